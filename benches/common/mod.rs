//! The situations the planner benches share: the paper's scenario files,
//! and j = 34 grown or cut to any number of targets. Only builds problems;
//! knows no planner and measures nothing.

use pontus::geo::Vec2;
use pontus::model::Target;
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

/// j = 2 with `n` targets: its own two, and beyond them ships keeping
/// station 5 to 12 nm off own ship (its course and speed: never a threat).
/// The manoeuvre stays j = 2's; what grows is the work every target costs
/// (screening, touches, the measured plan), apart from the search the
/// situation needs.
pub fn convoy(n: usize) -> Problem {
    let mut s = scenario("lisowski2024-j2.toml");
    s.targets.truncate(n);
    for k in 0..n.saturating_sub(s.targets.len()) {
        let range = 1852.0 * (5.0 + (k % 8) as f64);
        let bearing = k as f64 * 2.4;
        let pos = Vec2::new(range * bearing.sin(), range * bearing.cos());
        s.targets.push(Target::new(k as u32 + 3, pos, s.own_speed, s.own_course));
    }
    Problem::from_scenario(&s)
}
