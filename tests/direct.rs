//! The maximum-principle plans against an independent direct optimum
//! (tests/common/direct.rs: the rudder in pieces of one second, the model's
//! RK4, every distance penalised, the gradient by the discrete adjoint,
//! L-BFGS), started from the pmp plan itself and from dynamic programming's
//! plan (another basin, found by a global search). Every plan the direct
//! method returns is flown and measured from outside (`verify`).

mod common;

use common::{direct, verify};
use pontus::plan::dp::Dp;
use pontus::plan::pmp::Pmp;
use pontus::plan::{Plan, Planner, Problem};

fn problem(name: &str) -> Problem {
    let path = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Problem::from_scenario(&pontus::scenario::Scenario::load(std::path::Path::new(&path)).unwrap())
}

/// The direct optimum from `start`'s rudder, every target asked `asked`
/// (metres): its plan, verified.
fn direct_from(p: &Problem, start: &Plan, asked: Vec<f64>) -> (Plan, common::Checked) {
    let pieces = direct::optimise_asking(p, &direct::pieces_of(start, 60.0), asked);
    let plan = direct::plan_of(p, &pieces);
    let checked = verify(p, &plan);
    (plan, checked)
}

/// j = 2 and j = 18: the direct method, from the pmp plan or from dp's,
/// finds a plan that keeps every distance (3 m beyond Dreq), and none with
/// more than 1 % less path loss than pmp's. (Measured: j = 2 pmp 1097.8 m,
/// direct 1097.5 and 1097.8 m; j = 18 pmp 2014.2 m, direct 2007.6 and
/// 2007.0 m.)
#[test]
fn no_direct_optimum_beats_the_maximum_principle_by_1_percent_on_j2_and_j18() {
    for name in ["lisowski2024-j2", "lisowski2024-j18"] {
        for (from, c) in ["pmp", "dp"].iter().zip(assert_within_direct_of(&problem(name), name, 0.01)) {
            assert!(c.worst_shortfall <= 0.0, "{name} from {from}: {} m short", c.worst_shortfall);
        }
    }
}

/// j = 34, where the path rides target 13's domain for twenty minutes: with
/// target 13 asked what the pmp plan keeps of it and the rest Dreq (3 m
/// beyond), the direct method finds no plan with 1 % less path loss than
/// pmp's, which rides 13's domain on a boundary arc, then target 4's on a
/// second, and holds a few degrees off the course on a tail leg while
/// target 22 passes (1260 m; direct 1256 m from it, 1263 m from dp's plan).
/// The direct plans keep what they were asked.
#[test]
fn on_j34_no_direct_optimum_beats_the_maximum_principle_by_1_percent() {
    let p = problem("lisowski2024-j34");
    let pmp = Pmp::default().plan(&p);
    let mine = verify(&p, &pmp);
    let kept13 = pmp.passings.iter().find(|q| q.target_id == 13).map(|q| q.min_distance).unwrap_or(0.0);
    let asked: Vec<f64> = p
        .targets
        .iter()
        .map(|t| if t.id == 13 { kept13 } else { p.safe_distance.min(t.pos.norm()) + 3.0 })
        .collect();
    let mut best = f64::INFINITY;
    for start in [pmp.clone(), Dp::default().plan(&p)] {
        let (_, c) = direct_from(&p, &start, asked.clone());
        for (j, t) in p.targets.iter().enumerate() {
            let dreq = p.safe_distance.min(t.pos.norm());
            let want = if t.id == 13 { kept13 - 1.0 } else { dreq };
            assert!(
                c.min_distance[j] >= want,
                "target {} at {:.1} m, asked {want:.1}",
                t.id,
                c.min_distance[j]
            );
        }
        best = best.min(c.path_loss);
    }
    assert!(mine.path_loss <= 1.01 * best, "pmp {:.1} m, direct {best:.1} m", mine.path_loss);
}

/// The seeded family 1000–1019 (1 to 40 targets): from the pmp plan and
/// from dp's, the direct method finds a plan that keeps every distance (3 m
/// beyond Dreq), and none with more than 1 % less path loss than pmp's.
/// On 1008 (40 targets) dp's lattice weaves through the crowd 415 m short;
/// dp's path smoothed clear of the domains first (`pmp::smooth`) seeds
/// pmp's plan there.
///
/// In two halves of about equal work, so the test threads share it.
#[test]
fn the_seeded_family_is_within_1_percent_of_the_direct_optimum() {
    for (seed, n) in seeded_half(0) {
        assert_within_direct(seed, n, 0.01);
    }
}

/// The other half of the seeded family (see above).
#[test]
fn the_rest_of_the_seeded_family_is_within_1_percent_of_the_direct_optimum() {
    for (seed, n) in seeded_half(1) {
        assert_within_direct(seed, n, 0.01);
    }
}

/// Half `half` (0 or 1) of the seeded family 1000–1019 as (seed, targets):
/// the situations by size, largest first, dealt alternately, so each half
/// has about the same work.
fn seeded_half(half: usize) -> Vec<(u64, usize)> {
    let mut by_size: Vec<(u64, usize)> =
        common::SEEDED_TARGETS.iter().enumerate().map(|(i, &n)| (1000 + i as u64, n)).collect();
    by_size.sort_by_key(|&(seed, n)| (std::cmp::Reverse(n), seed));
    by_size.into_iter().skip(half).step_by(2).collect()
}

/// Seeded situation `seed` of `n` targets: see [`assert_within_direct_of`].
fn assert_within_direct(seed: u64, n: usize, slack: f64) {
    let p = Problem::from_scenario(&common::random_scenario(seed, n));
    assert_within_direct_of(&p, &format!("seed {seed}"), slack);
}

