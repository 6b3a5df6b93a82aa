//! The DP planner at its boundary (`Planner::plan` and the plan files),
//! checked independently of it: each plan's CSV rudder column is flown
//! again with the model's RK4 step at 0.05 s, distances to every target's
//! domain are sampled densely along it and along the straight continuation,
//! and the terminal conditions and reported figures are recomputed. Then the
//! plans are compared with a brute-force search over turn-hold-return
//! manoeuvres, and the lattice refinement is shown to converge.

use pontus::geo::Vec2;
use pontus::model::{RudderArc, ShipState, fly, rk4_step};
use pontus::plan::TerminalMode;
use pontus::plan::dp::{Dp, Settings};
use pontus::plan::{Method, Plan, Planner, Problem, finish, output};
use pontus::scenario::Scenario;
use pontus::units::{Degrees, Knots, wrap_pi};

fn load(name: &str) -> Problem {
    let path = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{name}: {e}"));
    Problem::from_scenario(&s)
}

const SINGLE: [&str; 8] = [
    "single-crossing-starboard",
    "single-crossing-port",
    "single-head-on",
    "single-overtaking",
    "single-route",
    "single-ellipse",
    "single-hexagon",
    "single-parabola",
];

/// Integration step of the independent check, seconds.
const FINE: f64 = 0.05;

/// What the independent check measured of one plan.
struct Measured {
    /// Smallest clearance to each target's domain, metres (the plan's
    /// margin measure: gauge above the required gauge, times the domain's
    /// nominal radius), and the smallest Euclidean distance.
    margin: Vec<f64>,
    distance: Vec<f64>,
}

