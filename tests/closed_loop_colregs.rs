//! The daemon held to the COLREGs (`[colregs]`, on in the shipped
//! configuration) steering j = 2 in lock step: every target passed at its
//! Dreq, back on course, the duties the offline plan with the rules keeps
//! kept in the loop by the independent checker of tests/colregs_check, and
//! the path loss near that plan's.

mod colregs_check;
mod common;
mod loop_support;

use colregs_check::{Track, judge, load};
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
    let mut csv = String::from("t_s,east_m,north_m,heading_deg,rate_deg_s,rudder_deg\n");
    for p in out.sim.track() {
        let hdg = p.state.psi.to_degrees().rem_euclid(360.0);
        csv += &format!("{:.1},{:.3},{:.3},{hdg:.4},0,0\n", p.t, p.state.pos.east, p.state.pos.north);
    }
    let path = format!("{}/fixtures/scenarios/lisowski2024-j2.toml", env!("CARGO_MANIFEST_DIR"));
    let verdicts = judge(&load(std::path::Path::new(&path)), &Track::parse(&csv));
    assert!(!verdicts.is_empty());
    assert!(verdicts.iter().all(|v| v.complies()), "{verdicts:?}");
    eprintln!("j2 held to the rules, in lock step: {o:?}\noffline plan: path loss {:.0} m", plan.path_loss);
}
