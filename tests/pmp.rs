//! The maximum-principle planner, checked from outside: every plan is
//! re-integrated and re-measured independently (tests/common), on the
//! paper's scenarios, on a seeded random family, against a brute-force
//! search over its manoeuvre family, and under mirroring.

mod common;

use common::{SEEDED_TARGETS, family_2000, random_scenario, verify};
use pontus::plan::TerminalMode;
use pontus::plan::pmp::Pmp;
use pontus::plan::{HoldCourse, Planner, Problem};
use pontus::scenario::Scenario;
use std::path::Path;

fn scenario(name: &str) -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenarios").join(name))
        .expect("scenario loads")
}

fn plan(problem: &Problem) -> pontus::plan::Plan {
    Pmp::default().plan(problem)
}

/// `s` in return-to-route mode.
fn to_the_route(mut s: Scenario) -> Problem {
    s.mode = TerminalMode::ReturnToRoute;
    Problem::from_scenario(&s)
}

#[test]
fn paper_j2_is_passed_safely_and_back_on_course() {
    let p = Problem::from_scenario(&scenario("lisowski2024-j2.toml"));
    let plan = plan(&p);
    let c = verify(&p, &plan);
    assert!(plan.feasible, "j2 has a feasible plan");
    assert_eq!(plan.diagnostics.json()["planned_worst_shortfall_m"], serde_json::json!(0.0));
    assert!(plan.is_manoeuvre());
    // Target 1 crosses from port on a collision course: it sets the path.
    assert!(c.min_distance[0] >= 1852.0 * 0.995);
    // The manoeuvre costs far less than a wide detour (about 1.1 km here).
    assert!(c.path_loss > 100.0 && c.path_loss < 1500.0, "path loss {}", c.path_loss);
    let diag = &plan.diagnostics.json();
    assert!(diag["iterations"].as_u64().unwrap_or(0) > 0);
    // One target, no arc: the plan is a KKT point of its structure.
    assert_eq!(diag["converged"], serde_json::json!(true), "{}", diag["stop"]);
    // And there the Hamiltonian, from the costates the touches' jumps give,
    // is the same at both ends of every stretch between touches.
    let (compared, worst) = hamiltonian_between_touches(&plan);
    assert!(compared > 0, "no stretch without a touch: {}", diag["legs"]);
    assert!(worst < 1e-4, "H moves by {worst} between touches: {}", diag["legs"]);
    assert!(
        diag["stationarity_residual"].as_f64().unwrap_or(1.0) < 1e-5,
        "{}",
        diag["stationarity_residual"]
    );
}

/// Of `plan`'s stretches between touches (the straight legs' ends, outside
/// its boundary arcs, with no touch between them): how many there are, and
/// the most the Hamiltonian, computed from the reported costate jumps,
/// differs between the two ends of one. With free final time and no touch
/// between, the maximum principle has it constant.
fn hamiltonian_between_touches(plan: &pontus::plan::Plan) -> (usize, f64) {
    let d = &plan.diagnostics.json();
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let touches: Vec<f64> =
        d["constraining_targets"].as_array().into_iter().flatten().map(|c| f(&c["t_s"])).collect();
    let arcs: Vec<(f64, f64)> = d["boundary_arcs"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|a| (f(&a["from_s"]), f(&a["to_s"])))
        .collect();
    let mut ends = Vec::new();
    for leg in d["legs"].as_array().into_iter().flatten() {
        ends.push((f(&leg["from_s"]), f(&leg["hamiltonian_start"])));
        ends.push((f(&leg["to_s"]), f(&leg["hamiltonian_end"])));
    }
    let (mut compared, mut worst) = (0, 0.0f64);
    for w in ends.windows(2) {
        let ((ta, ha), (tb, hb)) = (w[0], w[1]);
        let touched = touches.iter().any(|&t| t > ta && t <= tb);
        let ridden = arcs.iter().any(|&(a, b)| a < tb && b > ta);
        if touched || ridden {
            continue;
        }
        compared += 1;
        // (A missing figure fails.)
        let dh = (ha - hb).abs();
        worst = if dh.is_nan() { f64::INFINITY } else { worst.max(dh) };
    }
    (compared, worst)
}

/// Where a plan says it converged, the reported costate jumps are the
/// maximum principle's: on the seeds 1000–1019 and the family 2000–2079,
/// every converged plan (that had anything to choose) has its Hamiltonian
/// constant between touches, within what its stationarity residual allows.
/// The multipliers reported are the converged solution's, not the last
/// Newton step's.
#[test]
fn converged_plans_keep_the_hamiltonian_between_touches() {
    let cases = SEEDED_TARGETS;
    let seeds = cases.iter().enumerate().map(|(i, &n)| (1000 + i as u64, n));
    let mut checked = 0;
    for (seed, n) in seeds.chain(family_2000()) {
        let plan = plan(&Problem::from_scenario(&random_scenario(seed, n)));
        let d = &plan.diagnostics.json();
        if d["converged"] != serde_json::json!(true) || d["stop"] == "fixed" {
            continue;
        }
        let residual = d["stationarity_residual"].as_f64().unwrap_or(f64::INFINITY);
        let (compared, worst) = hamiltonian_between_touches(&plan);
        assert!(worst <= 1e-4 + 50.0 * residual, "seed {seed}: H moves by {worst} at residual {residual}");
        checked += (compared > 0) as usize;
    }
    assert!(checked >= 12, "only {checked} converged plans had a stretch between touches");
}

/// A plan says it converged only where it is stationary: a line search that
/// stalls far from a KKT point is reported as what it is.
fn assert_converged_only_where_stationary(seed: u64, plan: &pontus::plan::Plan) {
    let d = &plan.diagnostics.json();
    let stops = ["converged", "line_search_stalled", "iteration_limit", "gave_up", "fixed", "continued"];
    assert!(stops.iter().any(|s| d["stop"] == *s), "seed {seed}: stop {}", d["stop"]);
    if d["converged"] == serde_json::json!(true) && d["stop"] != "fixed" {
        let r = d["stationarity_residual"].as_f64().unwrap_or(f64::INFINITY);
        assert!(r <= pontus::plan::pmp::shooting::STATIONARY, "seed {seed}: converged at residual {r}");
    }
}

/// A boundary arc follows the moving domain itself: on j = 34 the plan
/// rides target 13's domain from its first touch to its last (the legs
/// between dropped), then target 4's about where the legs after it touch
/// it; loses less path than seven legs do without arcs, keeps every other
/// target at Dreq and target 13 no closer than the legs' plan, and the
/// arcs are reported.
#[test]
fn boundary_arcs_ride_targets_13_and_4_on_j34() {
    use pontus::plan::pmp::{MAX_LEGS, Settings};
    let p = Problem::from_scenario(&scenario("lisowski2024-j34.toml"));
    let plan = Pmp::default().plan(&p);
    let c = verify(&p, &plan);
    let arcs = &plan.diagnostics.json()["layout"]["boundary_arcs"];
    let ridden: Vec<_> = arcs.as_array().into_iter().flatten().map(|a| a["target"].clone()).collect();
    assert_eq!(
        ridden,
        [serde_json::json!(13), serde_json::json!(4)],
        "{}",
        plan.diagnostics.json()["layout"]
    );
    assert!(arcs[0]["duration_s"].as_f64().unwrap_or(0.0) > 300.0, "{arcs}");
    assert!(arcs[1]["duration_s"].as_f64().unwrap_or(0.0) > 10.0, "{arcs}");
    let legs_only = Settings { max_legs: MAX_LEGS, boundary_arcs: false, ..Settings::default() };
    let seven = verify(&p, &Pmp::new(legs_only).plan(&p));
    assert!(c.path_loss < 0.97 * seven.path_loss, "ride {} m, seven legs {} m", c.path_loss, seven.path_loss);
    // The second arc pays: the plan with the first alone loses more.
    let one_arc = Settings { max_boundary_arcs: 1, ..Settings::default() };
    let first_only = verify(&p, &Pmp::new(one_arc).plan(&p));
    assert!(
        c.path_loss < 0.995 * first_only.path_loss,
        "two arcs {} m, one {} m",
        c.path_loss,
        first_only.path_loss
    );
    for (j, t) in p.targets.iter().enumerate() {
        let dreq = p.safe_distance.min(t.pos.norm());
        let floor = if t.id == 13 { seven.min_distance[j] - 1.0 } else { 0.995 * dreq };
        assert!(c.min_distance[j] >= floor, "target {} at {:.1} m", t.id, c.min_distance[j]);
    }
    for a in plan.diagnostics.json()["boundary_arcs"].as_array().into_iter().flatten() {
        assert!(a["largest_rudder_deg"].as_f64().unwrap_or(99.0) < 35.0, "{a}");
    }
}

