//! The shared finish of every planner: a rudder schedule in, a measured
//! [`Plan`] out.
//!
//! The schedule (arcs of held rudder with any switching times) is turned
//! into plan-file rows at a fixed step, each row holding the schedule's
//! rudder, and a row the schedule switches in the rudder that settles own
//! ship on the schedule's heading ([`fly_schedule`]). The rows are flown through the one model and
//! every figure is measured on the flown path, with the exact closest
//! approach between rows and on the straight continuation at psi0 and V0
//! after tf.

use super::{Method, Passing, Plan, Problem};
use crate::geo::Vec2;
use crate::model::{RudderArc, Sample, ShipParams, ShipState, closest_on_ray, closest_on_segment, rk4_step};

/// The step of plan rows, seconds (PROBLEM.md: at most 1 s). Half a second
/// keeps the held-rudder rows within a few metres of the planned path.
pub const ROW_STEP_S: f64 = 0.5;
/// RK4 steps per row when flying the rows: one step of half a second is
/// within 2 mm of finer steps over the paper's plans (RK4's error goes as
/// the fourth power of a step far below the ship's time constant).
const SUBSTEPS: usize = 1;
/// Feasibility tolerance as a fraction of Ds (PROBLEM.md: 0.5 %).
pub const FEASIBILITY_TOLERANCE: f64 = 0.005;

/// The rows of a schedule: mean rudder over each [i, i+1) step.
pub fn rows_of(arcs: &[RudderArc], step: f64) -> Vec<f64> {
    let total: f64 = arcs.iter().map(|a| a.duration.max(0.0)).sum();
    let n = (total / step - 1e-9).ceil().max(0.0) as usize;
    let mut rudder = vec![0.0; n];
    let mut t = 0.0;
    for a in arcs {
        let (t0, t1) = (t, t + a.duration.max(0.0));
        t = t1;
        let (mut i, last) = ((t0 / step) as usize, ((t1 / step).ceil() as usize).min(n));
        while i < last {
            let lo = t0.max(i as f64 * step);
            let hi = t1.min((i + 1) as f64 * step);
            if hi > lo {
                rudder[i] += a.rudder * (hi - lo) / step;
            }
            i += 1;
        }
    }
    rudder
}

/// How far beyond its heading own ship turning at `r` settles with the
/// rudder amidships, signed as `r`: with `T r' = -r - a r|r|`,
/// `dpsi/dr = -T / (1 + a|r|)`, so `(T/a) ln(1 + a|r|)`.
fn settling_turn(ship: &ShipParams, r: f64) -> f64 {
    let (t, a) = (ship.time_constant, ship.nonlinearity);
    let ahead = if a > 1e-9 { t / a * (a * r.abs()).ln_1p() } else { t * r.abs() };
    r.signum() * ahead
}

/// The heading own ship settles on from `x` with the rudder amidships. It
/// does not change while the rudder stays amidships.
pub fn settling_heading(ship: &ShipParams, x: &ShipState) -> f64 {
    x.psi + settling_turn(ship, x.r)
}

/// Heading and rate after `t` seconds amidships from `x`, in closed form
/// (`r = r0 e / (1 + a |r0| (1 - e))`, `e = exp(-t/T)`); the position is
/// left as it was.
fn amidships(ship: &ShipParams, x: ShipState, t: f64) -> ShipState {
    if t <= 0.0 || x.r == 0.0 {
        return x;
    }
    let e = (-t / ship.time_constant).exp();
    let r0 = x.r.abs();
    let r = (r0 * e / (1.0 + ship.nonlinearity * r0 * (1.0 - e))).copysign(x.r);
    ShipState { psi: settling_heading(ship, &x) - settling_turn(ship, r), r, ..x }
}

