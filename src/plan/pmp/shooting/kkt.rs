//! The KKT conditions checked on their own at a solve's end: the best
//! nonnegative costate jumps and the stationarity residual they leave.

use super::super::touch::Touch;
use super::eval::{ACTIVE, Constraint, Eval, Key};
use super::{STATIONARY, Spec};
use nalgebra::{DMatrix, DVector};

/// Sum of violations, normalised (1 mm at Ds = 1 km), under which every
/// constraint of a KKT point holds.
const KKT_VIOLATION: f64 = 1e-6;
/// The SVD's convergence, in machine epsilons (nalgebra's own tolerance:
/// at one epsilon its factors can be off by 2 % on a rank-deficient
/// matrix), and its iteration bound (without one it need not end on a
/// non-finite entry).
const SVD_EPS_FACTOR: f64 = 5.0;
const SVD_MAX_ITERATIONS: usize = 500;
/// Singular values under this share of the largest are taken as zero: the
/// least-norm split of dependent touches.
const SVD_RANK_CUTOFF: f64 = 1e-10;
/// The normal equations' Cholesky factor is used where its diagonal's
/// smallest entry is over this share of its largest (columns far from
/// dependent); otherwise the SVD.
const CHOLESKY_CONDITIONED: f64 = 1e-4;
/// A column whose gain in the fit is under this (relative to `1 + |g|`)
/// does not enter: rounding, not a better fit.
const NNLS_GAIN: f64 = 1e-12;
/// Times each column may enter, bounding Lawson and Hanson's loop
/// against cycling.
const NNLS_ENTRIES: usize = 3;
/// A constrained jump at or under this is zero and leaves the passive set.
const NNLS_ZERO: f64 = 1e-14;

impl Spec<'_> {
    /// The KKT check (`kkt_check`) of `z`, a plan not solved as a whole
    /// (joined from two solves): the multipliers of the touches that bind
    /// there, the stationarity residual, and whether `z` is a KKT point.
    pub fn kkt_at(&self, z: &[f64]) -> (Vec<(Touch, f64)>, f64, bool) {
        let hard = Spec { shortfall_first: false, ..self.clone() };
        checked(&hard.eval(z), &[])
    }
}

/// The Lagrangian's gradient at `e`, `grad f - sum lambda grad c`, over the
/// constraints of `lambdas` that `e` has.
pub(super) fn lagrangian_gradient(e: &Eval, lambdas: &[(Key, f64)]) -> Vec<f64> {
    let mut g = e.grad.clone();
    for (key, l) in lambdas {
        if let Some(c) = e.cons.iter().find(|c| c.key == *key) {
            for (gi, ai) in g.iter_mut().zip(&c.grad) {
                *gi -= l * ai;
            }
        }
    }
    g
}

/// The KKT conditions at `e`, checked on their own: the multipliers of the
/// constraints active there (binding, or held in the last step's working
/// set `working`) that best explain the objective's gradient,
/// `grad f = sum lambda_i grad c_i` with `lambda_i >= 0` for inequalities
/// (free for the route's equality), by nonnegative least squares; and the
/// norm of the Lagrangian's gradient they leave, the stationarity residual.
pub(super) fn kkt_check(e: &Eval, working: &[Key]) -> (Vec<(Key, f64)>, f64) {
    // (Nothing to choose: nothing to explain.)
    if e.grad.is_empty() {
        return (Vec::new(), 0.0);
    }
    if !e.grad.iter().chain(e.cons.iter().flat_map(|c| &c.grad)).all(|x| x.is_finite()) {
        return (Vec::new(), f64::INFINITY);
    }
    let active: Vec<&Constraint> =
        e.cons.iter().filter(|c| c.equality || c.c < ACTIVE || working.contains(&c.key)).collect();
    let n = e.grad.len();
    let a = DMatrix::from_fn(n, active.len(), |i, k| active[k].grad[i]);
    let g = DVector::from_column_slice(&e.grad);
    let free: Vec<bool> = active.iter().map(|c| c.equality).collect();
    let lambda = nnls(&a, &g, &free);
    let residual = (&g - &a * &lambda).norm();
    (active.iter().zip(lambda.iter()).map(|(c, &l)| (c.key, l)).collect(), residual)
}

