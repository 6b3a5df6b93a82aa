//! The steering gear: the rudder follows the ordered angle at a limited rate
//! (SOLAS asks for 35 deg to 30 deg the other side in 28 s, about 2.3 deg/s;
//! 2.5 deg/s is the simulator's default). Pure: time is the `h` passed in.

/// A rudder that turns toward its order at no more than `rate_limit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RudderServo {
    angle: f64,
    order: f64,
    rate_limit: f64,
    max: f64,
}

impl RudderServo {
    /// A servo amidships with no order, the rudder limited to `max` radians
    /// either side and turning at `rate_limit` rad/s (infinite: at once; a
    /// value that is not a positive number is taken as infinite).
    pub fn new(max: f64, rate_limit: f64) -> Self {
        let rate_limit = if rate_limit > 0.0 { rate_limit } else { f64::INFINITY };
        RudderServo { angle: 0.0, order: 0.0, rate_limit, max: max.abs() }
    }

    /// The rudder angle now, radians, positive to starboard.
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// The angle ordered, radians (after the limit).
    pub fn order(&self) -> f64 {
        self.order
    }

    /// Orders a rudder angle; it is clamped to the limit. A non-finite
    /// order is refused (returns false) and the previous one stands.
    pub fn set_order(&mut self, rudder: f64) -> bool {
        if !rudder.is_finite() {
            return false;
        }
        self.order = rudder.clamp(-self.max, self.max);
        true
    }

    /// Moves the rudder for `h` seconds and returns its mean angle over
    /// them: the value the model holds over the step, which keeps the
    /// rudder's integral (and so the heading it turns) exact.
    pub fn advance(&mut self, h: f64) -> f64 {
        if h.is_nan() || h <= 0.0 {
            return self.angle;
        }
        let diff = self.order - self.angle;
        let reach = self.rate_limit * h;
        if diff.abs() <= reach {
            // The order is reached at tr within the step and held after it.
            let tr = if self.rate_limit.is_finite() { diff.abs() / self.rate_limit } else { 0.0 };
            let frac = tr / h;
            let mean = self.angle * (frac / 2.0) + self.order * (1.0 - frac / 2.0);
            self.angle = self.order;
            mean
        } else {
            let next = self.angle + reach.copysign(diff);
            let mean = 0.5 * (self.angle + next);
            self.angle = next;
            mean
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    #[test]
    fn turns_at_the_rate_limit_and_stops_at_the_order() {
        let mut s = RudderServo::new(35.0 * DEG, 2.5 * DEG);
        assert!(s.set_order(20.0 * DEG));
        // 20 deg at 2.5 deg/s takes 8 s; in 0.1 s steps the angle climbs by
        // 0.25 deg a step and never overshoots.
        let mut t = 0.0;
        let mut prev = 0.0;
        while t < 10.0 - 1e-9 {
            s.advance(0.1);
            t += 0.1;
            let a = s.angle();
            assert!(a - prev <= 0.25 * DEG + 1e-12, "at {t}: {a} after {prev}");
            assert!(a <= 20.0 * DEG + 1e-12);
            if t < 8.0 - 1e-9 {
                assert!((a - 2.5 * DEG * t).abs() < 1e-9, "at {t}: {}", a / DEG);
            }
            prev = a;
        }
        assert!((s.angle() - 20.0 * DEG).abs() < 1e-12);
        // Hard over the other way: 55 deg of travel take 22 s.
        s.set_order(-35.0 * DEG);
        s.advance(11.0);
        assert!((s.angle() - (20.0 - 27.5) * DEG).abs() < 1e-12);
        s.advance(11.0);
        assert!((s.angle() + 35.0 * DEG).abs() < 1e-12);
    }

    #[test]
    fn mean_over_a_step_keeps_the_integral() {
        // From 0 toward 1 deg at 2.5 deg/s over 1 s: reached at 0.4 s, so the
        // integral is 0.4 * 0.5 + 0.6 * 1 = 0.8 deg s.
        let mut s = RudderServo::new(35.0 * DEG, 2.5 * DEG);
        s.set_order(1.0 * DEG);
        assert!((s.advance(1.0) - 0.8 * DEG).abs() < 1e-12);
        // A ramp that does not arrive: the mean is the midpoint.
        s.set_order(-35.0 * DEG);
        assert!((s.advance(0.2) - 0.75 * DEG).abs() < 1e-12);
    }

    #[test]
    fn orders_are_clamped_and_bad_ones_refused() {
        let mut s = RudderServo::new(35.0 * DEG, f64::INFINITY);
        s.set_order(50.0 * DEG);
        assert!((s.order() - 35.0 * DEG).abs() < 1e-15);
        assert!(!s.set_order(f64::NAN));
        assert!((s.order() - 35.0 * DEG).abs() < 1e-15);
        // No rate limit: the rudder is there at once.
        assert!((s.advance(0.1) - 35.0 * DEG).abs() < 1e-15);
        let mut z = RudderServo::new(35.0 * DEG, 0.0);
        z.set_order(10.0 * DEG);
        assert!((z.advance(0.1) - 10.0 * DEG).abs() < 1e-15);
    }
}
