//! The robust margin is part of the problem (docs/PROBLEM.md, "Keeping Ds
//! under tracking errors"): with a margin m_j per target, every planner
//! keeps target j at Ds + m_j, and the re-flight check measures each plan
//! against that Dreq_j.

use pontus::plan::{Method, Problem, flown, planner};
use pontus::scenario::Scenario;

fn j2() -> Problem {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
    Problem::from_scenario(&Scenario::load(std::path::Path::new(p)).unwrap())
}

#[test]
fn every_planner_keeps_each_target_at_ds_plus_its_margin() {
    let margins = [150.0, 300.0];
    let ds = 1852.0;
    let p = Problem { margins: margins.to_vec(), ..j2() };
    for (j, m) in margins.iter().enumerate() {
        assert!((p.required(j) - (ds + m) / ds).abs() < 1e-12);
    }
    for method in [Method::Pmp, Method::Dp, Method::Penalty] {
        let plan = planner(method, Default::default(), Default::default()).plan(&p);
        assert!(plan.feasible, "{method:?}: {:?}", plan.passings);
        // Flown again from its rows against the same problem: the figures
        // the plan reports.
        let again = flown::passings(&p, &plan.rows);
        for (q, m) in again.iter().zip(margins) {
            assert!((q.required - (ds + m)).abs() < 1e-6, "{method:?}: {q:?}");
            let tolerance = flown::FEASIBILITY_TOLERANCE * ds;
            assert!(
                q.min_distance >= ds + m - tolerance,
                "{method:?}: target {} at {:.1} m",
                q.target_id,
                q.min_distance
            );
        }
        // Against the problem without margins the same plan keeps more
        // than Ds, and it costs path loss over the plan without them.
        let plain = planner(method, Default::default(), Default::default()).plan(&j2());
        assert!(
            plan.path_loss > plain.path_loss,
            "{method:?}: {} against {}",
            plan.path_loss,
            plain.path_loss
        );
        for q in flown::passings(&j2(), &plan.rows) {
            assert!(q.margin > 100.0, "{method:?}: {q:?}");
        }
    }
}

/// A target that starts inside its grown domain (but outside Ds) must come
/// no closer than it starts; one remembered at less is asked that; a
/// margin of 0, NaN or below 0 asks Ds.
#[test]
fn the_margin_is_capped_by_the_start_and_by_what_is_remembered() {
    let ds = 1852.0;
    let base = j2();
    let d0 = base.start_clearance(0);
    let p = Problem { margins: vec![ds * (d0 - 1.0) + 500.0, 0.0], ..base.clone() };
    assert_eq!(p.required(0), d0);
    assert_eq!(p.required(1), 1.0);
    let remembered = Problem { remembered: vec![Some(1.05), None], ..p.clone() };
    assert_eq!(remembered.required(0), 1.05);
    for m in [f64::NAN, -10.0, 0.0] {
        assert_eq!(Problem { margins: vec![m, m], ..base.clone() }.required(0), 1.0);
    }
    // Target j alone keeps its own margin.
    let q = Problem { margins: vec![100.0, 300.0], ..base };
    assert_eq!(q.only(1).required(0), q.required(1));
}
