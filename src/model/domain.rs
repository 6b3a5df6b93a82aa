//! Ship domains: the region around a target that own ship must stay out of.
//!
//! The circle of radius Ds is the problem of PROBLEM.md. The other shapes
//! are the paper's DP domains, all described in the target's own frame
//! (along and across its course) about a centre `ahead` metres ahead of the
//! target, so a domain can keep more water ahead of a target than astern
//! (the good-visibility COLREGs practice):
//!
//! - an ellipse with semi-axes `along` and `across`;
//! - a hexagon with its bow and stern points `along` ahead of and astern of
//!   the centre and its four shoulders `across` abeam at half that length;
//! - a parabola opening astern: its vertex `along` ahead of the centre, its
//!   arms through the points `across` abeam and `along` astern of the centre,
//!   closed there by a straight stern line.
//!
//! Two types. [`Domain`] is the smooth family, circle and ellipse: affine
//! images of the unit circle, so a straight relative motion stays straight
//! under [`Domain::normalise`] and the exact closest approach of
//! [`super::approach`] applies there; the maximum principle needs that form.
//! [`Shape`] is any of the four, the exact region own ship must stay out
//! of: the planners' checks and the DP measure against it. Every shape has a
//! smooth [`Shape::envelope`], the domain a smooth planner plans around
//! (the shape itself for circle and ellipse, an enclosing ellipse for
//! hexagon and parabola).
//!
//! A shape measures a relative position (own minus target) by its *gauge*:
//! 1 on the boundary, less inside, scaling linearly with the distance from
//! the centre (the Minkowski gauge of the convex shape). Along a straight
//! relative motion its minimum is found by [`Oriented::min_on_segment`] and
//! [`Oriented::min_on_ray`]: exactly for circle, ellipse and the hexagon's
//! piecewise-linear gauge, by a convex one-dimensional search for the
//! parabola. Knows nothing of planners or files.

use crate::geo::Vec2;

/// A smooth domain: the circle of PROBLEM.md or an ellipse.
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
    /// for a target whose course is `target_course` radians (an affine map:
    /// own ship is outside while the result is at least 1 long).
    pub fn normalise(&self, rel: Vec2, target_course: f64) -> Vec2 {
        // The maximum principle's hot path: computed directly.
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
        Shape::from(*self).nominal_radius()
    }

    /// The boundary as a closed polygon around a target at `centre` with
    /// course `target_course`, scaled by `scale` (for plots).
    pub fn outline(&self, centre: Vec2, target_course: f64, scale: f64, n: usize) -> Vec<Vec2> {
        Shape::from(*self).outline(centre, target_course, scale, n)
    }
}

impl From<Domain> for Shape {
    fn from(d: Domain) -> Shape {
        match d {
            Domain::Circle { radius } => Shape::Circle { radius },
            Domain::Ellipse { along, across, ahead } => Shape::Ellipse { along, across, ahead },
        }
    }
}

/// The exact shape of a target's domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A circle of `radius` metres around the target.
    Circle { radius: f64 },
    /// An ellipse with semi-axes `along` (the target's course) and `across`,
    /// centred `ahead` metres ahead of the target along its course.
    Ellipse { along: f64, across: f64, ahead: f64 },
    /// A hexagon with its bow and stern points `along` ahead of and astern
    /// of the centre (which lies `ahead` metres ahead of the target) and its
    /// four shoulders `across` abeam at half that length.
    Hexagon { along: f64, across: f64, ahead: f64 },
    /// A parabola opening astern: its vertex `along` ahead of the centre,
    /// its arms through the points `across` abeam and `along` astern of the
    /// centre, closed there by a straight stern line.
    Parabola { along: f64, across: f64, ahead: f64 },
}