/// [`kkt_check`] at `e` as an [`Outcome`] reports it: the touches with
/// their multipliers, the stationarity residual, and whether `e` is a KKT
/// point (every constraint holds, the residual under [`STATIONARY`]).
pub(super) fn checked(e: &Eval, working: &[Key]) -> (Vec<(Touch, f64)>, f64, bool) {
    let (kkt, residual) = kkt_check(e, working);
    let touches = kkt
        .iter()
        .filter_map(|(k, l)| match k {
            Key::Touch(j, key) => {
                e.touches.iter().find(|(k, t)| t.target == *j && k == key).map(|(_, t)| (*t, *l))
            }
            _ => None,
        })
        .collect();
    (touches, residual, e.violation < KKT_VIOLATION && residual <= STATIONARY)
}

/// `min |A x - g|` with `x_i >= 0` where not `free[i]` (Lawson and Hanson's
/// active-set method; dependent columns get the least-norm split).
fn nnls(a: &DMatrix<f64>, g: &DVector<f64>, free: &[bool]) -> DVector<f64> {
    let m = a.ncols();
    if m == 0 {
        return DVector::zeros(0);
    }
    let solve_on = |passive: &[bool]| -> DVector<f64> {
        let idx: Vec<usize> = (0..m).filter(|&i| passive[i]).collect();
        let mut out = DVector::zeros(m);
        if idx.is_empty() {
            return out;
        }
        // (Bounded: an SVD without a limit need not end on a non-finite
        // entry. At nalgebra's own tolerance: at f64::EPSILON its
        // factors can be off by 2 % on a rank-deficient matrix.)
        let Some(svd) =
            a.select_columns(&idx).try_svd(true, true, SVD_EPS_FACTOR * f64::EPSILON, SVD_MAX_ITERATIONS)
        else {
            return out;
        };
        let eps = SVD_RANK_CUTOFF * svd.singular_values.max();
        if let Ok(x) = svd.solve(g, eps) {
            for (k, &i) in idx.iter().enumerate() {
                out[i] = x[k];
            }
        }
        out
    };
    // Where the unconstrained fit has no negative jump it is the answer
    // (so at most KKT points): by the normal equations where the columns
    // are far from dependent, the cheap common case.
    let conditioned = |c: &nalgebra::Cholesky<f64, nalgebra::Dyn>| {
        let d = c.l_dirty().diagonal();
        d.min() > CHOLESKY_CONDITIONED * d.max()
    };
    let all = match (a.transpose() * a).cholesky().filter(conditioned) {
        Some(c) => c.solve(&(a.transpose() * g)),
        None => solve_on(&vec![true; m]),
    };
    if (0..m).all(|i| free[i] || all[i] >= 0.0) {
        return all;
    }
    let mut passive = free.to_vec();
    let mut x = solve_on(&passive);
    let tol = NNLS_GAIN * (1.0 + g.norm());
    // Each column enters at most a few times; bounded against cycling.
    for _ in 0..NNLS_ENTRIES * m + NNLS_ENTRIES {
        let w = a.transpose() * (g - a * &x);
        let Some(j) = (0..m).filter(|&j| !passive[j] && w[j] > tol).max_by(|&i, &j| w[i].total_cmp(&w[j]))
        else {
            break;
        };
        passive[j] = true;
        for _ in 0..=m {
            let z = solve_on(&passive);
            let bad: Vec<usize> = (0..m).filter(|&i| passive[i] && !free[i] && z[i] <= 0.0).collect();
            if bad.is_empty() {
                x = z;
                break;
            }
            // Back along the segment to where the first of them reaches 0.
            let alpha = bad.iter().map(|&i| x[i] / (x[i] - z[i])).fold(1.0, f64::min);
            x += (z - &x) * alpha;
            for i in 0..m {
                if passive[i] && !free[i] && x[i] <= NNLS_ZERO {
                    passive[i] = false;
                    x[i] = 0.0;
                }
            }
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The KKT check's multipliers: exact where the active gradients are
    /// independent; nonnegative and bounded where two touches' gradients
    /// nearly coincide (a solve of the KKT system splits such a pair into
    /// huge jumps of either sign); zero, leaving the gradient as the
    /// residual, where only a pull inward would explain it; of either sign
    /// for an equality.
    #[test]
    fn the_kkt_check_takes_the_best_nonnegative_jumps() {
        let a = DMatrix::from_column_slice(3, 2, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let x = nnls(&a, &DVector::from_column_slice(&[2.0, 3.0, 0.0]), &[false, false]);
        assert!((x[0] - 2.0).abs() < 1e-12 && (x[1] - 3.0).abs() < 1e-12, "{x}");
        // Nearly dependent: g is the first column; the second is it turned
        // by 1e-9.
        let a = DMatrix::from_column_slice(2, 2, &[1.0, 0.0, 1.0, 1e-9]);
        let x = nnls(&a, &DVector::from_column_slice(&[1.0, 0.0]), &[false, false]);
        assert!(x.iter().all(|&l| (0.0..=1.0 + 1e-9).contains(&l)), "{x}");
        assert!((x[0] + x[1] - 1.0).abs() < 1e-6, "{x}");
        // Only a negative jump fits: none, and the whole gradient is left.
        let a = DMatrix::from_column_slice(2, 1, &[1.0, 0.0]);
        let g = DVector::from_column_slice(&[-1.0, 0.5]);
        let x = nnls(&a, &g, &[false]);
        assert_eq!(x[0], 0.0);
        let x = nnls(&a, &g, &[true]);
        assert!((x[0] + 1.0).abs() < 1e-12, "{x}");
        // And the check itself, on an evaluation: one touch binding, one
        // far, a bound held in the working set.
        let con = |key, c, grad: Vec<f64>| Constraint { key, c, grad, equality: false };
        let e = Eval {
            f: 0.0,
            path_loss: 0.0,
            grad: vec![0.5, -0.25],
            cons: vec![
                con(Key::Touch(0, 0), 0.0, vec![1.0, 0.0]),
                con(Key::Touch(1, 0), 0.2, vec![0.0, 1.0]),
                con(Key::Lower(1), 0.1, vec![0.0, -1.0]),
            ],
            violation: 0.0,
            worst: 0.0,
            route_miss: 0.0,
            touches: Vec::new(),
        };
        let (l, r) = kkt_check(&e, &[Key::Lower(1)]);
        assert_eq!(l.len(), 2, "{l:?}");
        assert!((l[0].1 - 0.5).abs() < 1e-12 && (l[1].1 - 0.25).abs() < 1e-12, "{l:?}");
        assert!(r < 1e-12, "{r}");
        let (l, r) = kkt_check(&e, &[]);
        assert_eq!(l.len(), 1);
        assert!((r - 0.25).abs() < 1e-12, "{r}");
        // A non-finite gradient is no KKT point, and ends the check.
        let bad = Eval { grad: vec![f64::NAN, 0.0], ..e };
        let (l, r) = kkt_check(&bad, &[]);
        assert!(l.is_empty() && r == f64::INFINITY, "{l:?} {r}");
    }

    /// The nonnegative least squares meet their own optimality conditions
    /// on a few thousand random systems, some with duplicated or nearly
    /// duplicated columns and free ones: every jump that must be is
    /// nonnegative, and the gradient of the misfit, `w = A'(g - A x)`,
    /// vanishes on the free and the positive ones and points inward
    /// (`w <= 0`) on the rest.
    #[test]
    fn the_nonnegative_least_squares_are_optimal() {
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..3000 {
            let n = 1 + case % 7;
            let m = (case / 7) % 9;
            let mut a = DMatrix::from_fn(n, m, |_, _| next());
            if m >= 2 && case % 3 == 0 {
                let scale = [1.0, 1.0 + 1e-9, 2.0][case % 5 % 3];
                let col = a.column(0) * scale;
                a.set_column(1, &col);
            }
            let g = DVector::from_fn(n, |_, _| next());
            let free: Vec<bool> = (0..m).map(|_| next() > 0.8).collect();
            let x = nnls(&a, &g, &free);
            let w = a.transpose() * (&g - &a * &x);
            let tol = 1e-7 * (1.0 + a.norm() * g.norm());
            for i in 0..m {
                let ok = if free[i] || x[i] > 0.0 { w[i].abs() <= tol } else { x[i] == 0.0 && w[i] <= tol };
                assert!(ok, "case {case}: x {x} w {w} free {free:?}");
            }
        }
    }
}
