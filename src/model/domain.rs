//! Ship domains: the region around a target that own ship must stay out of.
//!
//! The circle of radius Ds is the problem of PROBLEM.md. An ellipse (semi-axes
//! along and across the target's course, optionally shifted ahead of the
//! target so it keeps more water ahead than astern, the good-visibility
//! COLREGs practice) is an affine image of the unit circle, so a straight
//! relative motion stays straight in domain coordinates and the exact
//! closest approach of [`super::approach`] still applies there.
//!
//! A domain works in *normalised* coordinates: `normalise(rel)` maps the
//! relative position (own minus target) so that the boundary is the unit
//! circle; own ship is outside while `|normalise(rel)| >= 1`.

use crate::geo::Vec2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Domain {
    /// A circle of `radius` metres around the target.
    Circle { radius: f64 },
    /// An ellipse with semi-axes `along` (the target's course) and `across`,
    /// centred `ahead` metres ahead of the target along its course.
    Ellipse { along: f64, across: f64, ahead: f64 },
}

impl Domain {
    /// Maps a relative position into the domain's unit-circle coordinates,
    /// for a target whose course is `target_course` radians.
    pub fn normalise(&self, rel: Vec2, target_course: f64) -> Vec2 {
        match *self {
            Domain::Circle { radius } => rel * (1.0 / radius),
            Domain::Ellipse { along, across, ahead } => {
                let fwd = Vec2::from_heading(target_course);
                let stbd = Vec2::new(fwd.north, -fwd.east);
                let q = rel - fwd * ahead;
                // Coordinates (across, along) keep the map orientation-preserving.
                Vec2::new(q.dot(stbd) / across, q.dot(fwd) / along)
            }
        }
    }

    /// The size of the domain for messages and plots: its largest extent, m.
    pub fn nominal_radius(&self) -> f64 {
        match *self {
            Domain::Circle { radius } => radius,
            Domain::Ellipse { along, across, .. } => along.max(across),
        }
    }

    /// The boundary as a closed polygon around a target at `centre` with
    /// course `target_course`, scaled by `scale` (for plots).
    pub fn outline(&self, centre: Vec2, target_course: f64, scale: f64, n: usize) -> Vec<Vec2> {
        let n = n.max(8);
        (0..=n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                let (s, c) = a.sin_cos();
                match *self {
                    Domain::Circle { radius } => centre + Vec2::new(s, c) * (radius * scale),
                    Domain::Ellipse { along, across, ahead } => {
                        let fwd = Vec2::from_heading(target_course);
                        let stbd = Vec2::new(fwd.north, -fwd.east);
                        centre
                            + fwd * (ahead * scale)
                            + stbd * (s * across * scale)
                            + fwd * (c * along * scale)
                    }
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_boundary_is_unit() {
        let d = Domain::Circle { radius: 1852.0 };
        assert!((d.normalise(Vec2::new(0.0, 1852.0), 0.3).norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn ellipse_axes_and_offset() {
        let d = Domain::Ellipse { along: 2000.0, across: 1000.0, ahead: 500.0 };
        // Target heading east: 2500 m ahead (east) is on the boundary, so is
        // 1500 m astern, and 1000 m abeam of the centre.
        let course = std::f64::consts::FRAC_PI_2;
        assert!((d.normalise(Vec2::new(2500.0, 0.0), course).norm() - 1.0).abs() < 1e-12);
        assert!((d.normalise(Vec2::new(-1500.0, 0.0), course).norm() - 1.0).abs() < 1e-12);
        assert!((d.normalise(Vec2::new(500.0, -1000.0), course).norm() - 1.0).abs() < 1e-12);
        for p in d.outline(Vec2::ZERO, course, 1.0, 36) {
            assert!((d.normalise(p, course).norm() - 1.0).abs() < 1e-9);
        }
    }
}
