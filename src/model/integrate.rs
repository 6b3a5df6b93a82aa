//! The single integrator: fixed-step fourth-order Runge-Kutta over a rudder
//! schedule that is constant on each arc. Every trajectory in pontus (plans,
//! checks, the simulator) comes out of [`fly`] or [`rk4_step`].

use super::nomoto::{ShipParams, ShipState};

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

/// One RK4 step of `dt` seconds at constant speed and rudder.
pub fn rk4_step(p: &ShipParams, x: &ShipState, speed: f64, rudder: f64, dt: f64) -> ShipState {
    let k1 = x.derivative(p, speed, rudder);
    let k2 = x.axpy(dt / 2.0, &k1).derivative(p, speed, rudder);
    let k3 = x.axpy(dt / 2.0, &k2).derivative(p, speed, rudder);
    let k4 = x.axpy(dt, &k3).derivative(p, speed, rudder);
    ShipState {
        pos: x.pos + (k1.pos + k2.pos * 2.0 + k3.pos * 2.0 + k4.pos) * (dt / 6.0),
        psi: x.psi + (k1.psi + 2.0 * k2.psi + 2.0 * k3.psi + k4.psi) * (dt / 6.0),
        r: x.r + (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r) * (dt / 6.0),
    }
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
