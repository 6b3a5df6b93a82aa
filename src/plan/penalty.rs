//! The maximum principle with a penalty function: the paper's first item of
//! future work, beside the constrained planner (`pmp`) so that the
//! trade-off is measured by `pontus compare`, not asserted.
//!
//! The distance constraints become a cost: every metre a target is inside
//! its Dreq costs `rho * V0 / Ds` metres of path loss per metre and second,
//! squared; the terminal conditions become a terminal cost; a small rudder
//! cost `eps * V0 * delta^2` makes the Hamiltonian's maximum unique. With
//! those, the Hamiltonian of docs/PROBLEM.md gains the penalty in its
//! running cost, and its costates are integrated backward from the terminal
//! cost's gradient. The rudder is a piecewise-constant schedule over a fixed
//! horizon, improved by projected steps along the Hamiltonian's gradient
//! (`dH/d delta = -eps V0 delta + l_r k / T`), with a backtracking line
//! search on the penalised cost, and the penalty raised round by round.
//!
//! What this gives up against `pmp`: a finite penalty leaves a small
//! shortfall (each round shrinks it), a fixed horizon instead of a free tf,
//! and no choice of side beyond its starting guesses. What it gains: no
//! contact structure to guess, so any number of targets costs the same per
//! iteration.

use super::diagnostics::Diagnostics;
use super::{Deadline, Method, Plan, Planner, Problem, TerminalMode, finish};
use crate::geo::Vec2;
use crate::model::{RudderArc, ShipState, rk4_step};

/// The tuning of the penalty planner; [`Settings::default`] is what
/// `pontus plan --method penalty` and `compare` use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Length of one rudder piece, seconds: the paper's ARPA cycle is a few
    /// seconds; shorter pieces cost iterations without changing the path.
    pub piece_s: f64,
    /// Integration substeps per piece (RK4): 1 s steps keep the heading
    /// error far below the 1 deg terminal tolerance.
    pub substeps: usize,
    /// Time after the last target's CPA on the original course that the
    /// horizon adds for the return, seconds: a 60 deg alteration and back
    /// at full rudder for the default ship takes about 400 s.
    pub return_allowance_s: f64,
    /// Shortest and longest horizon, seconds.
    pub min_horizon_s: f64,
    pub max_horizon_s: f64,
    /// The first round's penalty weight rho (dimensionless: metres of path
    /// loss per V0/Ds-scaled squared metre-second of shortfall).
    pub first_penalty: f64,
    /// The factor rho grows by from round to round.
    pub penalty_growth: f64,
    /// Rounds of growing penalty.
    pub rounds: usize,
    /// Gradient steps within a round at most.
    pub steps_per_round: usize,
    /// Rudder cost eps, per rad^2 (times V0): small enough to leave the
    /// path loss's optimum, large enough for a unique rudder.
    pub rudder_cost: f64,
    /// Terminal cost, seconds of V0 per rad^2 of heading error and per
    /// (rad/s * T)^2 of turn rate.
    pub terminal_s: f64,
    /// The cross-track length the terminal cost of `return-to-route`
    /// scales by, metres: its tolerance.
    pub route_scale_m: f64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            piece_s: 4.0,
            substeps: 4,
            return_allowance_s: 600.0,
            min_horizon_s: 600.0,
            max_horizon_s: 3600.0,
            first_penalty: 1.0,
            penalty_growth: 10.0,
            rounds: 5,
            steps_per_round: 400,
            rudder_cost: 1e-3,
            terminal_s: 2000.0,
            route_scale_m: 50.0,
        }
    }
}