/// `p` (named `label` in failures): pmp keeps every distance, and from its
/// plan and from dp's the direct method finds a feasible plan (asked 3 m
/// beyond Dreq) and none with more than `slack` less path loss than pmp's.
/// The direct plans' checks, from pmp's plan first.
fn assert_within_direct_of(p: &Problem, label: &str, slack: f64) -> Vec<common::Checked> {
    let pmp = Pmp::default().plan(p);
    let mine = verify(p, &pmp);
    assert!(pmp.feasible, "{label}");
    let asked = direct::asked_beyond_dreq(p, 3.0);
    let mut checks = Vec::new();
    for (from, start) in [("pmp", pmp.clone()), ("dp", Dp::default().plan(p))] {
        let (plan, c) = direct_from(p, &start, asked.clone());
        assert!(plan.feasible, "{label} from {from}: {} m short", c.worst_shortfall);
        assert!(
            mine.path_loss <= (1.0 + slack) * c.path_loss + 1.0,
            "{label}: the direct optimum from {from} loses {:.1} m, pmp {:.1} m",
            c.path_loss,
            mine.path_loss
        );
        checks.push(c);
    }
    checks
}

/// Threads between targets in the family 2000–2079: the second stage
/// samples its space where two targets or more shape the plan and tries
/// crossings of the course, and the later stages sample too. On 2052 (five
/// targets) and 2009 (24 targets) pmp is within 1 % of the direct optimum
/// from either start.
#[test]
fn threads_between_targets_are_found() {
    for (seed, n) in [(2052, 5), (2009, 24)] {
        assert_within_direct(seed, n, 0.01);
    }
}

/// Long encounters against one or two targets, where the lattice seed
/// runs: 5042 (overtaking slowly across the bow), 5093 and 5113 (crossing
/// far off), 6074 and 6113 (a slow target starting near its domain). pmp
/// is within 1 % of the direct optimum from either start.
#[test]
fn long_encounters_against_one_or_two_targets_are_within_1_percent() {
    for (seed, n) in [(5042, 1), (5093, 2), (5113, 2), (6074, 1), (6113, 2)] {
        assert_within_direct(seed, n, 0.01);
    }
}

/// Where no domain is met twice, the two touches that shape the plan most
/// each get an arc guess. Situation 1002 (three targets) is shaped by the
/// second: with the largest alone pmp lost 635.0 m, 4.5 % above the direct
/// optimum (607.4 m from pmp's plan); with both 608.2 m, within 1 %.
#[test]
fn the_second_single_touch_gets_its_arc_too() {
    let p = Problem::from_scenario(&common::random_scenario(1002, 3));
    let pmp = Pmp::default().plan(&p);
    let mine = verify(&p, &pmp);
    assert!(pmp.feasible);
    let arcs = pmp.diagnostics.json()["layout"]["boundary_arcs"].as_array().map_or(0, |a| a.len());
    assert!(arcs >= 1, "{}", pmp.diagnostics.json()["layout"]);
    let asked = direct::asked_beyond_dreq(&p, 3.0);
    let mut best = f64::INFINITY;
    for start in [pmp.clone(), Dp::default().plan(&p)] {
        let (plan, c) = direct_from(&p, &start, asked.clone());
        if plan.feasible {
            best = best.min(c.path_loss);
        }
    }
    assert!(best.is_finite(), "no feasible direct optimum");
    assert!(mine.path_loss <= 1.01 * best + 1.0, "pmp {:.1} m, direct optimum {best:.1} m", mine.path_loss);
}

/// Return-to-route: the direct method penalises the cross-track offset at
/// the end as well, and from the pmp plan and from dp's it finds a plan
/// that keeps every distance and ends on the route (`verify`: within
/// 50 m), and none with more than 1 % less path loss than pmp's. j = 2 to
/// the route (pmp 1250.1 m; direct 1247.1 m from it, 1244.2 m from dp's),
/// and the one-target 5004 and 5048 (407.6 and 680.0 m; direct 406.7 and
/// 680.2 m from pmp's plan).
#[test]
fn return_to_route_plans_are_within_1_percent_of_the_direct_optimum() {
    let route = |mut s: pontus::scenario::Scenario| {
        s.mode = pontus::plan::TerminalMode::ReturnToRoute;
        Problem::from_scenario(&s)
    };
    let path = format!("{}/fixtures/scenarios/lisowski2024-j2.toml", env!("CARGO_MANIFEST_DIR"));
    let j2 = pontus::scenario::Scenario::load(std::path::Path::new(&path)).unwrap();
    assert_within_direct_of(&route(j2), "j = 2 to the route", 0.01);
    for seed in [5004, 5048] {
        assert_within_direct_of(
            &route(common::random_scenario(seed, 1)),
            &format!("{seed} to the route"),
            0.01,
        );
    }
}

/// The direct method's gradient (the discrete adjoint) is the objective's:
/// against forward differences on j = 2 from the pmp plan, penalties on.
#[test]
fn the_direct_method_s_adjoint_is_the_objective_s_gradient() {
    let p = problem("lisowski2024-j2");
    let start = direct::pieces_of(&Pmp::default().plan(&p), 60.0);
    let (f0, g) = direct::objective(&p, &start, 1e4);
    let max = p.ship.max_rudder;
    for k in [5, 30, 100, start.len() / 2] {
        let h = 1e-6;
        let w = (start[k] / max).clamp(-0.999, 0.999).asin() + h;
        let mut moved = start.clone();
        moved[k] = max * w.sin();
        let fd = (direct::objective(&p, &moved, 1e4).0 - f0) / h;
        assert!((g[k] - fd).abs() <= 1e-3 * fd.abs().max(1e-3), "piece {k}: adjoint {} against {fd}", g[k]);
    }
}
