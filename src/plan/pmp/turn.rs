//! The bang-bang turn between two straight legs, with its switching time
//! in closed form.
//!
//! Away from the constraints the maximum principle gives full rudder,
//! `delta = delta_max sign(l_r)`, or a singular arc (`l_r = 0`, `r = 0`: a
//! straight leg). Going from one leg (or from the initial rate) to the next
//! leg's heading therefore takes one full-rudder arc towards the new heading
//! and one full counter-rudder arc that brings the rate back to zero exactly
//! on the new heading. With the rudder held, the Nomoto equation
//! `T dr/dt = k delta - r - a r|r|` separates, so the time and the heading
//! change of an arc from rate r_a to r_b are integrals of `1/Q(r)` and
//! `r/Q(r)` with Q quadratic: known in closed form. The peak rate r1 at the
//! switch is the root of `heading change(r1) = wanted change`, found by a
//! safeguarded Newton iteration, and its sensitivity to the wanted change
//! follows from the implicit function theorem, so durations come out as
//! [`Scalar`]s carrying their derivatives.

use crate::model::ShipParams;
use crate::model::sensitivity::Scalar;

/// One full-rudder turn: `first` seconds at `sign * max_rudder`, then
/// `second` seconds of counter rudder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn<S> {
    /// +1 for a first arc to starboard, -1 to port.
    pub sign: f64,
    pub first: S,
    pub second: S,
    /// Peak rate of turn at the switch, rad/s (signed).
    pub peak_rate: f64,
}

/// The quadratic `alpha r^2 + beta r + gamma` with its two integrals.
#[derive(Clone, Copy)]
struct Quadratic {
    alpha: f64,
    beta: f64,
    gamma: f64,
}

impl Quadratic {
    fn at<S: Scalar>(&self, r: S) -> S {
        r * r * self.alpha + r * self.beta + self.gamma
    }
    /// An antiderivative of 1/Q.
    fn f0<S: Scalar>(&self, r: S) -> S {
        let Quadratic { alpha, beta, gamma } = *self;
        if alpha == 0.0 {
            return if beta == 0.0 {
                r * (1.0 / gamma)
            } else {
                (r * beta + gamma).abs().ln() * (1.0 / beta)
            };
        }
        let disc = beta * beta - 4.0 * alpha * gamma;
        if disc < 0.0 {
            let q = (-disc).sqrt();
            ((r * (2.0 * alpha) + beta) * (1.0 / q)).atan() * (2.0 / q)
        } else if disc > 0.0 {
            let q = disc.sqrt();
            let u = r * (2.0 * alpha) + beta;
            ((u + (-q)) / (u + q)).abs().ln() * (1.0 / q)
        } else {
            // A double root r0: the antiderivative of 1/(alpha (r - r0)^2).
            -(S::constant(2.0) / (r * (2.0 * alpha) + beta))
        }
    }
    /// Antiderivatives of 1/Q and of r/Q together (the second needs the
    /// first: one arctangent or logarithm less than apart).
    fn f01<S: Scalar>(&self, r: S) -> (S, S) {
        let Quadratic { alpha, beta, gamma } = *self;
        let f0 = self.f0(r);
        if alpha == 0.0 {
            if beta == 0.0 {
                return (f0, r * r * (0.5 / gamma));
            }
            return (f0, r * (1.0 / beta) - (r * beta + gamma).abs().ln() * (gamma / (beta * beta)));
        }
        (f0, self.at(r).abs().ln() * (0.5 / alpha) - f0 * (beta / (2.0 * alpha)))
    }
}