/// Flies the CSV's rudder column again and checks the plan against it.
fn check(name: &str, problem: &Problem, plan: &Plan) -> Measured {
    let csv = output::csv(plan);
    let json = output::json(plan);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t_s,east_m,north_m,heading_deg,rate_deg_s,rudder_deg"), "{name}");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',').map(|x| x.parse::<f64>().unwrap_or_else(|e| panic!("{name}: {l}: {e}"))).collect()
        })
        .collect();
    assert!(!rows.is_empty(), "{name}");
    assert_eq!((rows[0][0], rows[0][1], rows[0][2]), (0.0, 0.0, 0.0), "{name}: first row");
    for w in rows.windows(2) {
        assert!(w[1][0] - w[0][0] <= 1.0 + 1e-9 && w[1][0] > w[0][0], "{name}: step {}", w[1][0] - w[0][0]);
    }
    let speed = Knots(json["speed_kn"].as_f64().unwrap()).mps();
    assert!(speed > 0.0 && speed <= problem.speed + 1e-3, "{name}: speed {speed}");
    // Re-integrate: each row's rudder held to the next row, fine RK4 steps.
    let ship = &problem.ship;
    let mut x = problem.start;
    let mut dense: Vec<(f64, ShipState)> = vec![(0.0, x)];
    for i in 0..rows.len() {
        let (t, e, n, hdg) = (rows[i][0], rows[i][1], rows[i][2], rows[i][3]);
        assert!(
            (x.pos - Vec2::new(e, n)).norm() < 1.0,
            "{name}: row {i} position off by {}",
            (x.pos - Vec2::new(e, n)).norm()
        );
        let dh = wrap_pi(Degrees(hdg).radians() - x.psi).abs().to_degrees();
        assert!(dh < 0.05, "{name}: row {i} heading off by {dh} deg");
        if i + 1 == rows.len() {
            break;
        }
        let dt = rows[i + 1][0] - t;
        let steps = (dt / FINE).round().max(1.0) as usize;
        let rudder = Degrees(rows[i][5]).radians();
        assert!(rudder.abs() <= ship.max_rudder + 1e-6, "{name}: rudder {} deg", rows[i][5]);
        for k in 0..steps {
            x = rk4_step(ship, &x, speed, rudder, dt / steps as f64);
            dense.push((t + dt * (k + 1) as f64 / steps as f64, x));
        }
    }
    let (tf, end) = *dense.last().unwrap();
    // Terminal conditions of PROBLEM.md.
    let dpsi = wrap_pi(end.psi - problem.course).abs().to_degrees();
    assert!(dpsi <= 1.0, "{name}: heading at tf off psi0 by {dpsi} deg");
    assert!(end.r.abs().to_degrees() <= 0.05, "{name}: rate at tf {} deg/s", end.r.to_degrees());
    let cross = problem.cross_track(end.pos);
    if problem.mode == TerminalMode::ReturnToRoute {
        assert!(cross.abs() <= 50.0, "{name}: {cross} m off the route at tf");
    }
    // The figures are those of the re-integrated path.
    let loss = problem.speed * tf - problem.along_track(end.pos);
    assert!((plan.path_loss - loss).abs() < 1.0, "{name}: path loss {} vs {loss}", plan.path_loss);
    assert!(
        (plan.final_deviation - cross).abs() < 1.0,
        "{name}: deviation {} vs {cross}",
        plan.final_deviation
    );
    assert!((plan.return_time - tf).abs() < 1e-6, "{name}: tf {} vs {tf}", plan.return_time);
    // Distances, densely: along the plan, then straight on at psi0 and V0
    // every 0.5 s for two hours (every target here has passed by then).
    let after = Vec2::velocity(problem.speed, problem.course);
    let tail = (1..=14_400).map(|i| {
        let dt = i as f64 * 0.5;
        (tf + dt, end.pos + after * dt)
    });
    let path: Vec<(f64, Vec2)> = dense.iter().map(|&(t, s)| (t, s.pos)).chain(tail).collect();
    let domain = problem.shape;
    let tol = 0.005 * problem.safe_distance;
    let mut margin = Vec::new();
    let mut distance = Vec::new();
    for (j, tg) in problem.targets.iter().enumerate() {
        let required = domain.gauge(problem.start.pos - tg.pos, tg.course).min(1.0);
        let (mut g, mut d) = (f64::INFINITY, f64::INFINITY);
        for &(t, p) in &path {
            let rel = p - tg.at(t);
            g = g.min(domain.gauge(rel, tg.course));
            d = d.min(rel.norm());
        }
        let m = (g - required) * domain.nominal_radius();
        let reported = json["min_distance_m"][tg.id.to_string()].as_f64().unwrap();
        assert!((reported - d).abs() < 0.5, "{name}: target {} distance {reported} vs sampled {d}", tg.id);
        let p = plan.passings[j];
        assert!((p.margin - m).abs() < 0.5, "{name}: target {} margin {} vs sampled {m}", tg.id, p.margin);
        if plan.feasible {
            assert!(m >= -tol, "{name}: target {} comes {m} m inside its domain", tg.id);
        }
        margin.push(m);
        distance.push(d);
    }
    let worst = margin.iter().copied().fold(f64::INFINITY, f64::min);
    if (worst + tol).abs() > 0.5 {
        assert_eq!(plan.feasible, worst >= -tol, "{name}: feasible flag against a worst margin of {worst} m");
    }
    assert!(!csv.contains("NaN") && !json.to_string().contains("NaN"), "{name}");
    Measured { margin, distance }
}

#[test]
fn paper_scenarios_fly_true() {
    let mut dp = Dp::default();
    for name in ["lisowski2024-j2", "lisowski2024-j18"] {
        let problem = load(name);
        let plan = dp.plan(&problem);
        assert_eq!(plan.method, Method::Dp);
        assert!(plan.feasible, "{name}: {:?}", plan.passings);
        assert!(plan.is_manoeuvre(), "{name}");
        check(name, &problem, &plan);
    }
    // j = 34: target 13 starts at 0.985 nm and closing, so no plan keeps
    // its distance; every other target must still keep its Dreq, and the
    // shortfall must stay small (it is what the first turn cannot avoid).
    let problem = load("lisowski2024-j34");
    let plan = dp.plan(&problem);
    assert!(!plan.feasible);
    let m = check("lisowski2024-j34", &problem, &plan);
    let tol = 0.005 * problem.safe_distance;
    for (tg, margin) in problem.targets.iter().zip(&m.margin) {
        if tg.id == 13 {
            assert!(*margin < -tol && *margin > -30.0, "target 13 margin {margin}");
        } else {
            assert!(*margin >= -tol, "target {} margin {margin}", tg.id);
        }
    }
    assert!(plan.diagnostics.json()["unavoidable_shortfall_m"].get("13").is_some(), "{:?}", plan.diagnostics);
}

