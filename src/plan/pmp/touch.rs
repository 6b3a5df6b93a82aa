//! Where a flight meets the targets: each target's closest approaches on
//! the manoeuvre and on its straight continuation (the touch points the
//! shooting constrains), the largest shortfall of a flight, and the
//! figures measured on it (path loss, final deviation).

use super::manoeuvre::{Point, domain_map, unit};
use crate::geo::Vec2;
use crate::model::closest_on_ray;
use crate::model::closest_on_segment;
use crate::model::sensitivity::Scalar;
use crate::plan::Problem;

/// Where a constraint is measured: on the manoeuvre, or on the straight
/// continuation at psi0 and V0 after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    Manoeuvre,
    Continuation,
}

/// The closest approach to one target on one part: the constraint
/// `rho >= required` in the domain's unit measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    pub target: usize,
    pub part: Part,
    /// Normalised distance at the closest approach.
    pub rho: f64,
    /// Segment index of the closest approach (the last point for the
    /// continuation).
    pub seg: usize,
    pub t: f64,
}

/// Own ship at `p` relative to target `tg`, in the unit measure of its
/// domain map.
fn relative(map: &(Vec2, Vec2, Vec2), tg: &crate::model::Target, p: &Point<f64>) -> Vec2 {
    let q = tg.at(p.t);
    let (e, n) = unit(map, p.x.east - q.east, p.x.north - q.north);
    Vec2::new(e, n)
}

/// Normalised distance beyond which a touch is not worth locating exactly.
const FAR: f64 = 1.6;

/// Every target's closest approach on both parts, in `f64`.
pub fn touches(problem: &Problem, points: &[Point<f64>]) -> Vec<Touch> {
    let Some(scan) = Scan::new(problem, points) else { return Vec::new() };
    (0..problem.targets.len()).flat_map(|j| scan.target(j)).collect()
}

/// The key of the continuation's touch in [`touch_points`].
pub const CONTINUATION: usize = usize::MAX;

/// How far (normalised) the distance must rise between two local minima
/// for them to be two touch points rather than one: a path that curves
/// around a domain has a local minimum on every chord of the flight, and
/// those are the discretisation's, not the path's. A full-rudder turn's
/// chords (3 s at most, 3 deg/s) lie within 0.6 m of the path at 20 kn
/// (3.3e-4 of a nautical mile). Where two real minima are merged (the
/// distance rising a few metres between them), the one left out of the
/// linearisation is violated by every step along the other's, and the line
/// search fails: so the threshold is just above the chords' error. Where a
/// false pair does stand (a straight leg's decaying rate, in 5 s steps, up
/// to 1.7 m off), it is the same constraint twice, which the step solves
/// (dependent touches are regularised).
pub const PROMINENCE: f64 = 0.0005;

/// Every touch point closer than `limit(j)`: each local minimum of target
/// j's distance along the manoeuvre and its continuation that stands out
/// by `PROMINENCE`, keyed by its place among that target's touches in
/// time (a key that stays while a touch slides along the path), the
/// continuation's keyed [`CONTINUATION`]. A path that rides along a moving
/// domain meets it at several isolated points (a third-order constraint
/// has touch points rather than boundary arcs), and each is a constraint of
/// its own with its own costate jump.
pub fn touch_points(
    problem: &Problem,
    points: &[Point<f64>],
    limit: impl Fn(usize) -> f64,
) -> Vec<(usize, Touch)> {
    let Some(scan) = Scan::new(problem, points) else { return Vec::new() };
    let mut out = Vec::new();
    for j in 0..problem.targets.len() {
        let limit = limit(j);
        let mut minima = Minima::new(j, limit);
        if scan.bound(j) <= limit {
            scan.distances(j, limit, |x2, at| minima.push(x2, at));
        }
        let c = scan.continuation(j);
        minima.push(c.rho * c.rho, Some((Part::Continuation, c.seg, c.t)));
        minima.finish();
        let mut ordinal = 0;
        for touch in minima.found {
            if touch.part == Part::Continuation {
                out.push((CONTINUATION, touch));
            } else {
                out.push((ordinal, touch));
                ordinal += 1;
            }
        }
    }
    out
}

/// Local minima of a sequence of distances that stand out by
/// [`PROMINENCE`] (a descending/ascending state machine). It takes squared
/// distances and takes a square root only where a run turns.
struct Minima {
    target: usize,
    limit2: f64,
    descending: bool,
    low2: f64,
    /// (sqrt(low2) + PROMINENCE)^2, once asked.
    rise2: Option<f64>,
    /// The lowest candidate of the present descent: (part, segment, time).
    pending: Option<(Part, usize, f64)>,
    high2: f64,
    /// (sqrt(high2) - PROMINENCE)^2, once asked.
    fall2: Option<f64>,
    found: Vec<Touch>,
}