/// Where no domain is met twice, the touches that shape the plan most are
/// ridden on arcs about them: the seeded family's situation 2079 (34
/// targets), whose legs meet three domains once each, loses 5.4 % less path
/// with them than with legs alone (2888 m), every distance kept.
#[test]
fn a_single_touch_is_ridden_where_no_domain_is_met_twice() {
    use pontus::plan::pmp::Settings;
    let p = Problem::from_scenario(&common::random_scenario(2079, 34));
    let legs_plan = Pmp::new(Settings { boundary_arcs: false, ..Settings::default() }).plan(&p);
    // The premise: the legs meet no domain twice on the manoeuvre.
    let mut touches = std::collections::BTreeMap::new();
    for c in legs_plan.diagnostics.json()["constraining_targets"].as_array().into_iter().flatten() {
        if c["part"] == "manoeuvre" {
            *touches.entry(c["target"].as_u64()).or_insert(0) += 1;
        }
    }
    assert!(!touches.is_empty() && touches.values().all(|&k| k == 1), "touches {touches:?}");
    let legs = verify(&p, &legs_plan);
    let plan = Pmp::default().plan(&p);
    let c = verify(&p, &plan);
    let arcs = plan.diagnostics.json()["layout"]["boundary_arcs"].as_array().map_or(0, |a| a.len());
    assert!(arcs >= 1, "{}", plan.diagnostics.json()["layout"]);
    assert!(c.path_loss < 0.98 * legs.path_loss, "arc {} m, legs {} m", c.path_loss, legs.path_loss);
    assert!(c.worst_shortfall <= 0.005 * p.safe_distance, "{} m short", c.worst_shortfall);
}

/// Where the path rides along a moving domain (j = 34: target 13 is
/// touched again and again), more legs follow it closer: five legs lose
/// less path than three, with the same checks passed (legs only: no
/// boundary arc).
#[test]
fn more_legs_follow_a_moving_domain_closer() {
    use pontus::plan::pmp::Settings;
    let p = Problem::from_scenario(&scenario("lisowski2024-j34.toml"));
    let legs = |max_legs| Settings { max_legs, boundary_arcs: false, ..Settings::default() };
    let three = verify(&p, &Pmp::new(legs(3)).plan(&p));
    let five_plan = Pmp::new(legs(5)).plan(&p);
    let five = verify(&p, &five_plan);
    assert!(
        five_plan.diagnostics.json()["layout"]["legs"].as_u64().unwrap_or(0) > 3,
        "{}",
        five_plan.diagnostics.json()["layout"]
    );
    assert!(
        five.path_loss < 0.95 * three.path_loss,
        "five legs lose {} m, three {} m",
        five.path_loss,
        three.path_loss
    );
    assert!(five.worst_shortfall < 25.0, "five legs fall {} m short", five.worst_shortfall);
    for (j, t) in p.targets.iter().enumerate() {
        if t.id != 13 {
            assert!(kept(&p, j, five.min_distance[j]), "target {} at {} m", t.id, five.min_distance[j]);
        }
    }
}

/// Target j kept at its Dreq within the 0.5 % tolerance.
fn kept(p: &Problem, j: usize, distance: f64) -> bool {
    distance >= p.required(j) * p.safe_distance - 0.005 * p.safe_distance
}

/// Boxed in: j = 34's targets repeated to 50 and 100, with offsets. Three
/// legs cannot thread them (the plans fall 273 m and 625 m short); while a
/// target still falls short of what it is asked, the planner goes on adding
/// legs (Algorithm 1's stages). Verified from outside, the plan keeps every
/// target but 13 at its Dreq, and falls short of target 13 (beyond escape,
/// as on j = 34) by no more than dynamic programming's plan falls short,
/// beyond the 0.5 % tolerance.
#[test]
fn boxed_in_the_planner_adds_legs_until_only_target_13_falls_short() {
    use pontus::plan::dp::Dp;
    for n in [50, 100] {
        let p = Problem::from_scenario(&scenario("lisowski2024-j34.toml").with_targets(n));
        let plan = plan(&p);
        let c = verify(&p, &plan);
        let dp = verify(&p, &Dp::default().plan(&p));
        let legs = plan.diagnostics.json()["layout"]["legs"].as_u64().unwrap_or(0);
        assert!(legs > 3, "{n} targets: {legs} legs");
        assert!(
            c.worst_shortfall <= dp.worst_shortfall + 0.005 * p.safe_distance,
            "{n} targets: {} m short, dp {} m",
            c.worst_shortfall,
            dp.worst_shortfall
        );
        for (j, t) in p.targets.iter().enumerate() {
            if t.id != 13 {
                assert!(kept(&p, j, c.min_distance[j]), "{n}: target {} at {} m", t.id, c.min_distance[j]);
            }
        }
    }
}

#[test]
fn paper_j18_is_feasible() {
    let p = Problem::from_scenario(&scenario("lisowski2024-j18.toml"));
    let plan = plan(&p);
    verify(&p, &plan);
    assert!(plan.feasible, "j18 has a feasible plan");
}

#[test]
fn paper_j34_is_best_effort_and_says_so() {
    let p = Problem::from_scenario(&scenario("lisowski2024-j34.toml"));
    let plan = plan(&p);
    let c = verify(&p, &plan);
    // Target 13 starts 0.985 nm away and closing (PROBLEM.md): no plan
    // keeps every distance, and the planner must say so.
    assert!(!plan.feasible);
    let hold = HoldCourse.plan(&p);
    let h = verify(&p, &hold);
    assert!(
        c.worst_shortfall < h.worst_shortfall,
        "best effort {} is no better than holding course {}",
        c.worst_shortfall,
        h.worst_shortfall
    );
    // The shortfall is target 13's own: escaping it alone still lacks about
    // 15 m (the dynamic-programming lattice finds 15.8 m). The best effort
    // may lack little more than that (the planning margin), and only
    // against target 13; every other target keeps
    // its Dreq within the 0.5 % tolerance.
    assert!(c.worst_shortfall < 25.0, "best effort falls {} m short", c.worst_shortfall);
    for (j, t) in p.targets.iter().enumerate() {
        if t.id != 13 {
            assert!(kept(&p, j, c.min_distance[j]), "target {} at {} m", t.id, c.min_distance[j]);
        }
    }
    // And the plan says how short it falls: its own figure is the one
    // re-flown here, to the planner's scan of its rows (a few decimetres).
    let planned = plan.diagnostics.json()["planned_worst_shortfall_m"].as_f64().unwrap_or(f64::NAN);
    assert!(
        (planned - c.worst_shortfall).abs() < 1.0,
        "planned {planned} m short, re-flown {}",
        c.worst_shortfall
    );
}

#[test]
fn no_threat_means_no_manoeuvre() {
    let mut s = scenario("lisowski2024-j2.toml");
    s.targets.retain(|t| t.id == 2);
    let p = Problem::from_scenario(&s);
    let plan = plan(&p);
    verify(&p, &plan);
    assert!(plan.feasible && !plan.is_manoeuvre() && plan.path_loss == 0.0);
    s.targets.clear();
    let p = Problem::from_scenario(&s);
    let plan = Pmp::default().plan(&p);
    assert!(plan.feasible && !plan.is_manoeuvre());
}

#[test]
fn return_to_route_comes_back_to_the_track() {
    let p = to_the_route(scenario("lisowski2024-j2.toml"));
    let plan = plan(&p);
    let c = verify(&p, &plan);
    assert!(plan.feasible);
    assert!(c.final_deviation.abs() <= 50.0);
}

/// Return-to-route over the seeded family 2000-2079 and four situations
/// from other families: every plan, re-flown here, ends on the route
/// (PROBLEM.md's 50 m), and its figures are true. Candidates are ranked by
/// their end on the route as well as their distances, a boundary arc's
/// search flight ends where its rows do, and a target's escape may cross
/// back to the route in more than one leg. Where dp keeps every distance
/// (2043, and 2045 and 2050 at half speed, where the lattice seed is asked
/// too), so does pmp.
#[test]
fn return_to_route_plans_end_on_the_route() {
    use pontus::plan::dp::Dp;
    let route = |seed: u64, n: usize| to_the_route(random_scenario(seed, n));
    let held_out = [(3014u64, 19usize), (3033, 32), (3044, 29), (4073, 32)];
    // Where dp keeps every distance, pmp must too.
    let kept = [2043u64, 2045, 2050];
    for (seed, n) in family_2000().chain(held_out) {
        let p = route(seed, n);
        let ours = verify(&p, &plan(&p));
        if kept.contains(&seed) {
            let dp = verify(&p, &Dp::default().plan(&p));
            let tol = 0.005 * p.safe_distance;
            assert!(
                dp.worst_shortfall <= tol && ours.worst_shortfall <= tol,
                "{seed}: {:.1} m short, dp {:.1} m",
                ours.worst_shortfall,
                dp.worst_shortfall
            );
        }
    }
}

/// Return-to-route where the best plan of a stage still falls short: the
/// later stages sample their whole space, thread and cross as in course
/// mode (only there: where every distance is kept, sampling costs path).
/// 8079 (34 targets) and 3067 (30) keep every distance; 8017 (40), where dp
/// falls about 200 m short, falls no further short than dp. Re-flown here.
#[test]
fn return_to_route_samples_where_the_best_falls_short() {
    use pontus::plan::dp::Dp;
    for (seed, n) in [(8079u64, 34usize), (3067, 30), (8017, 40)] {
        let p = to_the_route(random_scenario(seed, n));
        let tol = 0.005 * p.safe_distance;
        let ours = verify(&p, &plan(&p));
        if seed == 8017 {
            let dp = verify(&p, &Dp::default().plan(&p));
            assert!(
                ours.worst_shortfall <= dp.worst_shortfall + tol,
                "{seed}: {:.1} m short, dp {:.1} m",
                ours.worst_shortfall,
                dp.worst_shortfall
            );
        } else {
            assert!(ours.worst_shortfall <= tol, "{seed}: {:.1} m short", ours.worst_shortfall);
        }
    }
}

