//! The maximum-principle planner (the paper's Algorithm 1, on the corrected
//! problem of PROBLEM.md).
//!
//! The maximum principle fixes the form of an optimal manoeuvre: full-rudder
//! turns (`delta = delta_max sign(l_r)`) between straight legs (singular
//! arcs, `l_r = 0`, r = 0), the legs' headings changing only where the path
//! touches a moving domain, where the position costate jumps outward
//! ([`manoeuvre`], [`turn`]). For a given arc structure the switching and
//! junction times are found by Newton steps on the junction and
//! stationarity conditions with exact sensitivities ([`shooting`]); the
//! costates, the Hamiltonian and the switching function of the result are
//! then computed on their own and reported ([`costate`]).
//!
//! The problem is not convex: a target can be passed ahead or astern, to
//! port or to starboard. The driver here is the paper's multi-stage loop:
//! one leg first (turn, hold, return) on both sides from a screened set of
//! initial guesses, then a further leg for the next most dangerous target
//! while one is still violated or a second leg pays, then the speed-change
//! branch when no course alteration keeps every distance; and when nothing
//! keeps every distance, the largest shortfall is minimised first and the
//! path loss second. The previous cycle's solution is the first guess of
//! the next (warm start).

pub mod costate;
pub mod manoeuvre;
pub mod shooting;
pub mod turn;

use super::{Method, Plan, Planner, Problem, finish};
use manoeuvre::{Layout, STEADY_RATE, arcs, rudder_arcs};
use serde_json::{Map, Value, json};
use shooting::{Outcome, Spec};

/// Tuning of the maximum-principle planner.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Most legs in a manoeuvre (stages of Algorithm 1).
    pub max_legs: usize,
    /// Newton iterations per solve.
    pub max_iterations: usize,
    /// Speeds tried, as fractions of V0, when no course alteration is
    /// feasible (the paper's "change of speed").
    pub speed_factors: Vec<f64>,
    /// Extra clearance planned for, metres, so the plan-file rows (rudder
    /// held per second) keep the required distance.
    pub margin_m: f64,
    /// Initial guesses refined per side and stage.
    pub starts_per_side: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_legs: 3,
            max_iterations: 40,
            speed_factors: vec![1.0, 0.75, 0.5, 0.3],
            margin_m: 2.0,
            starts_per_side: 1,
        }
    }
}

/// The maximum-principle planner, with the previous cycle's solution kept
/// for a warm start.
#[derive(Debug, Clone, Default)]
pub struct Pmp {
    pub settings: Settings,
    warm: Option<Warm>,
}

/// The previous cycle's solution.
#[derive(Debug, Clone)]
struct Warm {
    layout: Layout,
    z: Vec<f64>,
    /// Speed as a fraction of V0.
    speed_factor: f64,
    /// Its largest shortfall, normalised.
    worst: f64,
}

impl Pmp {
    pub fn new(settings: Settings) -> Self {
        Pmp { settings, warm: None }
    }
}

/// A candidate is better when it keeps more distance (to the 0.1 % level),
/// then when it loses less path.
fn better(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    let (fa, fb) = (a.worst <= tol, b.worst <= tol);
    match (fa, fb) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.path_loss < b.path_loss - 1e-6,
        (false, false) => {
            a.worst < b.worst - 1e-9 || (a.worst <= b.worst + 1e-9 && a.path_loss < b.path_loss)
        }
    }
}

struct Search<'a> {
    problem: &'a Problem,
    required: Vec<f64>,
    settings: &'a Settings,
    tol: f64,
    margin: f64,
    solves: usize,
    iterations: usize,
}

