//! Flights in [`Dual`] at the width their parameters need.
//!
//! A manoeuvre's unknowns enter its flight one leg after another: the first
//! turn depends on the first alteration only, a boundary arc on the legs
//! before it and its own duration. Until a parameter enters, every
//! derivative with respect to it is zero, yet a `Dual<N>` computes all `N`
//! at every step. So each arc is flown in the narrowest `Dual` that holds
//! what is nonzero at its start, and its points are widened back. Every
//! operation of `Dual` is elementwise in the derivatives, so the numbers are
//! the ones the wide flight computes; only the zeros are not computed.

use super::manoeuvre::{Arc, Point, Ride, ride_rudder};
use crate::model::ShipParams;
use crate::model::integrate::{StateOf, rk4_held, sin_cos_on};
use crate::model::sensitivity::{Dual, Scalar};
use crate::plan::Problem;

/// Where a flight stands: the time, the state, and the sine and cosine of
/// its heading.
#[derive(Debug, Clone, Copy)]
pub struct Cursor<S> {
    pub t: S,
    pub x: StateOf<S>,
    pub sc: (S, S),
}

/// The number types a manoeuvre is flown in: how they fly its two loops.
pub trait Flown: Scalar {
    /// `n` RK4 steps of `dt` under `rudder` from `at`, each step's end
    /// pushed to `out`; where they end.
    fn steps(
        ship: &ShipParams,
        speed: f64,
        rudder: Self,
        dt: Self,
        n: usize,
        at: Cursor<Self>,
        out: &mut Vec<Point<Self>>,
    ) -> Cursor<Self>;

    /// A boundary arc flown in `pieces` from `at`, the law's rudder taken at
    /// each piece's start and held over it: each piece's end pushed to `pts`
    /// and the piece to `sched`; where it ends.
    fn ride(
        problem: &Problem,
        ride: &Ride,
        speed: f64,
        pieces: &[Self],
        at: Cursor<Self>,
        pts: &mut Vec<Point<Self>>,
        sched: &mut Vec<Arc<Self>>,
    ) -> Cursor<Self>;
}

fn steps_with<S: Scalar>(
    ship: &ShipParams,
    speed: f64,
    rudder: S,
    dt: S,
    n: usize,
    mut at: Cursor<S>,
    mut emit: impl FnMut(Point<S>),
) -> Cursor<S> {
    for _ in 0..n {
        let next = rk4_held(ship, &at.x, at.sc, speed, rudder, dt);
        at.sc = sin_cos_on(at.sc, at.x.psi, next.psi);
        at.x = next;
        at.t = at.t + dt;
        emit(Point { t: at.t, x: at.x });
    }
    at
}

/// The ride's pieces; `emit` gets each piece's number, the rudder applied
/// (clamped) and its end point.
fn ride_with<S: Scalar>(
    problem: &Problem,
    ride: &Ride,
    speed: f64,
    pieces: &[S],
    mut at: Cursor<S>,
    mut emit: impl FnMut(usize, f64, Point<S>),
) -> Cursor<S> {
    let limit = problem.ship.max_rudder;
    for (k, &dt) in pieces.iter().enumerate() {
        let rudder = ride_rudder(problem, ride, &at.x, at.sc, at.t, speed);
        let next = rk4_held(&problem.ship, &at.x, at.sc, speed, rudder, dt);
        at.sc = sin_cos_on(at.sc, at.x.psi, next.psi);
        at.x = next;
        at.t = at.t + dt;
        emit(k, rudder.value().clamp(-limit, limit), Point { t: at.t, x: at.x });
    }
    at
}

fn ride_piece<S>(rudder: f64, duration: S) -> Arc<S> {
    Arc { rudder, duration, straight: false, ends_at_rest: false, ride: true }
}

impl Flown for f64 {
    fn steps(
        ship: &ShipParams,
        speed: f64,
        rudder: f64,
        dt: f64,
        n: usize,
        at: Cursor<f64>,
        out: &mut Vec<Point<f64>>,
    ) -> Cursor<f64> {
        steps_with(ship, speed, rudder, dt, n, at, |p| out.push(p))
    }

    fn ride(
        problem: &Problem,
        ride: &Ride,
        speed: f64,
        pieces: &[f64],
        at: Cursor<f64>,
        pts: &mut Vec<Point<f64>>,
        sched: &mut Vec<Arc<f64>>,
    ) -> Cursor<f64> {
        ride_with(problem, ride, speed, pieces, at, |k, rudder, p| {
            pts.push(p);
            sched.push(ride_piece(rudder, pieces[k]));
        })
    }
}

