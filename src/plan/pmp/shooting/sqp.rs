//! The sequential quadratic programming iteration: active-set steps on
//! the KKT system, a damped BFGS curvature, a trust region and a line
//! search on an exact-penalty merit.

use super::super::numeric::{TINY_DIVISOR, dot};
use super::super::touch::to_the_route;
use super::eval::{ACTIVE, Constraint, Eval, Key};
use super::kkt::{checked, kkt_check, lagrangian_gradient};
use super::{MAX_SEED_UNKNOWNS, Outcome, SETTING_BAND, STATIONARY, Spec, Stop, others_short};
use nalgebra::{DMatrix, DVector};

/// Trust region: no unknown moves by more than this per step (rad for
/// alterations, hundreds of seconds for holds; longer steps for the holds
/// cost more iterations overall).
const TRUST_STEP: f64 = 0.35;
/// Halvings of the step the line search tries before it gives up (down to
/// 1/4096 of the step).
const LINE_SEARCH_HALVINGS: usize = 12;
/// The line search's sufficient decrease (Armijo's constant, the usual
/// 1e-4), and the step below which any decrease is accepted (a hundredth:
/// near a kink of the merit the slope promises more than any step gives).
const ARMIJO: f64 = 1e-4;
const SHORT_STEP: f64 = 1e-2;
/// Changes of the working set per row it may hold (unknowns and two
/// more) before a step is taken as it stands: a degenerate set cannot cycle.
const WORKING_SET_CHANGES: usize = 4;
/// An inequality's multiplier below minus this leaves the working set:
/// beneath it is the KKT solve's rounding.
const NEGATIVE_MULTIPLIER: f64 = 1e-12;
/// A linearised constraint below minus this after the step (normalised)
/// enters the working set: beneath it is rounding.
const VIOLATED_LINEARISATION: f64 = 1e-9;
/// The exact-penalty merit's first weight (per Ds of path loss per unit
/// of violation), and the factor over the largest multiplier it is raised
/// to: an exact penalty needs a weight above every multiplier.
const MERIT_WEIGHT: f64 = 10.0;
const MERIT_OVER_MULTIPLIERS: f64 = 2.0;
/// A step whose largest move is under this (rad or hold units) from a point
/// whose violations sum under the second (normalised) has converged.
const CONVERGED_STEP: f64 = 1e-7;
const CONVERGED_VIOLATION: f64 = 1e-7;
/// The KKT system's diagonal on the constraints' rows: small enough not to
/// move an independent step, large enough to solve dependent touches.
const DEPENDENT_ROWS: f64 = 1e-10;
/// Where the KKT system has no finite solution: this share of the
/// gradient downhill, a small step the line search can shorten.
const FALLBACK_STEP: f64 = 0.1;
/// Powell's damping: where `s'y` falls under this share of `s'Bs`, `y` is
/// blended toward `Bs` with weight `theta = 0.8 s'Bs / (s'Bs - s'y)`, so
/// that `s'y` is 0.2 of `s'Bs` and the update stays positive definite.
const POWELL_THRESHOLD: f64 = 0.2;
const POWELL_THETA: f64 = 0.8;
/// Curvatures (`s'Bs`, `s'y`) under this skip the update: it would divide
/// by rounding.
const CURVATURE_FLOOR: f64 = 1e-16;
/// Least diagonal entry of the quasi-Newton matrix, so that no direction
/// loses all curvature.
const DIAGONAL_FLOOR: f64 = 1e-8;

/// The working set at `ev` and the QP step with its multipliers: starting
/// from what binds now, what bound before (`working`) and what is
/// violated, the inequality with the most negative multiplier dropped and
/// the most violated linearisation outside added, until neither changes
/// (or the changes' bound, so a degenerate set cannot cycle). Returns the
/// set (indices into `ev.cons`), the step and the multipliers.
fn active_set_step(
    b: &DMatrix<f64>,
    ev: &Eval,
    working: &[Key],
    n: usize,
) -> (Vec<usize>, Vec<f64>, Vec<f64>) {
    let mut w: Vec<usize> = (ev.cons.iter().enumerate())
        .filter(|(_, c)| c.equality || c.c < ACTIVE || working.contains(&c.key))
        .map(|(i, _)| i)
        .collect();
    let mut changes = 0;
    loop {
        let (p, lam) = kkt_step(b, &ev.grad, &ev.cons, &w);
        changes += 1;
        if changes > WORKING_SET_CHANGES * (n + 2) {
            return (w, p, lam);
        }
        if let Some((k, _)) = (w.iter().zip(&lam).enumerate())
            .filter(|(_, (ci, l))| !ev.cons[**ci].equality && **l < -NEGATIVE_MULTIPLIER)
            .min_by(|a, b| a.1.1.total_cmp(b.1.1))
        {
            w.remove(k);
            continue;
        }
        let worst = (ev.cons.iter().enumerate())
            .filter(|(i, _)| !w.contains(i))
            .map(|(i, c)| (i, c.c + dot(&c.grad, &p)))
            .filter(|&(_, v)| v < -VIOLATED_LINEARISATION)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match worst {
            Some((i, _)) if w.len() < n + 2 => w.push(i),
            _ => return (w, p, lam),
        }
    }
}

