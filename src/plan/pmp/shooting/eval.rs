//! A guess flown in Dual numbers: the objective, the constraints near
//! binding with their exact gradients, and the merit the line search reads.

use super::super::manoeuvre::{Point, RIDE_PIECE_S, flight, flight_with_head};
use super::super::touch::to_the_route;
use super::super::touch::{PROMINENCE, Touch, final_deviation, path_loss, touch_points, touch_rho};
use super::Spec;
use crate::model::sensitivity::Dual;

/// A constraint `c >= 0` (or `c = 0`) at the current point.
#[derive(Debug, Clone)]
pub(super) struct Constraint {
    pub(super) key: Key,
    pub(super) c: f64,
    pub(super) grad: Vec<f64>,
    pub(super) equality: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(super) enum Key {
    /// A touch point: target and its key from `touch_points`.
    Touch(usize, usize),
    Lower(usize),
    Upper(usize),
    Route,
}

pub(super) struct Eval {
    pub(super) f: f64,
    /// The path loss, metres (`f`'s part without the shortfall).
    pub(super) path_loss: f64,
    pub(super) grad: Vec<f64>,
    pub(super) cons: Vec<Constraint>,
    /// Sum of constraint violations (inequalities below 0, equalities off 0).
    pub(super) violation: f64,
    pub(super) worst: f64,
    pub(super) route_miss: f64,
    /// The touch points, with their keys.
    pub(super) touches: Vec<(usize, Touch)>,
}

/// The heads of a flight with a boundary arc flown over fewer derivatives
/// ([`Spec::dual_flight`]), in unknowns: an initial hold and one leg, or
/// two (where the search's plans first ride a domain).
const HEAD_SMALL: usize = 3;
const HEAD_LARGE: usize = 5;
/// Constraints closer than this to binding (normalised units) are
/// linearised in each step; the rest only count in the merit.
const WATCH: f64 = 0.35;
pub(super) const ACTIVE: f64 = 1e-5;
/// Weight of the shortfall variable against path loss (per Ds of path loss).
const SHORTFALL_WEIGHT: f64 = 1e3;
/// A touch whose gradient is under this in every unknown is moved by none
/// (normalised clearance per unit of an unknown).
const UNMOVED: f64 = 1e-12;

impl Spec<'_> {
    /// Flies `z` in Dual numbers: objective, watched constraints and their
    /// exact gradients, and every target's touch values.
    pub(super) fn eval(&self, z: &[f64]) -> Eval {
        by_unknowns!(self, eval_n(z))
    }

    fn eval_n<const N: usize>(&self, z: &[f64]) -> Eval {
        self.eval_flown(z, &self.dual_flight::<N>(z))
    }

    /// The elastic form's start at `z`: the shortfall set to what the guess
    /// needs, `z` projected on its bounds, and its evaluation (the flight,
    /// which the shortfall does not move, flown once).
    pub(super) fn elastic_start(&self, z: &mut [f64]) -> Eval {
        by_unknowns!(self, elastic_start_n(z))
    }

    fn elastic_start_n<const N: usize>(&self, z: &mut [f64]) -> Eval {
        let (n, nl) = (self.n(), self.layout.len());
        let pts = self.dual_flight::<N>(z);
        let e = self.eval_flown(z, &pts);
        z[n - 1] = if self.held.is_empty() {
            e.worst.max(0.0) + self.margin
        } else {
            // What the targets not held lack of what they are asked.
            let lack = e.touches.iter().filter(|(_, t)| self.slack(t.target, 1.0) > 0.0);
            lack.map(|(_, t)| self.wanted(t.target) - t.rho).fold(0.0, f64::max)
        };
        let before: Vec<u64> = z[..nl].iter().map(|v| v.to_bits()).collect();
        self.project(z);
        if z[..nl].iter().map(|v| v.to_bits()).eq(before) {
            self.eval_flown(z, &pts)
        } else {
            self.eval_n::<N>(z)
        }
    }

    /// The flight of `z`'s layout unknowns in Dual numbers: its head (up
    /// to the first boundary arc's last piece) in the fewest that carry
    /// the head's unknowns, where those are few ([`flight_with_head`]).
    fn dual_flight<const N: usize>(&self, z: &[f64]) -> Vec<Point<Dual<N>>> {
        let (problem, speed, layout) = (self.problem, self.speed, &self.layout);
        let nl = layout.len();
        let zd: Vec<Dual<N>> = z[..nl].iter().enumerate().map(|(i, &v)| Dual::param(v, i)).collect();
        let head = layout.rides.get(0).map_or(nl, |r| layout.alteration_index(r.legs_before).min(nl));
        fn params<const K: usize>(z: &[f64]) -> Vec<Dual<K>> {
            z.iter().enumerate().map(|(i, &v)| Dual::param(v, i)).collect()
        }
        match head {
            0..=HEAD_SMALL if N > HEAD_SMALL => {
                let h = params::<HEAD_SMALL>(&z[..head]);
                flight_with_head(problem, speed, layout, (&h, Dual::widened), &zd, RIDE_PIECE_S).1
            }
            0..=HEAD_LARGE if N > HEAD_LARGE => {
                let h = params::<HEAD_LARGE>(&z[..head]);
                flight_with_head(problem, speed, layout, (&h, Dual::widened), &zd, RIDE_PIECE_S).1
            }
            _ => flight(problem, speed, layout, &zd).1,
        }
    }