fn state_width<const N: usize>(x: &StateOf<Dual<N>>) -> usize {
    x.east.width().max(x.north.width()).max(x.psi.width()).max(x.r.width())
}

fn cursor_width<const N: usize>(c: &Cursor<Dual<N>>) -> usize {
    state_width(&c.x).max(c.t.width()).max(c.sc.0.width()).max(c.sc.1.width())
}

fn narrow_state<const N: usize, const M: usize>(x: &StateOf<Dual<N>>) -> StateOf<Dual<M>> {
    StateOf { east: x.east.narrow(), north: x.north.narrow(), psi: x.psi.narrow(), r: x.r.narrow() }
}

fn widen_state<const N: usize, const M: usize>(x: &StateOf<Dual<M>>) -> StateOf<Dual<N>> {
    StateOf {
        east: Dual::widen(&x.east),
        north: Dual::widen(&x.north),
        psi: Dual::widen(&x.psi),
        r: Dual::widen(&x.r),
    }
}

fn narrow_cursor<const N: usize, const M: usize>(c: &Cursor<Dual<N>>) -> Cursor<Dual<M>> {
    Cursor { t: c.t.narrow(), x: narrow_state(&c.x), sc: (c.sc.0.narrow(), c.sc.1.narrow()) }
}

fn widen_cursor<const N: usize, const M: usize>(c: &Cursor<Dual<M>>) -> Cursor<Dual<N>> {
    Cursor { t: Dual::widen(&c.t), x: widen_state(&c.x), sc: (Dual::widen(&c.sc.0), Dual::widen(&c.sc.1)) }
}

fn widen_point<const N: usize, const M: usize>(p: &Point<Dual<M>>) -> Point<Dual<N>> {
    Point { t: Dual::widen(&p.t), x: widen_state(&p.x) }
}

/// Runs `$narrow` with the const `$m` the narrowest of 2, 4, 6, 8, 11 that
/// holds `$w` derivatives and is narrower than `$n`; `$full` otherwise.
macro_rules! at_width {
    ($n:expr, $w:expr, $m:ident => $narrow:expr, $full:expr) => {{
        if $n > 2 && $w <= 2 {
            const $m: usize = 2;
            $narrow
        } else if $n > 4 && $w <= 4 {
            const $m: usize = 4;
            $narrow
        } else if $n > 6 && $w <= 6 {
            const $m: usize = 6;
            $narrow
        } else if $n > 8 && $w <= 8 {
            const $m: usize = 8;
            $narrow
        } else if $n > 11 && $w <= 11 {
            const $m: usize = 11;
            $narrow
        } else {
            $full
        }
    }};
}

impl<const N: usize> Flown for Dual<N> {
    fn steps(
        ship: &ShipParams,
        speed: f64,
        rudder: Self,
        dt: Self,
        n: usize,
        at: Cursor<Self>,
        out: &mut Vec<Point<Self>>,
    ) -> Cursor<Self> {
        let w = cursor_width(&at).max(rudder.width()).max(dt.width());
        at_width!(
            N,
            w,
            M => {
                let end = steps_with::<Dual<M>>(
                    ship,
                    speed,
                    rudder.narrow(),
                    dt.narrow(),
                    n,
                    narrow_cursor(&at),
                    |p| out.push(widen_point(&p)),
                );
                widen_cursor(&end)
            },
            steps_with(ship, speed, rudder, dt, n, at, |p| out.push(p))
        )
    }