impl Spec<'_> {
    /// Solves from `z0` (projected onto the bounds first).
    pub fn solve(&self, z0: &[f64]) -> Outcome {
        let n = self.n();
        debug_assert!(self.layout.len() <= MAX_SEED_UNKNOWNS);
        let mut z: Vec<f64> = z0.to_vec();
        z.resize(n, 0.0);
        // In the elastic form, the shortfall starts at what the guess needs.
        let mut ev = if self.shortfall_first {
            self.elastic_start(&mut z)
        } else {
            self.project(&mut z);
            self.eval(&z)
        };
        let mut b = DMatrix::<f64>::identity(n, n);
        let mut mu: f64 = MERIT_WEIGHT;
        let mut working: Vec<Key> = Vec::new();
        let mut iterations = 0;
        // Nothing to choose: the structure alone fixes the path.
        let max_iterations = if n == 0 { 0 } else { self.max_iterations };
        let mut stop = if n == 0 { Stop::Fixed } else { Stop::IterationLimit };
        let mut restarts = self.restarts;
        for it in 0..max_iterations {
            if self.deadline.passed() {
                stop = Stop::Deadline;
                break;
            }
            iterations = it + 1;
            let (w, p, lam) = active_set_step(&b, &ev, &working, n);
            working = w.iter().map(|&i| ev.cons[i].key).collect();
            let lambdas: Vec<(Key, f64)> = w.iter().zip(&lam).map(|(&i, &l)| (ev.cons[i].key, l)).collect();
            let step = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if step < CONVERGED_STEP && ev.violation < CONVERGED_VIOLATION {
                stop = Stop::Converged;
                break;
            }
            if self.give_up.is_some_and(|(after, level)| it >= after && ev.worst > level) {
                stop = Stop::GaveUp;
                break;
            }
            mu = mu.max(MERIT_OVER_MULTIPLIERS * lam.iter().fold(0.0f64, |m, l| m.max(l.abs())));
            let accepted = self.line_search(&z, &p, &ev, mu);
            if accepted.is_none() && restarts > 0 && kkt_check(&ev, &working).1 > STATIONARY {
                // (The iteration is spent on it: the cap counts steps tried.)
                restarts -= 1;
                b = DMatrix::<f64>::identity(n, n);
                continue;
            }
            let Some((zn, en)) = accepted else {
                // No decrease along the step: a stationary point of the
                // merit, and of the problem only where the KKT check says so.
                stop = Stop::Stalled;
                break;
            };
            // Damped BFGS on the Lagrangian's gradient, multipliers held.
            let s: Vec<f64> = zn.iter().zip(&z).map(|(a, b)| a - b).collect();
            let (g0, g1) = (lagrangian_gradient(&ev, &lambdas), lagrangian_gradient(&en, &lambdas));
            let y: Vec<f64> = g1.iter().zip(&g0).map(|(a, b)| a - b).collect();
            bfgs_update(&mut b, &s, &y);
            z = zn;
            ev = en;
        }
        self.outcome(&z, &ev, &working, iterations, stop)
    }

    /// Along step `p` from `z` (where `ev` was evaluated), the first point
    /// of a backtracking line search on the exact-penalty merit (weight
    /// `mu`) that decreases it enough; None where none does.
    fn line_search(&self, z: &[f64], p: &[f64], ev: &Eval, mu: f64) -> Option<(Vec<f64>, Eval)> {
        // Trust region: no unknown moves by more than TRUST_STEP per step.
        let scale = p.iter().fold(1.0f64, |s, x| s.min(TRUST_STEP / x.abs().max(TINY_DIVISOR)));
        let merit0 = ev.f + mu * ev.violation;
        let slope = dot(&ev.grad, p) - mu * ev.violation;
        let mut alpha = scale.min(1.0);
        for _ in 0..LINE_SEARCH_HALVINGS {
            let mut zn: Vec<f64> = z.iter().zip(p).map(|(a, b)| a + alpha * b).collect();
            self.project(&mut zn);
            let sufficient = merit0 + ARMIJO * alpha * slope.min(0.0);
            // The merit is the objective plus a violation term that is never
            // negative: an objective past what the step would accept already
            // rejects it, and the touches need not be scanned.
            let past = |f: f64| f > sufficient && (alpha >= SHORT_STEP || f >= merit0);
            if let Some((f, violation)) = self.eval_merit(&zn, past) {
                let merit = f + mu * violation;
                if merit <= sufficient || (merit < merit0 && alpha < SHORT_STEP) {
                    let en = self.eval(&zn);
                    return Some((zn, en));
                }
            }
            alpha *= 0.5;
        }
        None
    }

    /// The outcome of a solve stopped at `z` (evaluated: `ev`, its working
    /// set `working`) after `iterations`, for `stop`.
    fn outcome(&self, z: &[f64], ev: &Eval, working: &[Key], iterations: usize, stop: Stop) -> Outcome {
        // Where it stopped, the KKT conditions checked on their own: the
        // best jumps of the constraints active there, and what they leave
        // of the gradient (the step's multipliers fit the quasi-Newton
        // model, not the problem: far from a solution, or along nearly
        // dependent touches, they can be anything).
        let (multipliers, stationarity, converged) = checked(ev, working);
        Outcome {
            layout: self.layout,
            z: z[..self.layout.len()].to_vec(),
            speed: self.speed,
            path_loss: ev.path_loss,
            worst: ev.worst,
            // (Each target's shortfall, measured apart: in the elastic form
            // the watch sees only those near the largest.)
            others: if ev.worst > SETTING_BAND {
                others_short(&self.searched_shortfalls(&z[..self.layout.len()]), ev.worst)
            } else {
                0.0
            },
            // A boundary arc's law in the search's longer pieces may end a
            // long plan far from where its rows do (the law's rudder held
            // longer drifts: tens of metres in the search, hundreds in the rows at
            // a low speed): the terminal condition is measured as the rows
            // fly.
            route_miss: if self.layout.rides.is_empty() || !to_the_route(self.problem) {
                ev.route_miss
            } else {
                self.route_miss_of(&self.flown(&z[..self.layout.len()]))
            },
            multipliers,
            iterations,
            stationarity,
            converged,
            stop,
        }
    }
}