/// The plan rows of a schedule, flown from `start`: each row holds the
/// schedule's rudder; a row the schedule switches in holds the one rudder
/// that leaves the row's end state settling on the heading the schedule's
/// own flight settles on there ([`settling_heading`]); where the rudder's
/// limit leaves some of that heading to gain, the next row gains it.
///
/// Why not the mean rudder there: the turn rate's damping is nonlinear, so
/// a mean over a switch turns own ship by about 1e-3 rad more or less than
/// the switch does, and on a leg of a thousand seconds that is metres off
/// the planned track for each switch. The settling heading is the one
/// figure that the legs after the row inherit; matched, the rows' legs lie
/// on the schedule's (to RK4's error), and the rudder's integral moves by a
/// fraction of a degree-second (0.2 on a typical turn). A schedule that
/// switches only between rows (dp's) is flown as it is.
pub fn fly_schedule(
    ship: &ShipParams,
    start: ShipState,
    speed: f64,
    arcs: &[RudderArc],
    step: f64,
) -> Vec<Sample> {
    let mut rudder = rows_of(arcs, step);
    let mut rows = Vec::with_capacity(rudder.len() + 1);
    // The schedule's own heading and rate, piece by piece within each row;
    // its time amidships is flown in closed form when a rudder piece
    // follows (the settling heading does not need it).
    let (mut exact, mut idle) = (start, 0.0);
    let mut x = start;
    let (mut k, mut t_in_arc) = (0usize, 0.0f64);
    let mut carry = false;
    for (i, row) in rudder.iter_mut().enumerate() {
        let row_end = (i + 1) as f64 * step;
        let mut t = i as f64 * step;
        let mut switched = false;
        let mut first_rudder = None;
        while t < row_end - 1e-12 && k < arcs.len() {
            let left = arcs[k].duration.max(0.0) - t_in_arc;
            let piece = left.min(row_end - t);
            if piece > 1e-12 {
                let d = arcs[k].rudder;
                if d == 0.0 {
                    idle += piece;
                } else {
                    exact = rk4_step(ship, &amidships(ship, exact, idle), speed, d, piece);
                    idle = 0.0;
                }
                match first_rudder {
                    None => first_rudder = Some(d),
                    Some(f) if f != d => switched = true,
                    _ => {}
                }
            }
            t += piece;
            t_in_arc += piece;
            if t_in_arc >= arcs[k].duration.max(0.0) - 1e-12 {
                k += 1;
                t_in_arc = 0.0;
            }
        }
        if t < row_end - 1e-12 {
            // The schedule ended inside this row: amidships for the rest.
            idle += row_end - t;
            switched |= first_rudder.is_some_and(|d| d != 0.0);
        }
        if switched || carry {
            let target = settling_heading(ship, &exact);
            let miss = |d: f64| settling_heading(ship, &fly_row(ship, x, speed, d, step)) - target;
            let limit = ship.max_rudder;
            let mut d = *row;
            for _ in 0..4 {
                let f = miss(d);
                let h = 1e-6;
                let slope = (miss(d + h) - f) / h;
                // (A flat or non-finite slope: the row keeps its mean.)
                if !f.is_finite() || !slope.is_finite() || slope.abs() <= 1e-12 || f.abs() < 1e-13 {
                    break;
                }
                d = (d - f / slope).clamp(-limit, limit);
            }
            *row = d;
            // At the rudder's limit short of the heading: the next row
            // makes up the rest.
            carry = miss(d).abs() > 1e-9;
        }
        rows.push(Sample { t: i as f64 * step, state: x, rudder: *row });
        x = fly_row(ship, x, speed, *row, step);
    }
    rows.push(Sample { t: rudder.len() as f64 * step, state: x, rudder: 0.0 });
    rows
}

/// Flies per-row rudder values from the problem's start state: one sample a
/// row, the last one at tf with the rudder amidships.
pub fn fly_rows(problem: &Problem, speed: f64, rudder: &[f64], step: f64) -> Vec<Sample> {
    let mut rows = Vec::with_capacity(rudder.len() + 1);
    let mut x = problem.start;
    for (i, &d) in rudder.iter().enumerate() {
        rows.push(Sample { t: i as f64 * step, state: x, rudder: d });
        x = fly_row(&problem.ship, x, speed, d, step);
    }
    rows.push(Sample { t: rudder.len() as f64 * step, state: x, rudder: 0.0 });
    rows
}

/// Flies one row of `step` seconds at `rudder` from `x`: exactly the
/// integration every plan row gets (for planners that schedule in rows).
pub fn fly_row(ship: &ShipParams, x: ShipState, speed: f64, rudder: f64, step: f64) -> ShipState {
    // The steps `model::fly` would take for this one arc, without its Vec.
    let dt = step / SUBSTEPS as f64;
    (0..SUBSTEPS).fold(x, |x, _| rk4_step(ship, &x, speed, rudder, dt))
}

