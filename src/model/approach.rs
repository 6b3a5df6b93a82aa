//! Exact closest approaches between samples.
//!
//! Between two samples own ship is taken to move on the straight chord, and
//! a target always moves straight, so their relative position is linear in
//! time and the closest approach on that stretch is the minimum of a
//! quadratic: found exactly, not by sampling. The same holds on the straight
//! continuation after a manoeuvre (a ray). With 1 s samples the chord lies
//! within a metre of the arc the ship turns on.

use crate::geo::Vec2;

/// The closest approach found on one stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// Seconds from the plan's start.
    pub t: f64,
    /// The relative position (own minus target) at that time.
    pub rel: Vec2,
}

impl Closest {
    pub fn distance(&self) -> f64 {
        self.rel.norm()
    }
}

/// The closest approach while the relative position goes linearly from
/// `rel0` at `t0` to `rel1` at `t1`.
pub fn closest_on_segment(t0: f64, rel0: Vec2, t1: f64, rel1: Vec2) -> Closest {
    let d = rel1 - rel0;
    let dd = d.norm2();
    let s = if dd > 0.0 { (-rel0.dot(d) / dd).clamp(0.0, 1.0) } else { 0.0 };
    Closest { t: t0 + (t1 - t0) * s, rel: rel0 + d * s }
}

/// The closest approach from `t0` on, the relative position starting at
/// `rel0` and moving with constant relative velocity `rel_vel` forever.
pub fn closest_on_ray(t0: f64, rel0: Vec2, rel_vel: Vec2) -> Closest {
    let vv = rel_vel.norm2();
    let s = if vv > 0.0 { (-rel0.dot(rel_vel) / vv).max(0.0) } else { 0.0 };
    Closest { t: t0 + s, rel: rel0 + rel_vel * s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_minimum_inside_and_at_the_ends() {
        let c = closest_on_segment(0.0, Vec2::new(-10.0, 5.0), 2.0, Vec2::new(10.0, 5.0));
        assert!((c.t - 1.0).abs() < 1e-12 && (c.distance() - 5.0).abs() < 1e-12);
        let c = closest_on_segment(0.0, Vec2::new(1.0, 5.0), 2.0, Vec2::new(10.0, 5.0));
        assert_eq!(c.t, 0.0);
        let c = closest_on_segment(3.0, Vec2::new(1.0, 1.0), 3.0, Vec2::new(1.0, 1.0));
        assert_eq!(c.t, 3.0);
    }

    #[test]
    fn ray_never_looks_back() {
        let c = closest_on_ray(10.0, Vec2::new(0.0, 100.0), Vec2::new(0.0, 1.0));
        assert_eq!(c.t, 10.0);
        let c = closest_on_ray(10.0, Vec2::new(50.0, -100.0), Vec2::new(0.0, 2.0));
        assert!((c.t - 60.0).abs() < 1e-12 && (c.distance() - 50.0).abs() < 1e-12);
    }

    #[test]
    fn segment_agrees_with_dense_sampling() {
        let (r0, r1) = (Vec2::new(-300.0, 1200.0), Vec2::new(900.0, -400.0));
        let exact = closest_on_segment(0.0, r0, 1.0, r1).distance();
        let sampled = (0..=100_000)
            .map(|i| (r0 + (r1 - r0) * (i as f64 / 100_000.0)).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(exact <= sampled + 1e-9 && sampled - exact < 1e-3);
    }
}
