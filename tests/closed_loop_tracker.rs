//! The lock-step closed loop with the ARPA's tracking errors at the IMO
//! figures on (`SimOptions::tracker`): the daemon plans on the noisy
//! picture it receives, the simulator measures the true passings. With the
//! robust margin (the shipped default, `[robust]`) every target is passed
//! at its least achievable distance, within 5 m, on every seed. The same
//! seeds without the margin, for comparison, are an ignored test (they
//! double the loops' time): `cargo test --test closed_loop_tracker --
//! --ignored --nocapture`.
//! Also asserted: the errors reach the daemon (the loop differs from the
//! exact one), a seed repeats to the metre, and own ship is back on course.

mod common;
mod loop_support;

use loop_support as closed;
use pontus::config::Config;
use pontus::plan::Plan;
use pontus::scenario::Scenario;
use pontus::sim::SimOptions;
use pontus::sim::outcome::Outcome;
use pontus::sim::run::closed_loop::LoopOutcome;
use pontus::sim::tracker::TrackerNoise;

/// How far inside its least achievable distance a target may be passed,
/// metres: the bar for the loop under tracking errors.
const TOLERANCE_M: f64 = 5.0;

/// The tracker's seeds each loop runs.
const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];
/// j = 2 and j = 18: every target within the bar, back on course.
const J2_BAR: Bar = Bar { inside_m: TOLERANCE_M, on_course: true };
const J18_BAR: Bar = J2_BAR;

fn noisy(seed: u64) -> SimOptions {
    SimOptions { tracker: Some(TrackerNoise::imo(seed)), ..SimOptions::default() }
}

fn config(robust: bool) -> Config {
    let mut c = Config::default_config().unwrap();
    c.robust.enabled = robust;
    c
}

/// Each target's least achievable distance, metres: `min(Ds, d(0))`, or,
/// where no plan keeps every distance (the plan on the exact picture,
/// `offline`, is not feasible), the distance that plan passes it at if
/// less.
fn least(s: &Scenario, offline: &Plan, id: u32) -> f64 {
    let tg = s.targets.iter().find(|t| t.id == id).expect("a scenario target");
    let dreq = s.safe_distance.min(tg.pos.norm());
    let planned = offline.passings.iter().find(|p| p.target_id == id).map_or(dreq, |p| p.min_distance);
    if offline.feasible { dreq } else { dreq.min(planned) }
}

/// The largest shortfall below a least achievable distance over the run
/// and its straight continuation, metres (positive: inside it), of the
/// targets that start outside Ds and of those that start inside it.
fn shortfalls(s: &Scenario, offline: &Plan, o: &Outcome) -> (f64, f64) {
    let mut worst = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in &o.passings {
        let short = least(s, offline, p.target_id) - p.closest();
        let tg = s.targets.iter().find(|t| t.id == p.target_id).expect("a scenario target");
        if tg.pos.norm() >= s.safe_distance {
            worst.0 = worst.0.max(short);
        } else {
            worst.1 = worst.1.max(short);
        }
    }
    worst
}

fn lockstep(s: &Scenario, sim: SimOptions, duration: f64, robust: bool) -> LoopOutcome {
    closed::pmp_lockstep(s, sim, duration, 0.0, config(robust))
}

/// What a situation's loops must reach: how far inside its least
/// achievable distance a target starting inside Ds may be passed (one
/// starting outside, [`TOLERANCE_M`]), and whether own ship must be back
/// on course at the end.
struct Bar {
    inside_m: f64,
    on_course: bool,
}