/// The smooth envelope of the parabola in its scaled coordinates: an
/// ellipse centred this far along (negative: astern of the shape's centre)
/// with these semi-axes across and along, holding the whole shape.
const PARABOLA_ENVELOPE: (f64, f64, f64) = (-0.2, 1.342, 1.2);
/// The hexagon's: centred, 2/sqrt 3 across (through the shoulders) and 1
/// along (through the bow and stern points), the least such ellipse.
const HEXAGON_ENVELOPE_ACROSS: f64 = 1.154_700_538_379_251_5;

/// Golden-section steps for the parabola's convex searches: the bracket
/// shrinks by 0.618 a step, so 90 steps reach below 1e-18 of it.
const GOLDEN_STEPS: usize = 90;

impl Shape {
    /// The scenario file's name of the shape.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Circle { .. } => "circle",
            Shape::Ellipse { .. } => "ellipse",
            Shape::Hexagon { .. } => "hexagon",
            Shape::Parabola { .. } => "parabola",
        }
    }

    /// Whether the shape is itself smooth (circle or ellipse), so that its
    /// envelope is exact.
    pub fn is_smooth(&self) -> bool {
        matches!(self, Shape::Circle { .. } | Shape::Ellipse { .. })
    }

    /// The smooth domain holding the shape: the shape itself for circle and
    /// ellipse, an enclosing ellipse for hexagon and parabola.
    pub fn envelope(&self) -> Domain {
        match *self {
            Shape::Circle { radius } => Domain::Circle { radius },
            Shape::Ellipse { along, across, ahead } => Domain::Ellipse { along, across, ahead },
            Shape::Hexagon { along, across, ahead } => {
                Domain::Ellipse { along, across: across * HEXAGON_ENVELOPE_ACROSS, ahead }
            }
            Shape::Parabola { along, across, ahead } => {
                let (shift, a, b) = PARABOLA_ENVELOPE;
                Domain::Ellipse { along: along * b, across: across * a, ahead: ahead + shift * along }
            }
        }
    }

    /// The domain of a target with course `target_course`, its frame
    /// computed once (for measuring many relative positions against it).
    pub fn oriented(&self, target_course: f64) -> Oriented {
        // A circle has no orientation: no sines and cosines for it.
        let fwd = if let Shape::Circle { .. } = self {
            Vec2::new(0.0, 1.0)
        } else {
            Vec2::from_heading(target_course)
        };
        Oriented { domain: *self, fwd, stbd: Vec2::new(fwd.north, -fwd.east) }
    }

    /// The gauge of a relative position (own minus target) for a target with
    /// course `target_course`: 1 on the boundary, below 1 inside.
    pub fn gauge(&self, rel: Vec2, target_course: f64) -> f64 {
        self.oriented(target_course).gauge(rel)
    }

    /// A relative position scaled so that its length is the gauge: the
    /// affine map of [`Domain::normalise`] for circle and ellipse, the
    /// radial projection for the others.
    pub fn normalise(&self, rel: Vec2, target_course: f64) -> Vec2 {
        self.oriented(target_course).normalise(rel)
    }

    /// The smallest gauge while the relative position goes linearly from
    /// `rel0` (s = 0) to `rel1` (s = 1): returns (s, gauge). Exact for
    /// circle, ellipse and hexagon; for the parabola to 1e-12 of the stretch.
    pub fn min_on_segment(&self, rel0: Vec2, rel1: Vec2, target_course: f64) -> (f64, f64) {
        self.oriented(target_course).min_on_segment(rel0, rel1)
    }

    /// The smallest gauge from now on while the relative position starts at
    /// `rel0` and moves with constant relative velocity `rel_vel`: returns
    /// (seconds from now, gauge).
    pub fn min_on_ray(&self, rel0: Vec2, rel_vel: Vec2, target_course: f64) -> (f64, f64) {
        self.oriented(target_course).min_on_ray(rel0, rel_vel)
    }

    /// The size of the domain for messages and margins: its largest
    /// half-extent, metres.
    pub fn nominal_radius(&self) -> f64 {
        match *self {
            Shape::Circle { radius } => radius,
            Shape::Ellipse { along, across, .. }
            | Shape::Hexagon { along, across, .. }
            | Shape::Parabola { along, across, .. } => along.max(across),
        }
    }

    /// The radius of a circle about the target that holds the whole domain,
    /// metres (for culling far targets quickly).
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Shape::Circle { radius } => radius,
            Shape::Ellipse { along, across, ahead }
            | Shape::Hexagon { along, across, ahead }
            | Shape::Parabola { along, across, ahead } => ahead.abs() + along.hypot(across),
        }
    }

    /// The boundary as a closed polygon around a target at `centre` with
    /// course `target_course`, scaled by `scale` (for plots).
    pub fn outline(&self, centre: Vec2, target_course: f64, scale: f64, n: usize) -> Vec<Vec2> {
        let n = n.max(8);
        let unit: Vec<Vec2> = match self {
            Shape::Circle { .. } | Shape::Ellipse { .. } => (0..=n)
                .map(|i| {
                    let (s, c) = (std::f64::consts::TAU * i as f64 / n as f64).sin_cos();
                    Vec2::new(s, c)
                })
                .collect(),
            Shape::Hexagon { .. } => {
                [(0.0, 1.0), (1.0, 0.5), (1.0, -0.5), (0.0, -1.0), (-1.0, -0.5), (-1.0, 0.5)]
                    .iter()
                    .chain(std::iter::once(&(0.0, 1.0)))
                    .map(|&(u, v)| Vec2::new(u, v))
                    .collect()
            }
            Shape::Parabola { .. } => {
                let mut pts: Vec<Vec2> = (0..=n)
                    .map(|i| {
                        let u = -1.0 + 2.0 * i as f64 / n as f64;
                        Vec2::new(u, 1.0 - 2.0 * u * u)
                    })
                    .collect();
                pts.push(Vec2::new(-1.0, -1.0));
                pts
            }
        };
        unit.into_iter().map(|p| centre + self.place(p * scale, target_course)).collect()
    }

    /// The inverse of [`Oriented::local`]: a relative position from the
    /// shape's scaled coordinates.
    fn place(&self, p: Vec2, target_course: f64) -> Vec2 {
        match *self {
            Shape::Circle { radius } => p * radius,
            Shape::Ellipse { along, across, ahead }
            | Shape::Hexagon { along, across, ahead }
            | Shape::Parabola { along, across, ahead } => {
                let fwd = Vec2::from_heading(target_course);
                let stbd = Vec2::new(fwd.north, -fwd.east);
                fwd * ahead + stbd * (p.east * across) + fwd * (p.north * along)
            }
        }
    }
}