impl Minima {
    fn new(target: usize, limit: f64) -> Minima {
        Minima {
            target,
            limit2: limit * limit,
            descending: true,
            low2: f64::INFINITY,
            rise2: None,
            pending: None,
            high2: 0.0,
            fall2: None,
            found: Vec::new(),
        }
    }

    /// The next squared distance `x2`, a candidate touch where `at` is given.
    fn push(&mut self, x2: f64, at: Option<(Part, usize, f64)>) {
        if !self.descending {
            if x2 > self.high2 {
                (self.high2, self.fall2) = (x2, None);
                return;
            }
            let high2 = self.high2;
            let fall2 = *self.fall2.get_or_insert_with(|| {
                let h = high2.sqrt() - PROMINENCE;
                if h > 0.0 { h * h } else { f64::NEG_INFINITY }
            });
            if x2 >= fall2 {
                return;
            }
            (self.descending, self.low2, self.rise2, self.pending) = (true, f64::INFINITY, None, None);
        }
        if at.is_some() && x2 < self.low2 {
            (self.low2, self.rise2, self.pending) = (x2, None, at);
            return;
        }
        let low2 = self.low2;
        let rise2 = *self.rise2.get_or_insert_with(|| {
            let l = low2.sqrt() + PROMINENCE;
            l * l
        });
        if x2 > rise2 {
            self.finish();
            (self.descending, self.high2, self.fall2) = (false, x2, None);
        }
    }

    /// Takes the pending minimum, if it is close enough to count.
    fn finish(&mut self) {
        if let Some((part, seg, t)) = self.pending.take()
            && self.low2 < self.limit2
        {
            self.found.push(Touch { target: self.target, part, rho: self.low2.sqrt(), seg, t });
        }
    }
}

/// The largest shortfall `required[j] - rho` over every touch, visiting the
/// targets in `order` and giving up (returning `None`) as soon as one falls
/// short by more than `cutoff`: screening many candidates needs only to
/// know the ones that can still beat the best so far.
pub fn worst_shortfall(
    problem: &Problem,
    points: &[Point<f64>],
    required: &[f64],
    order: &[usize],
    cutoff: f64,
) -> Option<f64> {
    let Some(scan) = Scan::new(problem, points) else { return Some(f64::NEG_INFINITY) };
    let mut worst = f64::NEG_INFINITY;
    for &j in order {
        for t in scan.target(j) {
            worst = worst.max(required[j] - t.rho);
        }
        if worst > cutoff {
            return None;
        }
    }
    Some(worst)
}

/// One flight's touch scan: the flight and own ship's bounding box over it.
struct Scan<'a> {
    problem: &'a Problem,
    points: &'a [Point<f64>],
    last: Point<f64>,
    lo: Vec2,
    hi: Vec2,
    reach: f64,
    shift: f64,
    /// Runs of segments with own ship's box over each: (first point, last
    /// point, lo, hi).
    chunks: Vec<(usize, usize, Vec2, Vec2)>,
    /// Own ship's velocity on the continuation.
    v_after: Vec2,
}

/// Segments per chunk of a flight when scanning for touches.
const CHUNK_SEGMENTS: usize = 8;

impl<'a> Scan<'a> {
    fn new(problem: &'a Problem, points: &'a [Point<f64>]) -> Option<Scan<'a>> {
        let last = *points.last()?;
        // Own ship's bounding box over the manoeuvre: a target whose own box
        // stays far from it cannot touch there, and is not scanned.
        let empty =
            (Vec2::new(f64::INFINITY, f64::INFINITY), Vec2::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        let grow = |(lo, hi): (Vec2, Vec2), p: &Point<f64>| {
            (
                Vec2::new(lo.east.min(p.x.east), lo.north.min(p.x.north)),
                Vec2::new(hi.east.max(p.x.east), hi.north.max(p.x.north)),
            )
        };
        let mut chunks = Vec::with_capacity(points.len() / CHUNK_SEGMENTS + 1);
        let mut first = 0;
        while first + 1 < points.len() {
            let end = (first + CHUNK_SEGMENTS).min(points.len() - 1);
            let (clo, chi) = points[first..=end].iter().fold(empty, grow);
            chunks.push((first, end, clo, chi));
            first = end;
        }
        // The whole flight's box is its chunks' (one point has no chunk).
        let (lo, hi) = if chunks.is_empty() {
            points.iter().fold(empty, grow)
        } else {
            chunks.iter().fold(empty, |(lo, hi), &(_, _, clo, chi)| {
                (
                    Vec2::new(lo.east.min(clo.east), lo.north.min(clo.north)),
                    Vec2::new(hi.east.max(chi.east), hi.north.max(chi.north)),
                )
            })
        };
        let (reach, shift) = match problem.domain {
            crate::model::Domain::Circle { radius } => (radius, 0.0),
            crate::model::Domain::Ellipse { along, across, ahead } => (along.max(across), ahead.abs()),
        };
        let v_after = Vec2::velocity(problem.speed, problem.course);
        Some(Scan { problem, points, last, lo, hi, reach, shift, chunks, v_after })
    }