/// A rudder smaller than this on the schedule's tail may be cut to
/// amidships once own ship is on course, radians (0.5 deg: over the
/// default ship's time constant it turns her by less than 0.05 deg).
const TAIL_RUDDER: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Heading and turn rate at which own ship counts as back on course after
/// the schedule, radians and rad/s: half docs/PROBLEM.md's tolerances.
const ON_COURSE: f64 = 0.5 * std::f64::consts::PI / 180.0;
const STEADY_RATE: f64 = 0.025 * std::f64::consts::PI / 180.0;
/// Amidships time allowed after the schedule for the rate to settle, s.
const SETTLE_LIMIT_S: f64 = 300.0;
/// Position step of the penalty's numerical gradient, metres.
const GRADIENT_STEP_M: f64 = 0.5;
/// Armijo's sufficient-decrease fraction, and the line search's halvings.
const ARMIJO: f64 = 1e-4;
const HALVINGS: usize = 30;
/// A round ends when a step improves the cost by less than this fraction.
const CONVERGED: f64 = 1e-9;
/// The starting guesses: a rudder, as a fraction of the limit, held from
/// the start for so many seconds. A small and a large alteration to each
/// side, and none: the descent keeps the side it starts on, so the side is
/// chosen by trying each.
const GUESSES: [(f64, f64); 5] = [(0.5, 40.0), (-0.5, 40.0), (0.5, 120.0), (-0.5, 120.0), (0.0, 0.0)];

/// The penalty planner.
#[derive(Debug, Clone, Default)]
pub struct Penalty {
    settings: Settings,
}

impl Penalty {
    pub fn new(settings: Settings) -> Penalty {
        Penalty { settings }
    }
}

impl Planner for Penalty {
    fn method(&self) -> Method {
        Method::Penalty
    }

    fn plan(&mut self, problem: &Problem) -> Plan {
        self.plan_within(problem, Deadline::NONE)
    }

    fn plan_within(&mut self, problem: &Problem, deadline: Deadline<'_>) -> Plan {
        let hold = finish(problem, Method::Penalty, problem.speed, &[], Default::default());
        if problem.targets.is_empty() || hold.feasible {
            return hold;
        }
        let cost = Cost::new(problem, self.settings);
        let mut best = hold;
        let limit = problem.ship.max_rudder;
        for (bias, held) in GUESSES {
            let mut rudder: Vec<f64> = (0..cost.pieces)
                .map(|i| if (i as f64) * cost.piece_s < held { bias * limit } else { 0.0 })
                .collect();
            let report = descend(&cost, &mut rudder, &deadline);
            let plan = self.finish_schedule(problem, &cost, &rudder, report);
            if better(&plan, &best) {
                best = plan;
            }
            if deadline.passed() {
                break;
            }
        }
        best
    }
}

/// What the descent did: the plan's diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Report {
    /// L-BFGS steps taken, in all rounds.
    pub steps: usize,
    /// Rounds of growing penalty run.
    pub rounds: usize,
    /// The last round's penalty weight rho.
    pub penalty: f64,
    /// The penalised cost at the end, metres.
    #[serde(rename = "penalised_cost_m")]
    pub cost: f64,
    /// The schedule's horizon, seconds.
    pub horizon_s: f64,
}

impl Penalty {
    /// The schedule as rudder arcs: the tail amidships, ending once own
    /// ship has settled on course, then flown and measured.
    fn finish_schedule(&self, problem: &Problem, cost: &Cost<'_>, rudder: &[f64], report: Report) -> Plan {
        // The manoeuvre ends at the first piece boundary after the last
        // rudder of any size where own ship is on course and steady; the
        // small rudders left after it (the descent never makes them exactly
        // zero) are amidships.
        let last = rudder.iter().rposition(|d| d.abs() >= TAIL_RUDDER).map_or(0, |i| i + 1);
        let mut x = problem.start;
        let mut end = rudder.len();
        for (i, &d) in rudder.iter().enumerate() {
            if i >= last && on_course(problem, &x) {
                end = i;
                break;
            }
            x = cost.fly_piece(x, d);
        }
        let mut arcs: Vec<RudderArc> =
            rudder[..end].iter().map(|&d| RudderArc { rudder: d, duration: cost.piece_s }).collect();
        let settle = settle_time(cost, x);
        if settle > 0.0 {
            arcs.push(RudderArc { rudder: 0.0, duration: settle });
        }
        let report = Report { horizon_s: cost.pieces as f64 * cost.piece_s, ..report };
        finish(problem, Method::Penalty, problem.speed, &arcs, Diagnostics::Penalty(report))
    }
}