/// A return to the route at a small angle is held as long as it takes
/// (four hours at most): on 2033 to the route (32 targets) dp crosses back
/// at 7 deg for three hours. There and on 3004 (29) pmp keeps every
/// distance with no more path than dp (1 % slack), as re-flown here.
#[test]
fn a_long_return_to_the_route_is_held_as_long_as_it_takes() {
    for (seed, n) in [(2033u64, 32usize), (3004, 29)] {
        assert_no_worse_than_dp_in(&to_the_route(random_scenario(seed, n)), &seed.to_string(), 0.01);
    }
}

/// Return-to-route where a target is beyond escape: the lattice seed runs
/// there too (in course mode the plan is the escape, and the seed only
/// costs time). On 2061 (28 targets, 114.5 m short as dp) and 8052 (5
/// targets) pmp falls no further short than dp (1 m slack) and loses less
/// than 20 % more path, as re-flown here.
#[test]
fn return_to_route_is_seeded_where_a_target_is_beyond_escape() {
    for (seed, n) in [(2061u64, 28usize), (8052, 5)] {
        assert_as_short_as_dp(&to_the_route(random_scenario(seed, n)), &seed.to_string(), 1.0, Some(1.2));
    }
}

/// Return-to-route against one or two targets: the lattice seed runs in
/// every cold plan there, since the search's first stage (out, and across
/// back) can miss dp's plan. On j = 2, 5004 and 5048 (one target each) pmp
/// loses no more than dp (1 % slack), ends on the route and keeps every
/// distance, as re-flown here; with the seed off each loses more than 1 %
/// more than dp.
#[test]
fn return_to_route_against_one_or_two_targets_is_seeded() {
    let cases = [scenario("lisowski2024-j2.toml"), random_scenario(5004, 1), random_scenario(5048, 1)];
    for s in cases {
        let name = s.name.clone();
        let p = to_the_route(s);
        let dp = assert_no_worse_than_dp_in(&p, &name, 0.01);
        assert_the_search_alone_loses_more(&p, &name, dp);
    }
}

#[test]
fn seeded_random_family() {
    let mut feasible = 0;
    let cases = SEEDED_TARGETS;
    for (i, &n) in cases.iter().enumerate() {
        let s = random_scenario(1000 + i as u64, n);
        let p = Problem::from_scenario(&s);
        let plan = plan(&p);
        let c = verify(&p, &plan);
        assert_converged_only_where_stationary(1000 + i as u64, &plan);
        let h = verify(&p, &HoldCourse.plan(&p));
        if plan.feasible {
            feasible += 1;
        } else {
            // Best effort is never worse than doing nothing.
            assert!(
                c.worst_shortfall <= h.worst_shortfall + 1.0,
                "seed {}: {} vs hold {}",
                1000 + i,
                c.worst_shortfall,
                h.worst_shortfall
            );
        }
    }
    assert!(feasible >= cases.len() / 2, "only {feasible} of {} random situations feasible", cases.len());
}

/// Where the path that passes best crosses the course (out ahead of one
/// target, then across astern of the next on the other side), the second
/// stage finds it: on the family's 2041 (8 targets) and 2019 (14), dp's
/// global search loses no less path than pmp (1 % slack), and pmp keeps
/// every distance as re-flown here.
#[test]
fn a_crossing_of_the_course_is_found_where_it_passes_best() {
    for (seed, n) in [(2041u64, 8usize), (2019, 14)] {
        assert_no_worse_than_dp(seed, n, 0.01);
    }
}

/// On the family's situation `seed` with `n` targets: pmp and dp both keep
/// every distance (PROBLEM.md's 0.5 % of Ds) as re-flown here, and pmp
/// loses no more than `1 + slack` times dp's path.
fn assert_no_worse_than_dp(seed: u64, n: usize, slack: f64) -> (Problem, f64) {
    let p = Problem::from_scenario(&random_scenario(seed, n));
    let dp = assert_no_worse_than_dp_in(&p, &format!("seed {seed}"), slack);
    (p, dp)
}

/// [`assert_no_worse_than_dp`] on `p` (named `label` in failures); returns
/// dp's path loss.
fn assert_no_worse_than_dp_in(p: &Problem, label: &str, slack: f64) -> f64 {
    use pontus::plan::dp::Dp;
    let ours = verify(p, &plan(p));
    let dp = verify(p, &Dp::default().plan(p));
    let tol = 0.005 * p.safe_distance;
    assert!(ours.worst_shortfall <= tol, "{label}: {} m short", ours.worst_shortfall);
    assert!(dp.worst_shortfall <= tol, "{label}: dp {} m short", dp.worst_shortfall);
    assert!(
        ours.path_loss <= (1.0 + slack) * dp.path_loss,
        "{label}: pmp {:.1} m, dp {:.1} m",
        ours.path_loss,
        dp.path_loss
    );
    dp.path_loss
}

/// Where both fall short: pmp on `p` (named `label` in failures), re-flown,
/// is no more than `slack_m` further short than dp, and where `path_factor`
/// is given loses at most that times dp's path. Returns dp's check.
fn assert_as_short_as_dp(
    p: &Problem,
    label: &str,
    slack_m: f64,
    path_factor: Option<f64>,
) -> common::Checked {
    use pontus::plan::dp::Dp;
    let ours = verify(p, &plan(p));
    let dp = verify(p, &Dp::default().plan(p));
    assert!(
        ours.worst_shortfall <= dp.worst_shortfall + slack_m,
        "{label}: pmp {:.1} m short, dp {:.1} m",
        ours.worst_shortfall,
        dp.worst_shortfall
    );
    if let Some(k) = path_factor {
        let (a, b) = (ours.path_loss, dp.path_loss);
        assert!(a <= k * b, "{label}: pmp {a:.1} m, dp {b:.1} m");
    }
    dp
}

/// With the lattice seed off, pmp on `p` (named `label` in failures) loses
/// more than 1 % more path than dp's `dp_loss`: the seed is what closes the
/// gap.
fn assert_the_search_alone_loses_more(p: &Problem, label: &str, dp_loss: f64) {
    let unseeded = pontus::plan::pmp::Settings { lattice_seed: false, ..Default::default() };
    let alone = verify(p, &Pmp::new(unseeded).plan(p));
    assert!(
        alone.path_loss > 1.01 * dp_loss,
        "{label}: the search alone {:.1} m, dp {:.1} m",
        alone.path_loss,
        dp_loss
    );
}

/// Where one leg falls short, the threads are tried at the second stage
/// too (unless a target is beyond escape): on the family's 2067 (30
/// targets) the first stage's best turn falls 550 m short and the thread
/// that passes best turns 52 deg for 7 minutes, then 16 deg for 27; pmp
/// loses no more path than dp (1 % slack). On 2014 (19 targets) pmp keeps
/// every distance. Every distance as re-flown here.
#[test]
fn a_thread_is_found_where_one_leg_falls_short() {
    assert_no_worse_than_dp(2067, 30, 0.01);
    let p = Problem::from_scenario(&random_scenario(2014, 19));
    let ours = verify(&p, &plan(&p));
    assert!(ours.worst_shortfall <= 0.005 * p.safe_distance, "2014: {} m short", ours.worst_shortfall);
}

/// Where the stages' best plan waits on the course before its first turn,
/// the same plan turning at once by a third of its first alteration is
/// solved too, with many iterations. On the family's 2032 (25 targets) dp
/// turns 12 deg at once, then 21 deg, on the same sides of the same four
/// targets; pmp turns at once too and loses no more path than dp (1 %
/// slack). Every distance as re-flown here.
#[test]
fn a_graded_start_turns_early_by_a_small_angle() {
    assert_no_worse_than_dp(2032, 25, 0.01);
}

/// A new last leg is also guessed held long (25 minutes): on the family's
/// 2056 (33 targets) pmp loses no more path than dp (1 % slack; it lost
/// 1496 m against dp's 1479 m), and on 2051 (38) it comes within 10 % of dp
/// (4068 m against 3792 m; it lost 5927 m, its last leg's hold a fraction of
/// the one before). Every distance as re-flown here.
#[test]
fn a_last_leg_held_long_passes_the_rest() {
    for (seed, n, slack) in [(2056u64, 33usize, 0.01), (2051, 38, 0.10)] {
        assert_no_worse_than_dp(seed, n, slack);
    }
}

/// Boxed in, the stages take every leg there is while a target falls
/// short, and a seventh leg that gains a few decimetres leaves no room for
/// a boundary arc among the unknowns; the arcs are then tried from the best
/// plan that had room. On the family's 2008 (17 targets) seven legs fall
/// 225 m short; an arc from the five-leg plan keeps every distance within
/// PROBLEM.md's tolerance (0.5 % of Ds), re-flown here. (With the lattice
/// seed off: with it, dp's path read as seven legs keeps them too, at 4 %
/// less path, and is the plan.)
#[test]
fn boxed_in_the_arcs_start_from_a_plan_with_room_for_them() {
    let p = Problem::from_scenario(&random_scenario(2008, 17));
    let settings = pontus::plan::pmp::Settings { lattice_seed: false, ..Default::default() };
    let arced = Pmp::new(settings).plan(&p);
    let c = verify(&p, &arced);
    assert!(c.worst_shortfall <= 0.005 * p.safe_distance, "{:.1} m short", c.worst_shortfall);
    assert!(arced.feasible);
    let arcs = arced.diagnostics.json()["layout"]["boundary_arcs"].as_array().map_or(0, |a| a.len());
    assert!(arcs >= 1, "no boundary arc: {}", arced.diagnostics.json()["layout"]);
    let seeded = verify(&p, &plan(&p));
    assert!(
        seeded.worst_shortfall <= 0.005 * p.safe_distance,
        "seeded: {:.1} m short",
        seeded.worst_shortfall
    );
    assert!(seeded.path_loss <= c.path_loss, "seeded {:.1} m, arcs {:.1} m", seeded.path_loss, c.path_loss);
}