    /// A lower bound on target `j`'s normalised distance over the whole
    /// manoeuvre.
    fn bound(&self, j: usize) -> f64 {
        let tg = &self.problem.targets[j];
        (crate::geo::box_gap(self.lo, self.hi, tg.pos, tg.at(self.last.t)) - self.shift) / self.reach
    }

    /// Target `j`'s squared distance along the manoeuvre in time order,
    /// for [`touch_points`]: each point's, and each segment's closest
    /// approach as a candidate touch (own ship's start excepted); a chunk
    /// that cannot come closer than `limit` gives only its lower bound.
    fn distances(&self, j: usize, limit: f64, mut visit: impl FnMut(f64, Option<(Part, usize, f64)>)) {
        let points = self.points;
        let tg = &self.problem.targets[j];
        let map = domain_map(self.problem, j);
        let rel = |p: &Point<f64>| relative(&map, tg, p);
        for &(a, b, clo, chi) in &self.chunks {
            let gap = (crate::geo::box_gap(clo, chi, tg.at(points[a].t), tg.at(points[b].t)) - self.shift)
                / self.reach;
            if gap > limit {
                visit(gap * gap, None);
                continue;
            }
            let mut prev = rel(&points[a]);
            for i in a..b {
                let next = rel(&points[i + 1]);
                let c = closest_on_segment(points[i].t, prev, points[i + 1].t, next);
                visit(prev.norm2(), None);
                let at_start = i == 0 && c.t <= points[i].t;
                visit(c.rel.norm2(), (!at_start).then_some((Part::Manoeuvre, i, c.t)));
                prev = next;
            }
            visit(prev.norm2(), None);
        }
    }

    /// Target `j`'s closest approach on the manoeuvre and on the continuation.
    fn target(&self, j: usize) -> [Touch; 2] {
        let (problem, points, last) = (self.problem, self.points, self.last);
        let tg = &problem.targets[j];
        let map = domain_map(problem, j);
        let rel = |p: &Point<f64>| relative(&map, tg, p);
        let bound = self.bound(j);
        let mut best = (f64::INFINITY, 0usize, 0.0);
        if bound <= FAR {
            let gaps: Vec<f64> = self
                .chunks
                .iter()
                .map(|&(a, b, clo, chi)| {
                    (crate::geo::box_gap(clo, chi, tg.at(points[a].t), tg.at(points[b].t)) - self.shift)
                        / self.reach
                })
                .collect();
            let scan = |k: usize, best: &mut (f64, usize, f64)| {
                let (a, b, _, _) = self.chunks[k];
                let mut prev = rel(&points[a]);
                for i in a..b {
                    let next = rel(&points[i + 1]);
                    let c = closest_on_segment(points[i].t, prev, points[i + 1].t, next);
                    // Own ship's start is data, not a touch: a target inside its
                    // domain at t = 0 is measured by where it comes closest after.
                    let at_start = i == 0 && c.t <= points[i].t;
                    let d2 = c.rel.norm2();
                    if d2 < best.0 && !at_start {
                        *best = (d2, i, c.t);
                    }
                    prev = next;
                }
            };
            // The nearest chunk first, so that the best so far rules out
            // nearly every other; then the rest that could come closer.
            let nearest = (0..gaps.len()).min_by(|&x, &y| gaps[x].total_cmp(&gaps[y]));
            if let Some(k) = nearest {
                scan(k, &mut best);
            }
            for (k, gap) in gaps.iter().enumerate() {
                if Some(k) == nearest || (*gap > 0.0 && gap * gap > best.0) {
                    continue;
                }
                scan(k, &mut best);
            }
        }
        // A lower bound stands in for the distance far beyond any watch.
        // Squared distances were compared; the touch keeps the distance.
        best.0 = if bound > FAR { bound } else { best.0.sqrt() };
        if points.len() == 1 {
            best = (rel(&last).norm(), 0, 0.0);
        }
        [
            Touch { target: j, part: Part::Manoeuvre, rho: best.0, seg: best.1, t: best.2 },
            self.continuation(j),
        ]
    }

