//! An independent direct optimum, for the comparison the planner issue asks
//! for (a direct method beside the maximum principle): the rudder held over
//! pieces of [`PIECE_S`], flown by the model's RK4 in steps of [`STEP_S`],
//! every distance penalised at every step and on the straight continuation,
//! the return to the course (heading and rate at the end, and in
//! return-to-route mode the cross-track offset) penalised too;
//! the gradient by the discrete adjoint (each step's Jacobian by
//! differences); minimised by L-BFGS under penalties raised stage by stage.
//!
//! It shares nothing with the planners: no arcs, no touch points, no
//! switching structure, only the scenario and the one ship model. What it
//! finds is flown through the plan-file rows and measured by `verify`.

use pontus::geo::Vec2;
use pontus::model::{RudderArc, ShipState, rk4_step};
use pontus::plan::{Method, Plan, Problem, flown};

/// Seconds each rudder value is held.
pub const PIECE_S: f64 = 1.0;
/// RK4 steps, seconds (two a piece).
const STEP_S: f64 = 0.5;
const STEPS_PER_PIECE: usize = 2;

/// The pieces' rudder (radians) of `plan`'s rows, `extra_s` of amidships
/// added at the end: a start for [`optimise`].
pub fn pieces_of(plan: &Plan, extra_s: f64) -> Vec<f64> {
    let rows = &plan.rows[..plan.rows.len().saturating_sub(1)];
    let per = (PIECE_S / pontus::plan::ROW_STEP_S).round() as usize;
    let mut out: Vec<f64> =
        rows.chunks(per).map(|c| c.iter().map(|r| r.rudder).sum::<f64>() / per as f64).collect();
    out.extend(std::iter::repeat_n(0.0, (extra_s / PIECE_S).ceil() as usize));
    out
}

struct Setup<'a> {
    p: &'a Problem,
    /// Distance asked of each target, metres (its Dreq and the margin).
    asked: Vec<f64>,
    mu: f64,
    /// The min-max form: with a weight, the last variable is a shortfall
    /// `s` (in Ds) allowed every target alike, `asked - s Ds` asked of
    /// each, and `weight * s` added to the cost; None: no such variable.
    epigraph: Option<f64>,
}