impl Quadratic {
    /// The integrals of 1/Q and of r/Q from `ra` to `rb`: [`Quadratic::f01`]
    /// at both ends, less one, with each difference of logarithms taken as
    /// the logarithm of a ratio (the closed-form turn is the search's most
    /// frequent transcendental work).
    fn span<S: Scalar>(&self, ra: S, rb: S) -> (S, S) {
        let Quadratic { alpha, beta, gamma } = *self;
        if alpha == 0.0 {
            if beta == 0.0 {
                return ((rb - ra) * (1.0 / gamma), (rb * rb - ra * ra) * (0.5 / gamma));
            }
            let d0 = ((rb * beta + gamma) / (ra * beta + gamma)).abs().ln() * (1.0 / beta);
            return (d0, (rb - ra) * (1.0 / beta) - d0 * (gamma / beta));
        }
        let disc = beta * beta - 4.0 * alpha * gamma;
        let d0 = if disc > 0.0 {
            let q = disc.sqrt();
            let (ua, ub) = (ra * (2.0 * alpha) + beta, rb * (2.0 * alpha) + beta);
            (((ub + (-q)) * (ua + q)) / ((ub + q) * (ua + (-q)))).abs().ln() * (1.0 / q)
        } else if disc < 0.0 {
            // atan b - atan a = atan((b - a) / (1 + a b)) while 1 + a b > 0.
            let q = (-disc).sqrt();
            let (xa, xb) = ((ra * (2.0 * alpha) + beta) * (1.0 / q), (rb * (2.0 * alpha) + beta) * (1.0 / q));
            let den = xa * xb + 1.0;
            if den.value() > 0.0 { ((xb - xa) / den).atan() * (2.0 / q) } else { self.f0(rb) - self.f0(ra) }
        } else {
            self.f0(rb) - self.f0(ra)
        };
        (d0, (self.at(rb) / self.at(ra)).abs().ln() * (0.5 / alpha) - d0 * (beta / (2.0 * alpha)))
    }
}

/// Time and heading change of an arc at constant rudder `delta` while the
/// rate goes from `ra` to `rb` without changing sign (both >= 0 or <= 0).
fn arc<S: Scalar>(p: &ShipParams, delta: f64, ra: S, rb: S) -> (S, S) {
    let q = rudder_quadratic(p, delta, ra.value() + rb.value() >= 0.0);
    let t = p.time_constant;
    let (dt, dh) = q.span(ra, rb);
    (dt * t, dh * t)
}

/// The same, splitting at r = 0 when the rate changes sign on the way.
fn arc_any<S: Scalar>(p: &ShipParams, delta: f64, ra: S, rb: S) -> (S, S) {
    if ra.value() * rb.value() < 0.0 {
        let zero = S::constant(0.0);
        let (t1, h1) = arc(p, delta, ra, zero);
        let (t2, h2) = arc(p, delta, zero, rb);
        (t1 + t2, h1 + h2)
    } else {
        arc(p, delta, ra, rb)
    }
}

/// Heading change and its derivative with respect to the peak rate, for a
/// starboard-first turn from rate `rs` peaking at `r1` (> max(rs, 0)).
fn change_for_peak(p: &ShipParams, rs: f64, r1: f64) -> (f64, f64) {
    let m = p.max_rudder;
    let (_, h1) = arc_any(p, m, rs, r1);
    let (_, h2) = arc(p, -m, r1, 0.0);
    let q1 = p.gain * m - r1 - p.nonlinearity * r1 * r1.abs();
    let q2 = -p.gain * m - r1 - p.nonlinearity * r1 * r1.abs();
    let d = p.time_constant * r1 * (1.0 / q1 - 1.0 / q2);
    (h1 + h2, d)
}

/// How far under the steady rate of full rudder a turn may start, as a
/// fraction of it.
const STEADY_RATE_ROOM: f64 = 1e-3;
/// The peak's first guess is kept between these shares of its bracket
/// (lo, r_inf), clear of the ends where the heading change is flat or
/// without bound.
const PEAK_GUESS_LOW: f64 = 0.05;
const PEAK_GUESS_HIGH: f64 = 0.95;
/// The peak's safeguarded Newton: at most this many steps, done when the
/// heading change is within the tolerance, rad (the step in the scalar
/// type after it squares the error), or the bracket narrower, rad/s.
const PEAK_ITERATIONS: usize = 100;
const PEAK_TOLERANCE: f64 = 1e-8;
const PEAK_BRACKET: f64 = 1e-15;

