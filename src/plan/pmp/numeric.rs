//! Small numeric helpers the solvers share.

/// Smallest divisor where a derivative or a step may be zero: far below
/// any value the planner meets, so it only keeps the quotient finite.
pub(super) const TINY_DIVISOR: f64 = 1e-300;

/// The dot product of two vectors of unknowns.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
