//! A lattice path read as legs: the guess that dp's global search gives
//! the shooting (where the multi-stage search falls short, and in a cold
//! plan among three targets or more).
//!
//! Bellman's dynamic programming (`crate::plan::dp`) searches a lattice of
//! headings over the whole plane, so it finds threads through a crowd that
//! branching from one or two legs does not reach. Its path is a chain of
//! straight legs joined by turns, which is the maximum principle's form
//! too; read as a [`Layout`] and its `z`, it
//! is one more initial guess, and the shooting then finds the extremal of
//! that structure (the lattice's legs pulled to their touches). Where the
//! solves from it end behind dp's own path, its track is read as straight
//! legs too ([`track_legs_of`]): a lattice path zigzags between its grid's
//! directions.

use super::manoeuvre::{HOLD_UNIT, Layout, STEADY_RATE};
use crate::model::Sample;
use crate::plan::Problem;
use crate::units::wrap_pi;

/// A steady stretch within this of the heading before it goes on with it
/// (the lattice pulled straight wanders by less).
const SAME_HEADING: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Fewest rows a track is read from: a start, a turn and an end.
const FEWEST_ROWS: usize = 3;
/// Two rows closer than this, metres, are one point: no chord between.
const SAME_POINT_M: f64 = 1e-9;
/// On the course within this, a stretch is the return.
const ON_COURSE: f64 = 1.0 * std::f64::consts::PI / 180.0;
/// Seconds of a stretch taken as the turn onto it rather than its hold.
const TURN_S: f64 = 30.0;

/// One leg of the path: its heading off the course (rad) and how long the
/// ship is on it, the turn onto the next included (s).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stretch {
    heading: f64,
    duration: f64,
    /// Whether the ship is steady on it at all (not only turning).
    held: bool,
}

impl Stretch {
    /// The two as one leg, at their time-weighted heading.
    fn joined(self, next: Stretch) -> Stretch {
        let duration = self.duration + next.duration;
        let heading = (self.heading * self.duration + next.heading * next.duration) / duration;
        Stretch { heading, duration, held: self.held || next.held }
    }
}

/// The legs of a path flown in `rows` (from t = 0), at most `most_legs` of
/// them, as a layout and its decision vector: the wait on the present
/// heading first (when own ship is steady), then each steady stretch as a
/// leg, the return to the course left to the layout's closed-form turn.
/// Where there are more stretches than legs, the neighbours nearest in
/// heading (weighted by the shorter's time: what joining them moves the
/// path) are joined first. (Not every pair within a few degrees first, as
/// the lattice's near-equal neighbours look: a few degrees held for 20
/// minutes move the path by hundreds of metres.) None when the path holds
/// the course throughout.
pub fn legs_of(problem: &Problem, rows: &[Sample], most_legs: usize) -> Option<(Layout, Vec<f64>)> {
    let step = match rows {
        [a, b, ..] => b.t - a.t,
        _ => return None,
    };
    if step.is_nan() || step <= 0.0 || most_legs == 0 {
        return None;
    }
    let mut stretches: Vec<Stretch> = Vec::new();
    for row in rows {
        let heading = wrap_pi(row.state.psi - problem.course);
        let steady = row.rudder == 0.0 && row.state.r.abs() < STEADY_RATE;
        match stretches.last_mut() {
            // A turn belongs to the stretch it leaves.
            Some(s) if !steady || (heading - s.heading).abs() < SAME_HEADING => {
                s.duration += step;
                s.held |= steady;
            }
            _ => stretches.push(Stretch { heading, duration: step, held: steady }),
        }
    }
    // A turn from the start where own ship is not steady (a replan's)
    // belongs to the leg it turns onto. (From a steady start, the turn
    // stays the wait's: with the wait at zero and the turn the first leg's,
    // the read starts turning early, where the lattice's path does not.)
    let steady = problem.start.r.abs() <= STEADY_RATE;
    if !steady && stretches.len() > 1 && !stretches[0].held {
        let turn = stretches.remove(0);
        stretches[0].duration += turn.duration;
    }
    // The wait on the present heading, where own ship is steady there.
    let present = wrap_pi(problem.start.psi - problem.course);
    let mut wait = 0.0;
    if steady && stretches.first().is_some_and(|s| (s.heading - present).abs() < SAME_HEADING) {
        wait = stretches.remove(0).duration;
    }
    while stretches.last().is_some_and(|s| s.heading.abs() < ON_COURSE) {
        stretches.pop();
    }
    while stretches.len() > most_legs {
        let cost = |k: usize| {
            let (a, b) = (stretches[k], stretches[k + 1]);
            (a.heading - b.heading).abs() * a.duration.min(b.duration)
        };
        let k = (0..stretches.len() - 1).min_by(|&a, &b| cost(a).total_cmp(&cost(b)))?;
        stretches[k] = stretches[k].joined(stretches.remove(k + 1));
    }
    if stretches.is_empty() {
        return None;
    }
    let layout = Layout::legs(steady, stretches.len());
    let mut z = Vec::with_capacity(layout.len());
    if steady {
        z.push(wait / HOLD_UNIT);
    }
    for s in &stretches {
        z.extend([s.heading, (s.duration - TURN_S).max(0.0) / HOLD_UNIT]);
    }
    Some((layout, z))
}

