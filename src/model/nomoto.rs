//! Own ship's dynamics: kinematics in the local plane and the second-order
//! nonlinear Nomoto model of PROBLEM.md (the paper's eq. 3 with the odd form
//! r|r| of its eq. 8):
//!
//! ```text
//! d(east)/dt  = V sin(psi)        d(psi)/dt = r
//! d(north)/dt = V cos(psi)        d(r)/dt   = (-r - a r|r| + k delta) / T
//! ```

use crate::geo::Vec2;

/// The steering constants of own ship. Construct with [`ShipParams::new`],
/// which rejects values that would make the model meaningless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShipParams {
    /// Time constant T, seconds.
    pub time_constant: f64,
    /// Rudder gain k, 1/s: the steady turn rate per radian of rudder.
    pub gain: f64,
    /// Nonlinearity a, seconds.
    pub nonlinearity: f64,
    /// Largest rudder angle, radians.
    pub max_rudder: f64,
}

/// Why a set of ship constants was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShipParamsError {
    #[error("{name} must be a finite number greater than 0, found {value}")]
    NotPositive { name: &'static str, value: f64 },
    #[error("nonlinearity_s must be a finite number of 0 or more, found {0}")]
    NegativeNonlinearity(f64),
    #[error("max_rudder_deg must lie in (0, 90], found {0}")]
    RudderOutOfRange(f64),
}

impl ShipParams {
    /// The default ship of PROBLEM.md (ours, not the paper's: it gives none).
    pub const DEFAULT: ShipParams = ShipParams {
        time_constant: 17.0,
        gain: 0.24,
        nonlinearity: 30.0,
        max_rudder: 35.0 * std::f64::consts::PI / 180.0,
    };

    pub fn new(
        time_constant: f64,
        gain: f64,
        nonlinearity: f64,
        max_rudder: f64,
    ) -> Result<Self, ShipParamsError> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ShipParamsError::NotPositive { name, value })
            }
        };
        positive("time_constant_s", time_constant)?;
        positive("gain_per_s", gain)?;
        if !(nonlinearity.is_finite() && nonlinearity >= 0.0) {
            return Err(ShipParamsError::NegativeNonlinearity(nonlinearity));
        }
        if !(max_rudder.is_finite() && max_rudder > 0.0 && max_rudder <= std::f64::consts::FRAC_PI_2) {
            return Err(ShipParamsError::RudderOutOfRange(max_rudder.to_degrees()));
        }
        Ok(ShipParams { time_constant, gain, nonlinearity, max_rudder })
    }

    /// d(r)/dt for rate `r` under rudder `delta` (clamped to the limit).
    pub fn yaw_acceleration(&self, r: f64, delta: f64) -> f64 {
        let d = delta.clamp(-self.max_rudder, self.max_rudder);
        (-r - self.nonlinearity * r * r.abs() + self.gain * d) / self.time_constant
    }

    /// The steady rate of turn under a constant rudder: the root of
    /// `r + a r|r| = k delta` with the sign of delta.
    pub fn steady_rate(&self, delta: f64) -> f64 {
        let c = self.gain * delta.clamp(-self.max_rudder, self.max_rudder);
        let a = self.nonlinearity;
        if a == 0.0 {
            return c;
        }
        let m = c.abs();
        let r = (-1.0 + (1.0 + 4.0 * a * m).sqrt()) / (2.0 * a);
        r.copysign(c)
    }
}

impl Default for ShipParams {
    fn default() -> Self {
        ShipParams::DEFAULT
    }
}

/// Own ship's state in the local plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShipState {
    /// Position, metres.
    pub pos: Vec2,
    /// Heading, radians clockwise from north (not wrapped while integrating).
    pub psi: f64,
    /// Rate of turn, rad/s, positive to starboard.
    pub r: f64,
}

impl ShipState {
    /// The time derivative of the state at speed `speed` under rudder `delta`.
    pub fn derivative(&self, p: &ShipParams, speed: f64, delta: f64) -> ShipState {
        ShipState { pos: Vec2::velocity(speed, self.psi), psi: self.r, r: p.yaw_acceleration(self.r, delta) }
    }
    pub fn is_finite(&self) -> bool {
        self.pos.is_finite() && self.psi.is_finite() && self.r.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_ship_turns_about_three_degrees_a_second() {
        let p = ShipParams::DEFAULT;
        let r = p.steady_rate(p.max_rudder).to_degrees();
        assert!((r - 3.2).abs() < 0.1, "steady rate {r}");
        assert!(p.yaw_acceleration(p.steady_rate(p.max_rudder), p.max_rudder).abs() < 1e-12);
        assert!((p.steady_rate(-p.max_rudder) + p.steady_rate(p.max_rudder)).abs() < 1e-15);
    }

    #[test]
    fn bad_constants_are_refused() {
        assert!(ShipParams::new(0.0, 0.24, 30.0, 0.6).is_err());
        assert!(ShipParams::new(17.0, f64::NAN, 30.0, 0.6).is_err());
        assert!(ShipParams::new(17.0, 0.24, -1.0, 0.6).is_err());
        assert!(ShipParams::new(17.0, 0.24, 30.0, 2.0).is_err());
        assert!(ShipParams::new(17.0, 0.24, 0.0, 0.6).is_ok());
    }
}