    /// Target `j`'s closest approach on the straight continuation at psi0
    /// and V0 after the manoeuvre.
    fn continuation(&self, j: usize) -> Touch {
        let (problem, last) = (self.problem, self.last);
        let tg = &problem.targets[j];
        let map = domain_map(problem, j);
        let w = self.v_after - tg.vel;
        let (we, wn) = unit(&map, w.east, w.north);
        let wv = Vec2::new(we - map.0.east, wn - map.0.north);
        let c = closest_on_ray(last.t, relative(&map, tg, &last), wv);
        Touch { target: j, part: Part::Continuation, rho: c.distance(), seg: self.points.len() - 1, t: c.t }
    }
}

/// The normalised distance of one touch, recomputed in the scalar type on
/// the same segment (so a `Dual` carries the constraint's gradient).
pub fn touch_rho<S: Scalar>(problem: &Problem, points: &[Point<S>], touch: &Touch) -> S {
    let tg = problem.targets[touch.target];
    let map = domain_map(problem, touch.target);
    let rel = |p: &Point<S>| {
        let e = p.x.east - p.t * tg.vel.east + (-tg.pos.east);
        let n = p.x.north - p.t * tg.vel.north + (-tg.pos.north);
        unit(&map, e, n)
    };
    let dot = |a: (S, S), b: (S, S)| a.0 * b.0 + a.1 * b.1;
    let closest = |r0: (S, S), d: (S, S), ray: bool| {
        let dd = dot(d, d).value();
        let s = if dd > 0.0 { -(dot(r0, d)) / dot(d, d) } else { S::constant(0.0) };
        let sv = s.value();
        let s = if sv < 0.0 || (!ray && sv > 1.0) || dd == 0.0 {
            S::constant(if !ray && sv > 1.0 { 1.0 } else { 0.0 })
        } else {
            s
        };
        let q = (r0.0 + d.0 * s, r0.1 + d.1 * s);
        dot(q, q).sqrt()
    };
    match touch.part {
        Part::Manoeuvre => {
            if points.len() < 2 {
                let r = rel(&points[0]);
                return dot(r, r).sqrt();
            }
            let (a, b) = (rel(&points[touch.seg]), rel(&points[touch.seg + 1]));
            closest(a, (b.0 - a.0, b.1 - a.1), false)
        }
        Part::Continuation => {
            let a = rel(&points[points.len() - 1]);
            let w = Vec2::velocity(problem.speed, problem.course) - tg.vel;
            let (we, wn) = unit(&map, S::constant(w.east), S::constant(w.north));
            closest(a, (we + (-map.0.east), wn + (-map.0.north)), true)
        }
    }
}

/// Path loss of a flown schedule, metres: `V0 tf - along-track progress`.
pub fn path_loss<S: Scalar>(problem: &Problem, points: &[Point<S>]) -> S {
    let Some(last) = points.last() else { return S::constant(0.0) };
    let u = problem.course_dir();
    let s = problem.start.pos;
    last.t * problem.speed - ((last.x.east + (-s.east)) * u.east + (last.x.north + (-s.north)) * u.north)
}

/// Cross-track offset at tf, metres, positive to starboard.
pub fn final_deviation<S: Scalar>(problem: &Problem, points: &[Point<S>]) -> S {
    let Some(last) = points.last() else { return S::constant(0.0) };
    let s = problem.start.pos;
    (last.x.east + (-s.east)) * problem.course.cos() - (last.x.north + (-s.north)) * problem.course.sin()
}

