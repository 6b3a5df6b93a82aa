//! The closed loop on one simulated clock (`sim::run::lockstep`): the
//! daemon's gateway and planner and the simulator in one thread, the orders
//! a fixed latency late. A run is exact: the verdicts on steering (path
//! loss against the offline plan, the heading settling, j = 18 and j = 34
//! over an hour) are measured here, on any machine, in seconds. The same
//! daemon behind its real pty and UDP on the wall clock is
//! `tests/closed_loop.rs`.

mod common;
mod loop_support;

use loop_support::{self as closed, FAST_GEAR};
use pontus::config::{Config, SteerBy};
use pontus::sim::SimOptions;

/// The shipped configuration without the robust margin: these loops are
/// measured against the plan made on the exact picture.
fn defaults() -> Config {
    closed::exact_config()
}

/// j = 2 as the daemon and simulator come (steering by heading, the
/// 2.5 deg/s gear): every target passed at Ds (2 % for sensor timing),
/// back on its course, within 10 % of the offline plan's path loss; and a
/// second run is the same run to the metre.
#[test]
fn j2_keeps_ds_returns_to_course_and_loses_what_the_plan_loses() {
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let out = closed::pmp_lockstep(&s, SimOptions::default(), 600.0, 0.0, defaults());
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    closed::assert_path_loss_near(&o, &plan, 0.10);
    assert!(out.stats.orders_applied > 500 && out.stats.orders_refused == 0, "{:?}", out.stats);
    assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
    let again = closed::pmp_lockstep(&s, SimOptions::default(), 600.0, 0.0, defaults());
    let (a, b) = (out.sim.track(), again.sim.track());
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(b).all(|(p, q)| p.state.pos == q.state.pos && p.rudder == q.rudder));
    eprintln!("j2 in lock step: {o:?}\noffline plan: path loss {:.0} m", plan.path_loss);
}

