//! The live closed loop on the paper's larger situations, j = 18 (18
//! targets) and j = 34 (34 targets, no plan keeps every distance): the same
//! harness as `tests/closed_loop.rs`, minutes of wall clock each, so behind
//! the `long-tests` feature and in release mode, and run by hand:
//!
//!     cargo test --release --features long-tests --test closed_loop_long
//!
//! Not in CI: on the wall clock the machine's timing is part of the run.
//! The same situations on one simulated clock, exactly and in seconds, are
//! in `tests/closed_loop_lockstep.rs`, and those run in CI.
//!
//! Both run as the daemon and simulator come by default (steering by
//! heading, the 2.5 deg/s steering gear); j = 34 also with the plan's rudder
//! ordered to a gear that follows it at once.

mod loop_support;

use loop_support::{self as closed, FAST_GEAR};
use pontus::config::SteerBy;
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
    // The 10 % verdict is the lock-step loop's; live, a busy machine's
    // stalls come on top.
    closed::assert_path_loss_near(&o, &plan, 0.25);
}

/// j = 34 at 10 times real time for an hour simulated (target 22 reaches
/// its CPA at 52 min): 6 min of wall clock. (At 20 times a cycle is 50 ms of
/// wall clock, and a cold search of a crowd, up to 35 ms, can miss that on
/// a busy machine.) No plan keeps every distance here (target 13 starts
/// 0.985 nm away and closing), so each target must be passed as far off as
/// the offline plan passes it, or at Ds. The path loss is not compared: the
/// offline plan is a best effort for an infeasible problem, and the loop,
/// replanning every cycle as targets pass, ends elsewhere.
///
/// The plan rides target 13's domain for ten minutes: a replan that took
/// the distance left (less the cycle's slip and the TTM's 0.001 nm steps)
/// as its new bar would ratchet it down, so the daemon remembers each
/// target's required distance for the manoeuvre, and a replan keeps what
/// the last plan kept.
///
/// The planner gets the wall-clock budget it has at real time (0.8 s) in
/// the daemon's seconds: a solve takes milliseconds, a cycle 100 ms of wall
/// clock.
fn j34_loop(sim: SimOptions, steer: SteerBy) {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j34");
    let plan = closed::offline_plan(&s);
    let speed = 10.0;
    let mut config = closed::exact_config();
    config.planner_budget_s *= speed;
    config.steer = steer;
    let out = closed::pmp_loop_with(&s, sim, speed, 3600.0, 30.0, config);
    eprint!("{}", pontus::sim::run::summary(&out.sim, &out.stats));
    assert_eq!(out.daemon.overruns, 0, "{:?}", out.daemon);
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
}

/// As the daemon and simulator come: steering by heading, the 2.5 deg/s
/// gear. The gear's slower first turn passes target 13 at 0.962 nm at 40 s,
/// 26 m nearer than the plan; the rest of the ride holds.
#[test]
fn j34_closed_loop_passes_every_target_as_well_as_the_plan() {
    j34_loop(SimOptions::default(), SteerBy::Heading);
}

/// The plan's rudder ordered (`steer = "rudder"`) to a gear that follows it
/// at once: the loop flies the plan as planned, so a replan's loss shows
/// undiluted.
#[test]
fn j34_closed_loop_flying_the_plan_s_rudder_passes_every_target_as_well_as_the_plan() {
    j34_loop(SimOptions { rudder_rate_limit: FAST_GEAR, ..SimOptions::default() }, SteerBy::Rudder);
}

/// How far inside its least achievable distance the 80 ms loop may pass a
/// target, metres: #37's 5 m.
const LEAST_ACHIEVABLE_SLACK_M: f64 = 5.0;

/// j = 34 at 10 times real time with the daemon's budget left as it is in
/// the daemon's seconds (0.8 s), 80 ms of wall clock: the anytime search
/// answers within it (the daemon asks its plan by 80 % of the budget), so
/// no plan is discarded for lateness, and every target is passed within
/// 5 m of the least distance achievable, the offline plan's where it falls
/// short of Ds (target 13, beyond escape). The plan's rudder is ordered to
/// a gear that follows it at once, so that what is measured is the
/// planner's: with the default 2.5 deg/s gear steered by heading the first
/// turn is slower than planned and passes target 13 some 25 m nearer than
/// the plan, whatever the budget (`j34_closed_loop_passes_every_target_as_well_as_the_plan`).
/// Six minutes of wall clock, and the machine's load is part of the run:
/// ignored unless asked for,
///
///     cargo test --release --features long-tests --test closed_loop_long -- --ignored
#[test]
#[ignore = "six minutes of wall clock, timing-dependent"]
fn j34_closed_loop_at_an_80_ms_budget_discards_no_plan_and_passes_every_target_as_well_as_it_can() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j34");
    let plan = closed::offline_plan(&s);
    let mut config = closed::exact_config();
    config.steer = SteerBy::Rudder;
    let sim = SimOptions { rudder_rate_limit: FAST_GEAR, ..SimOptions::default() };
    let out = closed::pmp_loop_with(&s, sim, 10.0, 3600.0, 30.0, config);
    eprint!("{}", pontus::sim::run::summary(&out.sim, &out.stats));
    let o = pontus::sim::outcome::Outcome::of(&out.sim);
    for (p, tg) in o.passings.iter().zip(&s.targets) {
        let dreq = s.safe_distance.min(tg.pos.norm());
        let planned = plan.passings.iter().find(|q| q.target_id == tg.id).map_or(dreq, |q| q.min_distance);
        let least = dreq.min(planned);
        eprintln!("target {}: passed at {:.1} m, least achievable {:.1} m", p.target_id, p.closest(), least);
        assert!(
            p.closest() >= least - LEAST_ACHIEVABLE_SLACK_M,
            "target {} passed at {:.1} m, {:.1} m inside the least achievable {:.1} m",
            p.target_id,
            p.closest(),
            least - p.closest(),
            least
        );
    }
    assert_eq!(out.daemon.overruns, 0, "plans later than the budget: {:?}", out.daemon);
    closed::assert_back_on_course(&o, 60.0);
}