/// The peak rate `r1` of a starboard turn from rate `rs` that changes the
/// heading by `want`, with the heading change at `r1` and its derivative.
fn newton_peak(p: &ShipParams, rs: f64, want: f64) -> (f64, f64, f64) {
    let m = p.max_rudder;
    let r_inf = p.steady_rate(m);
    // The peak lies in (lo, r_inf); the heading change grows without bound
    // towards r_inf, so a root exists. Safeguarded Newton on the closed form.
    let lo = rs.max(0.0);
    let (mut a, mut b) = (lo, r_inf);
    // First guess from the small-turn limit, where each arc changes the
    // heading by about T r1^2 / (2 k delta_max).
    let small = (p.gain * m * want.max(0.0) / p.time_constant).sqrt();
    let mut r1 = small.clamp(lo + PEAK_GUESS_LOW * (r_inf - lo), lo + PEAK_GUESS_HIGH * (r_inf - lo));
    let (mut h, mut dh) = change_for_peak(p, rs, r1);
    for _ in 0..PEAK_ITERATIONS {
        let f = h - want;
        // The Newton step in the scalar type after this squares the error.
        if f.abs() < PEAK_TOLERANCE {
            break;
        }
        if f > 0.0 {
            b = r1;
        } else {
            a = r1;
        }
        let newton = r1 - f / dh;
        r1 = if dh > 0.0 && newton > a && newton < b { newton } else { 0.5 * (a + b) };
        if b - a < PEAK_BRACKET {
            break;
        }
        (h, dh) = change_for_peak(p, rs, r1);
    }
    (r1, h, dh)
}

/// The full-rudder turn from rate `rate` (rad/s) that changes the heading by
/// `change` (radians, signed) and ends with the rate at zero.
///
/// `change` and `rate` may carry derivatives (a turn after a boundary arc
/// starts from the rate the ride ends with); the durations then carry theirs.
pub fn turn<S: Scalar>(p: &ShipParams, rate: S, change: S) -> Turn<S> {
    let rv = rate.value();
    // Mirror a port turn into a starboard one: the model is odd in (r, delta).
    let starboard = {
        let stop = if rv == 0.0 {
            0.0
        } else if rv > 0.0 {
            arc(p, -p.max_rudder, rv, 0.0).1
        } else {
            arc(p, p.max_rudder, rv, 0.0).1
        };
        change.value() >= stop
    };
    let sign = if starboard { 1.0 } else { -1.0 };
    let (rs, want) = (rate * sign, change * sign);
    // A start at or beyond the steady rate of full rudder (a rate sensor's
    // rounding in a steady hard turn, or a ship the model fits less well)
    // has no peak above it to turn through: planned from just under it.
    // (The flight starts from the true rate; the turn is a little long.)
    let limit = (1.0 - STEADY_RATE_ROOM) * p.steady_rate(p.max_rudder);
    let rs = if rs.value() > limit { rs + (limit - rs.value()) } else { rs };
    if let Some((r1, at_rest)) = (rv == 0.0).then(|| rest_peak(p, want.value())).flatten() {
        return from_rest(p, sign, want, r1, at_rest);
    }
    let m = p.max_rudder;
    let (r1, h, dh) = newton_peak(p, rs.value(), want.value());
    // One Newton step in the scalar type carries d(r1)/d(change) and, through
    // the first arc's heading change from `rs`, d(r1)/d(rate).
    let (_, h_first) = arc_any(p, m, rs, S::constant(r1));
    let (_, h_second) = arc(p, -m, r1, 0.0);
    let h = h_first + (h_second + (h - h_first.value() - h_second));
    let peak = S::constant(r1) + (want - h) * (1.0 / dh.max(super::numeric::TINY_DIVISOR));
    let (first, _) = arc_any(p, m, rs, peak);
    let (second, _) = arc(p, -m, peak, S::constant(0.0));
    Turn { sign, first, second, peak_rate: r1 * sign }
}

/// Every turn but a plan's first starts at rest, and a turn from rest
/// depends on the ship and the heading change alone: its peak rate is
/// tabulated once per ship (against `u = sqrt(change)`, in which it is
/// smooth) and looked up, instead of iterated for every candidate.
struct RestTurns {
    ship: ShipParams,
    /// Spacing of the table in `u`, sqrt(rad).
    step: f64,
    /// Peak rates at `u = i * step`, each solved when first looked up
    /// (NaN until then): a plan looks up a few tens of the entries, and
    /// solving all of them took most of a small plan's first cold time.
    peaks: Vec<f64>,
    /// The antiderivatives of 1/Q and r/Q at r = 0 of the full-rudder arc
    /// and of the counter-rudder arc (every turn from rest starts and ends
    /// at r = 0).
    at_rest: [(f64, f64); 2],
}

/// `T dr/dt = k delta - r - a r|r|` as the quadratic Q(r) on the side of
/// r = 0 given (`nonneg`: r >= 0).
fn rudder_quadratic(p: &ShipParams, delta: f64, nonneg: bool) -> Quadratic {
    let a = p.nonlinearity;
    Quadratic { alpha: if nonneg { -a } else { a }, beta: -1.0, gamma: p.gain * delta }
}