/// Steered by heading through the default gear, own ship steadies after
/// the manoeuvre: heading within 0.3 deg rms of the course, rudder under
/// 3 deg, and every order a heading to steer (HTC mode H), none a rudder
/// angle.
#[test]
fn j2_with_the_default_steering_gear_steadies_on_its_course() {
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let out = closed::pmp_lockstep(&s, SimOptions::default(), 600.0, 0.0, defaults());
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 120.0);
    let since = o.back_on_course_at.unwrap_or(0.0);
    let tail: Vec<_> = out.sim.track().iter().filter(|p| p.t >= since).collect();
    let off = |p: &&pontus::sim::TrackPoint| pontus::units::wrap_pi(p.state.psi - s.own_course).to_degrees();
    let rms = (tail.iter().map(|p| off(p).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
    let rudder = tail.iter().map(|p| p.rudder.to_degrees().abs()).fold(0.0, f64::max);
    assert!(rms < 0.3, "heading {rms:.2} deg rms off course after {since:.0} s");
    assert!(rudder < 3.0, "rudder up to {rudder:.1} deg after {since:.0} s");
    assert!(!out.bridge.orders.is_empty());
    assert!(out.bridge.orders.iter().all(|(_, r)| r.is_none()), "a rudder angle was ordered");
    assert_eq!(out.bridge.heard.get("ROR"), None);
}

/// What the live loop's timing does to the loop, swept: the daemon's
/// sentences 0 to 0.5 s late, and its cycle at ten phases against the
/// sensors' ticks. Fifty runs; in every one each target is passed at Ds
/// (to 0.1 %), own ship comes back to its course, and the path loss is
/// within 10 % of the plan's (half of them within 5 %). The sweep holds
/// with the offline plans' 2 m margin as with the daemon's 5 m (`[pmp]
/// margin_m`), and is asserted alike; the 5 m are room for the steering
/// gear to lag the plan near a closest approach.
#[test]
fn j2_over_the_loop_s_latencies_and_phases() {
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let sweep = |margin: Option<f64>| {
        let mut runs = Vec::new();
        for latency in [0.0, 0.1, 0.2, 0.3, 0.5] {
            for k in 0..10 {
                let phase = 1.0 + 0.1 * k as f64;
                let mut config = defaults();
                if let Some(m) = margin {
                    config.pmp.margin_m = m;
                }
                let out =
                    closed::pmp_lockstep_phased(&s, SimOptions::default(), 600.0, latency, phase, config);
                let o = closed::verdict(&s, &out, &plan, 0.02);
                closed::assert_back_on_course(&o, 60.0);
                let closest = o.passings.iter().map(|p| p.closest()).fold(f64::INFINITY, f64::min);
                runs.push((o.path_loss, closest, latency, phase));
            }
        }
        runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        runs
    };
    let runs = sweep(None);
    let (median, worst) = (runs[runs.len() / 2], runs[runs.len() - 1]);
    let nearest = runs.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    eprintln!(
        "j2 swept: plan {:.0} m; median {median:?}, worst {worst:?}, nearest {nearest:?}",
        plan.path_loss
    );
    assert!(nearest.1 >= 0.999 * s.safe_distance, "nearest {nearest:?}");
    assert!(median.0 <= 1.05 * plan.path_loss, "median {median:?}, plan {:.0} m", plan.path_loss);
    assert!(worst.0 <= 1.10 * plan.path_loss, "worst {worst:?}, plan {:.0} m", plan.path_loss);
    assert!(runs[0].0 >= 0.97 * plan.path_loss, "best {:?}: less than the plan?", runs[0]);
    // The offline margin in the daemon: no tail of runs that lose more.
    let tight = sweep(Some(2.0));
    let worst_tight = tight[tight.len() - 1];
    let nearest_tight = tight.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    eprintln!("with a 2 m margin: worst {worst_tight:?}, nearest {nearest_tight:?}");
    assert!(nearest_tight.1 >= 0.999 * s.safe_distance, "2 m margin: nearest {nearest_tight:?}");
    assert!(
        worst_tight.0 <= 1.10 * plan.path_loss,
        "2 m margin: worst {worst_tight:?}, plan {:.0} m",
        plan.path_loss
    );
}

/// j = 18 for 25 minutes: every target at Ds, back on course, within 10 %
/// of the plan's path loss.
#[test]
fn j18_keeps_ds_returns_to_course_and_loses_what_the_plan_loses() {
    let s = closed::scenario("lisowski2024-j18");
    let plan = closed::offline_plan(&s);
    assert!(plan.feasible);
    let out = closed::pmp_lockstep(&s, SimOptions::default(), 1500.0, 0.0, defaults());
    eprint!("{}", pontus::sim::run::summary(&out.sim, &out.stats));
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    closed::assert_path_loss_near(&o, &plan, 0.10);
}

/// j = 34 for an hour simulated (target 22 reaches its CPA at 52 min). No
/// plan keeps every distance (target 13 starts 0.985 nm away and closing),
/// so each target must be passed as far off as the offline plan passes
/// it, or at Ds. The path loss is not compared: the offline plan is a best
/// effort for an infeasible problem, and the loop, replanning every cycle
/// as targets pass, ends elsewhere. This is the run that found the ratchet
/// (target 13 passed at 1700 m against the plan's 1806 m).
fn j34_loop(sim: SimOptions, steer: SteerBy) {
    let s = closed::scenario("lisowski2024-j34");
    let plan = closed::offline_plan(&s);
    let mut config = defaults();
    config.steer = steer;
    let out = closed::pmp_lockstep(&s, sim, 3600.0, 0.0, config);
    eprint!("{}", pontus::sim::run::summary(&out.sim, &out.stats));
    assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
}

/// As the daemon and simulator come: steering by heading, the 2.5 deg/s gear.
#[test]
fn j34_passes_every_target_as_well_as_the_plan() {
    j34_loop(SimOptions::default(), SteerBy::Heading);
}

/// The plan's rudder ordered (`steer = "rudder"`) to a gear that follows it
/// at once: the loop flies the plan as planned, so a replan's loss shows
/// undiluted.
#[test]
fn j34_flying_the_plan_s_rudder_passes_every_target_as_well_as_the_plan() {
    j34_loop(SimOptions { rudder_rate_limit: FAST_GEAR, ..SimOptions::default() }, SteerBy::Rudder);
}

/// A crowd of the seeded family replanned every cycle for an hour, with the
/// plan's rudder ordered to a gear that follows it at once: every target
/// passed as far off as the offline plan (2 %), back on course, no plan
/// refused.
fn a_family_crowd_flown_as_planned(seed: u64, n: usize) {
    let s = common::random_scenario(seed, n);
    let plan = closed::offline_plan(&s);
    let mut config = defaults();
    config.steer = SteerBy::Rudder;
    let sim = SimOptions { rudder_rate_limit: FAST_GEAR, ..SimOptions::default() };
    let out = closed::pmp_lockstep(&s, sim, 3600.0, 0.0, config);
    assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
    assert!(out.daemon.plans > 3000, "{:?}", out.daemon);
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    eprintln!("{seed} in lock step: {o:?}");
}

/// 2008 (17 targets; the offline plan keeps every distance within
/// PROBLEM.md's tolerance): a steady hard turn's rate may read a little
/// above the model's steady rate of full rudder (0.0552100 against
/// 0.0551997 rad/s), and pmp's turn takes it without a panic. (Steered by
/// heading through the 2.5 deg/s gear the same loop falls 81 m short of a
/// target: the planner does not model the autopilot or the rudder's rate.)
#[test]
fn a_family_crowd_replanned_every_cycle_passes_every_target_as_the_plan() {
    a_family_crowd_flown_as_planned(2008, 17);
}

/// 2072 (25 targets): the daemon's first plan decides it. Without boundary
/// arcs that plan falls 156 m short of target 13, which the offline plan,
/// riding its domain, keeps, and every warm replan keeps what the ship was
/// left with. With the arcs (the daemon's default) it keeps every distance
/// within 2 m.
#[test]
fn a_crowd_the_first_plan_decides_is_passed_as_the_plan() {
    a_family_crowd_flown_as_planned(2072, 25);
}

/// 2034 (39 targets): no plan keeps every distance, and the daemon's first
/// plan decides the loop. That plan keeps at Dreq every target that does
/// not set its largest shortfall (the next test), and the loop, flying the
/// plan's rudder, passes every target as far off as the offline plan
/// (2 %), and is back on course within the hour. (Steered by heading
/// through the 2.5 deg/s gear it passes two targets 23 and 29 m closer
/// than that: the planner models neither the autopilot nor the rudder's
/// rate. About 3 min in the test profile.)
#[test]
fn a_crowd_whose_first_plan_is_a_best_effort_is_passed_as_the_plan() {
    a_family_crowd_flown_as_planned(2034, 39);
}

/// A crowd of 36 (2005) as the daemon and simulator come: steering by
/// heading through the 2.5 deg/s gear, replanned every cycle for an hour.
/// Every target passed as far off as the offline plan, to PROBLEM.md's
/// tolerance (0.5 % of Ds), no plan refused. (At the hour the ship is
/// still manoeuvring among the crowd, 10 deg off its course, with three
/// targets still to pass: their closest approaches ahead count too.)
#[test]
fn a_crowd_steered_by_heading_passes_every_target_as_the_plan() {
    let s = common::random_scenario(2005, 36);
    let plan = closed::offline_plan(&s);
    let out = closed::pmp_lockstep(&s, SimOptions::default(), 3600.0, 0.0, defaults());
    assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
    let o = closed::verdict(&s, &out, &plan, 0.005);
    eprintln!("2005 in lock step: {o:?}");
}

/// Boxed in: j = 34's targets repeated to 50 and to 100. No plan keeps
/// every distance (the offline plans fall 16 m short of target 13, which
/// is beyond escape, and keep every other target); for an hour the loop
/// replans through it, passes every target as far off as the offline plan
/// (2 %), and comes back to its course. No plan it acts on falls short of
/// a target other than 13, passed within the hour, by more than 0.5 % of
/// Ds, warm replans and cold searches in the crowd alike.
#[test]
fn boxed_in_the_loop_passes_every_target_as_well_as_the_plan() {
    use std::sync::{Arc, Mutex};
    for n in [50, 100] {
        let s = closed::crowd(n);
        let plan = closed::offline_plan(&s);
        assert!(!plan.feasible, "{n} targets: a plan keeps every distance?");
        // Each cycle's worst margin to a target other than 13 within the hour.
        let worst = Arc::new(Mutex::new((f64::INFINITY, 0.0, 0u32)));
        let seen = worst.clone();
        let watch = move |p: &pontus::plan::Problem, plan: &pontus::plan::Plan| {
            let mut w = seen.lock().unwrap_or_else(|e| e.into_inner());
            for q in plan.passings.iter().filter(|q| q.target_id != 13 && q.at <= 3600.0) {
                if q.margin < w.0 {
                    *w = (q.margin, p.time, q.target_id);
                }
            }
        };
        let out = closed::pmp_lockstep_watched(&s, 3600.0, defaults(), watch);
        let (margin, at, id) = *worst.lock().unwrap_or_else(|e| e.into_inner());
        assert!(
            margin >= -0.005 * s.safe_distance,
            "{n} targets: the plan at {at:.0} s falls {:.1} m short of target {id}",
            -margin
        );
        eprint!("{n} targets: {}", pontus::sim::run::summary(&out.sim, &out.stats));
        assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
        let o = closed::verdict(&s, &out, &plan, 0.02);
        closed::assert_back_on_course(&o, 60.0);
    }
}

/// Bellman's dynamic programming steers the same loop (the paper's
/// comparison, closed): on j = 2, j = 18 and j = 34 every target passed as
/// far off as dp's own offline plan (2 %), back on course, and within 10 %
/// of that plan's path loss.
#[test]
fn dp_steers_the_loop_too() {
    use pontus::plan::Planner;
    for (name, duration) in
        [("lisowski2024-j2", 600.0), ("lisowski2024-j18", 1500.0), ("lisowski2024-j34", 3600.0)]
    {
        let s = closed::scenario(name);
        let offline = pontus::plan::dp::Dp::default().plan(&pontus::plan::Problem::from_scenario(&s));
        let mut config = defaults();
        config.planner = pontus::plan::Method::Dp;
        let first_cycle = config.cycle_s;
        let out = closed::lockstep(&s, SimOptions::default(), duration, 0.0, first_cycle, config);
        assert_eq!(out.daemon.refused_plans, 0, "{name}: {:?}", out.daemon);
        let o = closed::verdict(&s, &out, &offline, 0.02);
        closed::assert_back_on_course(&o, 60.0);
        closed::assert_path_loss_near(&o, &offline, 0.10);
    }
}

/// A best effort keeps at Dreq every target that does not set its largest
/// shortfall (PROBLEM.md). 2034 (39 targets): no plan keeps every
/// distance, and the daemon's first plan (t = 1 s) is one. Its search
/// meets two ways through 0.5 mm apart at 713.6 m short: one with six
/// targets at that and the rest at Dreq, one a little less short that
/// leaves five more targets 139-669 m short. Largest shortfalls within
/// PROBLEM.md's tolerance rank as one, and the other targets' shortfalls
/// rank before the path loss. Re-flown here: every target short by more
/// than the tolerance is short within it of the largest.
#[test]
fn a_best_effort_keeps_the_targets_that_do_not_set_its_shortfall() {
    use std::sync::{Arc, Mutex};
    let s = common::random_scenario(2034, 39);
    let first = Arc::new(Mutex::new(None));
    let seen = first.clone();
    let watch = move |p: &pontus::plan::Problem, plan: &pontus::plan::Plan| {
        let mut f = seen.lock().unwrap_or_else(|e| e.into_inner());
        if f.is_none() {
            *f = Some((p.clone(), plan.clone()));
        }
    };
    closed::pmp_lockstep_watched(&s, 1.5, defaults(), watch);
    let (p, plan) = first.lock().unwrap_or_else(|e| e.into_inner()).take().expect("a plan at t = 1 s");
    common::assert_a_best_effort_keeping_the_rest(&p, &common::verify(&p, &plan), "2034's first plan");
}