/// Where the search's plan falls short of a distance and dp's lattice
/// path keeps it, the shooting from that path keeps it too: on 4077 (20
/// targets) dp keeps every distance at 3/4 speed (7.2 km of path). pmp
/// keeps every distance within PROBLEM.md's tolerance, re-flown here, with
/// no more path than dp's (1 % slack); with the seed off it falls short, so
/// the seed is what keeps it.
#[test]
fn a_lattice_path_seeds_the_plan_where_the_search_falls_short() {
    use pontus::plan::dp::Dp;
    let seed = 4077u64;
    let p = Problem::from_scenario(&random_scenario(seed, 20));
    let tol = 0.005 * p.safe_distance;
    let unseeded =
        pontus::plan::pmp::Settings { lattice_seed: false, mirror_when_short: false, ..Default::default() };
    let alone = verify(&p, &Pmp::new(unseeded).plan(&p));
    assert!(alone.worst_shortfall > tol, "{seed}: the search alone is {:.1} m short", alone.worst_shortfall);
    let plan = plan(&p);
    let ours = verify(&p, &plan);
    let dp = verify(&p, &Dp::default().plan(&p));
    assert!(ours.worst_shortfall <= tol, "{seed}: {:.1} m short", ours.worst_shortfall);
    assert!(plan.feasible, "{seed}: not called feasible");
    assert!(dp.worst_shortfall <= tol, "{seed}: dp {:.1} m short", dp.worst_shortfall);
    assert!(
        ours.path_loss <= 1.01 * dp.path_loss,
        "{seed}: pmp {:.1} m, dp {:.1} m",
        ours.path_loss,
        dp.path_loss
    );
    assert!(plan.speed < p.speed, "{seed}: kept at full speed");
}

/// A search's plan short by less than PROBLEM.md's tolerance gets its best
/// effort before a seed's plan that keeps every distance replaces it: on
/// 3073 (32 targets) the search's plan at full speed is 2.2 m short, and
/// dp's path at half speed keeps every distance for 14.1 km of path. The
/// best effort from the search's plan keeps every distance, re-flown here,
/// for 8.0 km, and is the plan. With the seed off too.
#[test]
fn a_search_plan_within_the_tolerance_gets_its_best_effort_before_a_seed_replaces_it() {
    use pontus::plan::dp::Dp;
    let p = Problem::from_scenario(&random_scenario(3073, 32));
    let tol = 0.005 * p.safe_distance;
    let dp = verify(&p, &Dp::default().plan(&p));
    assert!(dp.worst_shortfall <= tol, "dp {:.1} m short", dp.worst_shortfall);
    let unseeded = pontus::plan::pmp::Settings { lattice_seed: false, ..Default::default() };
    for (label, plan) in [("seeded", plan(&p)), ("unseeded", Pmp::new(unseeded).plan(&p))] {
        let ours = verify(&p, &plan);
        assert!(ours.worst_shortfall <= tol && plan.feasible, "{label}: {:.1} m short", ours.worst_shortfall);
        assert!(
            ours.path_loss <= 0.6 * dp.path_loss,
            "{label}: pmp {:.1} m, dp {:.1} m",
            ours.path_loss,
            dp.path_loss
        );
    }
}

/// Among three targets or more, a cold plan also starts from dp's lattice
/// path where every distance is kept: branching from one or two legs
/// misses the threads dp's global search finds. On the family's 2060 (21
/// targets) and 2017 (40 targets, one beyond escape by 1.2 m, within
/// PROBLEM.md's tolerance, where dp weaves in some twenty legs) pmp loses
/// no more path than dp (1 % slack), every distance as re-flown here; with
/// the seed off each loses more than 1 % more than dp.
#[test]
fn a_lattice_path_seeds_the_plan_where_dp_passes_better() {
    for (seed, n) in [(2060u64, 21usize), (2017, 40)] {
        let (p, dp) = assert_no_worse_than_dp(seed, n, 0.01);
        assert_the_search_alone_loses_more(&p, &seed.to_string(), dp);
    }
}

/// A lattice path whose solve is still short after the elastic phase's few
/// steps is solved hard from its legs as well. 4017 to the route (40
/// targets), where the elastic steps end 195 m short, keeps every distance
/// with no more path than dp (1 % slack); 2073 to the course (32 targets),
/// where dp falls 611 m short, keeps every distance. Both re-flown here.
#[test]
fn a_lattice_path_short_after_the_elastic_steps_is_solved_hard() {
    assert_no_worse_than_dp_in(&to_the_route(random_scenario(4017, 40)), "4017", 0.01);
    let p = Problem::from_scenario(&random_scenario(2073, 32));
    let ours = verify(&p, &plan(&p));
    let tol = 0.005 * p.safe_distance;
    assert!(ours.worst_shortfall <= tol, "2073: {:.1} m short", ours.worst_shortfall);
}

/// The lattice path is read as ten legs too (the search builds seven at
/// most): dp weaves through a crowd in more. On 8011 (38 targets) and 2017
/// to the route (40) pmp keeps every distance with no more path than dp
/// (1 % slack), as re-flown here.
#[test]
fn a_lattice_path_is_read_in_more_legs_than_the_search_builds() {
    assert_no_worse_than_dp(8011, 38, 0.01);
    assert_no_worse_than_dp_in(&to_the_route(random_scenario(2017, 40)), "2017 to the route", 0.01);
}

/// Where the solves from dp's path read by heading end behind that path,
/// its track is read as straight legs too (a lattice path zigzags between
/// its grid's directions). On 12032 (25 targets) pmp keeps every distance
/// within 1 % of dp's path; on the family's 2016 (33, about 610.8 m short
/// either way) it is within 1 % of dp's path at no larger shortfall.
/// Re-flown here.
#[test]
fn a_zigzag_lattice_path_is_read_by_its_track() {
    assert_no_worse_than_dp(12032, 25, 0.01);
    assert_as_short_as_dp(&Problem::from_scenario(&random_scenario(2016, 33)), "2016", 0.5, Some(1.01));
}

/// Against one or two targets, a cold plan starts from dp's lattice path
/// too where the encounter is long (on the heading held, the last target
/// that comes within Dreq out of it again after 1000 s or more). On 5113
/// (two targets, 8 and 13 nm off, crossing slowly) dp holds 10 deg for 36
/// minutes, 180 m of path; 5042 is one target overtaking slowly across the
/// bow. pmp loses no more path than dp (1 % slack), every distance as
/// re-flown here; with the seed off each loses more than 1 % more than dp.
#[test]
fn a_long_encounter_is_seeded_against_one_or_two_targets() {
    for (seed, n) in [(5113u64, 2usize), (5042, 1)] {
        let (p, dp) = assert_no_worse_than_dp(seed, n, 0.01);
        assert_the_search_alone_loses_more(&p, &seed.to_string(), dp);
    }
}

/// One and two targets, two seeded families of 160 situations (5000-5159
/// and 6000-6159: one target at even seeds, two at odd), each planned by
/// pmp and by dp and re-flown here: pmp falls short nowhere that dp keeps
/// every distance, and where both keep every distance dp loses no more
/// than 1 % less path.
#[test]
fn one_and_two_targets_lose_no_more_path_than_dp() {
    use pontus::plan::dp::Dp;
    let mut worse = Vec::new();
    for seed in (5000u64..5160).chain(6000..6160) {
        let n = 1 + (seed % 2) as usize;
        let p = Problem::from_scenario(&random_scenario(seed, n));
        let ours = verify(&p, &plan(&p));
        let dp = verify(&p, &Dp::default().plan(&p));
        let tol = 0.005 * p.safe_distance;
        if dp.worst_shortfall <= tol {
            assert!(
                ours.worst_shortfall <= tol,
                "seed {seed}: {:.1} m short, dp keeps",
                ours.worst_shortfall
            );
            if ours.path_loss > 1.01 * dp.path_loss + 1.0 {
                worse.push(format!("{seed}: pmp {:.1} m, dp {:.1} m", ours.path_loss, dp.path_loss));
            }
        }
    }
    assert!(worse.is_empty(), "dp loses more than 1 % less path: {worse:?}");
}

/// A long solve (the lattice seed's here) starts its quasi-Newton curvature
/// afresh where its line search stalls short of a KKT point: on the
/// family's 2066 (23 targets) the seven-leg seed stalls after 15
/// iterations, 1.2 % above dp's path; with the restarts it goes on to
/// within 1 % of dp, every distance as re-flown here.
#[test]
fn a_stalled_long_solve_starts_its_curvature_afresh() {
    assert_no_worse_than_dp(2066, 23, 0.01);
}