#[test]
fn single_target_plans_fly_true() {
    let mut dp = Dp::default();
    for name in SINGLE {
        let problem = load(name);
        let plan = dp.plan(&problem);
        assert!(plan.feasible, "{name}: {:?}", plan.passings);
        let m = check(name, &problem, &plan);
        // Close to the domain where it binds: the plan does not waste water.
        assert!(m.margin[0] < 0.01 * problem.safe_distance, "{name}: margin {}", m.margin[0]);
        assert!(m.distance[0] > 0.0);
    }
}

#[test]
fn no_threat_means_no_manoeuvre() {
    let mut problem = load("single-crossing-starboard");
    // The target passes 2 nm ahead: nothing to do.
    problem.targets[0].pos.north += 2.0 * 1852.0;
    let plan = Dp::default().plan(&problem);
    assert!(plan.feasible && !plan.is_manoeuvre() && plan.path_loss == 0.0);
    check("no threat", &problem, &plan);
    problem.targets.clear();
    let plan = Dp::default().plan(&problem);
    assert!(plan.feasible && plan.rows.len() == 1 && plan.passings.is_empty());
    // A ship with no way on cannot be planned for on a lattice: it says so.
    let mut still = load("single-head-on");
    still.speed = 0.0;
    still.targets[0].pos.east = 0.0;
    let plan = Dp::default().plan(&still);
    assert!(!plan.is_manoeuvre() && plan.path_loss.is_finite());
    assert!(plan.diagnostics.json()["reason"].as_str().unwrap().contains("no way on"));
}

/// The daemon replans every cycle from own ship as it is: off psi0 on a
/// leg of the manoeuvre, or mid-turn. From any such state the plan must
/// still end steady on psi0 (holding another heading would never return
/// to the course), fly true from that state, and stay of a sane length.
#[test]
fn replans_from_a_ship_off_course_or_turning() {
    let deg = std::f64::consts::PI / 180.0;
    let mut clear = load("single-crossing-starboard");
    clear.targets.clear();
    let j2 = load("lisowski2024-j2");
    for (what, base, psi, r) in [
        ("clear, steady 55 deg to port", &clear, -55.0, 0.0),
        ("clear, turning back", &clear, -20.0, 2.0),
        ("clear, turning away", &clear, -20.0, -2.0),
        ("clear, swinging through psi0", &clear, 0.5, 1.8),
        ("j2, mid-turn to port", &j2, -30.0, -1.5),
        ("j2, turning the wrong way", &j2, 10.0, 1.0),
        ("j2, steady on the leg", &j2, -48.0, 0.0),
    ] {
        let mut problem = base.clone();
        problem.start = ShipState { pos: Vec2::ZERO, psi: problem.course + psi * deg, r: r * deg };
        let plan = Dp::default().plan(&problem);
        assert!(plan.is_manoeuvre(), "{what}: {:?}", plan.diagnostics);
        assert!(plan.rows.len() < 4 * 3600, "{what}: {} rows", plan.rows.len());
        check(what, &problem, &plan);
        if base.targets.is_empty() {
            // Nothing in the way: straight back, a single turn.
            assert!(plan.return_time < 120.0, "{what}: back only after {} s", plan.return_time);
        } else {
            assert!(plan.feasible, "{what}: {:?}", plan.passings);
        }
    }
}

