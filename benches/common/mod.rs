//! The situations the planner benches share: the paper's scenario files,
//! and j = 34 grown or cut to any number of targets. Only builds problems;
//! knows no planner and measures nothing.

use pontus::plan::Problem;
use pontus::scenario::Scenario;
use std::path::Path;

/// A scenario of fixtures/scenarios by file name.
pub fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenarios").join(name);
    Scenario::load(&path).expect("paper scenario loads")
}

/// The numbers of targets the growth benches plan for.
pub const TARGET_COUNTS: [usize; 7] = [2, 5, 10, 20, 34, 50, 100];

/// The j = 34 situation with `n` targets: its own, cut to `n`, or repeated
/// with small offsets beyond 34 (every planner's growth bench uses this).
pub fn crowd(n: usize) -> Problem {
    Problem::from_scenario(&scenario("lisowski2024-j34.toml").with_targets(n))
}