impl Setup<'_> {
    fn rudder(&self, w: f64) -> f64 {
        self.p.ship.max_rudder * w.sin()
    }

    /// Penalty on every target's distance from own ship at `pos` at time
    /// `t` (or, `continuation`, from the straight line at psi0 and V0 on
    /// from there: its closest approach), and its gradient in the position.
    /// With `allowed` metres of shortfall allowed every target; the last
    /// figure is the penalty's derivative in `allowed`, per metre.
    fn penalty(&self, pos: Vec2, t: f64, continuation: bool, allowed: f64) -> (f64, Vec2, f64) {
        let ds = self.p.safe_distance;
        let mut gs = 0.0;
        let v = Vec2::velocity(self.p.speed, self.p.course);
        let mut f = 0.0;
        let mut g = Vec2::ZERO;
        for (tg, asked) in self.p.targets.iter().zip(&self.asked) {
            let rel = pos - tg.at(t);
            let w = v - tg.vel;
            let s = if continuation && w.norm2() > 0.0 { (-rel.dot(w) / w.norm2()).max(0.0) } else { 0.0 };
            // At the closest approach the gradient is the distance's at fixed s.
            let c = rel + w * s;
            let d = c.norm();
            let asked = asked - allowed;
            if d < asked && d > 0.0 {
                let short = (asked - d) / ds;
                f += self.mu * short * short;
                g += c * (-2.0 * self.mu * short / (ds * d));
                gs -= 2.0 * self.mu * short / ds;
            }
        }
        (f, g, gs)
    }

    /// Objective and gradient in the unconstrained variables `w`
    /// (rudder = max sin w).
    fn eval(&self, vars: &[f64]) -> (f64, Vec<f64>) {
        let p = self.p;
        let (ship, v0, psi0, ds) = (&p.ship, p.speed, p.course, p.safe_distance);
        let (w, s) = match self.epigraph {
            Some(_) => (&vars[..vars.len() - 1], vars[vars.len() - 1]),
            None => (vars, 0.0),
        };
        let allowed = s * ds;
        // The cost's derivative in `s` (per Ds).
        let mut gs = self.epigraph.map_or(0.0, |weight| weight);
        let n = w.len() * STEPS_PER_PIECE;
        let mut xs = Vec::with_capacity(n + 1);
        let mut x = ShipState { pos: Vec2::ZERO, ..p.start };
        xs.push(x);
        for i in 0..n {
            x = rk4_step(ship, &x, v0, self.rudder(w[i / STEPS_PER_PIECE]), STEP_S);
            xs.push(x);
        }
        // Cost: path loss (per Ds), distances, the return at the end.
        let mut f = 0.0;
        let tf = n as f64 * STEP_S;
        let end = xs[n];
        let weight = self.mu;
        let (dpsi, tr) = (end.psi - psi0, ship.time_constant * end.r);
        f += weight * (dpsi * dpsi + tr * tr);
        let (fc, gc, sc) = self.penalty(end.pos, tf, true, allowed);
        let (fe, ge, se) = self.penalty(end.pos, tf, false, allowed);
        f += fc + fe + self.epigraph.map_or(0.0, |weight| weight * s);
        gs += (sc + se) * ds;
        // Return-to-route: the cross-track offset at the end too (per Ds;
        // positions are from own ship's start).
        let (normal_east, normal_north) = (psi0.cos(), -psi0.sin());
        let (mut ge_route, mut gn_route) = (0.0, 0.0);
        if p.mode == pontus::plan::TerminalMode::ReturnToRoute {
            let cross = (end.pos.east * normal_east + end.pos.north * normal_north) / ds;
            f += weight * cross * cross;
            ge_route = 2.0 * weight * cross * normal_east / ds;
            gn_route = 2.0 * weight * cross * normal_north / ds;
        }
        // Adjoint at the end: (east, north, psi, r).
        let mut lam = [
            gc.east + ge.east + ge_route,
            gc.north + ge.north + gn_route,
            2.0 * weight * dpsi,
            2.0 * weight * tr * ship.time_constant,
        ];
        let mut grad = vec![0.0; w.len()];
        for i in (0..n).rev() {
            let xi = xs[i];
            let t = i as f64 * STEP_S;
            let d = self.rudder(w[i / STEPS_PER_PIECE]);
            // The step's Jacobian in psi, r and the rudder, by differences
            // (in east and north the step is a translation).
            let base = xs[i + 1];
            let col = |dx: ShipState, h: f64| {
                [
                    (dx.pos.east - base.pos.east) / h,
                    (dx.pos.north - base.pos.north) / h,
                    (dx.psi - base.psi) / h,
                    (dx.r - base.r) / h,
                ]
            };
            let h = 1e-7;
            let a_psi = col(rk4_step(ship, &ShipState { psi: xi.psi + h, ..xi }, v0, d, STEP_S), h);
            let a_r = col(rk4_step(ship, &ShipState { r: xi.r + h, ..xi }, v0, d, STEP_S), h);
            let b = col(rk4_step(ship, &xi, v0, d + h, STEP_S), h);
            let dot = |c: [f64; 4]| c.iter().zip(&lam).map(|(a, l)| a * l).sum::<f64>();
            let k = i / STEPS_PER_PIECE;
            grad[k] += dot(b) * p.ship.max_rudder * w[k].cos();
            // The step's own cost at x_i.
            let off = xi.psi - psi0;
            f += v0 * (1.0 - off.cos()) * STEP_S / ds;
            let (fd, gd, sd) =
                if i > 0 { self.penalty(xi.pos, t, false, allowed) } else { (0.0, Vec2::ZERO, 0.0) };
            f += fd;
            gs += sd * ds;
            lam = [lam[0] + gd.east, lam[1] + gd.north, dot(a_psi) + v0 * off.sin() * STEP_S / ds, dot(a_r)];
        }
        if self.epigraph.is_some() {
            grad.push(gs);
        }
        (f, grad)
    }
}

/// L-BFGS from `w` for at most `iterations` steps.
fn lbfgs(s: &Setup, w: &mut Vec<f64>, iterations: usize) {
    let m = 12;
    let (mut f, mut g) = s.eval(w);
    let mut hist: Vec<(Vec<f64>, Vec<f64>, f64)> = Vec::new();
    for _ in 0..iterations {
        // Two-loop recursion.
        let mut q = g.clone();
        let mut alphas = Vec::with_capacity(hist.len());
        for (sv, yv, rho) in hist.iter().rev() {
            let a = rho * sv.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>();
            for (qi, yi) in q.iter_mut().zip(yv) {
                *qi -= a * yi;
            }
            alphas.push(a);
        }
        let gamma = hist.last().map_or(1e-3, |(sv, yv, _)| {
            sv.iter().zip(yv).map(|(a, b)| a * b).sum::<f64>() / yv.iter().map(|a| a * a).sum::<f64>()
        });
        for qi in q.iter_mut() {
            *qi *= gamma;
        }
        for ((sv, yv, rho), a) in hist.iter().zip(alphas.iter().rev()) {
            let b = rho * yv.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>();
            for (qi, si) in q.iter_mut().zip(sv) {
                *qi += (a - b) * si;
            }
        }
        let dir: Vec<f64> = q.iter().map(|x| -x).collect();
        let slope: f64 = dir.iter().zip(&g).map(|(a, b)| a * b).sum();
        if slope >= 0.0 {
            hist.clear();
            continue;
        }
        let mut step = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let wn: Vec<f64> = w.iter().zip(&dir).map(|(a, b)| a + step * b).collect();
            let (fn_, gn) = s.eval(&wn);
            if fn_ <= f + 1e-4 * step * slope {
                accepted = Some((wn, fn_, gn));
                break;
            }
            step *= 0.5;
        }
        let Some((wn, fn_, gn)) = accepted else { break };
        let sv: Vec<f64> = wn.iter().zip(w.iter()).map(|(a, b)| a - b).collect();
        let yv: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy: f64 = sv.iter().zip(&yv).map(|(a, b)| a * b).sum();
        if sy > 1e-16 {
            hist.push((sv, yv, 1.0 / sy));
            if hist.len() > m {
                hist.remove(0);
            }
        }
        let done = (f - fn_).abs() < 1e-13 * f.abs().max(1.0);
        *w = wn;
        f = fn_;
        g = gn;
        if done {
            break;
        }
    }
}