/// A domain turned to its target's course: the measuring half of
/// [`Shape`], with the frame's sines and cosines computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oriented {
    domain: Shape,
    /// Unit vectors of the target's course and of its starboard side.
    fwd: Vec2,
    stbd: Vec2,
}

impl Oriented {
    /// The relative position in the shape's own scaled coordinates about its
    /// centre: (across / across-size, along / along-size).
    fn local(&self, rel: Vec2) -> Vec2 {
        match self.domain {
            Shape::Circle { radius } => rel * (1.0 / radius),
            Shape::Ellipse { along, across, ahead }
            | Shape::Hexagon { along, across, ahead }
            | Shape::Parabola { along, across, ahead } => {
                let q = rel - self.fwd * ahead;
                // Coordinates (across, along) keep the map orientation-preserving.
                Vec2::new(q.dot(self.stbd) / across, q.dot(self.fwd) / along)
            }
        }
    }

    /// The linear part of [`Oriented::local`], which carries velocities.
    fn local_vel(&self, v: Vec2) -> Vec2 {
        match self.domain {
            Shape::Circle { radius } => v * (1.0 / radius),
            Shape::Ellipse { along, across, .. }
            | Shape::Hexagon { along, across, .. }
            | Shape::Parabola { along, across, .. } => {
                Vec2::new(v.dot(self.stbd) / across, v.dot(self.fwd) / along)
            }
        }
    }

