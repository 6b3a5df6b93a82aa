//! The daemon held to the COLREGs (`[colregs]`, on in the shipped
//! configuration) steering j = 2 in lock step: every target passed at its
//! Dreq, back on course, the duties the offline plan with the rules keeps
//! kept in the loop by the independent checker of tests/colregs_check, and
//! the path loss near that plan's; and so with every cycle's plan cut short
//! by its deadline, as a live loop at 40 times real time cuts it.

mod colregs_check;
mod common;
mod loop_support;

use colregs_check::{Track, alteration, judge, load};
use loop_support as closed;
use pontus::config::Config;
use pontus::plan::colregs::rules::Rules;
use pontus::plan::{Planner, Problem};
use pontus::sim::SimOptions;

#[test]
fn j2_held_to_the_rules_keeps_ds_and_the_duties_in_the_loop() {
    let config = Config::default_config().unwrap();
    let settings = config.colregs.expect("the shipped configuration holds plans to the rules");
    let s = closed::scenario("lisowski2024-j2");
    let problem = Problem::from_scenario(&s);
    let rules = Rules::of_problem(&problem, settings);
    let plan = pontus::plan::pmp::Pmp::default().plan(&Problem { rules: Some(rules), ..problem });
    assert!(plan.feasible && plan.colregs.iter().all(|c| c.complies()), "{:?}", plan.colregs);
    let mut config = config;
    config.planner = pontus::plan::Method::Pmp;
    let out =
        closed::lockstep_as_configured(&s, SimOptions::default(), 900.0, 0.0, config.cycle_s, config.clone());
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    closed::assert_path_loss_near(&o, &plan, 0.10);
    // The loop's own track, judged as a plan's would be.
    let csv = track_csv(&out);
    let path = format!("{}/fixtures/scenarios/lisowski2024-j2.toml", env!("CARGO_MANIFEST_DIR"));
    let verdicts = judge(&load(std::path::Path::new(&path)), &Track::parse(&csv));
    assert!(!verdicts.is_empty());
    assert!(verdicts.iter().all(|v| v.complies()), "{verdicts:?}");
    eprintln!("j2 held to the rules, in lock step: {o:?}\noffline plan: path loss {:.0} m", plan.path_loss);
}

/// The loop's track as the plan CSV's columns (heading only): what the
/// independent checker reads.
fn track_csv(out: &pontus::sim::run::closed_loop::LoopOutcome) -> String {
    let mut csv = String::from("t_s,east_m,north_m,heading_deg,rate_deg_s,rudder_deg\n");
    for p in out.sim.track() {
        let hdg = p.state.psi.to_degrees().rem_euclid(360.0);
        csv += &format!("{:.1},{:.3},{:.3},{hdg:.4},0,0\n", p.t, p.state.pos.east, p.state.pos.north);
    }
    csv
}

/// The daemon's cycle budget at `pontus demo --speed 40` is 1/40 of the
/// shipped 0.8 s (16 ms, 80 % of it searched): j = 2's whole search held
/// to the rules polls its deadline about 140 times, in 4-9 ms here (2
/// cores shared), so the live loop's deadline passes anywhere in it, from
/// before its first poll on a stalled cycle to never. In lock step each
/// cycle is cut at a fixed count of polls instead, each count a run: the
/// first plan and every warm replan alike. In every run every heading
/// ordered is to starboard of the course (a degree of slack for the return
/// turn's overshoot) and the ship alters by more than Rule 8's 30 deg,
/// every target is passed at Ds, own ship is back on course, and the duties
/// are kept as the independent checker judges the track.
#[test]
fn j2_held_to_the_rules_under_the_demo_s_deadline_never_alters_to_port() {
    use std::sync::{Arc, atomic::AtomicUsize, atomic::Ordering};
    let s = closed::scenario("lisowski2024-j2");
    let path = format!("{}/fixtures/scenarios/lisowski2024-j2.toml", env!("CARGO_MANIFEST_DIR"));
    let situation = load(std::path::Path::new(&path));
    let mut config = Config::default_config().unwrap();
    config.planner = pontus::plan::Method::Pmp;
    let problem = Problem::from_scenario(&s);
    let rules = Rules::of_problem(&problem, config.colregs.expect("rules on"));
    let plan = pontus::plan::pmp::Pmp::default().plan(&Problem { rules: Some(rules), ..problem });
    for polls in [0, 3, 10, 30, 100] {
        let (inner, steering) = pontus::daemon::planner_for(&config).unwrap();
        let cut = Arc::new(AtomicUsize::new(0));
        let planner = Box::new(closed::CutAfterPolls { inner, polls, cut: cut.clone() });
        let mut setup =
            pontus::sim::run::lockstep::Lockstep::new(s.clone(), config.clone(), planner, steering);
        setup.duration = 900.0;
        // The heading ordered, off the course, at every tick.
        let (mut most_port, mut orders) = (0.0f64, 0usize);
        let out = pontus::sim::run::lockstep::run(setup, &mut |sim, _| {
            if let Some(h) = sim.heading_order() {
                most_port = most_port.min(pontus::units::wrap_pi(h - s.own_course).to_degrees());
                orders += 1;
            }
            true
        })
        .unwrap();
        let name = format!("cut after {polls} polls");
        assert!(cut.load(Ordering::Relaxed) > 0, "{name}: no cycle was cut short");
        assert!(orders > 500, "{name}: {orders} ticks with a heading ordered");
        assert!(most_port >= -1.0, "{name}: a heading ordered {most_port:.1} deg to port of the course");
        let o = closed::verdict(&s, &out, &plan, 0.02);
        closed::assert_back_on_course(&o, 60.0);
        let track = Track::parse(&track_csv(&out));
        let a = alteration(&situation, &track);
        assert!(a.first_side > 0.0 && a.largest_deg > 30.0, "{name}: {a:?}");
        let verdicts = judge(&situation, &track);
        assert!(!verdicts.is_empty() && verdicts.iter().all(|v| v.complies()), "{name}: {verdicts:?}");
        eprintln!(
            "{name}: {} of the cycles cut; largest alteration {:.1} deg; {o:?}",
            cut.load(Ordering::Relaxed),
            a.largest_deg
        );
    }
}