/// Each target's Dreq and `margin_m` beyond it, metres.
pub fn asked_beyond_dreq(problem: &Problem, margin_m: f64) -> Vec<f64> {
    problem.targets.iter().map(|t| problem.safe_distance.min(t.pos.norm()) + margin_m).collect()
}

/// The direct optimum from the rudder pieces `start` (radians), each
/// target asked its distance in `asked` (metres): the rudder per piece.
pub fn optimise_asking(problem: &Problem, start: &[f64], asked: Vec<f64>) -> Vec<f64> {
    let max = problem.ship.max_rudder;
    let mut w: Vec<f64> = start.iter().map(|d| (d / max).clamp(-0.999, 0.999).asin()).collect();
    for mu in [1e2, 1e3, 1e4, 1e5, 1e6] {
        lbfgs(&Setup { p: problem, asked: asked.clone(), mu, epigraph: None }, &mut w, 400);
    }
    w.iter().map(|x| max * x.sin()).collect()
}

/// How much a metre of the largest shortfall weighs in the min-max form
/// against a metre of path loss: 100, so the least largest shortfall is
/// found first (a metre of it is worth 100 m of path) while the path loss
/// still shapes the rest of the plan.
pub const SHORTFALL_WEIGHT: f64 = 100.0;

/// The direct optimum of the largest shortfall from the rudder pieces
/// `start` (radians): every target asked its Dreq less one shortfall `s`
/// shared by all, and `s` minimised first ([`SHORTFALL_WEIGHT`]), the path
/// loss second (an epigraph variable under the same rising penalties).
/// The rudder per piece; its shortfall is the plan's, measured by `verify`.
pub fn least_largest_shortfall(problem: &Problem, start: &[f64]) -> Vec<f64> {
    let max = problem.ship.max_rudder;
    let asked = asked_beyond_dreq(problem, 0.0);
    let mut vars: Vec<f64> = start.iter().map(|d| (d / max).clamp(-0.999, 0.999).asin()).collect();
    // The start's own largest shortfall, in Ds: its plan is where `s` starts.
    let flown = shortfall_flown(problem, start);
    vars.push(flown / problem.safe_distance);
    for mu in [1e2, 1e3, 1e4, 1e5, 1e6] {
        let setup = Setup { p: problem, asked: asked.clone(), mu, epigraph: Some(SHORTFALL_WEIGHT) };
        lbfgs(&setup, &mut vars, 400);
    }
    vars.pop();
    vars.iter().map(|x| max * x.sin()).collect()
}

/// The largest shortfall below Dreq of the pieces flown (the model's RK4
/// at the direct method's step, every step and the straight
/// continuation), metres: where the min-max form starts its shortfall.
fn shortfall_flown(problem: &Problem, pieces: &[f64]) -> f64 {
    let asked = asked_beyond_dreq(problem, 0.0);
    let mut x = ShipState { pos: Vec2::ZERO, ..problem.start };
    let v = Vec2::velocity(problem.speed, problem.course);
    let mut worst = f64::NEG_INFINITY;
    let mut measure = |x: &ShipState, t: f64, continuation: bool| {
        for (tg, a) in problem.targets.iter().zip(&asked) {
            let rel = x.pos - tg.at(t);
            let w = v - tg.vel;
            let s = if continuation && w.norm2() > 0.0 { (-rel.dot(w) / w.norm2()).max(0.0) } else { 0.0 };
            worst = worst.max(a - (rel + w * s).norm());
        }
    };
    let mut t = 0.0;
    for &rudder in pieces {
        for _ in 0..STEPS_PER_PIECE {
            x = rk4_step(&problem.ship, &x, problem.speed, rudder, STEP_S);
            t += STEP_S;
            measure(&x, t, false);
        }
    }
    measure(&x, t, true);
    worst.max(0.0)
}

/// Objective and gradient at `pieces` (for checking the adjoint).
pub fn objective(problem: &Problem, pieces: &[f64], mu: f64) -> (f64, Vec<f64>) {
    let asked = asked_beyond_dreq(problem, 0.0);
    let max = problem.ship.max_rudder;
    let w: Vec<f64> = pieces.iter().map(|d| (d / max).clamp(-0.999, 0.999).asin()).collect();
    Setup { p: problem, asked, mu, epigraph: None }.eval(&w)
}

/// `pieces` as a plan (rows flown and measured as any planner's).
pub fn plan_of(problem: &Problem, pieces: &[f64]) -> Plan {
    let arcs: Vec<RudderArc> = pieces.iter().map(|&rudder| RudderArc { duration: PIECE_S, rudder }).collect();
    flown::finish(problem, Method::Dp, problem.speed, &arcs, Default::default())
}