    /// [`Self::eval`] of `z` flown as `pts` (its [`Self::dual_flight`]).
    fn eval_flown<const N: usize>(&self, z: &[f64], pts: &[Point<Dual<N>>]) -> Eval {
        let n = self.n();
        let nl = self.layout.len();
        let pts_f: Vec<Point<f64>> = pts.iter().map(value_point).collect();
        let ds = self.problem.safe_distance;
        let j = path_loss(self.problem, pts);
        let mut grad: Vec<f64> = (0..n).map(|i| if i < nl { j.d[i] / ds } else { 0.0 }).collect();
        let mut f = j.v / ds;
        let s = if self.shortfall_first { z[nl] } else { 0.0 };
        if self.shortfall_first {
            f += SHORTFALL_WEIGHT * s;
            grad[nl] = SHORTFALL_WEIGHT;
        }
        let mut violation = 0.0;
        let local = touch_points(self.problem, &pts_f, |j| self.wanted(j) - self.slack(j, s) + WATCH);
        // Room for every touch, the route and a bound on each unknown.
        let mut cons = Vec::with_capacity(local.len() + 1 + n);
        // Every shortfall is at a touch point within the watch; with none
        // there, every target is at least that far beyond its requirement.
        let worst = local.iter().map(|(_, t)| self.required[t.target] - t.rho).fold(-WATCH, f64::max);
        for (key, t) in &local {
            let req = self.wanted(t.target);
            let c = t.rho - req + self.slack(t.target, s);
            if c < 0.0 {
                violation -= c;
            }
            if c < WATCH {
                let rho = touch_rho(self.problem, pts, t);
                let mut g: Vec<f64> = (0..n).map(|i| if i < nl { rho.d[i] } else { 0.0 }).collect();
                // A touch that no decision moves (own ship's start, or a
                // stretch of the initial hold before its end) is data, not a
                // constraint to steer by; but it does bound the shortfall.
                if self.shortfall_first {
                    g[nl] = self.slack(t.target, 1.0);
                }
                if g.iter().all(|x| x.abs() < UNMOVED) {
                    continue;
                }
                cons.push(Constraint { key: Key::Touch(t.target, *key), c, grad: g, equality: false });
            }
        }
        let mut route_miss = 0.0;
        if to_the_route(self.problem) {
            let e = final_deviation(self.problem, pts);
            route_miss = e.v.abs();
            let c = e.v / ds;
            violation += c.abs();
            let g = (0..n).map(|i| if i < nl { e.d[i] / ds } else { 0.0 }).collect();
            cons.push(Constraint { key: Key::Route, c, grad: g, equality: true });
        }
        // A bound's unit vector is built only where the bound is near (the
        // upper bound's zeros negative, as negating the unit made them).
        let unit = |i: usize, sign: f64| {
            let mut e = vec![0.0 * sign; n];
            e[i] = sign;
            e
        };
        for (i, &zi) in z.iter().enumerate().take(n) {
            let (lo, hi) = self.bounds(i);
            if zi - lo < WATCH {
                cons.push(Constraint { key: Key::Lower(i), c: zi - lo, grad: unit(i, 1.0), equality: false });
            }
            if hi - zi < WATCH {
                cons.push(Constraint {
                    key: Key::Upper(i),
                    c: hi - zi,
                    grad: unit(i, -1.0),
                    equality: false,
                });
            }
        }
        Eval { f, path_loss: j.v, grad, cons, violation, worst, route_miss, touches: local }
    }

    /// The merit's parts at `z` without sensitivities: objective and the
    /// sum of violations (for the line search); None, the touches not
    /// scanned, where the objective alone is `past` what the search takes.
    pub(super) fn eval_merit(&self, z: &[f64], past: impl Fn(f64) -> bool) -> Option<(f64, f64)> {
        let nl = self.layout.len();
        let (_, pts) = flight(self.problem, self.speed, &self.layout, &z[..nl]);
        let ds = self.problem.safe_distance;
        let mut f = path_loss(self.problem, &pts) / ds;
        let s = if self.shortfall_first { z[nl] } else { 0.0 };
        f += SHORTFALL_WEIGHT * s;
        if past(f) {
            return None;
        }
        // Only violated touches count, so the scan may stop short of the
        // watch: twice the prominence beyond the requirement, every skipped
        // stretch of the flight still parts two violated touches as the
        // full scan would, and the sum is the same.
        let asked = |j| self.wanted(j) - self.slack(j, s);
        let mut violation: f64 = touch_points(self.problem, &pts, |j| asked(j) + 2.0 * PROMINENCE)
            .iter()
            .map(|(_, t)| (asked(t.target) - t.rho).max(0.0))
            .sum();
        if to_the_route(self.problem) {
            violation += (final_deviation(self.problem, &pts) / ds).abs();
        }
        Some((f, violation))
    }
}

fn value_point<const N: usize>(p: &Point<Dual<N>>) -> Point<f64> {
    Point {
        t: p.t.v,
        x: crate::model::StateOf { east: p.x.east.v, north: p.x.north.v, psi: p.x.psi.v, r: p.x.r.v },
    }
}