    /// The gauge of a point given in [`Oriented::local`] coordinates.
    fn gauge_local(&self, p: Vec2) -> f64 {
        match self.domain {
            Shape::Circle { .. } | Shape::Ellipse { .. } => p.norm(),
            Shape::Hexagon { .. } => p.east.abs().max(0.5 * p.east.abs() + p.north.abs()),
            Shape::Parabola { .. } => {
                // Inside: v >= -1 (stern line) and v <= 1 - 2 u^2 (the arms);
                // scaling the point by 1/g onto each boundary gives these.
                let (u, v) = (p.east, p.north);
                let arms = 0.5 * (v + (v * v + 8.0 * u * u).sqrt());
                arms.max(-v)
            }
        }
    }

    /// See [`Shape::gauge`].
    pub fn gauge(&self, rel: Vec2) -> f64 {
        self.gauge_local(self.local(rel))
    }

    /// See [`Shape::normalise`].
    pub fn normalise(&self, rel: Vec2) -> Vec2 {
        let p = self.local(rel);
        if self.domain.is_smooth() {
            return p;
        }
        let n = p.norm();
        if n > 0.0 { p * (self.gauge_local(p) / n) } else { p }
    }

    /// See [`Shape::min_on_segment`].
    pub fn min_on_segment(&self, rel0: Vec2, rel1: Vec2) -> (f64, f64) {
        let p0 = self.local(rel0);
        let d = self.local_vel(rel1 - rel0);
        match self.domain {
            Shape::Circle { .. } | Shape::Ellipse { .. } => {
                let c = super::approach::closest_on_segment(0.0, p0, 1.0, p0 + d);
                (c.t, c.distance())
            }
            Shape::Hexagon { .. } => hexagon_min(p0, d, 1.0),
            Shape::Parabola { .. } => self.golden(p0, d, 1.0),
        }
    }

    /// See [`Shape::min_on_ray`].
    pub fn min_on_ray(&self, rel0: Vec2, rel_vel: Vec2) -> (f64, f64) {
        let p0 = self.local(rel0);
        let d = self.local_vel(rel_vel);
        let dn = d.norm();
        match self.domain {
            Shape::Circle { .. } | Shape::Ellipse { .. } => {
                let c = super::approach::closest_on_ray(0.0, p0, d);
                (c.t, c.distance())
            }
            _ if dn == 0.0 => (0.0, self.gauge_local(p0)),
            Shape::Hexagon { .. } => hexagon_min(p0, d, f64::INFINITY),
            Shape::Parabola { .. } => {
                // The unit shape lies in the box |u|, |v| <= 1, so the gauge is
                // at least |p| / sqrt 2 and the minimum cannot lie beyond `end`.
                let g0 = self.gauge_local(p0);
                let end = (std::f64::consts::SQRT_2 * g0 + p0.norm()) / dn;
                self.golden(p0, d, end)
            }
        }
    }