impl<'a> Search<'a> {
    fn spec(&self, layout: Layout, speed: f64) -> Spec<'a> {
        Spec {
            problem: self.problem,
            layout,
            speed,
            allowance: Vec::new(),
            shortfall_first: false,
            margin: self.margin,
            max_iterations: self.settings.max_iterations,
            required: self.required.clone(),
        }
    }

    fn solve_one(&mut self, spec: &Spec, z: &[f64]) -> Outcome {
        let o = spec.solve(z);
        self.solves += 1;
        self.iterations += o.iterations;
        o
    }

    /// Solves from `z`: in the elastic form while the guess violates a
    /// distance (its steps exist from anywhere), then with hard touch
    /// constraints from the feasible point it reached (fresh curvature, so
    /// the heavy shortfall weight does not spoil the convergence).
    fn solve(&mut self, spec: &Spec, z: &[f64]) -> Outcome {
        let (worst, _) = spec.score(z);
        let mut start = z.to_vec();
        let mut elastic_result = None;
        if worst > -self.margin {
            let mut elastic = spec.clone();
            elastic.shortfall_first = true;
            let o = self.solve_one(&elastic, z);
            if o.worst > -0.5 * self.margin {
                return o;
            }
            start = o.z.clone();
            elastic_result = Some(o);
        }
        let mut hard = spec.clone();
        hard.shortfall_first = false;
        let o = self.solve_one(&hard, &start);
        match elastic_result {
            Some(e) if !better(&o, &e, self.tol) => e,
            _ => o,
        }
    }

    /// Screens `guesses` cheaply and refines the best few on each side.
    fn refine(&mut self, layout: Layout, speed: f64, guesses: Vec<Vec<f64>>, best: &mut Option<Outcome>) {
        let spec = self.spec(layout, speed);
        let mut scored: Vec<(f64, f64, f64, Vec<f64>)> = guesses
            .into_iter()
            .map(|z| {
                let (worst, loss) = spec.score(&z);
                let side = z[layout.alteration_index(0)].signum();
                (worst.max(self.tol), loss, side, z)
            })
            .collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        for side in [1.0, -1.0] {
            for (_, _, _, z) in scored.iter().filter(|s| s.2 == side).take(self.settings.starts_per_side) {
                let o = self.solve(&spec, z);
                if best.as_ref().is_none_or(|b| better(&o, b, self.tol)) {
                    *best = Some(o);
                }
            }
        }
    }

    /// One speed: the multi-stage search over arc structures.
    fn at_speed(&mut self, speed: f64) -> Outcome {
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let route = self.problem.mode == crate::scenario::Mode::ReturnToRoute;
        let mut best: Option<Outcome> = None;
        // Stage 0: no leg at all (back to the course now, or hold it).
        if !route || self.problem.cross_track(self.problem.start.pos).abs() < 1.0 {
            let l0 = Layout { initial_hold: false, legs: 0 };
            let o = self.solve(&self.spec(l0, speed), &[]);
            if o.worst <= self.tol {
                return o;
            }
            best = Some(o);
        }
        let deg = std::f64::consts::PI / 180.0;
        let alterations = [12.0, 25.0, 40.0, 60.0, 90.0];
        let holds = [0.4, 1.2, 3.0, 7.0, 15.0];
        let first_legs = if route { 2 } else { 1 };
        for legs in first_legs..=self.settings.max_legs {
            let layout = Layout { initial_hold: steady, legs };
            let h0: Vec<f64> = if steady { vec![0.0] } else { Vec::new() };
            let mut guesses = Vec::new();
            if legs == first_legs {
                for side in [1.0, -1.0] {
                    for a in alterations {
                        for h in holds {
                            let mut z = h0.clone();
                            if route {
                                // Out, across at the same angle the other way, back.
                                z.extend([side * a * deg, h, -side * a * deg, h]);
                            } else {
                                z.extend([side * a * deg, h]);
                            }
                            z.resize(layout.len(), 0.0);
                            guesses.push(z);
                        }
                    }
                }
            } else {
                // Stage k + 1 starts from the best of stage k with one more
                // leg for the next most dangerous target.
                let Some(prev) = best.as_ref().filter(|b| b.layout.legs + 1 == legs) else { break };
                let base = prev.z.clone();
                let last_a = base[prev.layout.alteration_index(prev.layout.legs - 1)];
                let last_h = base[prev.layout.hold_index(prev.layout.legs - 1)];
                for da in [-40.0, -20.0, 20.0, 40.0, -90.0, 90.0] {
                    for hf in [0.25, 0.5, 1.0] {
                        let mut z = base.clone();
                        z[prev.layout.hold_index(prev.layout.legs - 1)] = last_h * hf;
                        let a =
                            (last_a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
                        z.extend([a, (last_h * (1.0 - hf)).max(0.3)]);
                        guesses.push(z);
                    }
                }
            }
            let before = best.as_ref().map(|b| (b.worst, b.path_loss));
            self.refine(layout, speed, guesses, &mut best);
            let Some(b) = best.as_ref() else { continue };
            // Another stage only while it helps: a target still violated, or
            // the new leg paid off by more than 1 %.
            let improved = before.is_none_or(|(w, l)| b.worst < w - 1e-6 || b.path_loss < 0.99 * l);
            if b.layout.legs < legs || (b.worst <= self.tol && !improved && legs > first_legs) {
                break;
            }
            // Still short of a distance: another leg only if this one gained
            // more than 0.5 % of Ds on the largest shortfall.
            if b.worst > self.tol && legs > first_legs && before.is_some_and(|(w, _)| b.worst > w - 0.005) {
                break;
            }
            // A further leg pays only where more than one target shapes the
            // path; with one, the leg's two junctions already fix it.
            let shaping: std::collections::BTreeSet<usize> =
                b.multipliers.iter().map(|(t, _)| t.target).collect();
            if b.worst <= self.tol && shaping.len() <= 1 {
                break;
            }
        }
        best.unwrap_or_else(|| {
            let l0 = Layout { initial_hold: false, legs: 0 };
            self.spec(l0, speed).solve(&[])
        })
    }

    /// Last cycle's solution, re-solved for this cycle's situation: once
    /// own ship has started to turn its initial hold is over and drops out.
    fn warm(&mut self, w: &Warm) -> Outcome {
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let (layout, z) = match (w.layout.initial_hold, steady) {
            (true, false) => (Layout { initial_hold: false, legs: w.layout.legs }, w.z[1..].to_vec()),
            (false, true) => {
                let mut z = vec![0.0];
                z.extend_from_slice(&w.z);
                (Layout { initial_hold: true, legs: w.layout.legs }, z)
            }
            _ => (w.layout, w.z.clone()),
        };
        let mut spec = self.spec(layout, self.problem.speed * w.speed_factor);
        // Last cycle's optimum moved by one cycle: a few Newton steps suffice.
        spec.max_iterations = spec.max_iterations.min(12);
        self.solve(&spec, &z)
    }

    /// The speed-change branch: the best course-only structure and a fresh
    /// one-leg search, both at `speed`.
    fn slower(&mut self, speed: f64, full: &Outcome) -> Outcome {
        let mut best = None;
        if !full.layout.is_empty() {
            let spec = self.spec(full.layout, speed);
            best = Some(self.solve(&spec, &full.z));
        }
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let layout = Layout {
            initial_hold: steady,
            legs: if self.problem.mode == crate::scenario::Mode::ReturnToRoute { 2 } else { 1 },
        };
        let deg = std::f64::consts::PI / 180.0;
        let mut guesses = Vec::new();
        for side in [1.0, -1.0] {
            for a in [30.0, 60.0, 90.0] {
                for h in [1.0, 4.0] {
                    let mut z: Vec<f64> = if steady { vec![0.0] } else { Vec::new() };
                    z.extend([side * a * deg, h]);
                    if layout.legs == 2 {
                        z.extend([-side * a * deg, h]);
                    }
                    guesses.push(z);
                }
            }
        }
        self.refine(layout, speed, guesses, &mut best);
        best.unwrap_or_else(|| full.clone())
    }

    /// The whole search: course alteration first; a lower speed only when
    /// no alteration keeps every distance (the paper's "change of speed"
    /// branch), searched from the best course-only structure.
    fn full(&mut self) -> Outcome {
        let full = self.at_speed(self.problem.speed);
        let mut chosen = full.clone();
        if full.worst > 0.0 {
            for &f in self.settings.speed_factors.iter().filter(|&&f| f < 1.0) {
                let o = self.slower(self.problem.speed * f, &full);
                let (feasible, gained) = (o.worst <= 0.0, better(&o, &chosen, 0.0));
                if gained {
                    chosen = o;
                }
                // Slowing further is tried only while slowing helps.
                if feasible || !gained {
                    break;
                }
            }
        }
        chosen
    }

    /// No plan keeps every distance: the largest shortfall first, then the
    /// path loss with only the targets that set it allowed that shortfall.
    fn best_effort(&mut self, o: Outcome) -> Outcome {
        let mut spec = self.spec(o.layout, o.speed);
        spec.shortfall_first = true;
        let phase1 = self.solve_one(&spec, &o.z);
        let base = if better(&phase1, &o, self.tol) { phase1 } else { o };
        let shortfall = base.worst.max(0.0) + 1e-4;
        let p = self.problem;
        let (_, pts) = {
            let sched = arcs(p, &base.layout, &base.z);
            ((), manoeuvre::fly(p, base.speed, &sched))
        };
        let t = manoeuvre::touches(p, &pts);
        let mut spec2 = self.spec(base.layout, base.speed);
        spec2.allowance = (0..p.targets.len())
            .map(|j| {
                let short = t
                    .iter()
                    .filter(|x| x.target == j)
                    .map(|x| p.required(j) - x.rho)
                    .fold(f64::NEG_INFINITY, f64::max);
                if short > 0.5 * shortfall { shortfall } else { 0.0 }
            })
            .collect();
        let phase2 = self.solve_one(&spec2, &base.z);
        if phase2.worst <= base.worst + 1e-4 && phase2.path_loss < base.path_loss { phase2 } else { base }
    }
}