/// The quadratics of a starboard turn's two arcs while the rate is >= 0:
/// full rudder, then counter rudder.
fn starboard_arcs(p: &ShipParams) -> [Quadratic; 2] {
    [rudder_quadratic(p, p.max_rudder, true), rudder_quadratic(p, -p.max_rudder, true)]
}

/// Heading changes beyond this (rad) are iterated, not looked up: close to
/// the steady rate the heading change is too steep in the peak rate for
/// the table to keep 1e-9 rad.
const REST_TABLE_MAX_CHANGE: f64 = 3.0;
const REST_TABLE_POINTS: usize = 1024;
/// A table lookup missing the heading change by more than this, rad, takes
/// a plain Newton step before the one in the scalar type.
const TABLE_MISS: f64 = 1e-7;

impl RestTurns {
    fn new(p: &ShipParams) -> RestTurns {
        let step = REST_TABLE_MAX_CHANGE.sqrt() / (REST_TABLE_POINTS - 1) as f64;
        let mut peaks = vec![f64::NAN; REST_TABLE_POINTS];
        peaks[0] = 0.0;
        let [up, down] = starboard_arcs(p);
        RestTurns { ship: *p, step, peaks, at_rest: [up.f01(0.0), down.f01(0.0)] }
    }

    /// Entry `i` of the table, solved now if it is not yet.
    fn peak(&mut self, i: usize) -> f64 {
        if self.peaks[i].is_nan() {
            let u = i as f64 * self.step;
            self.peaks[i] = newton_peak(&self.ship, 0.0, u * u).0;
        }
        self.peaks[i]
    }
}

thread_local! {
    /// The table of the ship planned for last (a memo: a pure function of
    /// the ship's constants, so no state leaks between plans).
    static REST_TURNS: std::cell::RefCell<Option<RestTurns>> = const { std::cell::RefCell::new(None) };
}

/// The peak rate of a starboard turn from rest changing the heading by
/// `change` (> 0), to within about 1e-7 rad/s, with the table's
/// antiderivatives at rest; `None` beyond the table.
fn rest_peak(p: &ShipParams, change: f64) -> Option<(f64, [(f64, f64); 2])> {
    if !(change > 0.0 && change < REST_TABLE_MAX_CHANGE) {
        return None;
    }
    REST_TURNS.with(|cell| {
        let mut cell = cell.borrow_mut();
        if cell.as_ref().is_none_or(|t| t.ship != *p) {
            *cell = Some(RestTurns::new(p));
        }
        let t = cell.as_mut()?;
        let x = change.sqrt() / t.step;
        let i = (x as usize).min(t.peaks.len() - 2);
        let f = x - i as f64;
        Some((t.peak(i) * (1.0 - f) + t.peak(i + 1) * f, t.at_rest))
    })
}

