//! The single integrator: fixed-step fourth-order Runge-Kutta over a rudder
//! schedule that is constant on each arc. Every trajectory in pontus (plans,
//! checks, the simulator) comes out of [`fly`] or [`rk4_step`].

use super::nomoto::{ShipParams, ShipState};
use super::sensitivity::Scalar;
use crate::geo::Vec2;

/// A stretch of time with the rudder held: `duration` seconds at `rudder`
/// radians (positive to starboard).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RudderArc {
    pub duration: f64,
    pub rudder: f64,
}

/// One point of a flown trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Seconds from the start of the plan.
    pub t: f64,
    pub state: ShipState,
    /// The rudder held from this sample to the next, radians.
    pub rudder: f64,
}

/// Own ship's state over any [`Scalar`]: plain numbers, or numbers that
/// carry their sensitivities to a schedule's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateOf<S> {
    pub east: S,
    pub north: S,
    pub psi: S,
    pub r: S,
}

impl<S: Scalar> StateOf<S> {
    /// The state's rate of change, `sin` and `cos` being those of its
    /// heading, `kd` the rudder's term (gain times the rudder held).
    /// (Always inlined, as `axpy`: RK4 calls them four times a step, and
    /// where codegen units fall apart from the flight they were not.)
    #[inline(always)]
    fn derivative(&self, p: &ShipParams, speed: f64, kd: S, (sin, cos): (S, S)) -> StateOf<S> {
        StateOf {
            east: sin * speed,
            north: cos * speed,
            psi: self.r,
            r: (-self.r - self.r * self.r.abs() * p.nonlinearity + kd) * (1.0 / p.time_constant),
        }
    }
    #[inline(always)]
    fn axpy(&self, k: S, d: &StateOf<S>) -> StateOf<S> {
        StateOf {
            east: self.east + k * d.east,
            north: self.north + k * d.north,
            psi: self.psi + k * d.psi,
            r: self.r + k * d.r,
        }
    }
}

impl From<ShipState> for StateOf<f64> {
    fn from(x: ShipState) -> Self {
        StateOf { east: x.pos.east, north: x.pos.north, psi: x.psi, r: x.r }
    }
}

impl From<StateOf<f64>> for ShipState {
    fn from(x: StateOf<f64>) -> Self {
        ShipState { pos: Vec2::new(x.east, x.north), psi: x.psi, r: x.r }
    }
}

/// Below this turn (rad) a heading takes its sine and cosine from a
/// nearby one's by [`turned`]: the series' first omitted terms are below
/// 6e-16 there.
const SMALL_TURN: f64 = 0.2;

/// `(sin, cos)` of a heading `turn` radians on from the one whose sine and
/// cosine are `(s, c)`: the angle sum, with the small turn's sine to the
/// ninth power and cosine to the tenth.
fn turned((s, c): (f64, f64), turn: f64) -> (f64, f64) {
    let d2 = turn * turn;
    let sin = turn
        * ((((d2 * (-1.0 / 72.0) + 1.0) * d2 * (-1.0 / 42.0) + 1.0) * d2 * (-1.0 / 20.0) + 1.0)
            * d2
            * (-1.0 / 6.0)
            + 1.0);
    let cos = ((((d2 * (-1.0 / 90.0) + 1.0) * d2 * (-1.0 / 56.0) + 1.0) * d2 * (-1.0 / 30.0) + 1.0)
        * d2
        * (-1.0 / 12.0)
        + 1.0)
        * d2
        * (-0.5)
        + 1.0;
    (s * cos + c * sin, c * cos - s * sin)
}

/// The sine and cosine of heading `to` from those of heading `from`
/// (`sc`): by `turned` over a small turn, else afresh. A flight carries
/// them from step to step this way instead of one sincos a step (the
/// angle sums drift by about an ulp a step).
pub fn sin_cos_on<S: Scalar>(sc: (S, S), from: S, to: S) -> (S, S) {
    let turn = to.value() - from.value();
    if turn.abs() <= SMALL_TURN {
        let (s, c) = turned((sc.0.value(), sc.1.value()), turn);
        to.sin_cos_valued(s, c)
    } else {
        to.sin_cos()
    }
}

