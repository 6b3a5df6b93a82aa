//! The simulated autopilot: what steers own ship when the daemon orders a
//! heading (HTC in steering mode H) instead of a rudder angle. A PD law on
//! the heading error, `order = Kp e - Kd r`, its gains placed for the
//! ship's own Nomoto constants (natural frequency 0.1 rad/s, damping 0.9:
//! a 20 deg alteration settles in about a minute without overshoot); the
//! order goes through the same rate-limited steering gear as any other.
//! Pure: it maps a state to a rudder order.

use crate::model::ShipParams;
use crate::units::wrap_pi;

/// Closed-loop natural frequency of heading control, rad/s.
const OMEGA_N: f64 = 0.1;
/// Closed-loop damping ratio.
const ZETA: f64 = 0.9;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Autopilot {
    /// The heading to steer, radians.
    pub heading: f64,
    /// The largest rudder it may order, radians.
    pub limit: f64,
    kp: f64,
    kd: f64,
}

impl Autopilot {
    /// Steering `heading` for a ship with constants `ship`, the rudder
    /// limited to `limit` (and the ship's own limit).
    pub fn new(ship: &ShipParams, heading: f64, limit: f64) -> Self {
        // Linearised: T psi'' + psi' = k delta, delta = kp e - kd psi', so
        // omega_n^2 = k kp / T and 2 zeta omega_n = (1 + k kd) / T.
        let t = ship.time_constant;
        let k = ship.gain;
        let kp = OMEGA_N * OMEGA_N * t / k;
        let kd = ((2.0 * ZETA * OMEGA_N * t - 1.0) / k).max(0.0);
        let limit =
            if limit.is_finite() && limit > 0.0 { limit.min(ship.max_rudder) } else { ship.max_rudder };
        Autopilot { heading, limit, kp, kd }
    }

    /// The rudder to order at heading `psi` and rate `r`, radians.
    pub fn rudder(&self, psi: f64, r: f64) -> f64 {
        let e = wrap_pi(self.heading - psi);
        (self.kp * e - self.kd * r).clamp(-self.limit, self.limit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::model::{ShipState, rk4_step};
    use crate::sim::RudderServo;
    use crate::units::Degrees;

    #[test]
    fn a_twenty_degree_alteration_settles_without_overshoot() {
        let ship = ShipParams::DEFAULT;
        let ap = Autopilot::new(&ship, Degrees(20.0).radians(), ship.max_rudder);
        let mut servo = RudderServo::new(ship.max_rudder, Degrees(2.5).radians());
        let mut x = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 };
        let mut peak: f64 = 0.0;
        let mut settled_at = None;
        for i in 0..3000 {
            servo.set_order(ap.rudder(x.psi, x.r));
            let held = servo.advance(0.1);
            x = rk4_step(&ship, &x, 6.7, held, 0.1);
            peak = peak.max(x.psi.to_degrees());
            let off = (x.psi.to_degrees() - 20.0).abs();
            if off > 0.5 {
                settled_at = None;
            } else if settled_at.is_none() {
                settled_at = Some(i as f64 * 0.1);
            }
        }
        assert!(peak < 21.0, "overshoot to {peak:.2} deg");
        let t = settled_at.unwrap();
        assert!(t < 90.0, "within 0.5 deg only after {t:.0} s");
        assert!(x.r.abs() < 1e-4);
    }

    #[test]
    fn the_short_way_round_and_the_limit() {
        let ship = ShipParams::DEFAULT;
        let ap = Autopilot::new(&ship, Degrees(350.0).radians(), Degrees(10.0).radians());
        // From 010 to 350 is 20 deg to port, not 340 to starboard.
        let r = ap.rudder(Degrees(10.0).radians(), 0.0);
        assert!(r < 0.0 && (r + Degrees(10.0).radians()).abs() < 1e-12);
        assert_eq!(Autopilot::new(&ship, 0.0, f64::NAN).limit, ship.max_rudder);
    }
}