/// Amidships time until own ship, from `x`, is back on course and steady,
/// seconds (at most [`SETTLE_LIMIT_S`]).
fn settle_time(cost: &Cost<'_>, mut x: ShipState) -> f64 {
    let step = cost.piece_s / cost.substeps as f64;
    let mut t = 0.0;
    while t < SETTLE_LIMIT_S {
        if on_course(cost.problem, &x) {
            return t;
        }
        x = rk4_step(&cost.problem.ship, &x, cost.problem.speed, 0.0, step);
        t += step;
    }
    t
}

/// Whether own ship in `x` is on the problem's course and steady.
fn on_course(problem: &Problem, x: &ShipState) -> bool {
    wrap(x.psi - problem.course).abs() < ON_COURSE && x.r.abs() < STEADY_RATE
}

/// Safe before short, less short before more, then less path loss.
fn better(a: &Plan, b: &Plan) -> bool {
    let shortfall = |p: &Plan| (-p.smallest_margin()).max(0.0);
    match (a.feasible, b.feasible) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.path_loss < b.path_loss,
        (false, false) => {
            shortfall(a) < shortfall(b) || (shortfall(a) == shortfall(b) && a.path_loss < b.path_loss)
        }
    }
}

/// A heading difference in (-pi, pi].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI { w - std::f64::consts::TAU } else { w }
}

/// The rudder of an unbounded variable: `delta = delta_max tanh(u)`, so
/// the descent needs no projection onto the rudder's limits.
fn rudder_of(u: &[f64], limit: f64) -> Vec<f64> {
    u.iter().map(|v| limit * v.tanh()).collect()
}

/// The inverse, a hair inside the limits.
fn unbounded_of(rudder: &[f64], limit: f64) -> Vec<f64> {
    rudder.iter().map(|d| (d / limit).clamp(-BOUND_FRACTION, BOUND_FRACTION).atanh()).collect()
}

/// How close to the limit a starting rudder may lie (tanh's inverse is
/// infinite at the limit itself).
const BOUND_FRACTION: f64 = 0.999;
/// The longest step of the unbounded rudder variable in one iteration
/// (0.5 is about a third of the rudder's range near amidships).
const MAX_STEP_U: f64 = 2.0;
/// Curvature pairs L-BFGS keeps: the usual choice.
const MEMORY: usize = 8;