/// One RK4 step of `dt` seconds at constant speed and rudder, over any
/// scalar: the one integrator of pontus.
pub fn rk4<S: Scalar>(p: &ShipParams, x: &StateOf<S>, speed: f64, rudder: f64, dt: S) -> StateOf<S> {
    rk4_held(p, x, x.psi.sin_cos(), speed, S::constant(rudder), dt)
}

/// [`rk4`] with the rudder itself a scalar (a control law's, carrying its
/// sensitivities), clamped here to the limit: at the limit it is a
/// constant. `sc` is the sine and cosine of `x.psi` (the law's own).
// Inlined into each flight: returned by value, a step's `Dual` state was
// copied with memcpy (6 % of a plan's instructions).
#[inline(always)]
pub fn rk4_held<S: Scalar>(
    p: &ShipParams,
    x: &StateOf<S>,
    sc: (S, S),
    speed: f64,
    rudder: S,
    dt: S,
) -> StateOf<S> {
    let kd = if rudder.value().abs() > p.max_rudder {
        S::constant(p.gain * p.max_rudder.copysign(rudder.value()))
    } else {
        rudder * p.gain
    };
    let half = dt * 0.5;
    // One sine and cosine per step: the stages' headings differ from the
    // step's by a small turn, whose own sine and cosine are a short series.
    // (The planner's flights spent a third of their time in sincos.)
    // (The values only: a series over sensitivities would cost more than
    // the sincos it saves.)
    let sc0 = (sc.0.value(), sc.1.value());
    let k1 = x.derivative(p, speed, kd, sc);
    let (y, at) = stage(x, sc0, &k1, half);
    let k2 = y.derivative(p, speed, kd, at);
    let (y, at) = stage(x, sc0, &k2, half);
    let k3 = y.derivative(p, speed, kd, at);
    let (y, at) = stage(x, sc0, &k3, dt);
    let k4 = y.derivative(p, speed, kd, at);
    let w = dt * (1.0 / 6.0);
    StateOf {
        east: x.east + w * (k1.east + k2.east * 2.0 + k3.east * 2.0 + k4.east),
        north: x.north + w * (k1.north + k2.north * 2.0 + k3.north * 2.0 + k4.north),
        psi: x.psi + w * (k1.psi + k2.psi * 2.0 + k3.psi * 2.0 + k4.psi),
        r: x.r + w * (k1.r + k2.r * 2.0 + k3.r * 2.0 + k4.r),
    }
}

/// An RK4 stage's state, `x` moved `h` along `k`, and its heading's sine
/// and cosine (`sc0` those of `x`'s). (A function, not a closure, so that
/// it can be inlined always: as a closure it was not, in some builds.)
#[inline(always)]
fn stage<S: Scalar>(x: &StateOf<S>, sc0: (f64, f64), k: &StateOf<S>, h: S) -> (StateOf<S>, (S, S)) {
    let y = x.axpy(h, k);
    let turn = (h * k.psi).value();
    let at = if turn.abs() <= SMALL_TURN {
        let (s, c) = turned(sc0, turn);
        y.psi.sin_cos_valued(s, c)
    } else {
        y.psi.sin_cos()
    };
    (y, at)
}

/// One RK4 step of `dt` seconds at constant speed and rudder.
pub fn rk4_step(p: &ShipParams, x: &ShipState, speed: f64, rudder: f64, dt: f64) -> ShipState {
    rk4(p, &StateOf::from(*x), speed, rudder, dt).into()
}