/// Measures the closest approach of every target along `rows` (own ship on
/// the chords between rows) and then along the continuation at psi0 and V0.
pub fn passings(problem: &Problem, rows: &[Sample]) -> Vec<Passing> {
    let Some(last) = rows.last() else { return Vec::new() };
    let v_after = Vec2::velocity(problem.speed, problem.course);
    let shape = problem.shape;
    let chunks = Chunk::all(rows);
    let reach = shape.bounding_radius();
    (0..problem.targets.len())
        .map(|j| {
            let tg = problem.targets[j];
            let rel = |s: &Sample| s.state.pos - tg.at(s.t);
            // Euclidean distance and domain clearance are measured apart: for
            // a circle they agree, for other shapes they need not. The
            // domain's gauge is minimised exactly along each straight stretch
            // of relative motion (see model::domain).
            let v_rel_after = v_after - tg.vel;
            let oriented = shape.oriented(tg.course);
            let mut best = closest_on_ray(last.t, rel(last), v_rel_after);
            let mut best_unit = oriented.min_on_ray(rel(last), v_rel_after).1;
            let gaps: Vec<f64> = chunks.iter().map(|c| c.gap(tg.at(c.t0), tg.at(c.t1))).collect();
            let scan = |chunk: &Chunk, best: &mut crate::model::Closest, best_unit: &mut f64| {
                for w in rows[chunk.first..=chunk.last].windows(2) {
                    let (r0, r1) = (rel(&w[0]), rel(&w[1]));
                    let c = closest_on_segment(w[0].t, r0, w[1].t, r1);
                    if c.distance() < best.distance() {
                        *best = c;
                    }
                    *best_unit = best_unit.min(oriented.min_on_segment(r0, r1).1);
                }
            };
            // The nearest stretch first, so that the best so far rules out
            // nearly every other.
            let nearest = (0..gaps.len()).min_by(|&x, &y| gaps[x].total_cmp(&gaps[y]));
            if let Some(k) = nearest {
                scan(&chunks[k], &mut best, &mut best_unit);
            }
            for (k, chunk) in chunks.iter().enumerate() {
                // A stretch of rows that cannot come closer than the best so
                // far, by either measure, is skipped (the gauge is at least
                // the distance over the domain's bounding radius).
                let gap = gaps[k];
                if Some(k) == nearest || (gap > best.distance() && gap / reach > best_unit) {
                    continue;
                }
                scan(chunk, &mut best, &mut best_unit);
            }
            let required = problem.required(j);
            let scale = shape.nominal_radius();
            Passing {
                target_id: tg.id,
                min_distance: best.distance(),
                at: best.t,
                required: required * scale,
                margin: (best_unit - required) * scale,
            }
        })
        .collect()
}

/// A run of consecutive rows with own ship's bounding box over it.
struct Chunk {
    first: usize,
    last: usize,
    t0: f64,
    t1: f64,
    lo: Vec2,
    hi: Vec2,
}

/// Rows per chunk when measuring passings.
const CHUNK_ROWS: usize = 32;

impl Chunk {
    fn all(rows: &[Sample]) -> Vec<Chunk> {
        let mut out = Vec::new();
        let mut first = 0;
        while first + 1 < rows.len() {
            let last = (first + CHUNK_ROWS).min(rows.len() - 1);
            let (mut lo, mut hi) = (rows[first].state.pos, rows[first].state.pos);
            for r in &rows[first..=last] {
                lo = Vec2::new(lo.east.min(r.state.pos.east), lo.north.min(r.state.pos.north));
                hi = Vec2::new(hi.east.max(r.state.pos.east), hi.north.max(r.state.pos.north));
            }
            out.push(Chunk { first, last, t0: rows[first].t, t1: rows[last].t, lo, hi });
            first = last;
        }
        out
    }

    /// A lower bound on the distance from own ship in this chunk to a
    /// target moving straight from `a` (at `t0`) to `b` (at `t1`).
    fn gap(&self, a: Vec2, b: Vec2) -> f64 {
        crate::geo::box_gap(self.lo, self.hi, a, b)
    }
}

