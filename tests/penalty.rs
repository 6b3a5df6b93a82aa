//! The penalty-function planner, checked independently of it (the shared
//! re-flight of `tests/common`: the CSV's rudder column flown again in fine
//! steps, every distance sampled densely, the terminal conditions and the
//! reported figures recomputed), and measured against the constrained
//! maximum-principle planner on the same problems: the trade-off
//! BENCHMARKS.md reports.

mod common;

use pontus::plan::penalty::Penalty;
use pontus::plan::pmp::Pmp;
use pontus::plan::{Method, Planner, Problem};
use pontus::scenario::Scenario;

fn load(name: &str) -> Problem {
    let path = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{name}: {e}"));
    Problem::from_scenario(&s)
}

/// Feasible situations: the penalty plan verifies, keeps every target at
/// Dreq, and its path loss is within this fraction of the constrained
/// planner's: 5 % on the paper's situations, 10 % on single targets (the
/// overtaking one, with its long slow passing, reads about 9.5 %).
const PAPER_WITHIN: f64 = 0.05;
const SINGLE_WITHIN: f64 = 0.10;

fn feasible_case(name: &str, problem: &Problem, within: f64) -> (f64, f64) {
    let plan = Penalty::default().plan(problem);
    assert_eq!(plan.method, Method::Penalty);
    let checked = common::verify(problem, &plan);
    assert!(plan.feasible, "{name}: {:?}", plan.passings);
    assert!(
        checked.worst_shortfall <= 0.005 * problem.safe_distance,
        "{name}: {} m short",
        checked.worst_shortfall
    );
    let pmp = Pmp::default().plan(problem);
    assert!(pmp.feasible, "{name}: the constrained planner's plan is the yardstick");
    let ratio = plan.path_loss / pmp.path_loss;
    eprintln!(
        "{name}: penalty {:.1} m, pmp {:.1} m ({:+.2} %)",
        plan.path_loss,
        pmp.path_loss,
        100.0 * (ratio - 1.0)
    );
    assert!(
        ratio <= 1.0 + within,
        "{name}: path loss {:.1} m against pmp's {:.1} m",
        plan.path_loss,
        pmp.path_loss
    );
    (plan.path_loss, pmp.path_loss)
}

#[test]
fn the_paper_s_feasible_situations_verify_near_the_constrained_optimum() {
    for name in ["lisowski2024-j2", "lisowski2024-j18"] {
        feasible_case(name, &load(name), PAPER_WITHIN);
    }
}

#[test]
fn single_targets_verify_near_the_constrained_optimum() {
    for name in ["single-crossing-starboard", "single-crossing-port", "single-head-on", "single-overtaking"] {
        feasible_case(name, &load(name), SINGLE_WITHIN);
    }
}

#[test]
fn j34_s_best_effort_is_as_short_as_the_constrained_planner_s() {
    // No plan keeps target 13 (it starts inside Ds and closing): the
    // penalty's best effort verifies and falls short by no more than 5 m
    // beyond the constrained planner's least shortfall.
    let problem = load("lisowski2024-j34");
    let plan = Penalty::default().plan(&problem);
    let checked = common::verify(&problem, &plan);
    let pmp = common::verify(&problem, &Pmp::default().plan(&problem));
    eprintln!(
        "j34: penalty {:.1} m short, path loss {:.1} m; pmp {:.1} m short, path loss {:.1} m",
        checked.worst_shortfall, plan.path_loss, pmp.worst_shortfall, pmp.path_loss
    );
    assert!(!plan.feasible);
    assert!(
        checked.worst_shortfall <= pmp.worst_shortfall + 5.0,
        "{} against {}",
        checked.worst_shortfall,
        pmp.worst_shortfall
    );
}