/// Integrates `arcs` from `start` at `speed`, in steps of at most `max_step`
/// seconds (each arc is split into equal steps, so the result is a smooth
/// function of the arc durations). Returns every step point, the first being
/// `start` at t = 0; the last sample's rudder is 0 (amidships after the end).
pub fn fly(p: &ShipParams, start: ShipState, speed: f64, arcs: &[RudderArc], max_step: f64) -> Vec<Sample> {
    let mut out = Vec::with_capacity(arcs.len() * 8 + 1);
    let mut x = start;
    let mut t = 0.0;
    for arc in arcs {
        if arc.duration.is_nan() || arc.duration <= 0.0 {
            continue;
        }
        let n = (arc.duration / max_step).ceil().max(1.0) as usize;
        let dt = arc.duration / n as f64;
        for _ in 0..n {
            out.push(Sample { t, state: x, rudder: arc.rudder });
            x = rk4_step(p, &x, speed, arc.rudder, dt);
            t += dt;
        }
    }
    out.push(Sample { t, state: x, rudder: 0.0 });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook step, every stage's heading through `sin_cos`.
    fn rk4_reference(p: &ShipParams, x: &StateOf<f64>, speed: f64, rudder: f64, dt: f64) -> StateOf<f64> {
        let f = |y: &StateOf<f64>| {
            y.derivative(p, speed, p.gain * rudder.clamp(-p.max_rudder, p.max_rudder), y.psi.sin_cos())
        };
        let k1 = f(x);
        let k2 = f(&x.axpy(dt * 0.5, &k1));
        let k3 = f(&x.axpy(dt * 0.5, &k2));
        let k4 = f(&x.axpy(dt, &k3));
        let w = dt / 6.0;
        StateOf {
            east: x.east + w * (k1.east + 2.0 * k2.east + 2.0 * k3.east + k4.east),
            north: x.north + w * (k1.north + 2.0 * k2.north + 2.0 * k3.north + k4.north),
            psi: x.psi + w * (k1.psi + 2.0 * k2.psi + 2.0 * k3.psi + k4.psi),
            r: x.r + w * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r),
        }
    }

    /// The step with one sine and cosine is the textbook step: headings all
    /// round, rates to 3 deg/s, full rudder either way, steps to 20 s (past
    /// the small-turn series, where every stage takes its own).
    #[test]
    fn one_sincos_per_step_is_the_textbook_step() {
        let p = ShipParams::DEFAULT;
        let mut worst: f64 = 0.0;
        for i in 0..36 {
            for r_deg in [-3.0, -0.7, 0.0, 0.05, 1.2, 3.0] {
                for rudder_deg in [-35.0, 0.0, 10.0, 35.0] {
                    for dt in [0.1, 0.5, 3.0, 5.0, 20.0] {
                        let x = StateOf {
                            east: 10.0,
                            north: -20.0,
                            psi: (10.0 * i as f64).to_radians(),
                            r: f64::to_radians(r_deg),
                        };
                        let (a, b) = (
                            rk4(&p, &x, 7.0, f64::to_radians(rudder_deg), dt),
                            rk4_reference(&p, &x, 7.0, f64::to_radians(rudder_deg), dt),
                        );
                        for d in [a.east - b.east, a.north - b.north, a.psi - b.psi, a.r - b.r] {
                            worst = worst.max(d.abs());
                        }
                    }
                }
            }
        }
        assert!(worst < 1e-11, "{worst}");
    }

    /// Carried step to step by [`sin_cos_on`] over a long, turning flight,
    /// the sine and cosine stay those of the heading, to 1e-13.
    #[test]
    fn carried_sine_and_cosine_stay_the_heading_s() {
        let p = ShipParams::DEFAULT;
        let mut x = StateOf { east: 0.0, north: 0.0, psi: 2.0, r: 0.0 };
        let mut sc = x.psi.sin_cos();
        let mut worst: f64 = 0.0;
        let mut fresh = 0;
        for i in 0..5000 {
            // Full rudder one way and the other, held for 60 s each.
            let rudder = if (i / 12) % 2 == 0 { p.max_rudder } else { -p.max_rudder };
            let next = rk4_held(&p, &x, sc, 7.0, rudder, 5.0);
            if (next.psi - x.psi).abs() > SMALL_TURN {
                fresh += 1;
            }
            sc = sin_cos_on(sc, x.psi, next.psi);
            x = next;
            worst = worst.max((sc.0 - x.psi.sin()).abs()).max((sc.1 - x.psi.cos()).abs());
        }
        assert!(worst < 1e-13, "{worst}");
        // Both branches were taken: the series and a fresh sincos.
        assert!(fresh > 0 && fresh < 5000, "{fresh}");
    }

    /// The series of a small turn is the angle sum to an ulp or two.
    #[test]
    fn small_turns_are_the_angle_sum() {
        for i in 0..=400 {
            let turn = SMALL_TURN * (i as f64 / 200.0 - 1.0);
            let (s, c) = turned(1.1f64.sin_cos(), turn);
            assert!((s - (1.1 + turn).sin()).abs() < 1e-15, "{turn}");
            assert!((c - (1.1 + turn).cos()).abs() < 1e-15, "{turn}");
        }
    }

    #[test]
    fn straight_run_is_exact() {
        let p = ShipParams::DEFAULT;
        let s = ShipState { pos: Default::default(), psi: 0.3, r: 0.0 };
        let tr = fly(&p, s, 5.0, &[RudderArc { duration: 100.0, rudder: 0.0 }], 1.0);
        let end = tr.last().unwrap().state;
        assert!((end.pos.east - 500.0 * 0.3f64.sin()).abs() < 1e-9);
        assert!((end.pos.north - 500.0 * 0.3f64.cos()).abs() < 1e-9);
        assert_eq!(tr.len(), 101);
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        // The yaw rate under full rudder from rest, against a fine reference.
        let p = ShipParams::DEFAULT;
        let s = ShipState { pos: Default::default(), psi: 0.0, r: 0.0 };
        let arcs = [RudderArc { duration: 40.0, rudder: p.max_rudder }];
        let reference = fly(&p, s, 8.0, &arcs, 0.01).last().unwrap().state;
        let e1 = (fly(&p, s, 8.0, &arcs, 2.0).last().unwrap().state.psi - reference.psi).abs();
        let e2 = (fly(&p, s, 8.0, &arcs, 1.0).last().unwrap().state.psi - reference.psi).abs();
        assert!(e2 < e1 / 10.0, "errors {e1} {e2}");
        assert!(e1 < 1e-4);
    }
}