/// A turn by `change` radians from steady to steady at full rudder, found
/// independently of the planner: the full-rudder time by bisection, the
/// counter-rudder time until the rate is zero by stepping and bisection.
fn bang_bang(problem: &Problem, change: f64) -> [RudderArc; 2] {
    let ship = &problem.ship;
    let d = ship.max_rudder * change.signum();
    let run = |full: f64| -> (f64, f64) {
        let start = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 };
        let mut x =
            fly(ship, start, 1.0, &[RudderArc { duration: full, rudder: d }], 0.05).last().unwrap().state;
        let mut counter = 0.0;
        loop {
            let y = rk4_step(ship, &x, 1.0, -d, 0.05);
            if y.r * d.signum() <= 0.0 {
                let (mut lo, mut hi) = (0.0, 0.05);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if rk4_step(ship, &x, 1.0, -d, mid).r * d.signum() > 0.0 { lo = mid } else { hi = mid }
                }
                x = rk4_step(ship, &x, 1.0, -d, hi);
                return (x.psi, counter + hi);
            }
            x = y;
            counter += 0.05;
        }
    };
    let (mut lo, mut hi) = (0.0, 120.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if run(mid).0.abs() < change.abs() { lo = mid } else { hi = mid }
    }
    let counter = run(hi).1;
    [RudderArc { duration: hi, rudder: d }, RudderArc { duration: counter, rudder: -d }]
}

/// The least path loss of a feasible turn-hold-return manoeuvre (turn at
/// once, hold, turn back onto psi0), over turns every degree and then every
/// quarter degree around the best, each with its shortest feasible hold:
/// (path loss, final deviation).
fn brute_force(problem: &Problem) -> (f64, f64) {
    let best_for = |change: f64| -> Option<(f64, f64)> {
        let (out, back) = (bang_bang(problem, change), bang_bang(problem, -change));
        let plan_of = |hold: f64| {
            let arcs = [out[0], out[1], RudderArc { duration: hold, rudder: 0.0 }, back[0], back[1]];
            finish(problem, Method::Hold, problem.speed, &arcs, Default::default())
        };
        let mut lo = 0.0;
        let mut hi = (0..=60).map(|k| k as f64 * 40.0).find(|&h| {
            let ok = plan_of(h).feasible;
            if !ok {
                lo = h;
            }
            ok
        })?;
        if hi > 0.0 {
            for _ in 0..14 {
                let mid = 0.5 * (lo + hi);
                if plan_of(mid).feasible { hi = mid } else { lo = mid }
            }
        }
        let p = plan_of(hi);
        Some((p.path_loss, p.final_deviation))
    };
    let search = |degrees: &mut dyn Iterator<Item = f64>| {
        degrees
            .filter(|d| *d != 0.0)
            .filter_map(|d| best_for(d.to_radians()).map(|b| (b, d)))
            .fold(((f64::INFINITY, 0.0), 0.0), |a, b| if b.0.0 < a.0.0 { b } else { a })
    };
    let (_, d) = search(&mut (-60..=60).map(f64::from));
    let (fine, _) = search(&mut (-4..=4).map(|k| d + 0.25 * k as f64));
    fine
}

/// The lattice tolerance stated in BENCHMARKS.md: the default resolution's
/// path loss lies within 2.5 % (and 2 m) above the best turn-hold-return
/// manoeuvre; it may lie below it, since the lattice also has three-leg
/// paths, but not by more than 3 %.
#[test]
fn agrees_with_brute_force_on_single_targets() {
    let mut dp = Dp::default();
    for name in SINGLE.iter().filter(|n| **n != "single-route") {
        let problem = load(name);
        let plan = dp.plan(&problem);
        let (loss, deviation) = brute_force(&problem);
        assert_eq!(plan.final_deviation.signum(), deviation.signum(), "{name}: passes on the other side");
        assert!(
            plan.path_loss <= 1.025 * loss + 2.0 && plan.path_loss >= 0.97 * loss,
            "{name}: dp {} against turn-hold-return {loss}",
            plan.path_loss
        );
    }
}