impl Planner for Pmp {
    fn method(&self) -> Method {
        Method::Pmp
    }

    fn plan(&mut self, problem: &Problem) -> Plan {
        let ds = problem.safe_distance;
        let mut search = Search {
            problem,
            required: (0..problem.targets.len()).map(|j| problem.required(j)).collect(),
            settings: &self.settings,
            tol: 0.0,
            margin: self.settings.margin_m / problem.domain.nominal_radius(),
            solves: 0,
            iterations: 0,
        };
        // A replan starts from last cycle's solution: when it still keeps
        // every distance it kept (the situation moved on by one cycle, not
        // its structure), it is the plan; otherwise the full search runs.
        let mut chosen = None;
        let mut warm_used = false;
        if let Some(w) = self.warm.clone() {
            // Once the danger is past, no manoeuvre at all (or straight back
            // to the course) beats any warm start.
            let back =
                search.solve(&search.spec(Layout { initial_hold: false, legs: 0 }, problem.speed), &[]);
            let o = if back.worst <= 0.0 { back } else { search.warm(&w) };
            if o.worst <= 0.0 || (w.worst > 0.0 && o.worst <= w.worst + 0.005) {
                chosen = Some(o);
                warm_used = true;
            }
        }
        if chosen.is_none() {
            chosen = Some(search.full());
        }
        let mut best = match chosen {
            Some(o) => o,
            None => return finish(problem, Method::Pmp, problem.speed, &[], Map::new()),
        };
        // (A warm start already carries last cycle's best effort.)
        if best.worst > 0.0 && !warm_used {
            best = search.best_effort(best);
        }
        self.warm = (best.layout.legs > 0).then(|| Warm {
            layout: best.layout,
            z: best.z.clone(),
            speed_factor: best.speed / problem.speed,
            worst: best.worst,
        });
        let sched = arcs(problem, &best.layout, &best.z);
        let mut diag = Map::new();
        diag.insert(
            "layout".into(),
            json!({"initial_hold": best.layout.initial_hold, "legs": best.layout.legs}),
        );
        diag.insert("solves".into(), json!(search.solves));
        diag.insert("warm_start".into(), json!(warm_used));
        diag.insert("iterations".into(), json!(search.iterations));
        diag.insert("converged".into(), json!(best.converged));
        diag.insert("stationarity_residual".into(), json!(best.stationarity));
        diag.insert("planned_worst_shortfall_m".into(), json!(best.worst * ds));
        let constraining: Vec<Value> = best
            .multipliers
            .iter()
            .map(|(t, nu)| {
                json!({
                    "target": problem.targets[t.target].id,
                    "part": match t.part { manoeuvre::Part::Manoeuvre => "manoeuvre", manoeuvre::Part::Continuation => "continuation" },
                    "t_s": t.t,
                    "multiplier": nu,
                })
            })
            .collect();
        diag.insert("constraining_targets".into(), Value::Array(constraining));
        costate::report(problem, &best, &mut diag);
        finish(problem, Method::Pmp, best.speed, &rudder_arcs(&sched), diag)
    }
}