    /// Golden-section search of the convex gauge along p0 + s d, s in [0, end].
    fn golden(&self, p0: Vec2, d: Vec2, end: f64) -> (f64, f64) {
        let f = |s: f64| self.gauge_local(p0 + d * s);
        let k = (5f64.sqrt() - 1.0) / 2.0;
        let (mut a, mut b) = (0.0, end);
        let (mut x1, mut x2) = (b - k * (b - a), a + k * (b - a));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..GOLDEN_STEPS {
            if f1 <= f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - k * (b - a);
                f1 = f(x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + k * (b - a);
                f2 = f(x2);
            }
        }
        // The ends are candidates too: the minimum may sit on either.
        [(0.0, f(0.0)), (end, f(end)), (0.5 * (a + b), f(0.5 * (a + b)))]
            .into_iter()
            .fold((0.0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
    }
}

/// The smallest hexagon gauge `max(|u|, |u|/2 + |v|)` along p0 + s d for s
/// in [0, end]: a maximum of six linear functions, so its minimum lies at
/// s = 0, at `end`, or where two of them cross.
fn hexagon_min(p0: Vec2, d: Vec2, end: f64) -> (f64, f64) {
    // Each piece as (value at s = 0, slope): a u + b v for the six (a, b).
    const PIECES: [(f64, f64); 6] =
        [(1.0, 0.0), (-1.0, 0.0), (0.5, 1.0), (0.5, -1.0), (-0.5, 1.0), (-0.5, -1.0)];
    let lines = PIECES.map(|(a, b)| (a * p0.east + b * p0.north, a * d.east + b * d.north));
    let g = |s: f64| lines.iter().map(|&(c, m)| c + m * s).fold(f64::NEG_INFINITY, f64::max);
    let mut best = (0.0, g(0.0));
    let mut consider = |s: f64| {
        if s > 0.0 && s <= end {
            let v = g(s);
            if v < best.1 {
                best = (s, v);
            }
        }
    };
    if end.is_finite() {
        consider(end);
    }
    for i in 0..6 {
        for j in i + 1..6 {
            let dm = lines[i].1 - lines[j].1;
            if dm != 0.0 {
                consider((lines[j].0 - lines[i].0) / dm);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const EAST: f64 = std::f64::consts::FRAC_PI_2;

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
        let course = EAST;
        assert!((d.normalise(Vec2::new(2500.0, 0.0), course).norm() - 1.0).abs() < 1e-12);
        assert!((d.normalise(Vec2::new(-1500.0, 0.0), course).norm() - 1.0).abs() < 1e-12);
        assert!((d.normalise(Vec2::new(500.0, -1000.0), course).norm() - 1.0).abs() < 1e-12);
        for p in d.outline(Vec2::ZERO, course, 1.0, 36) {
            assert!((d.normalise(p, course).norm() - 1.0).abs() < 1e-9);
        }
    }

    // (shape, relative position for a target heading east, expected gauge)
    fn gauge_cases() -> Vec<(Shape, Vec2, f64)> {
        let h = Shape::Hexagon { along: 2000.0, across: 1000.0, ahead: 500.0 };
        let p = Shape::Parabola { along: 2000.0, across: 1000.0, ahead: 500.0 };
        vec![
            // Hexagon: bow point 2500 m ahead, stern point 1500 m astern,
            // shoulders 1000 m abeam at 1000 m either side of the centre.
            (h, Vec2::new(2500.0, 0.0), 1.0),
            (h, Vec2::new(-1500.0, 0.0), 1.0),
            (h, Vec2::new(1500.0, -1000.0), 1.0),
            (h, Vec2::new(500.0, 1000.0), 1.0),
            (h, Vec2::new(1000.0, 0.0), 0.25),
            (h, Vec2::new(500.0, 2000.0), 2.0),
            // Parabola: vertex 2500 m ahead, stern corners 1500 m astern and
            // 1000 m abeam, stern line between them; the centre is gauge 0.
            (p, Vec2::new(2500.0, 0.0), 1.0),
            (p, Vec2::new(-1500.0, 1000.0), 1.0),
            (p, Vec2::new(-1500.0, 0.0), 1.0),
            (p, Vec2::new(500.0, 0.0), 0.0),
            // Half-way abeam of the centre the arms are at u = 1/sqrt 2.
            (p, Vec2::new(500.0, -1000.0 / 2f64.sqrt()), 1.0),
            (p, Vec2::new(-2500.0, 0.0), 1.5),
        ]
    }

    #[test]
    fn hexagon_and_parabola_gauges() {
        for (d, rel, want) in gauge_cases() {
            let g = d.gauge(rel, EAST);
            assert!((g - want).abs() < 1e-12, "{} at {rel:?}: gauge {g}, want {want}", d.kind());
            assert!((d.normalise(rel, EAST).norm() - want).abs() < 1e-12);
        }
        for d in [gauge_cases()[0].0, gauge_cases()[6].0] {
            for p in d.outline(Vec2::new(10.0, -20.0), 0.7, 1.0, 40) {
                assert!((d.gauge(p - Vec2::new(10.0, -20.0), 0.7) - 1.0).abs() < 1e-9, "{}", d.kind());
            }
        }
    }

    #[test]
    fn minima_along_motions_agree_with_dense_sampling() {
        let shapes = [
            Shape::Circle { radius: 1852.0 },
            Shape::Ellipse { along: 2000.0, across: 1000.0, ahead: 500.0 },
            Shape::Hexagon { along: 2000.0, across: 1000.0, ahead: 500.0 },
            Shape::Parabola { along: 2000.0, across: 1000.0, ahead: 500.0 },
        ];
        let motions = [
            (Vec2::new(-3000.0, 1200.0), Vec2::new(3500.0, -900.0)),
            (Vec2::new(4000.0, 300.0), Vec2::new(-5000.0, 200.0)),
            (Vec2::new(200.0, 2500.0), Vec2::new(2600.0, 2400.0)),
            (Vec2::new(-2500.0, -2500.0), Vec2::new(-2000.0, 1000.0)),
        ];
        for d in shapes {
            for (a, b) in motions {
                let (s, g) = d.min_on_segment(a, b, 0.4);
                let sampled = (0..=20_000)
                    .map(|i| d.gauge(a + (b - a) * (i as f64 / 20_000.0), 0.4))
                    .fold(f64::INFINITY, f64::min);
                assert!(g <= sampled + 1e-12 && sampled - g < 5e-4, "{}: {g} vs {sampled}", d.kind());
                assert!((d.gauge(a + (b - a) * s, 0.4) - g).abs() < 1e-9);
                // The ray through the same motion, sampled far beyond its end. (Kinked
                // minima of the hexagon need the looser sampling bound.)
                let (t, gr) = d.min_on_ray(a, (b - a) * 0.01, 0.4);
                let sampled = (0..=40_000)
                    .map(|i| d.gauge(a + (b - a) * 0.01 * (i as f64 * 0.02), 0.4))
                    .fold(f64::INFINITY, f64::min);
                assert!(gr <= sampled + 1e-12 && sampled - gr < 5e-4, "{} ray: {gr} vs {sampled}", d.kind());
                assert!(t >= 0.0);
            }
        }
    }

    #[test]
    fn envelopes_hold_their_shapes() {
        for shape in
            [gauge_cases()[0].0, gauge_cases()[6].0, Shape::Ellipse { along: 2.0, across: 1.0, ahead: 0.5 }]
        {
            let env = Shape::from(shape.envelope());
            assert!(env.is_smooth());
            let mut touch: f64 = 0.0;
            for p in shape.outline(Vec2::ZERO, 1.1, 1.0, 400) {
                let g = env.gauge(p, 1.1);
                assert!(g <= 1.0 + 1e-9, "{}: boundary point at envelope gauge {g}", shape.kind());
                touch = touch.max(g);
            }
            // Tight: the envelope touches the shape somewhere.
            assert!(touch > 0.97, "{}: {touch}", shape.kind());
        }
        let c = Domain::Circle { radius: 5.0 };
        assert_eq!(Shape::from(c).envelope(), c);
    }

    #[test]
    fn a_still_relative_position_keeps_its_gauge() {
        let d = Shape::Parabola { along: 2000.0, across: 1000.0, ahead: 0.0 };
        let (t, g) = d.min_on_ray(Vec2::new(0.0, 3000.0), Vec2::ZERO, 0.0);
        assert_eq!(t, 0.0);
        assert!((g - d.gauge(Vec2::new(0.0, 3000.0), 0.0)).abs() < 1e-15);
    }
}