/// The best effort's solves restart their curvature too: on the family's
/// 2072 (25 targets) no plan of the search keeps every distance, and the
/// best effort's shortfall-first solve stalls 43.7 m short; with the
/// restarts it goes on to 8.3 m, within PROBLEM.md's 0.5 % of Ds, and the
/// plan is feasible (dp's plan falls 675 m short there). Re-flown here.
#[test]
fn the_best_effort_goes_on_past_a_stall() {
    let p = Problem::from_scenario(&random_scenario(2072, 25));
    let plan = plan(&p);
    let c = verify(&p, &plan);
    assert!(c.worst_shortfall <= 0.005 * p.safe_distance, "{:.1} m short", c.worst_shortfall);
    assert!(plan.feasible);
}

/// Where the plan falls short of what the escapes leave too, the best
/// effort ranks the largest shortfall against Dreq itself: on the family's
/// 2022 (35 targets; 10 and 21 start inside Ds) dp's plan falls 18.6 m
/// short, and pmp's largest shortfall, as re-flown here, is within 1 m of
/// dp's. Its path loss too is no more than dp's (1 % slack): the lattice
/// seed's elastic phase, carried on with all its iterations where its
/// first steps end short, finds dp's basin.
#[test]
fn the_best_effort_ranks_the_largest_shortfall_against_dreq() {
    let p = Problem::from_scenario(&random_scenario(2022, 35));
    assert_as_short_as_dp(&p, "2022", 1.0, Some(1.01));
}

/// A best effort still short of targets that do not set its largest
/// shortfall asks them Dreq once more, the shortfall allowed only to the
/// targets that set it (PROBLEM.md: "the targets that do not set it still
/// keep their Dreq"). On 3079 (34 targets) the plan is about 345 m short
/// of the targets that set it, every other target at Dreq. Re-flown here.
#[test]
fn a_best_effort_asks_dreq_of_the_targets_that_do_not_set_its_shortfall() {
    let p = Problem::from_scenario(&random_scenario(3079, 34));
    common::assert_a_best_effort_keeping_the_rest(&p, &verify(&p, &plan(&p)), "3079");
}

/// Where no solve near the plan brings the targets that do not set its
/// largest shortfall to Dreq, the best effort looks for the plan that keeps
/// them there, however short of those that set it: PROBLEM.md ranks the
/// largest shortfall first among plans whose other targets keep their Dreq.
/// The family's 2034 to the route (39 targets) and 3062 to the course (35)
/// are such; and where no solve near the plan keeps them either, the
/// staged search runs once more, those that set the shortfall asked only
/// what the plan keeps of them (3043 to the route, 22 targets: short of
/// target 7 alone). Each within its bound, every other target at Dreq,
/// re-flown here. (Planned without the repair at the end, which on 3043
/// to the route finds every distance kept:
/// `the_repair_keeps_every_distance_where_the_best_effort_fell_short`.)
#[test]
fn a_best_effort_keeps_the_targets_that_do_not_set_its_shortfall_however_short() {
    let settings = pontus::plan::pmp::Settings { repair_when_short: false, ..Default::default() };
    for (p, name, at_most) in [
        (to_the_route(random_scenario(2034, 39)), "2034 to the route", 725.0),
        (Problem::from_scenario(&random_scenario(3062, 35)), "3062", 460.0),
        (to_the_route(random_scenario(3043, 22)), "3043 to the route", 175.0),
    ] {
        let c = verify(&p, &Pmp::new(settings.clone()).plan(&p));
        common::assert_a_best_effort_keeping_the_rest(&p, &c, name);
        assert!(c.worst_shortfall <= at_most, "{name}: {:.1} m short", c.worst_shortfall);
    }
}

/// 3043 to the route (22 targets): the phases before the repair end short
/// of target 7 alone; the repair of that plan (its structure at the other
/// speeds, a leg more) keeps every distance, as re-flown here.
#[test]
fn the_repair_keeps_every_distance_where_the_best_effort_fell_short() {
    let p = to_the_route(random_scenario(3043, 22));
    let unrepaired = pontus::plan::pmp::Settings { repair_when_short: false, ..Default::default() };
    assert!(!Pmp::new(unrepaired).plan(&p).feasible, "3043 to the route: feasible without the repair");
    let planned = plan(&p);
    let c = verify(&p, &planned);
    assert!(planned.feasible, "3043 to the route: {:.1} m short", c.worst_shortfall);
    assert!(
        c.worst_shortfall <= 0.005 * p.safe_distance,
        "3043 to the route: {:.1} m short",
        c.worst_shortfall
    );
}

/// Where no way past a target beyond escape keeps the rest at Dreq (the
/// shortfalls interact), dp's paths are solved for the least largest
/// shortfall against Dreq too, not only ranked against what the escapes
/// leave. On 9051 (38 targets; 36 starts inside Ds, its escape alone
/// 339.8 m short), to the course and to the route, and on 2022 to the
/// route, each largest shortfall, as re-flown here, is within 0.5 m of
/// dp's, and on 9051 with no more path (1 % slack).
#[test]
fn where_the_shortfalls_interact_dp_paths_are_solved_against_dreq() {
    let course = |seed, n| Problem::from_scenario(&random_scenario(seed, n));
    let cases = [
        ("9051", course(9051, 38), Some(1.01)),
        ("9051 to the route", to_the_route(random_scenario(9051, 38)), Some(1.01)),
        ("2022 to the route", to_the_route(random_scenario(2022, 35)), None),
    ];
    for (label, p, path_factor) in cases {
        let dp = assert_as_short_as_dp(&p, label, 0.5, path_factor);
        assert!(dp.worst_shortfall > 0.005 * p.safe_distance, "{label}: dp keeps every distance");
    }
}

/// Where slowing a little makes a target's escape worse (the encounter
/// changes: it then crosses ahead instead of astern), slower speeds are
/// still looked at: on the family's 2050 (31 targets) the escape from one
/// target falls 14 m short at full speed and 48 m at 3/4; at half speed
/// it is escaped, and the
/// plan keeps every distance (re-flown here) with no more path than dp's
/// (1 % slack).
#[test]
fn slower_speeds_are_looked_at_where_slowing_a_little_loses() {
    let p = Problem::from_scenario(&random_scenario(2050, 31));
    let plan = plan(&p);
    assert!((plan.speed - 0.5 * p.speed).abs() < 1e-9, "speed {} of {}", plan.speed, p.speed);
    assert_no_worse_than_dp(2050, 31, 0.01);
}

/// An escape forgiven as within PROBLEM.md's tolerance at full speed, whose
/// plan still ends beyond it as flown, is planned slower too: on 10033 (32
/// targets; target 5 starts inside Ds) the escape is 8.4 m short at full
/// speed (0.5 % of Ds is 9.26 m), and dp keeps every distance at 3/4
/// speed. pmp keeps every distance too, to the course and to the route,
/// re-flown here, slower, seeded by dp's path at that speed, with no more
/// path than dp (1 % slack).
#[test]
fn a_forgiven_escape_that_ends_beyond_the_tolerance_is_planned_slower() {
    use pontus::plan::dp::Dp;
    let s = random_scenario(10033, 32);
    for (label, p) in
        [("to the course", Problem::from_scenario(&s)), ("to the route", to_the_route(s.clone()))]
    {
        let ours = plan(&p);
        let (c, dp) = (verify(&p, &ours), verify(&p, &Dp::default().plan(&p)));
        assert!(c.worst_shortfall <= 0.005 * p.safe_distance, "{label}: {:.1} m short", c.worst_shortfall);
        assert!(ours.speed < p.speed, "{label}: at full speed");
        assert!(
            c.path_loss <= 1.01 * dp.path_loss,
            "{label}: {:.1} m, dp {:.1} m",
            c.path_loss,
            dp.path_loss
        );
    }
}

/// A brute-force search over turn-hold-return manoeuvres (wait, turn by an
/// alteration, hold, return) for one- and two-target situations must not
/// find a feasible plan with less path loss than the planner (1 % slack).
/// Waits to 15 minutes and holds to 100: 5042, 5093 and 5113 are long
/// encounters, where the brute force beat the search alone by 2 to 700 %
/// (5113: 10 deg held 35 minutes, 190 m, against 1512 m).
#[test]
fn brute_force_finds_nothing_better() {
    use pontus::plan::pmp::manoeuvre::{Layout, arcs, rudder_arcs};
    use pontus::plan::pmp::shooting::Spec;
    let mut cases: Vec<Scenario> = Vec::new();
    let mut j2 = scenario("lisowski2024-j2.toml");
    cases.push(j2.clone());
    j2.targets.retain(|t| t.id == 1);
    cases.push(j2);
    for seed in [7u64, 11, 23] {
        cases.push(random_scenario(seed, 1));
        cases.push(random_scenario(seed + 100, 2));
    }
    cases.extend([random_scenario(5042, 1), random_scenario(5093, 2), random_scenario(5113, 2)]);
    // Fine holds to 25 minutes, coarser to 100.
    let holds: Vec<f64> =
        (1..=100).map(|k| k as f64 * 0.15).chain((51..=200).map(|k| k as f64 * 0.3)).collect();
    for s in &cases {
        let p = Problem::from_scenario(s);
        let plan = plan(&p);
        if !plan.feasible || !plan.is_manoeuvre() {
            continue;
        }
        let layout = Layout::legs(true, 1);
        let spec = Spec::new(&p, layout, p.speed);
        let mut best: Option<(f64, Vec<f64>)> = None;
        for h0 in [0.0, 0.3, 0.6, 1.0, 1.5, 2.5, 4.0, 6.0, 9.0] {
            for a in (-90..=90).filter(|a| *a != 0) {
                for &h in &holds {
                    let z = [h0, (a as f64).to_radians(), h];
                    let (worst, loss) = spec.score(&z);
                    if worst <= 0.0 && best.as_ref().is_none_or(|b| loss < b.0) {
                        best = Some((loss, z.to_vec()));
                    }
                }
            }
        }
        if let Some((_, z)) = best {
            // Measure the brute-force optimum exactly as a plan is measured.
            let sched = arcs(&p, &layout, &z);
            let bf = pontus::plan::finish(
                &p,
                pontus::plan::Method::Pmp,
                p.speed,
                &rudder_arcs(&sched),
                Default::default(),
            );
            if bf.feasible {
                assert!(
                    plan.path_loss <= bf.path_loss * 1.01 + 1.0,
                    "{}: brute force {} beats pmp {}",
                    s.name,
                    bf.path_loss,
                    plan.path_loss
                );
            }
        }
    }
}

