//! Forward sensitivities: numbers that carry their derivatives.
//!
//! A [`Dual`] holds a value and its partial derivatives with respect to up
//! to [`MAX_PARAMS`] parameters. The integrator is written once over the
//! [`Scalar`] trait, so flying a schedule in `Dual` gives the trajectory and
//! its exact Jacobian with respect to the schedule's parameters — the
//! forward-sensitivity equations of the model, discretised by the same RK4
//! step as the trajectory itself. Planners use this for Newton steps.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The most parameters a [`Dual`] carries derivatives for.
pub const MAX_PARAMS: usize = 8;

/// What the integrator needs of a number.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    fn constant(v: f64) -> Self;
    fn value(&self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    /// Both at once (one evaluation of the pair where the type allows).
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Sine and cosine, their values `(s, c)` found some cheaper way: only
    /// the derivatives are taken here.
    fn sin_cos_valued(self, s: f64, c: f64) -> (Self, Self);
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn ln(self) -> Self;
    fn atan(self) -> Self;
}

impl Scalar for f64 {
    fn constant(v: f64) -> Self {
        v
    }
    fn value(&self) -> f64 {
        *self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn sin_cos_valued(self, s: f64, c: f64) -> (Self, Self) {
        (s, c)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn ln(self) -> Self {
        f64::ln(self)
    }
    fn atan(self) -> Self {
        f64::atan(self)
    }
}

/// A value with its gradient with respect to `N` parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<const N: usize = MAX_PARAMS> {
    pub v: f64,
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// Parameter number `i` with value `v`.
    pub fn param(v: f64, i: usize) -> Self {
        let mut d = [0.0; N];
        if i < N {
            d[i] = 1.0;
        }
        Dual { v, d }
    }
    /// This value with derivatives with respect to `M` parameters: its
    /// own first, those it does not carry zero (beyond `M`, dropped).
    pub fn widened<const M: usize>(self) -> Dual<M> {
        let mut d = [0.0; M];
        for (x, y) in d.iter_mut().zip(self.d) {
            *x = y;
        }
        Dual { v: self.v, d }
    }
    /// A value whose derivatives are `f'(v)` times this one's (chain rule).
    fn chain(self, v: f64, dv: f64) -> Self {
        let mut d = self.d;
        for x in &mut d {
            *x *= dv;
        }
        Dual { v, d }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(o.d) {
            *x += y;
        }
        Dual { v: self.v + o.v, d }
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(o.d) {
            *x -= y;
        }
        Dual { v: self.v - o.v, d }
    }
}
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; N];
        for (i, x) in d.iter_mut().enumerate() {
            *x = self.d[i] * o.v + self.v * o.d[i];
        }
        Dual { v: self.v * o.v, d }
    }
}
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        let v = self.v * inv;
        let mut d = [0.0; N];
        for (i, x) in d.iter_mut().enumerate() {
            *x = (self.d[i] - v * o.d[i]) * inv;
        }
        Dual { v, d }
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}
impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    fn add(self, o: f64) -> Self {
        Dual { v: self.v + o, d: self.d }
    }
}
impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    fn mul(self, o: f64) -> Self {
        self.chain(self.v * o, o)
    }
}

impl<const N: usize> Scalar for Dual<N> {
    fn constant(v: f64) -> Self {
        Dual { v, d: [0.0; N] }
    }
    fn value(&self) -> f64 {
        self.v
    }
    fn sin(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c)
    }
    fn cos(self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s)
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    fn sin_cos_valued(self, s: f64, c: f64) -> (Self, Self) {
        (self.chain(s, c), self.chain(c, -s))
    }
    fn abs(self) -> Self {
        if self.v < 0.0 { -self } else { self }
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, if s > 0.0 { 0.5 / s } else { 0.0 })
    }
    fn ln(self) -> Self {
        self.chain(self.v.ln(), 1.0 / self.v)
    }
    fn atan(self) -> Self {
        self.chain(self.v.atan(), 1.0 / (1.0 + self.v * self.v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<S: Scalar>(x: S, y: S) -> S {
        (x * y).sin() + (x * x + 1.0).sqrt().ln() * y.cos() + (x / (y + 3.0)).atan() - x.abs()
    }

    // Every derivative rule against a central finite difference.
    #[test]
    fn derivatives_match_finite_differences() {
        for &(x, y) in &[(0.3, -1.2), (-2.0, 0.7), (1.5, 2.5)] {
            let g = f(Dual::<2>::param(x, 0), Dual::<2>::param(y, 1));
            let h = 1e-6;
            let dx = (f(x + h, y) - f(x - h, y)) / (2.0 * h);
            let dy = (f(x, y + h) - f(x, y - h)) / (2.0 * h);
            assert!((g.v - f(x, y)).abs() < 1e-14);
            assert!((g.d[0] - dx).abs() < 1e-7, "{} {}", g.d[0], dx);
            assert!((g.d[1] - dy).abs() < 1e-7, "{} {}", g.d[1], dy);
        }
    }
}