/// Whether `problem` asks the plan to end on the route, not only on the
/// course (the one place the search reads the terminal mode).
pub(super) fn to_the_route(problem: &Problem) -> bool {
    problem.mode == crate::plan::TerminalMode::ReturnToRoute
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Target;
    use crate::model::integrate::StateOf;
    use crate::plan::pmp::manoeuvre::{Layout, flight};

    fn problem(targets: Vec<Target>) -> Problem {
        Problem::north_at_10(targets, 1000.0)
    }

    fn point(t: f64, east: f64, north: f64) -> Point<f64> {
        Point { t, x: StateOf { east, north, psi: 0.0, r: 0.0 } }
    }

    /// Two passes of a stationary target are two touch points; a path that
    /// curves around it in many short chords is one.
    #[test]
    fn each_separate_approach_is_a_touch_point() {
        let p = problem(vec![Target::new(1, Vec2::new(0.0, 5000.0), 0.0, 0.0)]);
        // North past the target 900 m off, then back south 1100 m off: the
        // distance rises to 5 km between the two approaches.
        let out_and_back = [
            point(0.0, 900.0, 0.0),
            point(1000.0, 900.0, 10_000.0),
            point(1100.0, 1100.0, 10_000.0),
            point(2100.0, 1100.0, 0.0),
        ];
        let touches: Vec<(usize, Touch)> = touch_points(&p, &out_and_back, |_| 1.2)
            .into_iter()
            .filter(|(_, t)| t.part == Part::Manoeuvre)
            .collect();
        assert_eq!(touches.len(), 2, "{touches:?}");
        assert_eq!((touches[0].0, touches[1].0), (0, 1));
        assert!((touches[0].1.rho - 0.9).abs() < 1e-9 && (touches[0].1.t - 500.0).abs() < 1e-6);
        assert!((touches[1].1.rho - 1.1).abs() < 1e-9 && (touches[1].1.t - 1600.0).abs() < 1e-6);
        // Half way round the target at 1000 m in 3 deg chords (3.4e-4 of the
        // radius inside the circle at their middles, as far as a full-rudder
        // turn's chords at 20 kn lie inside the path): every chord has its
        // own minimum, 1000 cos 1.5 deg, but the path never draws away.
        let around: Vec<Point<f64>> = (0..=60)
            .map(|k| {
                let a = (k as f64 * 3.0).to_radians();
                point(k as f64 * 5.25, -1000.0 * a.cos(), 5000.0 + 1000.0 * a.sin())
            })
            .collect();
        let touches: Vec<(usize, Touch)> = touch_points(&p, &around, |_| 1.2)
            .into_iter()
            .filter(|(_, t)| t.part == Part::Manoeuvre)
            .collect();
        assert_eq!(touches.len(), 1, "{touches:?}");
        assert!((touches[0].1.rho - 1.5f64.to_radians().cos()).abs() < 1e-9);
        // Beyond the limit there is no touch at all.
        assert!(touch_points(&p, &out_and_back, |_| 0.85).is_empty());
    }

    /// The touch scan, which measures the stretch of the flight nearest a
    /// target first and skips the stretches that cannot come closer,
    /// measures what every segment measures: among 40 targets near and
    /// far, circle and ellipse, along a manoeuvre of three legs.
    #[test]
    fn the_touch_scan_measures_what_every_segment_measures() {
        // Strewn along the track, slow, crossing it every way.
        let targets: Vec<Target> = (0..40)
            .map(|i| {
                let side = if i % 2 == 0 { 1.0 } else { -1.0 };
                let pos = Vec2::new(side * (300.0 + 150.0 * (i % 9) as f64), 800.0 + 500.0 * i as f64);
                Target::new(i, pos, 0.5 + (i % 5) as f64, i as f64 * 0.9)
            })
            .collect();
        let layout = Layout::legs(true, 3);
        let z = [0.5, 0.6, 2.0, -0.4, 3.0, 0.2, 4.0];
        for domain in [
            crate::model::Domain::Circle { radius: 1000.0 },
            crate::model::Domain::Ellipse { along: 1500.0, across: 700.0, ahead: 300.0 },
        ] {
            let p = Problem { domain, ..problem(targets.clone()) };
            let (_, pts) = flight(&p, p.speed, &layout, &z[..]);
            assert!(pts.len() > 50, "{} points", pts.len());
            let found = touches(&p, &pts);
            let mut exact = 0;
            for (j, tg) in p.targets.iter().enumerate() {
                let map = domain_map(&p, j);
                let mut best = f64::INFINITY;
                for i in 0..pts.len() - 1 {
                    let (a, b) = (relative(&map, tg, &pts[i]), relative(&map, tg, &pts[i + 1]));
                    let c = closest_on_segment(pts[i].t, a, pts[i + 1].t, b);
                    if !(i == 0 && c.t <= pts[i].t) {
                        best = best.min(c.rel.norm2());
                    }
                }
                let scanned = found.iter().find(|t| t.target == j && t.part == Part::Manoeuvre).unwrap();
                if best.sqrt() <= FAR {
                    assert_eq!(scanned.rho, best.sqrt(), "target {j}");
                    exact += 1;
                } else {
                    // Far beyond any watch: a lower bound stands in.
                    assert!(scanned.rho > FAR && scanned.rho <= best.sqrt(), "target {j}");
                }
            }
            assert!(exact >= 10, "only {exact} targets near the flight");
        }
    }
}