/// A scenario mirrored about own course gives the mirrored plan: in
/// return-to-route mode too, where the first stage's guesses cross back
/// at the same angle the other way (at 90 deg a half circle, which both
/// ways read as +pi). And where the search falls short one way (3051, 38
/// targets, on course 000), a plan short beyond the tolerance is searched
/// in the mirror image too, and both keep every distance.
#[test]
fn mirror_gives_the_mirrored_plan() {
    let mut j2_route = scenario("lisowski2024-j2.toml");
    j2_route.mode = TerminalMode::ReturnToRoute;
    let mut boxed_in = random_scenario(3051, 38);
    boxed_in.own_course = 0.0;
    for s in [scenario("lisowski2024-j2.toml"), random_scenario(5, 3), j2_route, boxed_in] {
        let mut m = s.clone();
        let c = s.own_course;
        for t in &mut m.targets {
            // Reflect position and course about the line through the origin at psi0.
            let u = pontus::geo::Vec2::from_heading(c);
            let along = t.pos.dot(u);
            let across = t.pos - u * along;
            t.pos = u * along - across;
            let v_along = t.vel.dot(u);
            let v_across = t.vel - u * v_along;
            t.vel = u * v_along - v_across;
            t.course = (2.0 * c - t.course).rem_euclid(std::f64::consts::TAU);
        }
        let (p, pm) = (Problem::from_scenario(&s), Problem::from_scenario(&m));
        let (a, b) = (plan(&p), plan(&pm));
        verify(&p, &a);
        verify(&pm, &b);
        assert_eq!(a.feasible, b.feasible);
        assert!(
            (a.path_loss - b.path_loss).abs() <= 0.005 * a.path_loss.abs() + 1.0,
            "{} vs {}",
            a.path_loss,
            b.path_loss
        );
        assert!((a.final_deviation + b.final_deviation).abs() <= 0.01 * a.final_deviation.abs() + 2.0);
        assert_eq!(a.rows.len(), b.rows.len(), "{}", s.name);
        for (ra, rb) in a.rows.iter().zip(&b.rows) {
            assert!((ra.rudder + rb.rudder).abs() < 1e-3, "{}: rudder at {} s not mirrored", s.name, ra.t);
        }
    }
}

/// A cold plan still short beyond PROBLEM.md's tolerance is searched
/// again in the situation's mirror image, its plan reflected back: the
/// search is not symmetric about the course, and where it falls short its
/// greedy stages part far. 9022 (35 targets) keeps every distance to the
/// course (11.3 km of path); with the mirror off it falls short: the
/// mirror, not anything else, finds it.
#[test]
fn a_plan_short_one_way_is_searched_in_the_mirror_image() {
    let p = Problem::from_scenario(&random_scenario(9022, 35));
    let tolerance = 0.005 * p.safe_distance;
    let plan = Pmp::default().plan(&p);
    let c = verify(&p, &plan);
    assert!(c.worst_shortfall <= tolerance, "9022: {:.1} m short", c.worst_shortfall);
    assert!(plan.feasible);
    assert_eq!(plan.diagnostics.json()["mirror_image"], serde_json::json!(true));
    let one_way =
        Pmp::new(pontus::plan::pmp::Settings { mirror_when_short: false, ..Default::default() }).plan(&p);
    let c1 = verify(&p, &one_way);
    assert!(c1.worst_shortfall > 300.0, "9022 one way: {:.1} m short", c1.worst_shortfall);
}

/// The daemon's loop: replan every 10 s from where own ship is, warm from
/// the last plan, for `cycles` cycles; `check` sees each problem and plan
/// (at time `t`). Own ship flown along each plan's first cycle must keep Ds
/// (0.5 %) from every target `kept` says. Returns the last problem and how
/// many replans used the warm start.
fn replan_every_cycle(
    s: &Scenario,
    settings: &pontus::plan::pmp::Settings,
    cycles: usize,
    kept: impl Fn(&pontus::model::Target) -> bool,
    mut check: impl FnMut(&Problem, &pontus::plan::Plan, f64),
) -> (Problem, usize) {
    use pontus::geo::Vec2;
    use pontus::model::{ShipState, Target};
    let mut p = Problem::from_scenario(s);
    let mut pmp = Pmp::new(settings.clone());
    let cycle = 10.0;
    let mut own = Vec2::ZERO;
    let mut t = 0.0;
    let mut warm_used = 0;
    for _ in 0..cycles {
        let plan = pmp.plan(&p);
        check(&p, &plan, t);
        if plan.diagnostics.json().get("warm_start") == Some(&serde_json::json!(true)) {
            warm_used += 1;
        }
        // Fly one cycle of the plan and move the world on.
        let i = ((cycle / pontus::plan::ROW_STEP_S) as usize).min(plan.rows.len() - 1);
        let st = plan.rows[i].state;
        own += st.pos;
        t += cycle;
        for tg in s.targets.iter().filter(|tg| kept(tg)) {
            let d = (tg.at(t) - own).norm();
            assert!(d >= 1852.0 * 0.995, "target {} at {d:.0} m at t = {t} s", tg.id);
        }
        p.start = ShipState { pos: Vec2::ZERO, psi: st.psi, r: st.r };
        p.time = t;
        p.targets = s.targets.iter().map(|tg| Target { pos: tg.at(t) - own, ..*tg }).collect();
    }
    (p, warm_used)
}

/// The daemon's way: replan every cycle from where the ship is, warm from
/// the last plan. Each plan must verify, and the ship flown along the
/// successive plans' first seconds must keep every distance.
#[test]
fn replanning_every_cycle_stays_safe() {
    let s = scenario("lisowski2024-j2.toml");
    let (p, warm_used) = replan_every_cycle(
        &s,
        &Default::default(),
        60,
        |_| true,
        |p, plan, t| {
            verify(p, plan);
            assert!(plan.feasible, "replan at t = {t} s infeasible");
        },
    );
    assert!(warm_used > 10, "warm start used only {warm_used} times");
    // Ten minutes on, the ship is back on its course.
    assert!((p.start.psi - p.course).abs() < 1f64.to_radians());
}

/// The daemon's way through j = 34, where target 13 cannot be escaped: a
/// warm replan (last cycle's plan refined) must fall short by no more than
/// a cold plan of the same moment, and the ship flown along the
/// successive plans keeps every other target at Dreq. The plans ride
/// target 13's domain on a boundary arc, and warm replans pick the arc up
/// where the ship is. With the lattice seed too (the daemon's default),
/// against the same cold plan without it: once target 13's escape falls
/// within PROBLEM.md's tolerance, a cold plan's seed finds a path less
/// short than the escape (0.3 m at t = 30 s), which a warm replan, kept
/// while it is no shorter than last cycle's, does not look for (3.1 m;
/// both within the tolerance of 9.3 m). The arc ridden warm is counted
/// with the seed off: with it, a replan's full search takes dp's path.
#[test]
fn replanning_through_an_unavoidable_shortfall_matches_a_cold_plan() {
    let s = scenario("lisowski2024-j34.toml");
    let unseeded = pontus::plan::pmp::Settings { lattice_seed: false, ..Default::default() };
    for settings in [Default::default(), unseeded.clone()] {
        let mut riding_warm = 0;
        let (_, warm_used) = replan_every_cycle(
            &s,
            &settings,
            30,
            |tg| tg.id != 13,
            |p, plan, t| {
                let d = &plan.diagnostics.json();
                if d["warm_start"] == serde_json::json!(true)
                    && d["layout"]["boundary_arcs"].as_array().is_some_and(|a| !a.is_empty())
                {
                    riding_warm += 1;
                }
                let c = verify(p, plan);
                let cold = verify(p, &Pmp::new(unseeded.clone()).plan(p));
                assert!(
                    c.worst_shortfall.max(0.0) <= cold.worst_shortfall.max(0.0) + 2.0,
                    "t = {t} s: replan {} m short, cold plan (no seed) {} m (seed {})",
                    c.worst_shortfall,
                    cold.worst_shortfall,
                    settings.lattice_seed
                );
            },
        );
        assert!(warm_used > 10, "warm start used only {warm_used} times (seed {})", settings.lattice_seed);
        // (8 of the 30 plans: the other replans are cold, where the warm plan
        // lost to the search, or warm without the arc, once it is dropped.)
        if !settings.lattice_seed {
            assert!(riding_warm >= 5, "a warm replan rode the arc only {riding_warm} times");
        }
    }
}