/// Solves the KKT system of the working set `w`:
/// `B p - A' lambda = -g`, `A p = -c`. Dependent rows are regularised.
fn kkt_step(b: &DMatrix<f64>, g: &[f64], cons: &[Constraint], w: &[usize]) -> (Vec<f64>, Vec<f64>) {
    let n = g.len();
    let m = w.len();
    if n == 0 {
        return (Vec::new(), vec![0.0; m]);
    }
    let mut k = DMatrix::<f64>::zeros(n + m, n + m);
    let mut rhs = DVector::<f64>::zeros(n + m);
    k.view_mut((0, 0), (n, n)).copy_from(b);
    for i in 0..n {
        rhs[i] = -g[i];
    }
    for (r, &ci) in w.iter().enumerate() {
        for (j, a) in cons[ci].grad.iter().enumerate() {
            k[(n + r, j)] = *a;
            k[(j, n + r)] = -*a;
        }
        rhs[n + r] = -cons[ci].c;
        // A tiny regularisation keeps dependent touches solvable.
        k[(n + r, n + r)] = -DEPENDENT_ROWS;
    }
    match k.lu().solve(&rhs) {
        Some(x) if x.iter().all(|v| v.is_finite()) => {
            (x.rows(0, n).iter().copied().collect(), x.rows(n, m).iter().copied().collect())
        }
        _ => (g.iter().map(|x| -x * FALLBACK_STEP).collect(), vec![0.0; m]),
    }
}

/// Powell-damped BFGS update, keeping `b` positive definite.
fn bfgs_update(b: &mut DMatrix<f64>, s: &[f64], y: &[f64]) {
    let n = s.len();
    let sv = DVector::from_column_slice(s);
    let mut yv = DVector::from_column_slice(y);
    let bs = &*b * &sv;
    let sbs = sv.dot(&bs);
    if sbs <= CURVATURE_FLOOR {
        return;
    }
    let sy = sv.dot(&yv);
    if sy < POWELL_THRESHOLD * sbs {
        let theta = POWELL_THETA * sbs / (sbs - sy);
        yv = &yv * theta + &bs * (1.0 - theta);
    }
    let sy = sv.dot(&yv);
    if sy <= CURVATURE_FLOOR {
        return;
    }
    // The rank-two update in place (no matrix of it built apart).
    for j in 0..n {
        for i in 0..n {
            b[(i, j)] += -(bs[i] * bs[j]) / sbs + yv[i] * yv[j] / sy;
        }
    }
    for i in 0..n {
        b[(i, i)] = b[(i, i)].max(DIAGONAL_FLOOR);
    }
}