/// The turn from rest of (mirrored, positive) heading change `want` about
/// the looked-up peak `r1`: one Newton step on the closed form, applied to
/// the durations to first order (the step is ~1e-7, so its square is far
/// below any tolerance), carries both the correction and the derivatives.
fn from_rest<S: Scalar>(
    p: &ShipParams,
    sign: f64,
    want: S,
    mut r1: f64,
    at_rest: [(f64, f64); 2],
) -> Turn<S> {
    let m = p.max_rudder;
    let t = p.time_constant;
    let [up, down] = starboard_arcs(p);
    let [(t0_up, h0_up), (t0_down, h0_down)] = at_rest;
    let at = |r1: f64| {
        // `arc` from rest to r1 and back, its values at rest looked up.
        let ((tu, hu), (td, hd)) = (up.f01(r1), down.f01(r1));
        let (t1, h1) = ((tu - t0_up) * t, (hu - h0_up) * t);
        let (t2, h2) = ((t0_down - td) * t, (h0_down - hd) * t);
        let q1 = p.gain * m - r1 - p.nonlinearity * r1 * r1.abs();
        let q2 = -p.gain * m - r1 - p.nonlinearity * r1 * r1.abs();
        (t1, t2, h1 + h2, q1, q2, t * r1 * (1.0 / q1 - 1.0 / q2))
    };
    let (mut t1, mut t2, mut h, mut q1, mut q2, mut dh) = at(r1);
    // Near the steady rate the table is coarser: a plain step there first.
    if (want.value() - h).abs() > TABLE_MISS {
        r1 += (want.value() - h) / dh;
        (t1, t2, h, q1, q2, dh) = at(r1);
    }
    let dpeak = (want + (-h)) * (1.0 / dh);
    Turn {
        sign,
        first: S::constant(t1) + dpeak * (t / q1),
        second: S::constant(t2) + dpeak * (-t / q2),
        peak_rate: (r1 + dpeak.value()) * sign,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::integrate::{StateOf, rk4};
    use crate::model::sensitivity::Dual;

    fn fly_turn(p: &ShipParams, psi: f64, rate: f64, t: &Turn<f64>) -> StateOf<f64> {
        let mut x = StateOf { east: 0.0, north: 0.0, psi, r: rate };
        for (d, dur) in [(t.sign * p.max_rudder, t.first), (-t.sign * p.max_rudder, t.second)] {
            let n = 2000;
            for _ in 0..n {
                x = rk4(p, &x, 8.0, d, dur / n as f64);
            }
        }
        x
    }

    /// A ship in a steady hard turn whose rate sensor reads a little above
    /// the model's steady rate (the rate's rounding), or a ship that turns
    /// faster than its model, has no peak above its rate for the peak's
    /// search. Each turn is finite, and from just above the steady rate it
    /// still ends near the heading asked.
    #[test]
    fn turns_from_beyond_the_steady_rate_are_planned() {
        let p = ShipParams::DEFAULT;
        let steady = p.steady_rate(p.max_rudder);
        for f in [1.0, 1.0002, 1.5] {
            for change in [0.5, 2.0, -0.3, 0.05] {
                let t = turn(&p, f * steady, change);
                assert!(t.first.is_finite() && t.second.is_finite(), "{f} {change}: {t:?}");
                assert!(t.first >= 0.0 && t.second >= 0.0, "{f} {change}: {t:?}");
                if f < 1.001 {
                    let end = fly_turn(&p, 0.3, f * steady, &t);
                    assert!((end.psi - 0.3 - change).abs() < 0.02, "{f} {change}: {}", end.psi - 0.3);
                }
            }
        }
    }

    #[test]
    fn turns_end_on_the_new_heading_at_rest() {
        for p in [ShipParams::DEFAULT, ShipParams::new(30.0, 0.1, 0.0, 0.6).unwrap()] {
            for (rate, change) in
                [(0.0, 0.6), (0.0, -0.3), (0.0, 0.02), (0.01, 1.2), (0.02, -0.4), (-0.03, 0.1), (0.0, 2.5)]
            {
                let t = turn(&p, rate, change);
                assert!(t.first >= 0.0 && t.second >= 0.0, "{t:?}");
                let end = fly_turn(&p, 0.3, rate, &t);
                assert!((end.psi - 0.3 - change).abs() < 1e-9, "{rate} {change}: {}", end.psi - 0.3);
                assert!(end.r.abs() < 1e-10, "{rate} {change}: r {}", end.r);
            }
        }
    }

    #[test]
    fn looked_up_turns_from_rest_are_as_exact_as_iterated_ones() {
        let p = ShipParams::DEFAULT;
        for i in 0..455 {
            // Changes from 0.0001 rad to about 3.5 rad (past the table's end), between table points.
            let change = 1e-4 * (1.0233f64).powi(i);
            for c in [change, -change] {
                let t = turn(&p, 0.0, c);
                let end = fly_turn(&p, 0.3, 0.0, &t);
                assert!((end.psi - 0.3 - c).abs() < 1e-9, "{c}: {}", end.psi - 0.3 - c);
                assert!(end.r.abs() < 1e-10, "{c}: r {}", end.r);
            }
        }
    }

    #[test]
    fn durations_carry_their_derivatives() {
        let p = ShipParams::DEFAULT;
        let c = 0.7;
        let t = turn(&p, Dual::<1>::constant(0.0), Dual::<1>::param(c, 0));
        let h = 1e-6;
        let (tp, tm) = (turn(&p, 0.0, c + h), turn(&p, 0.0, c - h));
        let d1 = (tp.first - tm.first) / (2.0 * h);
        let d2 = (tp.second - tm.second) / (2.0 * h);
        assert!((t.first.d[0] - d1).abs() < 1e-4 * d1.abs().max(1.0), "{} {}", t.first.d[0], d1);
        assert!((t.second.d[0] - d2).abs() < 1e-4 * d2.abs().max(1.0), "{} {}", t.second.d[0], d2);
    }
}