/// L-BFGS on the penalised cost in the unbounded variable, round by round
/// with a growing penalty; stops early at the deadline.
fn descend(cost: &Cost<'_>, rudder: &mut [f64], deadline: &Deadline<'_>) -> Report {
    let limit = cost.problem.ship.max_rudder;
    let mut u = unbounded_of(rudder, limit);
    let mut report = Report::default();
    let mut rho = cost.settings.first_penalty;
    let eval = |u: &[f64], rho: f64| {
        let d = rudder_of(u, limit);
        let (v, g) = cost.value_and_gradient(&d, rho);
        let g: Vec<f64> = g.iter().zip(u).map(|(g, u)| g * limit * (1.0 - u.tanh().powi(2))).collect();
        (v, g)
    };
    for round in 0..cost.settings.rounds {
        report.rounds = round + 1;
        report.penalty = rho;
        let (mut value, mut grad) = eval(&u, rho);
        let mut memory: Vec<(Vec<f64>, Vec<f64>, f64)> = Vec::new();
        for _ in 0..cost.settings.steps_per_round {
            if deadline.passed() {
                break;
            }
            let mut dir = two_loop(&grad, &memory);
            let mut slope: f64 = dir.iter().zip(&grad).map(|(d, g)| d * g).sum();
            if slope >= 0.0 || slope.is_nan() {
                memory.clear();
                dir = grad.iter().map(|g| -g).collect();
                slope = -grad.iter().map(|g| g * g).sum::<f64>();
            }
            if slope == 0.0 {
                break;
            }
            // No step moves any piece's rudder variable by more than
            // MAX_STEP_U: the first steps' scale is the gradient's, which
            // knows nothing of the rudder's range.
            let longest = dir.iter().fold(0.0f64, |m, d| m.max(d.abs()));
            let mut step = if longest > MAX_STEP_U { MAX_STEP_U / longest } else { 1.0 };
            let mut accepted = None;
            for _ in 0..HALVINGS {
                let trial: Vec<f64> = u.iter().zip(&dir).map(|(u, d)| u + step * d).collect();
                let (v, g) = eval(&trial, rho);
                if v.is_finite() && v <= value + ARMIJO * step * slope {
                    accepted = Some((trial, v, g));
                    break;
                }
                step *= 0.5;
            }
            let Some((trial, v, g)) = accepted else { break };
            let s: Vec<f64> = trial.iter().zip(&u).map(|(a, b)| a - b).collect();
            let y: Vec<f64> = g.iter().zip(&grad).map(|(a, b)| a - b).collect();
            let sy: f64 = s.iter().zip(&y).map(|(a, b)| a * b).sum();
            if sy > 1e-12 {
                if memory.len() == MEMORY {
                    memory.remove(0);
                }
                memory.push((s, y, 1.0 / sy));
            }
            let gain = value - v;
            u = trial;
            value = v;
            grad = g;
            report.steps += 1;
            if gain <= CONVERGED * value.abs().max(1.0) {
                break;
            }
        }
        report.cost = value;
        if deadline.passed() {
            break;
        }
        rho *= cost.settings.penalty_growth;
    }
    rudder.copy_from_slice(&rudder_of(&u, limit));
    report
}

/// L-BFGS's two-loop recursion: the quasi-Newton direction for `grad`.
fn two_loop(grad: &[f64], memory: &[(Vec<f64>, Vec<f64>, f64)]) -> Vec<f64> {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut q: Vec<f64> = grad.to_vec();
    let mut alphas = Vec::with_capacity(memory.len());
    for (s, y, rho) in memory.iter().rev() {
        let a = rho * dot(s, &q);
        q.iter_mut().zip(y).for_each(|(q, y)| *q -= a * y);
        alphas.push(a);
    }
    if let Some((s, y, _)) = memory.last() {
        let gamma = dot(s, y) / dot(y, y).max(1e-300);
        q.iter_mut().for_each(|q| *q *= gamma);
    }
    for ((s, y, rho), a) in memory.iter().zip(alphas.iter().rev()) {
        let b = rho * dot(y, &q);
        q.iter_mut().zip(s).for_each(|(q, s)| *q += (a - b) * s);
    }
    q.iter().map(|q| -q).collect()
}

/// The penalised cost of a rudder schedule, and its gradient by the
/// Hamiltonian's costates.
struct Cost<'a> {
    problem: &'a Problem,
    settings: Settings,
    pieces: usize,
    piece_s: f64,
    substeps: usize,
    /// Each target's Dreq in the domain's normalised measure.
    required: Vec<f64>,
    /// psi0 as the turn from the start's heading (not wrapped): a round
    /// turn ends 2 pi off it, so the terminal cost refuses what the path
    /// loss's cosine would not see.
    course: f64,
}

/// One integration node: time and own ship's state.
#[derive(Clone, Copy)]
struct Node {
    t: f64,
    x: ShipState,
}