/// More legs on the seeded random family: every plan still verifies, and
/// none falls shorter or (where both keep every distance) loses more path
/// than the default's (four legs), beyond 1 m and 1 %.
#[test]
fn five_legs_on_the_random_family() {
    use pontus::plan::pmp::Settings;
    let five = Settings { max_legs: 5, ..Settings::default() };
    let cases = SEEDED_TARGETS;
    for (i, &n) in cases.iter().enumerate() {
        let p = Problem::from_scenario(&random_scenario(1000 + i as u64, n));
        let four_plan = plan(&p);
        let five_plan = Pmp::new(five.clone()).plan(&p);
        let (a, b) = (verify(&p, &four_plan), verify(&p, &five_plan));
        let seed = 1000 + i;
        assert!(
            b.worst_shortfall.max(0.0) <= a.worst_shortfall.max(0.0) + 1.0,
            "seed {seed}: five legs {} m short, four {} m",
            b.worst_shortfall,
            a.worst_shortfall
        );
        if four_plan.feasible && five_plan.feasible {
            assert!(
                b.path_loss <= 1.01 * a.path_loss + 1.0,
                "seed {seed}: five legs lose {} m, four {} m",
                b.path_loss,
                a.path_loss
            );
        }
    }
}

/// Riding a domain it cannot clear, replanned every second: j = 34's target
/// 13 starts inside Ds and closing, and the plan rides its domain for ten
/// minutes. The ship flies each plan's first second exactly (its rows); the
/// targets are seen as the radar reports them, range to 0.001 nm and
/// bearing to 0.1 deg (TTM); each target is asked, as the daemon asks it,
/// what the manoeuvre's first plan kept of it. Over two minutes of replans
/// the flown track may pass target 13 no nearer than the first plan by more
/// than 1 m, and no plan, in its own picture, by more than the picture's
/// error (0.2 % of Ds); the replans are warm.
///
/// Without the daemon's remembered distances, the margin above a relaxed
/// bar and the warm plan's clearance kept, the track came 2.9 m nearer; in
/// the daemon's hour-long loop the same loss per cycle came to 100 m.
#[test]
fn replanning_every_second_along_a_domain_loses_no_clearance() {
    use pontus::geo::Vec2;
    use pontus::model::{ShipState, Target};
    let s = scenario("lisowski2024-j34.toml");
    let j13 = s.targets.iter().position(|t| t.id == 13).expect("target 13");
    let mut p = Problem::from_scenario(&s);
    let mut pmp = Pmp::default();
    let passing = |plan: &pontus::plan::Plan| {
        plan.passings.iter().find(|q| q.target_id == 13).map(|q| q.required + q.margin).expect("passing 13")
    };
    let first = pmp.plan(&p);
    let bar = passing(&first);
    p.remembered = first.passings.iter().map(|q| Some(q.kept() / s.safe_distance)).collect();
    let mut plan = first;
    let (mut own, mut t) = (Vec2::ZERO, 0.0);
    let mut flown = f64::INFINITY;
    let mut warm = 0;
    let one_second = (1.0 / pontus::plan::ROW_STEP_S).round() as usize;
    for _ in 0..120 {
        let st = plan.rows[one_second.min(plan.rows.len() - 1)].state;
        own += st.pos;
        t += 1.0;
        flown = flown.min((s.targets[j13].at(t) - own).norm());
        p.start = ShipState { pos: Vec2::ZERO, psi: st.psi, r: st.r };
        p.time = t;
        p.targets = s
            .targets
            .iter()
            .map(|tg| {
                let rel = tg.at(t) - own;
                let range = (rel.norm() / 1852.0 * 1000.0).round() / 1000.0 * 1852.0;
                let bearing = (rel.bearing().to_degrees() * 10.0).round() / 10.0;
                Target { pos: Vec2::from_heading(bearing.to_radians()) * range, ..*tg }
            })
            .collect();
        plan = pmp.plan(&p);
        let now = passing(&plan);
        warm += (plan.diagnostics.json().get("warm_start") == Some(&serde_json::json!(true))) as usize;
        assert!(
            now >= bar - 0.002 * s.safe_distance,
            "t = {t} s: replan passes target 13 at {now:.1} m, the first plan at {bar:.1} m"
        );
    }
    assert!(flown >= bar - 1.0, "flown to {flown:.1} m of target 13, the first plan {bar:.1} m");
    assert!(warm >= 100, "only {warm} of 120 replans warm");
}

/// The tail leg: j = 34's last leg, searched again from the start of its
/// hold, holds a few degrees off the course while target 22 passes instead
/// of clearing it from the course on a wider leg. Re-flown and re-measured,
/// the plan loses 1.9 % less path (1248 m against 1273 m), takes one leg
/// more, and keeps every target at least as far off as the plan without
/// the tail does, or at its Dreq.
#[test]
fn the_tail_leg_loses_less_path_at_no_distance_s_price() {
    use pontus::plan::pmp::Settings;
    let p = Problem::from_scenario(&scenario("lisowski2024-j34.toml"));
    let without_plan = Pmp::new(Settings { tail_leg: false, ..Settings::default() }).plan(&p);
    let without = verify(&p, &without_plan);
    let plan = Pmp::default().plan(&p);
    let with = verify(&p, &plan);
    assert!(
        with.path_loss < 0.985 * without.path_loss,
        "tail {} m, without {} m",
        with.path_loss,
        without.path_loss
    );
    let legs = |plan: &pontus::plan::Plan| plan.diagnostics.json()["layout"]["legs"].as_u64();
    assert_eq!(legs(&plan), legs(&without_plan).map(|l| l + 1));
    let tol = 0.005 * p.safe_distance;
    for (j, t) in p.targets.iter().enumerate() {
        let dreq = p.safe_distance.min(t.pos.norm());
        let asked = without.min_distance[j].min(dreq);
        assert!(
            with.min_distance[j] >= asked - tol,
            "target {}: {:.1} m with the tail, {:.1} m without",
            t.id,
            with.min_distance[j],
            without.min_distance[j]
        );
    }
}

/// Situations a radar and a ship can hand the planner that the seeded
/// family never does, each made from `base` (own ship at the origin):
/// a target on top of own ship; one keeping station with own ship inside
/// Ds; one reported twice; one closing head-on at 30 m/s; one stopped 100 m
/// dead ahead; every target converging on the point own ship reaches in
/// 15 minutes; own ship 45 deg off its course and turning at the start.
fn degenerate(base: &Problem) -> Vec<(&'static str, Problem)> {
    use pontus::geo::Vec2;
    let own = Vec2::velocity(base.speed, base.course);
    let with = |what: &'static str, f: &dyn Fn(&mut Problem)| {
        let mut p = base.clone();
        f(&mut p);
        (what, p)
    };
    vec![
        with("a target on top of own ship", &|p| p.targets[0].pos = Vec2::ZERO),
        with("a target keeping station inside Ds", &|p| {
            p.targets[0].pos = Vec2::new(300.0, 500.0);
            p.targets[0].vel = own;
        }),
        with("a target reported twice", &|p| {
            let mut twin = p.targets[0];
            twin.id = 99;
            p.targets.push(twin);
        }),
        with("a target closing head-on at 30 m/s", &|p| {
            p.targets[0].pos = own * 300.0;
            p.targets[0].vel = Vec2::velocity(30.0, p.course + std::f64::consts::PI);
            p.targets[0].course = p.course + std::f64::consts::PI;
        }),
        with("a target stopped 100 m dead ahead", &|p| {
            p.targets[0].pos = own * (100.0 / p.speed);
            p.targets[0].vel = Vec2::ZERO;
        }),
        with("every target converging on one point", &|p| {
            let meet = own * 900.0;
            let n = p.targets.len() as f64;
            for (i, t) in p.targets.iter_mut().enumerate() {
                let bearing = std::f64::consts::TAU * (i as f64 + 0.5) / n;
                let speed = 4.0 + 2.0 * i as f64;
                let from = Vec2::from_heading(bearing);
                t.pos = meet + from * (speed * 900.0);
                t.vel = from * -speed;
                t.course = bearing + std::f64::consts::PI;
            }
        }),
        with("own ship off its course and turning", &|p| {
            p.start.psi = p.course - std::f64::consts::FRAC_PI_4;
            p.start.r = 0.02;
        }),
        // A steady hard turn whose rate reads a little above the model's
        // steady rate (a closed loop's ROT, rounded): pmp's turn panicked.
        with("own ship turning beyond the steady rate of full rudder", &|p| {
            p.start.psi = p.course + 0.3;
            p.start.r = 1.0002 * p.ship.steady_rate(p.ship.max_rudder);
        }),
        with("own ship turning a fifth faster than its model can", &|p| {
            p.start.psi = p.course - 0.3;
            p.start.r = -1.2 * p.ship.steady_rate(p.ship.max_rudder);
        }),
    ]
}