/// Turns a planner's rudder schedule at `speed` into a measured plan.
pub fn finish(
    problem: &Problem,
    method: Method,
    speed: f64,
    arcs: &[RudderArc],
    diagnostics: crate::plan::diagnostics::Diagnostics,
) -> Plan {
    let rows = fly_schedule(&problem.ship, problem.start, speed, arcs, ROW_STEP_S);
    let passings = passings(problem, &rows);
    let end = rows.last().map_or(problem.start, |s| s.state);
    let tf = rows.last().map_or(0.0, |s| s.t);
    let tolerance = FEASIBILITY_TOLERANCE * problem.safe_distance;
    let colregs = problem
        .rules
        .as_ref()
        .map_or_else(Vec::new, |r| crate::plan::colregs::judge::judge(problem, r, &rows, speed));
    Plan {
        method,
        feasible: passings.iter().all(|p| p.margin >= -tolerance),
        speed,
        return_time: tf,
        path_loss: problem.speed * tf - problem.along_track(end.pos),
        final_deviation: problem.cross_track(end.pos),
        passings,
        rows,
        diagnostics,
        solve_ms: 0.0,
        colregs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Target;

    fn problem(targets: Vec<Target>) -> Problem {
        Problem::north_at_10(targets, 1852.0)
    }

    #[test]
    fn row_means_keep_the_rudder_integral() {
        let arcs = [
            RudderArc { duration: 2.5, rudder: 0.6 },
            RudderArc { duration: 1.25, rudder: -0.6 },
            RudderArc { duration: 3.0, rudder: 0.0 },
        ];
        let rows = rows_of(&arcs, 1.0);
        assert_eq!(rows.len(), 7);
        let integral: f64 = rows.iter().sum();
        assert!((integral - (2.5 - 1.25) * 0.6).abs() < 1e-12);
        assert!((rows[2] - 0.0).abs() < 1e-12 && (rows[3] - -0.45).abs() < 1e-12);
    }

    /// A turn whose switches fall inside rows: a port turn, the
    /// counter-rudder, then a long leg, flown finely (rows of a millisecond,
    /// within micro-radians of the switches themselves).
    fn turn_between_rows() -> (ShipParams, ShipState, Vec<RudderArc>, ShipState) {
        let ship = ShipParams::DEFAULT;
        let start = ShipState { pos: Vec2::ZERO, psi: 0.3, r: 0.0 };
        let d = ship.max_rudder;
        let arcs = vec![
            RudderArc { duration: 0.3, rudder: 0.0 },
            RudderArc { duration: 8.78, rudder: -d },
            RudderArc { duration: 4.22, rudder: d },
            RudderArc { duration: 1200.2, rudder: 0.0 },
        ];
        let fine = rows_of(&arcs, 1e-3);
        let end = fine.iter().fold(start, |x, &dr| fly_row(&ship, x, 6.0, dr, 1e-3));
        (ship, start, arcs, end)
    }

    #[test]
    fn matched_rows_settle_on_the_heading_the_schedule_settles_on() {
        let (ship, start, arcs, fine) = turn_between_rows();
        let fly = |rows: &[f64]| rows.iter().fold(start, |x, &d| fly_row(&ship, x, 6.0, d, ROW_STEP_S));
        let flown = fly_schedule(&ship, start, 6.0, &arcs, ROW_STEP_S);
        let matched: Vec<f64> = flown[..flown.len() - 1].iter().map(|s| s.rudder).collect();
        let mean = rows_of(&arcs, ROW_STEP_S);
        assert_eq!(flown.last().map(|s| s.state), Some(fly(&matched)));
        assert_eq!(matched.len(), mean.len());
        let (m, a) = (fly(&matched), fly(&mean));
        // The mean over a switch misses by about 1e-3 rad: 7 m across
        // the leg's 1200 s. Matched, the leg lies on the schedule's.
        assert!((a.psi - fine.psi).abs() > 3e-4, "mean rows miss by {}", a.psi - fine.psi);
        assert!((m.psi - fine.psi).abs() < 2e-5, "matched rows miss by {}", m.psi - fine.psi);
        assert!((m.pos - fine.pos).norm() < 0.5, "{:?} {:?}", m.pos, fine.pos);
        assert!((a.pos - fine.pos).norm() > 3.0, "{:?} {:?}", a.pos, fine.pos);
        // Only the rows around the switches change, within the rudder's
        // limit, and the rudder's integral moves by under half a deg s.
        let changed: Vec<usize> = (0..mean.len()).filter(|&i| matched[i] != mean[i]).collect();
        assert!(!changed.is_empty() && changed.len() <= 6, "{changed:?}");
        assert!(matched.iter().all(|d| d.abs() <= ship.max_rudder));
        let (im, ia): (f64, f64) = (matched.iter().sum(), mean.iter().sum());
        assert!(((im - ia) * ROW_STEP_S).abs() < 0.5f64.to_radians(), "{}", (im - ia) * ROW_STEP_S);
    }

    /// A schedule that switches only at row boundaries (dp's) is its rows.
    #[test]
    fn a_schedule_in_whole_rows_keeps_its_rows() {
        let ship = ShipParams::DEFAULT;
        let start = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.01 };
        let rows: Vec<f64> = (0..400).map(|i| [0.0, 0.61, -0.61, 0.2, 0.0][(i / 37) % 5]).collect();
        let arcs: Vec<RudderArc> =
            rows.iter().map(|&rudder| RudderArc { duration: ROW_STEP_S, rudder }).collect();
        let flown = fly_schedule(&ship, start, 7.0, &arcs, ROW_STEP_S);
        let direct = fly_rows(&Problem { start, ..problem(Vec::new()) }, 7.0, &rows, ROW_STEP_S);
        assert_eq!(flown, direct);
    }

    #[test]
    fn the_settling_heading_is_where_the_heading_settles() {
        let ship = ShipParams::DEFAULT;
        for r in [0.04, -0.02, 0.0] {
            let x0 = ShipState { pos: Vec2::ZERO, psi: 1.0, r };
            let settled = (0..200_000).fold(x0, |x, _| fly_row(&ship, x, 5.0, 0.0, 0.01));
            assert!((settled.psi - settling_heading(&ship, &x0)).abs() < 1e-6, "{r}: {}", settled.psi);
            assert!((settling_heading(&ship, &settled) - settling_heading(&ship, &x0)).abs() < 1e-6);
        }
    }

    #[test]
    fn skipping_far_stretches_measures_what_every_row_measures() {
        // A long turning path among targets near and far, circle and ellipse.
        let targets: Vec<Target> = (0..40)
            .map(|i| {
                let a = i as f64 * 0.7;
                let d = 2000.0 + 900.0 * i as f64;
                Target::new(i, Vec2::new(d * a.sin(), d * a.cos()), 3.0 + (i % 7) as f64, a * 1.3)
            })
            .collect();
        let mut p = problem(targets);
        let rudder: Vec<f64> = (0..3000).map(|i| 0.3 * ((i as f64) / 300.0).sin()).collect();
        for shape in [
            crate::model::Shape::Circle { radius: 1852.0 },
            crate::model::Shape::Ellipse { along: 2500.0, across: 1200.0, ahead: 400.0 },
        ] {
            p.shape = shape;
            let rows = fly_rows(&p, 8.0, &rudder, ROW_STEP_S);
            let measured = passings(&p, &rows);
            for (j, pass) in measured.iter().enumerate() {
                let tg = p.targets[j];
                let oriented = shape.oriented(tg.course);
                let (mut d, mut u) = (f64::INFINITY, f64::INFINITY);
                let last = rows.last().unwrap();
                let rel = |s: &Sample| s.state.pos - tg.at(s.t);
                let v = Vec2::velocity(p.speed, p.course) - tg.vel;
                d = d.min(closest_on_ray(last.t, rel(last), v).distance());
                u = u.min(oriented.min_on_ray(rel(last), v).1);
                for w in rows.windows(2) {
                    d = d.min(closest_on_segment(w[0].t, rel(&w[0]), w[1].t, rel(&w[1])).distance());
                    u = u.min(oriented.min_on_segment(rel(&w[0]), rel(&w[1])).1);
                }
                let scale = shape.nominal_radius();
                assert_eq!(pass.min_distance, d, "target {j}");
                assert_eq!(pass.margin, (u - p.required(j)) * scale, "target {j}");
            }
        }
    }

    #[test]
    fn holding_course_measures_the_straight_cpa() {
        // A target crossing 1000 m ahead of the track: CPA found on the ray.
        let p = problem(vec![Target::new(7, Vec2::new(-5000.0, 6000.0), 10.0, std::f64::consts::FRAC_PI_2)]);
        let plan = finish(&p, Method::Hold, 10.0, &[], Default::default());
        assert_eq!(plan.rows.len(), 1);
        assert_eq!(plan.path_loss, 0.0);
        let pass = plan.passings[0];
        // Relative motion (-10, 10) m/s from (5000, -6000): CPA 1000/sqrt2 m.
        assert!((pass.min_distance - 1000.0 / 2f64.sqrt()).abs() < 1e-6, "{pass:?}");
        assert!(!plan.feasible);
    }
}
