//! The shared finish of every planner: a rudder schedule in, a measured
//! [`Plan`] out.
//!
//! The schedule (arcs of held rudder with any switching times) is turned
//! into plan-file rows at a fixed step, each row holding the mean rudder of
//! the schedule over that row (so the rudder's integral, and with it the
//! heading change, is kept). The rows are flown through the one model and
//! every figure is measured on the flown path, with the exact closest
//! approach between rows and on the straight continuation at psi0 and V0
//! after tf.

use super::{Method, Passing, Plan, Problem};
use crate::geo::Vec2;
use crate::model::{RudderArc, Sample, closest_on_ray, closest_on_segment, fly};

/// The step of plan rows, seconds (PROBLEM.md: at most 1 s). Half a second
/// keeps the held-rudder rows within a few metres of the planned path.
pub const ROW_STEP_S: f64 = 0.5;
/// RK4 steps per row when flying the rows.
const SUBSTEPS: usize = 4;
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

/// Flies per-row rudder values from the problem's start state: one sample a
/// row, the last one at tf with the rudder amidships.
pub fn fly_rows(problem: &Problem, speed: f64, rudder: &[f64], step: f64) -> Vec<Sample> {
    let mut rows = Vec::with_capacity(rudder.len() + 1);
    let mut x = problem.start;
    for (i, &d) in rudder.iter().enumerate() {
        rows.push(Sample { t: i as f64 * step, state: x, rudder: d });
        let arc = [RudderArc { duration: step, rudder: d }];
        let flown = fly(&problem.ship, x, speed, &arc, step / SUBSTEPS as f64);
        x = flown.last().map_or(x, |s| s.state);
    }
    rows.push(Sample { t: rudder.len() as f64 * step, state: x, rudder: 0.0 });
    rows
}

/// Measures the closest approach of every target along `rows` (own ship on
/// the chords between rows) and then along the continuation at psi0 and V0.
pub fn passings(problem: &Problem, rows: &[Sample]) -> Vec<Passing> {
    let Some(last) = rows.last() else { return Vec::new() };
    let v_after = Vec2::velocity(problem.speed, problem.course);
    let domain = problem.domain;
    (0..problem.targets.len())
        .map(|j| {
            let tg = problem.targets[j];
            let rel = |s: &Sample| s.state.pos - tg.at(s.t);
            // The domain map is affine, so a straight relative motion stays
            // straight in its unit coordinates: velocities map by its linear part.
            let unit = |r: Vec2| domain.normalise(r, tg.course);
            let unit_vel = |v: Vec2| unit(v) - unit(Vec2::ZERO);
            // Euclidean distance and domain clearance are measured apart: for
            // a circle they agree, for an ellipse they need not.
            let mut best = closest_on_ray(last.t, rel(last), v_after - tg.vel);
            let mut best_unit =
                closest_on_ray(last.t, unit(rel(last)), unit_vel(v_after - tg.vel)).distance();
            for w in rows.windows(2) {
                let (r0, r1) = (rel(&w[0]), rel(&w[1]));
                let c = closest_on_segment(w[0].t, r0, w[1].t, r1);
                if c.distance() < best.distance() {
                    best = c;
                }
                best_unit = best_unit.min(closest_on_segment(w[0].t, unit(r0), w[1].t, unit(r1)).distance());
            }
            let required = problem.required(j);
            let scale = domain.nominal_radius();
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

/// Turns a planner's rudder schedule at `speed` into a measured plan.
pub fn finish(
    problem: &Problem,
    method: Method,
    speed: f64,
    arcs: &[RudderArc],
    diagnostics: serde_json::Map<String, serde_json::Value>,
) -> Plan {
    let rudder = rows_of(arcs, ROW_STEP_S);
    let rows = fly_rows(problem, speed, &rudder, ROW_STEP_S);
    let passings = passings(problem, &rows);
    let end = rows.last().map_or(problem.start, |s| s.state);
    let tf = rows.last().map_or(0.0, |s| s.t);
    let tolerance = FEASIBILITY_TOLERANCE * problem.safe_distance;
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ShipParams, Target};
    use crate::scenario::Mode;

    fn problem(targets: Vec<Target>) -> Problem {
        Problem {
            ship: ShipParams::DEFAULT,
            start: crate::model::ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 },
            speed: 10.0,
            course: 0.0,
            mode: Mode::ReturnToCourse,
            safe_distance: 1852.0,
            domain: crate::model::Domain::Circle { radius: 1852.0 },
            targets,
        }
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