/// Largest distance (m) of dp's track from the straight legs read off it.
const TRACK_TOLERANCE_M: f64 = 10.0;

/// The track of a path flown in `rows` at `speed` as at most `most_legs`
/// straight legs (Douglas and Peucker's simplification, split where the
/// track strays furthest until it is within 10 m of it): the
/// wait on the present heading first, as [`legs_of`] reads it, then each
/// straight leg at its heading, held as long as the ship takes to cover it.
/// A lattice path zigzags between its grid's directions where the optimum
/// runs straight; read by heading, the zigzag's legs join into headings
/// the track does not go.
pub fn track_legs_of(
    problem: &Problem,
    rows: &[Sample],
    speed: f64,
    most_legs: usize,
) -> Option<(Layout, Vec<f64>)> {
    if rows.len() < FEWEST_ROWS || most_legs == 0 || speed.is_nan() || speed <= 0.0 {
        return None;
    }
    let steady = problem.start.r.abs() <= STEADY_RATE;
    let present = wrap_pi(problem.start.psi - problem.course);
    let heading = |s: &Sample| wrap_pi(s.state.psi - problem.course);
    let at_rest = |s: &Sample| s.rudder == 0.0 && s.state.r.abs() < STEADY_RATE;
    // The wait: steady on the present heading from the start.
    let mut a = 0;
    if steady {
        while a + 1 < rows.len() && at_rest(&rows[a]) && (heading(&rows[a]) - present).abs() < SAME_HEADING {
            a += 1;
        }
    }
    // The return: the last stretch on the course.
    let mut b = rows.len() - 1;
    while b > a && at_rest(&rows[b]) && heading(&rows[b]).abs() < ON_COURSE {
        b -= 1;
    }
    if b <= a + 1 {
        return None;
    }
    let pos = |i: usize| rows[i].state.pos;
    let stray = |i0: usize, i1: usize| -> (f64, usize) {
        let (p0, d) = (pos(i0), pos(i1) - pos(i0));
        let len = d.norm();
        (i0 + 1..i1)
            .map(|i| {
                let q = pos(i) - p0;
                let off = if len > SAME_POINT_M { (q.cross(d) / len).abs() } else { q.norm() };
                (off, i)
            })
            .fold((0.0, i0), |m, x| if x.0 > m.0 { x } else { m })
    };
    let mut cuts = vec![a, b];
    while cuts.len() <= most_legs {
        let (off, at) =
            cuts.windows(2).map(|w| stray(w[0], w[1])).fold((0.0, 0), |m, x| if x.0 > m.0 { x } else { m });
        if off < TRACK_TOLERANCE_M {
            break;
        }
        let k = cuts.partition_point(|&c| c < at);
        cuts.insert(k, at);
    }
    let layout = Layout::legs(steady, cuts.len() - 1);
    let mut z = Vec::with_capacity(layout.len());
    if steady {
        z.push(rows[a].t / HOLD_UNIT);
    }
    for w in cuts.windows(2) {
        let d = pos(w[1]) - pos(w[0]);
        let leg = wrap_pi(d.east.atan2(d.north) - problem.course);
        z.extend([leg, (d.norm() / speed - TURN_S).max(0.0) / HOLD_UNIT]);
    }
    Some((layout, z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::model::ShipState;

    fn problem() -> Problem {
        Problem::north_at_10(Vec::new(), 1000.0)
    }

    /// Rows holding `legs` (heading in degrees off the course 0, seconds)
    /// one after another, each entered by 10 s of rudder.
    fn rows(legs: &[(f64, f64)]) -> Vec<Sample> {
        let mut out = Vec::new();
        let mut t = 0.0;
        for &(deg, secs) in legs {
            let psi = deg.to_radians();
            let mut k = 0.0;
            while k < secs {
                let turning = k < 10.0 && t > 0.0;
                let state = ShipState { pos: Vec2::new(0.0, 0.0), psi, r: if turning { 0.01 } else { 0.0 } };
                out.push(Sample { t, state, rudder: if turning { 0.3 } else { 0.0 } });
                t += 0.5;
                k += 0.5;
            }
        }
        out
    }

    #[test]
    fn each_steady_stretch_is_a_leg_and_the_return_is_dropped() {
        let p = problem();
        let (layout, z) =
            legs_of(&p, &rows(&[(0.0, 60.0), (30.0, 200.0), (-20.0, 330.0), (0.0, 100.0)]), 7).expect("legs");
        assert_eq!(layout, Layout::legs(true, 2));
        // The wait takes the 10 s turn off it; each leg the turn onto the next.
        let want = [0.7, 30f64.to_radians(), 1.7, -20f64.to_radians(), 3.0];
        for (got, want) in z.iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{z:?}");
        }
    }

    #[test]
    fn too_many_legs_join_the_nearest_in_heading_and_time() {
        let p = problem();
        // With room, each stretch is a leg, however near in heading.
        let path =
            rows(&[(0.0, 10.0), (30.0, 100.0), (31.0, 100.0), (10.0, 100.0), (14.0, 100.0), (-40.0, 100.0)]);
        let (layout, _) = legs_of(&p, &path, 7).expect("legs");
        assert_eq!(layout, Layout::legs(true, 5));
        // Three legs: 30 and 31 deg join first, then 10 and 14 deg.
        let (layout, z) = legs_of(&p, &path, 3).expect("legs");
        assert_eq!(layout, Layout::legs(true, 3));
        assert!((z[1].to_degrees() - 30.5).abs() < 1e-6, "{z:?}");
        assert!((z[3].to_degrees() - 12.0).abs() < 1e-6, "{z:?}");
        assert!((z[5].to_degrees() + 40.0).abs() < 1e-6, "{z:?}");
        let (layout, _) = legs_of(&p, &path, 1).expect("legs");
        assert_eq!(layout.legs, 1);
    }

    #[test]
    fn a_turn_from_the_start_belongs_to_the_leg_it_turns_onto() {
        let mut p = problem();
        p.start.r = 0.01;
        // 20 s turning at 5 deg, then 25 deg held 200 s.
        let mut path = rows(&[(5.0, 20.0), (25.0, 200.0)]);
        for row in path.iter_mut().take(40) {
            row.state.r = 0.01;
            row.rudder = 0.3;
        }
        let (layout, z) = legs_of(&p, &path, 7).expect("legs");
        assert_eq!(layout, Layout::legs(false, 1));
        assert!((z[0].to_degrees() - 25.0).abs() < 1e-9, "{z:?}");
        assert!((z[1] - 1.9).abs() < 1e-9, "{z:?}");
    }

    /// Rows flown at `speed` from the origin along `legs` (heading in
    /// degrees off the course 0, seconds), each held at rest, then the
    /// course for 100 s.
    fn track(legs: &[(f64, f64)], speed: f64) -> Vec<Sample> {
        let mut out = Vec::new();
        let (mut t, mut pos) = (0.0, Vec2::new(0.0, 0.0));
        for &(deg, secs) in legs.iter().chain([(0.0, 100.0)].iter()) {
            let psi = f64::to_radians(deg);
            for _ in 0..(secs as usize) {
                out.push(Sample { t, state: ShipState { pos, psi, r: 0.0 }, rudder: 0.0 });
                pos += Vec2::velocity(speed, psi);
                t += 1.0;
            }
        }
        out
    }

    #[test]
    fn a_zigzag_track_is_read_as_the_straight_leg_it_makes_good() {
        let p = problem();
        // 60 s on the course, then 25 and 5 deg by turns, 5 s each, for 100 s:
        // the track strays less than the tolerance from the line it makes
        // good, 15 deg (read by heading, a zigzag of a lattice's unequal
        // stretches joins into other headings).
        let mut legs = vec![(0.0, 60.0)];
        for _ in 0..10 {
            legs.extend([(25.0, 5.0), (5.0, 5.0)]);
        }
        let rows = track(&legs, 10.0);
        let (layout, z) = track_legs_of(&p, &rows, 10.0, 7).expect("legs");
        assert_eq!(layout, Layout::legs(true, 1), "{z:?}");
        assert!((z[0] - 0.6).abs() < 1e-9, "the wait: {z:?}");
        assert!((z[1].to_degrees() - 15.0).abs() < 0.5, "heading {:.2} deg", z[1].to_degrees());
        // Held as long as the ship takes to make the line good, less a turn.
        let made_good = 100.0 * 10.0 * 10f64.to_radians().cos();
        assert!((z[2] * HOLD_UNIT + TURN_S - made_good / 10.0).abs() < 2.0, "{z:?}");
        // A track that bends is split where it strays furthest: at the bend.
        let rows = track(&[(0.0, 60.0), (30.0, 600.0), (-30.0, 600.0)], 10.0);
        let (layout, z) = track_legs_of(&p, &rows, 10.0, 7).expect("legs");
        assert_eq!(layout, Layout::legs(true, 2), "{z:?}");
        assert!((z[1].to_degrees() - 30.0).abs() < 0.5 && (z[3].to_degrees() + 30.0).abs() < 0.5, "{z:?}");
        // On the course throughout: nothing to read.
        assert!(track_legs_of(&p, &track(&[(0.0, 600.0)], 10.0), 10.0, 7).is_none());
    }

    #[test]
    fn a_path_on_the_course_has_no_legs() {
        let p = problem();
        assert!(legs_of(&p, &rows(&[(0.0, 600.0)]), 7).is_none());
        assert!(legs_of(&p, &[], 7).is_none());
    }
}