#[test]
fn degenerate_situations_fly_true_with_both_planners() {
    use pontus::plan::dp::Dp;
    for mode in [TerminalMode::ReturnToCourse, TerminalMode::ReturnToRoute] {
        let mut s = random_scenario(50_003, 4);
        s.mode = mode;
        let base = Problem::from_scenario(&s);
        for (what, p) in degenerate(&base) {
            for (name, plan) in [("pmp", plan(&p)), ("dp", Dp::default().plan(&p))] {
                let finite = plan.rows.iter().all(|r| {
                    [r.t, r.state.pos.east, r.state.pos.north, r.state.psi, r.state.r, r.rudder]
                        .iter()
                        .all(|v| v.is_finite())
                });
                assert!(finite, "{name}, {what}, {mode:?}: a row is not finite");
                assert!(
                    plan.path_loss.is_finite() && plan.final_deviation.is_finite(),
                    "{name}, {what}, {mode:?}"
                );
                // Every figure recomputed, the feasibility claim checked
                // (verify panics with what was wrong).
                eprintln!("{name}, {what}, {mode:?}");
                let c = verify(&p, &plan);
                eprintln!("  path loss {:.1} m, worst shortfall {:.1} m", c.path_loss, c.worst_shortfall);
            }
        }
    }
}

/// A target the radar reports twice (two ARPA numbers on one echo) is
/// planned around as once: the same feasibility, within 2 % of the path
/// loss (the twin's touches are dependent constraints of the shooting).
#[test]
fn a_target_reported_twice_is_planned_as_once() {
    for seed in [60_003u64, 60_013, 60_017] {
        let n = 1 + (seed as usize % 20 * 3) % 8;
        let mut s = random_scenario(seed, n);
        if seed % 2 == 1 {
            s.mode = TerminalMode::ReturnToRoute;
        }
        let once = Problem::from_scenario(&s);
        let mut twice = once.clone();
        let mut twin = twice.targets[0];
        twin.id = 99;
        twice.targets.push(twin);
        let (a, b) = (plan(&once), plan(&twice));
        let (ca, cb) = (verify(&once, &a), verify(&twice, &b));
        assert_eq!(a.feasible, b.feasible, "{seed}: feasible once {} twice {}", a.feasible, b.feasible);
        assert!(ca.path_loss > 100.0, "{seed}: no manoeuvre to compare ({:.1} m)", ca.path_loss);
        assert!(
            (cb.path_loss - ca.path_loss).abs() <= 0.02 * ca.path_loss,
            "{seed}: path loss once {:.1} m, twice {:.1} m",
            ca.path_loss,
            cb.path_loss
        );
    }
}

/// A target stopped 100 m dead ahead (inside Ds, so asked not to come
/// closer): at full speed the hard turn away passes it 19 m off, at 3/4
/// speed 28 m off (a gain under PROBLEM.md's tolerance, so the speed-change
/// branch must not stop there), at 0.3 of V0 60 m off. The plan slows
/// down, and falls no more than 10 m further short than dp's (dp's slowest
/// speed is 1/4 of V0: 65 m off).
#[test]
fn a_target_stopped_close_ahead_is_passed_slower() {
    use pontus::geo::Vec2;
    use pontus::plan::dp::Dp;
    for mode in [TerminalMode::ReturnToCourse, TerminalMode::ReturnToRoute] {
        let mut s = random_scenario(50_003, 4);
        s.mode = mode;
        let mut p = Problem::from_scenario(&s);
        p.targets[0].pos = Vec2::velocity(100.0, p.course);
        p.targets[0].vel = Vec2::ZERO;
        let (a, d) = (plan(&p), Dp::default().plan(&p));
        let (ca, cd) = (verify(&p, &a), verify(&p, &d));
        assert!(a.speed < p.speed, "{mode:?}: held full speed ({:.2} m/s)", a.speed);
        assert!(ca.min_distance[0] > 50.0, "{mode:?}: passed {:.1} m off", ca.min_distance[0]);
        assert!(
            ca.worst_shortfall <= cd.worst_shortfall + 10.0,
            "{mode:?}: {:.1} m short, dp {:.1} m",
            ca.worst_shortfall,
            cd.worst_shortfall
        );
    }
}

/// A target beyond escape near own ship (`p`'s first, inside Ds at the
/// start): planned at 1/4 of V0, less than `short_under` metres short, and
/// no more than `dp_slack` metres further short than dp.
fn assert_escaped_at_a_quarter(p: &Problem, short_under: f64, dp_slack: f64) {
    assert!(p.start_clearance(0) < 1.0, "the target is not inside Ds");
    let (a, d) = (plan(p), pontus::plan::dp::Dp::default().plan(p));
    let (ca, cd) = (verify(p, &a), verify(p, &d));
    assert!(a.speed <= 0.26 * p.speed, "planned at {:.2} of V0", a.speed / p.speed);
    assert!(ca.worst_shortfall < short_under, "{:.1} m short", ca.worst_shortfall);
    assert!(
        ca.worst_shortfall <= cd.worst_shortfall + dp_slack,
        "{:.1} m short, dp {:.1} m",
        ca.worst_shortfall,
        cd.worst_shortfall
    );
}

/// A target stopped 726 m ahead, 7 deg off the course (inside Ds, so asked
/// not to come closer), among two others, to the route: at 0.3 of V0 the
/// plan would fall 60.6 m short, dp 63.3 m at 1/4. With 1/4 among pmp's
/// speeds too, the escape there gains more than PROBLEM.md's tolerance,
/// and the plan falls 50.7 m short.
#[test]
fn a_target_stopped_ahead_is_escaped_at_a_quarter_of_the_speed() {
    use pontus::geo::Vec2;
    let mut s = random_scenario(70_136, 3);
    s.mode = TerminalMode::ReturnToRoute;
    let mut p = Problem::from_scenario(&s);
    p.targets[0].pos = Vec2::velocity(725.63, p.course + 0.1236);
    p.targets[0].vel = Vec2::ZERO;
    assert_escaped_at_a_quarter(&p, 55.0, 0.0);
}

/// Two targets to the route, one inside Ds at the start and beyond escape:
/// each step slower gains a little under PROBLEM.md's tolerance (the escape
/// 0.0236 Ds short at half speed, 0.0189 at 0.3, 0.0179 at 1/4), the steps
/// together over it. The search follows the trend to 1/4 of V0 (dp, at
/// 1/4: 33.7 m short) instead of stopping at half speed (43.9 m).
#[test]
fn a_lead_that_falls_a_little_at_each_speed_is_followed_to_the_slowest() {
    use pontus::geo::Vec2;
    let mut rng = common::Rng::new(79 * 977 + 3);
    let mut s = random_scenario(95_079, 2);
    s.mode = TerminalMode::ReturnToRoute;
    let mut p = Problem::from_scenario(&s);
    let t0 = &mut p.targets[0];
    t0.pos = Vec2::velocity(rng.range(0.3, 0.95) * p.safe_distance, rng.range(0.0, std::f64::consts::TAU));
    let c = rng.range(0.0, std::f64::consts::TAU);
    (t0.vel, t0.course) = (Vec2::velocity(rng.range(0.0, 10.0), c), c);
    assert_escaped_at_a_quarter(&p, 38.0, 1.0);
}

/// A target inside Ds at the start (0.73 nm off, asked not to come closer)
/// with own ship 12 deg off its course and turning at 1.2 deg/s: the escape
/// from it is within the tolerance at half speed, where the search's legs
/// alone lose far more path than dp at 1/4; the lattice seed runs against
/// one or two targets where one starts inside Ds.
#[test]
fn a_target_inside_ds_from_a_turning_start_is_seeded() {
    use pontus::plan::dp::Dp;
    let mut rng = common::Rng::new(7);
    let mut p = Problem::from_scenario(&random_scenario(90_000, 1));
    p.start.psi = p.course + rng.range(-0.7, 0.7);
    p.start.r = rng.range(-0.03, 0.03);
    assert!(p.start_clearance(0) < 1.0 && p.start.r.abs() > 0.01, "the situation is not the one described");
    let (a, d) = (plan(&p), Dp::default().plan(&p));
    let (ca, cd) = (verify(&p, &a), verify(&p, &d));
    assert!(a.feasible && d.feasible);
    assert!(ca.path_loss <= 1.01 * cd.path_loss, "path loss {:.1} m, dp {:.1} m", ca.path_loss, cd.path_loss);
}

/// Around an elliptic domain (1.5 nm along, 0.8 across) PROBLEM.md's
/// tolerance is 0.5 % of Ds in metres of the domain's nominal radius, as
/// `finish` measures every plan, and the search uses the same measure: on
/// this situation (two targets, to the route), where dp keeps every
/// distance at half speed, the plan keeps every distance (at 3/4 speed)
/// and its planned shortfall is the measured one.
#[test]
fn an_elliptic_domain_is_asked_the_tolerance_in_metres() {
    let ellipse = scenario("single-ellipse.toml");
    let mut s = random_scenario(80_007, 2);
    s.domain = ellipse.domain;
    s.shape = ellipse.shape;
    s.mode = TerminalMode::ReturnToRoute;
    let p = Problem::from_scenario(&s);
    let a = plan(&p);
    let measured = (-a.smallest_margin()).max(0.0);
    let planned =
        a.diagnostics.json()["planned_worst_shortfall_m"].as_f64().expect("planned shortfall reported");
    assert!(a.feasible, "{measured:.1} m short as measured");
    assert!((planned - measured).abs() < 1.0, "planned {planned:.2} m short, measured {measured:.2} m");
}