#[cfg(test)]
mod sensitivity_tests {
    use super::*;
    use crate::model::sensitivity::Dual;

    // The sensitivity of a turn's end state to its duration, carried by the
    // integrator in Dual numbers, against a finite difference of the same
    // integrator.
    #[test]
    fn dual_flight_gives_the_jacobian() {
        let p = ShipParams::DEFAULT;
        let run = |t1: Dual| {
            let mut x = StateOf {
                east: Dual::constant(0.0),
                north: Dual::constant(0.0),
                psi: Dual::constant(0.2),
                r: Dual::constant(0.0),
            };
            for _ in 0..10 {
                x = rk4(&p, &x, 9.0, p.max_rudder, t1 * 0.1);
            }
            x
        };
        let t = 14.0;
        let x = run(Dual::param(t, 0));
        let h = 1e-5;
        let xp = run(Dual::constant(t + h));
        let xm = run(Dual::constant(t - h));
        for (a, b, c) in [
            (x.east, xp.east, xm.east),
            (x.north, xp.north, xm.north),
            (x.psi, xp.psi, xm.psi),
            (x.r, xp.r, xm.r),
        ] {
            let fd = (b.v - c.v) / (2.0 * h);
            assert!((a.d[0] - fd).abs() < 1e-6 * (1.0 + fd.abs()), "{} vs {}", a.d[0], fd);
        }
    }
}