/// Refining the lattice (more corridor passes, each dividing the node
/// spacing by three) never makes the plan worse beyond a metre of flying
/// noise, and the last refinement changes the path loss by under 1 %.
#[test]
fn refinement_converges() {
    for name in ["single-head-on", "single-crossing-starboard", "lisowski2024-j2"] {
        let problem = load(name);
        let losses: Vec<f64> = (0..=3)
            .map(|refinements| {
                let mut dp = Dp::new(Settings { refinements, ..Settings::default() });
                let plan = dp.plan(&problem);
                assert!(plan.feasible, "{name} at {refinements} refinements");
                plan.path_loss
            })
            .collect();
        for w in losses.windows(2) {
            assert!(w[1] <= w[0] + 1.0, "{name}: {losses:?}");
        }
        let (a, b) = (losses[2], losses[3]);
        assert!((a - b).abs() <= 0.01 * b, "{name}: {losses:?}");
    }
}

/// The speed-change branch: in a corridor of stationary targets no turn
/// avoids the crossing target, so the plan slows down, holds the lower
/// speed to tf and is feasible.
#[test]
fn slows_down_when_no_turn_will_do() {
    let problem = load("dp-slow-down");
    let plan = Dp::default().plan(&problem);
    assert!(plan.feasible, "{:?}", plan.passings.iter().map(|p| p.margin).collect::<Vec<_>>());
    assert!(plan.speed < 0.8 * problem.speed, "speed {}", plan.speed);
    check("dp-slow-down", &problem, &plan);
    // At V0 alone nothing is feasible.
    let only_v0 = Dp::new(Settings { speed_fractions: vec![], ..Settings::default() }).plan(&problem);
    assert!(!only_v0.feasible);
}

/// Boxed in: j = 34's targets and a shifted copy of them, where no plan
/// keeps every distance. The best effort must still manoeuvre, fall far
/// less short than holding the course, and fly true.
#[test]
fn boxed_in_falls_short_as_little_as_it_can() {
    let base = load("lisowski2024-j34");
    let mut problem = base.clone();
    problem.targets = (0..50)
        .map(|i| {
            let t = base.targets[i % base.targets.len()];
            let k = (i / base.targets.len()) as f64;
            pontus::model::Target { id: i as u32 + 1, pos: t.pos + Vec2::new(700.0 * k, -500.0 * k), ..t }
        })
        .collect();
    let plan = Dp::default().plan(&problem);
    let hold = pontus::plan::HoldCourse.plan(&problem);
    assert!(!plan.feasible && plan.is_manoeuvre());
    assert!(
        plan.smallest_margin() > 0.5 * hold.smallest_margin(),
        "{} vs {}",
        plan.smallest_margin(),
        hold.smallest_margin()
    );
    check("boxed in", &problem, &plan);
}

/// Both planners on single targets: they pass on the same side, and their
/// path losses agree within the lattice tolerance of BENCHMARKS.md (2.5 %
/// and 2 m), both ways. (On `single-overtaking` the lattice's path wraps the
/// domain; the maximum principle follows it with further legs.)
#[test]
fn both_planners_agree_on_single_targets() {
    let tolerance = |loss: f64| 0.025 * loss + 2.0;
    for name in [
        "single-crossing-starboard",
        "single-crossing-port",
        "single-head-on",
        "single-ellipse",
        "single-overtaking",
    ] {
        let problem = load(name);
        let dp = Dp::default().plan(&problem);
        let pmp = pontus::plan::pmp::Pmp::default().plan(&problem);
        assert!(dp.feasible && pmp.feasible, "{name}");
        assert_eq!(dp.final_deviation.signum(), pmp.final_deviation.signum(), "{name}: opposite sides");
        assert!(
            dp.path_loss <= pmp.path_loss + tolerance(pmp.path_loss),
            "{name}: dp {} pmp {}",
            dp.path_loss,
            pmp.path_loss
        );
        assert!(
            pmp.path_loss <= dp.path_loss + tolerance(dp.path_loss),
            "{name}: dp {} pmp {}",
            dp.path_loss,
            pmp.path_loss
        );
    }
}