/// `seeds` with the margin: every target within the bar of its least
/// achievable distance (and own ship back on course where the bar asks
/// it); printed, and beside it the same seed without the margin where
/// `compare` asks.
fn run(name: &str, duration: f64, seeds: &[u64], bar: Bar, compare: bool) {
    let _one = closed::one_at_a_time();
    let s = closed::scenario(name);
    let offline = closed::offline_plan(&s);
    let exact = lockstep(&s, SimOptions::default(), duration, true);
    let o = Outcome::of(&exact.sim);
    let (out_m, in_m) = shortfalls(&s, &offline, &o);
    eprintln!(
        "{name} exact picture, robust: shortfall {out_m:.1} m (targets starting inside Ds: {in_m:.1} m), path loss {:.0} m (offline plan {:.0} m)",
        o.path_loss, offline.path_loss
    );
    let mut bad = Vec::new();
    for &seed in seeds {
        let out = lockstep(&s, noisy(seed), duration, true);
        let o = Outcome::of(&out.sim);
        let (short, inside) = shortfalls(&s, &offline, &o);
        let off = o.final_heading_error.to_degrees();
        eprintln!(
            "{name} tracker seed {seed}: robust shortfall {short:.1} m (inside Ds {inside:.1} m), path loss {:.0} m, {off:+.2} deg off course at the end",
            o.path_loss
        );
        if compare {
            let none = Outcome::of(&lockstep(&s, noisy(seed), duration, false).sim);
            let (short_none, inside_none) = shortfalls(&s, &offline, &none);
            eprintln!(
                "{name} tracker seed {seed}, no margin: shortfall {short_none:.1} m (inside Ds {inside_none:.1} m), path loss {:.0} m, {:+.2} deg",
                none.path_loss,
                none.final_heading_error.to_degrees()
            );
        }
        if short > TOLERANCE_M {
            bad.push(format!("seed {seed}: {short:.1} m inside Dreq"));
        }
        if inside > bar.inside_m {
            bad.push(format!("seed {seed}: {inside:.1} m inside the least achievable distance"));
        }
        if bar.on_course && !o.on_course() {
            bad.push(format!("seed {seed}: {off:.2} deg off course at the end"));
        }
        assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
        assert_ne!(
            out.sim.track().last().map(|p| p.state.pos),
            exact.sim.track().last().map(|p| p.state.pos)
        );
        if seed == seeds[0] {
            let again = Outcome::of(&lockstep(&s, noisy(seed), duration, true).sim);
            assert_eq!(again, o, "seed {seed} repeats");
        }
    }
    assert!(bad.is_empty(), "{name}: {}", bad.join("; "));
}

#[test]
fn j2_with_the_tracker_errors() {
    run("lisowski2024-j2", 600.0, &SEEDS, J2_BAR, false);
}

/// Target 4 starts inside Ds: it must come no closer than it starts.
#[test]
fn j18_with_the_tracker_errors() {
    run("lisowski2024-j18", 1500.0, &SEEDS, J18_BAR, false);
}

/// Every target starting outside Ds is kept there (within 5 m), and own
/// ship is back on her course at the end. No plan
/// keeps target 13 at its Dreq (it starts 0.985 nm off and closing): its
/// bar is what the plan on the exact picture keeps, which has no room for
/// a margin, and which the loop misses by up to 2 % of Ds (as
/// tests/closed_loop_lockstep.rs allows the exact loop): the 2.5 deg/s
/// gear's first turn alone costs about 24 m on the exact picture, the
/// tracker's errors over the ten-minute ride along its domain more.
#[test]
fn j34_with_the_tracker_errors() {
    run("lisowski2024-j34", 3600.0, &SEEDS[..3], Bar { inside_m: 0.02 * 1852.0, on_course: true }, false);
}

/// j = 2 and j = 18 on the same seeds with and without the margin, both
/// printed (BENCHMARKS.md's closed-loop table); the margin's arm asserted
/// as above.
#[test]
#[ignore = "the comparison doubles the loops' time: run by hand"]
fn j2_and_j18_with_the_margin_against_none() {
    run("lisowski2024-j2", 600.0, &SEEDS, J2_BAR, true);
    run("lisowski2024-j18", 1500.0, &SEEDS, J18_BAR, true);
}