impl<'a> Cost<'a> {
    fn new(problem: &'a Problem, settings: Settings) -> Cost<'a> {
        let own_vel = Vec2::velocity(problem.speed, problem.course);
        let last_cpa = problem
            .targets
            .iter()
            .map(|tg| {
                let (p, v) = (tg.pos - problem.start.pos, tg.vel - own_vel);
                if v.norm2() > 0.0 { (-p.dot(v) / v.norm2()).max(0.0) } else { 0.0 }
            })
            .fold(0.0, f64::max);
        let horizon =
            (last_cpa + settings.return_allowance_s).clamp(settings.min_horizon_s, settings.max_horizon_s);
        let piece_s = settings.piece_s.max(0.5);
        Cost {
            problem,
            settings,
            pieces: (horizon / piece_s).ceil() as usize,
            piece_s,
            substeps: settings.substeps.max(1),
            required: (0..problem.targets.len()).map(|j| problem.required(j)).collect(),
            course: problem.start.psi + wrap(problem.course - problem.start.psi),
        }
    }

    fn dt(&self) -> f64 {
        self.piece_s / self.substeps as f64
    }

    fn fly_piece(&self, x: ShipState, rudder: f64) -> ShipState {
        let dt = self.dt();
        (0..self.substeps).fold(x, |x, _| rk4_step(&self.problem.ship, &x, self.problem.speed, rudder, dt))
    }

    fn nodes(&self, rudder: &[f64]) -> Vec<Node> {
        let dt = self.dt();
        let mut nodes = Vec::with_capacity(rudder.len() * self.substeps + 1);
        let mut x = self.problem.start;
        nodes.push(Node { t: 0.0, x });
        for &d in rudder {
            for _ in 0..self.substeps {
                x = rk4_step(&self.problem.ship, &x, self.problem.speed, d, dt);
                nodes.push(Node { t: nodes.len() as f64 * dt, x });
            }
        }
        nodes
    }

    /// The penalty weight per squared metre-second of shortfall.
    fn weight(&self, rho: f64) -> f64 {
        rho * self.problem.speed / self.problem.safe_distance
    }

    /// Target `j`'s shortfall below its requirement (metres, 0 when clear)
    /// for own ship at `pos` at `t`.
    fn shortfall(&self, j: usize, pos: Vec2, t: f64) -> f64 {
        (self.required[j] - self.problem.normalised(j, pos, t).norm()).max(0.0) * self.problem.safe_distance
    }

    /// Sum over targets of the squared shortfall (metres^2) at own `pos`, `t`.
    fn shortfall2(&self, pos: Vec2, t: f64) -> f64 {
        (0..self.problem.targets.len()).map(|j| self.shortfall(j, pos, t).powi(2)).sum()
    }

    /// The straight continuation's shortfall after the horizon: each
    /// target's CPA from own ship at `pos`, `t` on psi0 at V0 (metres^2).
    fn continuation2(&self, pos: Vec2, t: f64) -> f64 {
        let p = self.problem;
        let own_vel = Vec2::velocity(p.speed, p.course);
        (0..p.targets.len())
            .map(|j| {
                let tg = &p.targets[j];
                let (rel, v) = (pos - tg.at(t), own_vel - tg.vel);
                let ahead = if v.norm2() > 0.0 { (-rel.dot(v) / v.norm2()).max(0.0) } else { 0.0 };
                self.shortfall(j, pos + own_vel * ahead, t + ahead).powi(2)
            })
            .sum()
    }

    fn terminal(&self, x: &ShipState) -> f64 {
        let p = self.problem;
        let k = p.speed * self.settings.terminal_s;
        let heading = x.psi - self.course;
        let rate = x.r * p.ship.time_constant;
        let route = match p.mode {
            TerminalMode::ReturnToRoute => (p.cross_track(x.pos) / self.settings.route_scale_m).powi(2),
            TerminalMode::ReturnToCourse => 0.0,
        };
        k * (heading * heading + rate * rate + route)
    }

    /// Running cost at a node without the rudder's: path loss rate and penalty.
    fn running(&self, n: &Node, w: f64) -> f64 {
        let p = self.problem;
        p.speed * (1.0 - (n.x.psi - p.course).cos()) + w * self.shortfall2(n.x.pos, n.t)
    }

    #[cfg(test)]
    fn value(&self, rudder: &[f64], rho: f64) -> f64 {
        let nodes = self.nodes(rudder);
        self.value_of(&nodes, rudder, rho)
    }

    fn value_of(&self, nodes: &[Node], rudder: &[f64], rho: f64) -> f64 {
        let (w, dt) = (self.weight(rho), self.dt());
        let eps = self.settings.rudder_cost * self.problem.speed;
        // Each node's running cost once; the trapezoid then pairs them.
        let at: Vec<f64> = nodes.iter().map(|n| self.running(n, w)).collect();
        let running: f64 = at.windows(2).map(|r| 0.5 * dt * (r[0] + r[1])).sum();
        let rudder_cost: f64 = rudder.iter().map(|d| eps * d * d * self.piece_s).sum();
        let Some(end) = nodes.last() else { return f64::INFINITY };
        running
            + rudder_cost
            + self.terminal(&end.x)
            + w * self.piece_s * self.continuation2(end.x.pos, end.t)
    }

    /// The cost and its gradient per piece: costates integrated backward
    /// along the nodes (`lambda' = -dH/dx` with the penalised running
    /// cost), then `-dH/d delta` integrated over each piece.
    fn value_and_gradient(&self, rudder: &[f64], rho: f64) -> (f64, Vec<f64>) {
        let nodes = self.nodes(rudder);
        let value = self.value_of(&nodes, rudder, rho);
        let p = self.problem;
        let (w, dt) = (self.weight(rho), self.dt());
        let ship = &p.ship;
        let Some(end) = nodes.last() else { return (value, vec![0.0; rudder.len()]) };
        // Costates of a minimisation (lambda = dJ/dx): the sign flip of
        // PROBLEM.md's lambda0 = -1 convention, so dH/d delta's sign is too.
        let mut lam = self.terminal_gradient(end, w);
        let mut grad = vec![0.0; rudder.len()];
        let eps = self.settings.rudder_cost * p.speed;
        for i in (1..nodes.len()).rev() {
            let n = &nodes[i - 1];
            let piece = (i - 1) / self.substeps;
            let d = rudder[piece];
            // dJ/d delta on this substep: the rudder cost and the costate
            // of the rate through the gain.
            grad[piece] += dt * (2.0 * eps * d + lam[3] * ship.gain / ship.time_constant);
            let (ge, gn) = self.penalty_gradient(n, w);
            let (s, c) = n.x.psi.sin_cos();
            let dl_psi = p.speed * (n.x.psi - p.course).sin() + lam[0] * p.speed * c - lam[1] * p.speed * s;
            let dl_r = lam[2] - lam[3] * (1.0 + 2.0 * ship.nonlinearity * n.x.r.abs()) / ship.time_constant;
            // Backward: lambda(t - dt) = lambda(t) + dt * dL/dx-terms.
            lam[0] += dt * ge;
            lam[1] += dt * gn;
            lam[2] += dt * dl_psi;
            lam[3] += dt * dl_r;
        }
        (value, grad)
    }

    /// d(running penalty)/d(east, north) at a node: central differences of
    /// the terms of the targets short there, each alone (a target clear at
    /// the node adds at most O(h^2) within the step; most nodes have none).
    fn penalty_gradient(&self, n: &Node, w: f64) -> (f64, f64) {
        let h = GRADIENT_STEP_M;
        let (east, north) = (Vec2 { east: h, north: 0.0 }, Vec2 { east: 0.0, north: h });
        let term = |j: usize, pos: Vec2| w * self.shortfall(j, pos, n.t).powi(2);
        (0..self.problem.targets.len()).filter(|&j| self.shortfall(j, n.x.pos, n.t) > 0.0).fold(
            (0.0, 0.0),
            |(e, nn), j| {
                let pos = n.x.pos;
                let de = (term(j, pos + east) - term(j, pos - east)) / (2.0 * h);
                let dn = (term(j, pos + north) - term(j, pos - north)) / (2.0 * h);
                (e + de, nn + dn)
            },
        )
    }

    /// dJ/dx at the end: the terminal cost's and the continuation's.
    fn terminal_gradient(&self, end: &Node, w: f64) -> [f64; 4] {
        let p = self.problem;
        let k = p.speed * self.settings.terminal_s;
        let h = GRADIENT_STEP_M;
        let tail = |pos: Vec2| {
            self.terminal(&ShipState { pos, ..end.x }) + w * self.piece_s * self.continuation2(pos, end.t)
        };
        let de = (tail(end.x.pos + Vec2 { east: h, north: 0.0 })
            - tail(end.x.pos - Vec2 { east: h, north: 0.0 }))
            / (2.0 * h);
        let dn = (tail(end.x.pos + Vec2 { east: 0.0, north: h })
            - tail(end.x.pos - Vec2 { east: 0.0, north: h }))
            / (2.0 * h);
        let tc = p.ship.time_constant;
        [de, dn, 2.0 * k * (end.x.psi - self.course), 2.0 * k * end.x.r * tc * tc]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Target;

    fn crossing() -> Problem {
        // A target from starboard on a collision course, both at 10 m/s
        // (north_at_10's speed): CPA 0 in 20 min.
        let speed = 10.0;
        let meet = Vec2::velocity(speed, 0.0) * 1200.0;
        let course = std::f64::consts::FRAC_PI_2 * 3.0;
        let vel = Vec2::velocity(speed, course);
        Problem::north_at_10(vec![Target { id: 1, pos: meet - vel * 1200.0, vel, course }], 1852.0)
    }

    #[test]
    fn the_costates_give_the_cost_s_gradient() {
        let problem = crossing();
        let cost = Cost::new(&problem, Settings::default());
        let rudder: Vec<f64> = (0..cost.pieces).map(|i| 0.2 * ((i as f64) * 0.05).sin()).collect();
        let (_, grad) = cost.value_and_gradient(&rudder, 10.0);
        // Central differences on a few pieces: the adjoint is the
        // continuous one integrated with Euler steps, so within a few %.
        for i in [0, 10, 40, 100] {
            let h = 1e-5;
            let mut up = rudder.clone();
            up[i] += h;
            let mut down = rudder.clone();
            down[i] -= h;
            let fd = (cost.value(&up, 10.0) - cost.value(&down, 10.0)) / (2.0 * h);
            assert!(
                (grad[i] - fd).abs() <= 0.05 * fd.abs() + 1e-3,
                "piece {i}: costates {} against {fd}",
                grad[i]
            );
        }
    }

    #[test]
    fn a_crossing_target_is_kept_at_ds_and_own_ship_returns_to_course() {
        let problem = crossing();
        let hold = finish(&problem, Method::Hold, problem.speed, &[], Default::default());
        assert!(!hold.feasible, "the test's target must be a threat");
        let plan = Penalty::default().plan(&problem);
        eprintln!(
            "{} m path loss, tf {} s, {:?}, {:?}",
            plan.path_loss, plan.return_time, plan.passings, plan.diagnostics
        );
        assert_eq!(plan.method, Method::Penalty);
        assert!(plan.feasible, "{:?}", plan.passings);
        let end = plan.rows.last().map(|s| s.state).unwrap_or(problem.start);
        assert!(wrap(end.psi - problem.course).abs() < 1f64.to_radians(), "heading {}", end.psi.to_degrees());
        assert!(end.r.abs() < 0.05f64.to_radians(), "rate {}", end.r.to_degrees());
        assert!(plan.path_loss > 0.0 && plan.path_loss.is_finite());
    }

    #[test]
    fn no_target_no_manoeuvre() {
        let problem = Problem::north_at_10(Vec::new(), 1852.0);
        let plan = Penalty::default().plan(&problem);
        assert!(plan.feasible && !plan.is_manoeuvre());
    }
}