    fn ride(
        problem: &Problem,
        ride: &Ride,
        speed: f64,
        pieces: &[Self],
        at: Cursor<Self>,
        pts: &mut Vec<Point<Self>>,
        sched: &mut Vec<Arc<Self>>,
    ) -> Cursor<Self> {
        // The arc's own duration enters only its last piece (its unknown
        // comes after every leg's): the pieces before are flown as narrow
        // as the start allows, the rest as wide as they need.
        let w = cursor_width(&at);
        let k = pieces.iter().position(|p| p.width() > w).unwrap_or(pieces.len());
        if k < pieces.len() && k > 0 {
            let at = Self::ride(problem, ride, speed, &pieces[..k], at, pts, sched);
            return Self::ride(problem, ride, speed, &pieces[k..], at, pts, sched);
        }
        let w = pieces.iter().map(Dual::width).fold(w, usize::max);
        at_width!(
            N,
            w,
            M => {
                let narrow: Vec<Dual<M>> = pieces.iter().map(Dual::narrow).collect();
                let end = ride_with(problem, ride, speed, &narrow, narrow_cursor(&at), |i, rudder, p| {
                    pts.push(widen_point(&p));
                    sched.push(ride_piece(rudder, pieces[i]));
                });
                widen_cursor(&end)
            },
            ride_with(problem, ride, speed, pieces, at, |i, rudder, p| {
                pts.push(p);
                sched.push(ride_piece(rudder, pieces[i]));
            })
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::model::Target;
    use crate::plan::pmp::manoeuvre::{Layout, Rides};

    /// A number with value `v` and derivatives in the first `w` places
    /// only (arbitrary, nonzero).
    fn seeded<const N: usize>(v: f64, w: usize, k: f64) -> Dual<N> {
        let mut x = Dual::<N>::constant(v);
        for i in 0..w {
            x = x + Dual::param(0.0, i) * (k + 0.37 * i as f64);
        }
        x
    }

    fn cursor(w: usize) -> Cursor<Dual<15>> {
        let x = StateOf {
            east: seeded(120.0, w, 1.0),
            north: seeded(-40.0, w, -2.0),
            psi: seeded(0.3, w, 0.01),
            r: seeded(0.004, w, 1e-3),
        };
        Cursor { t: seeded(50.0, w, 3.0), x, sc: x.psi.sin_cos() }
    }

    // The narrowed loops give the wide loop's numbers, every derivative.
    #[test]
    fn narrow_flights_are_the_wide_ones() {
        let ship = ShipParams::DEFAULT;
        for w in [0, 1, 3, 5, 7, 9, 12, 15] {
            let at = cursor(w);
            let (rudder, dt) = (Dual::constant(0.3), seeded(2.5, w.min(4), 0.2));
            let (mut narrow, mut wide) = (Vec::new(), Vec::new());
            let end = Dual::<15>::steps(&ship, 8.0, rudder, dt, 7, at, &mut narrow);
            let end_wide = steps_with(&ship, 8.0, rudder, dt, 7, at, |p| wide.push(p));
            assert_eq!(narrow, wide, "width {w}");
            assert_eq!((end.t, end.x, end.sc), (end_wide.t, end_wide.x, end_wide.sc));
        }
        let problem = Problem::north_at_10(vec![Target::new(1, Vec2::new(900.0, 2000.0), 3.0, 4.0)], 1000.0);
        let ride = Ride { legs_before: 1, target: 0, rho: 1.0 };
        for w in [0, 2, 4, 8, 15] {
            let at = cursor(w);
            // The last piece carries a later unknown, as an arc's duration does.
            let mut pieces = vec![Dual::constant(5.0); 9];
            pieces.push(seeded(3.0, 14, 0.5));
            let (mut pts, mut sched) = (Vec::new(), Vec::new());
            let end = Dual::<15>::ride(&problem, &ride, 10.0, &pieces, at, &mut pts, &mut sched);
            let mut wide = Vec::new();
            let end_wide = ride_with(&problem, &ride, 10.0, &pieces, at, |_, _, p| wide.push(p));
            assert_eq!(pts, wide, "width {w}");
            assert_eq!((end.t, end.x), (end_wide.t, end_wide.x));
            assert_eq!(sched.len(), pieces.len());
        }
    }

    // The flight meets the initial hold, the legs before the first arc, its
    // duration, the next legs, the second arc's, the rest.
    #[test]
    fn unknowns_are_placed_in_the_order_flown() {
        let r = |legs_before| Ride { legs_before, target: 0, rho: 1.0 };
        let Some(rides) = Rides::one(r(1)).then(r(2)) else { panic!("two arcs") };
        let layout = Layout { initial_hold: true, legs: 3, rides };
        assert_eq!(layout.flight_order(), vec![0, 1, 2, 4, 5, 7, 8, 3, 6]);
        assert_eq!(Layout::legs(false, 2).flight_order(), vec![0, 1, 2, 3]);
        let first = Layout { initial_hold: false, legs: 2, rides: Rides::one(r(0)) };
        assert_eq!(first.flight_order(), vec![1, 2, 3, 4, 0]);
    }
}
