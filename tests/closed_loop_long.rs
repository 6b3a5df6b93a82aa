//! The closed loop on the paper's larger situations, j = 18 (18 targets)
//! and j = 34 (34 targets, no plan keeps every distance): the same harness
//! and verdicts as `tests/closed_loop.rs`, minutes of wall clock each, so
//! behind the `long-tests` feature and in release mode:
//!
//!     cargo test --release --features long-tests --test closed_loop_long j18   # in CI (.ci/run)
//!     cargo test --release --features long-tests --test closed_loop_long j34   # by hand, about 30 min
//!
//! j = 18 runs as the daemon and simulator come by default: steering by
//! heading, the 2.5 deg/s steering gear. j = 34 is kept as it was last run
//! through (30 min a run; not yet repeated with the defaults): the plan's
//! rudder ordered (`steer = "rudder"`) to a gear that follows it at once.

mod loop_support;

use loop_support::{self as closed, FAST_GEAR};
use pontus::config::{Config, SteerBy};
use pontus::sim::SimOptions;

/// j = 18 at 10 times real time: 25 min simulated, 2.5 min of wall clock.
#[test]
fn j18_closed_loop_keeps_ds_returns_to_course_and_loses_what_the_plan_loses() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j18");
    let plan = closed::offline_plan(&s);
    assert!(plan.feasible);
    let sim = SimOptions::default();
    let out = closed::pmp_loop(&s, sim, 10.0, 1500.0);
    eprint!("{}", pontus::sim::run::summary(&out.sim, &out.stats));
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    closed::assert_path_loss_near(&o, &plan, 0.10);
}

/// j = 34 at twice real time for an hour simulated (target 22 reaches its
/// CPA at 52 min). No plan keeps every distance here (target 13 starts
/// 0.985 nm away and closing), so each target must be passed as far off as
/// the offline plan passes it, or at Ds. The path loss is not compared:
/// the offline plan is a best effort for an infeasible problem, and the
/// loop, replanning every cycle as targets pass, ends elsewhere.
///
/// A solve for 34 targets takes about half a second of wall clock, which
/// does not speed up with the clock: the planner gets the wall-clock budget
/// it has at real time (0.8 s), so twice the default in the daemon's
/// seconds. At 5 times real time (0.16 s of wall clock a solve) most cycles
/// overran and one run passed target 13 at 0.43 nm.
#[test]
fn j34_closed_loop_passes_every_target_as_well_as_the_plan() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j34");
    let plan = closed::offline_plan(&s);
    let sim = SimOptions { rudder_rate_limit: FAST_GEAR, ..SimOptions::default() };
    let speed = 2.0;
    let mut config = Config::default_config().unwrap();
    config.planner_budget_s *= speed;
    config.steer = SteerBy::Rudder;
    let out = closed::pmp_loop_with(&s, sim, speed, 3600.0, 30.0, config);
    eprint!("{}", pontus::sim::run::summary(&out.sim, &out.stats));
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
}
