//! Flying a lattice path: its corners become full-rudder turns through the
//! one model, scheduled in whole plan rows so that the plan's rudder column
//! re-integrates to exactly the path flown here.
//!
//! A turn is full rudder toward the new heading for whole rows, one row
//! of partial rudder, full rudder against it for whole rows and one last
//! partial row: the two partial values are solved (Newton) so that the turn
//! ends on the new heading with the rate of turn zero, as the rows will be
//! integrated ([`crate::plan::flown::fly_row`]). Row means of bang-bang
//! switching times would not do: the model is nonlinear in the rate, and
//! the heading errors of many turns add up.
//!
//! The first corner (at the start, if the path leaves psi0 at once, or if
//! own ship is not steady on the first leg's heading, as in the daemon's
//! replans mid-manoeuvre) is turned from t = 0, from own ship's rate of
//! turn, as the lattice's first edge assumed. Every later corner
//! is rounded: the turn starts before the corner (to the nearest row),
//! timed so that the ship comes out of it on the next leg's line. The line
//! the ship actually flies is carried from corner to corner (the next
//! corner is where it meets the next leg), so small offsets do not add up.
//! The last turn ends on psi0 with the rate zero: that is tf. At a reduced
//! speed the plan holds psi0 on to the lattice's terminal node, where the
//! lattice assumed V0 resumes. Knows nothing of targets.

use super::lattice::{Path, Setup};
use super::turn::{self, Turn, TurnTable};
use crate::geo::Vec2;
use crate::model::{RudderArc, ShipParams, ShipState};
use crate::plan::ROW_STEP_S;
use crate::plan::flown::{fly_row, rows_of};
use crate::units::wrap_pi;

/// Heading changes below this are flown straight, radians.
const NO_TURN: f64 = 1e-7;
/// A rate of turn below this is steady, rad/s.
const NO_RATE: f64 = 1e-9;

/// The corners of `path` in the local plane with the heading of the leg
/// that leaves each. The first leg is the first edge's straight part (its
/// turn starts at once), the others run from node to node.
fn corners(setup: &Setup, path: &Path) -> Vec<(Vec2, f64)> {
    let psi0 = setup.problem.course;
    let n = &path.nodes;
    let mut out = Vec::new();
    let mut prev = path.first_heading;
    let start = setup.problem.start;
    let off = wrap_pi(psi0 + prev - start.psi).abs() > NO_TURN || start.r.abs() > NO_RATE;
    if prev != 0.0 || off {
        out.push((setup.to_world(n[0].pos), psi0 + prev));
    }
    for i in 1..n.len().saturating_sub(1) {
        let d = n[i + 1].pos - n[i].pos;
        let h = d.east.atan2(d.north);
        if (h - prev).abs() > 1e-12 {
            out.push((setup.to_world(n[i].pos), psi0 + h));
            prev = h;
        }
    }
    out
}

/// Flies rudder rows from `x` at `speed`.
fn fly_rows(ship: &ShipParams, mut x: ShipState, speed: f64, rows: &[f64]) -> ShipState {
    for &d in rows {
        x = fly_row(ship, x, speed, d, ROW_STEP_S);
    }
    x
}

/// The rows of a turn by `change` radians from the rate of turn `r0`
/// (rad/s; 0: a steady heading), ending steady on the new heading: full
/// rudder rows, a partial row, counter-rudder rows and a partial row, the
/// two partial values solved by Newton from the steady turn's. When a
/// partial value runs into the rudder limit the row counts move by one
/// and the solve starts again. None if no such rows were found.
pub fn turn_rows(table: &TurnTable, change: f64, r0: f64) -> Option<Vec<f64>> {
    let ship = table.ship();
    let dmax = ship.max_rudder;
    // The continuous turn: from the table when steady, else solved from
    // the rate; as a turn to starboard, a turn to port being its mirror.
    let (sign, exact) = if r0.abs() <= NO_RATE {
        (change.signum(), table.exact(change)?)
    } else {
        let t = turn::from_rate(ship, change, r0)?;
        (t.sign, Turn { change: change * t.sign, full: t.full, counter: t.counter, disp: Vec2::ZERO })
    };
    let c = change * sign;
    let r0 = if r0.abs() <= NO_RATE { 0.0 } else { r0 * sign };
    // The continuous bang-bang turn laid on rows: its full-rudder time ends
    // in row n1, its counter-rudder time in row n1 + 1 + n2.
    let dt = ROW_STEP_S;
    let f1 = exact.full / dt - (exact.full / dt).floor();
    let rest = (exact.counter / dt - (1.0 - f1)).max(0.0);
    let mut n1 = (exact.full / dt).floor() as usize;
    let mut n2 = rest.floor() as usize;
    let (mut a, mut b) = (dmax * (2.0 * f1 - 1.0), -dmax * (rest - rest.floor()));
    let build = |n1: usize, n2: usize, a: f64, b: f64| -> Vec<f64> {
        let mut r = vec![dmax; n1];
        r.push(a);
        r.extend(std::iter::repeat_n(-dmax, n2));
        r.push(b);
        r
    };
    for _ in 0..8 {
        // Heading error and rate after the rows (the yaw does not depend on speed).
        let end = |a: f64, b: f64| {
            let x = fly_rows(ship, ShipState { pos: Vec2::ZERO, psi: 0.0, r: r0 }, 1.0, &build(n1, n2, a, b));
            (x.psi - c, x.r)
        };
        for _ in 0..20 {
            let (f, g) = end(a, b);
            if f.abs() < 1e-10 && g.abs() < 1e-12 {
                return Some(build(n1, n2, a, b).into_iter().map(|d| d * sign).collect());
            }
            let h = 1e-6;
            let (fa, ga) = end(a + h, b);
            let (fb, gb) = end(a, b + h);
            let (j11, j12, j21, j22) = ((fa - f) / h, (fb - f) / h, (ga - g) / h, (gb - g) / h);
            let det = j11 * j22 - j12 * j21;
            if det.abs() < 1e-300 {
                break;
            }
            a = (a - (j22 * f - j12 * g) / det).clamp(-dmax, dmax);
            b = (b - (-j21 * f + j11 * g) / det).clamp(-dmax, dmax);
        }
        // A partial row at its limit: one row more or less of full rudder.
        let at = |x: f64, lim: f64| (x - lim).abs() < 1e-9;
        if at(b, -dmax) {
            n2 += 1;
            b = -0.5 * dmax;
        } else if at(b, dmax) && n2 > 0 {
            n2 -= 1;
            b = 0.0;
        } else if at(a, dmax) {
            n1 += 1;
            a = 0.0;
        } else if at(a, -dmax) && n1 > 0 {
            n1 -= 1;
            a = 0.0;
        } else {
            break;
        }
    }
    None
}

/// The rows of a turn from the rate `r0`: solved ones, or else the row
/// means of the exact bang-bang turn from steady (a corner is never
/// skipped; the plan's own flight measures what it does).
fn rows_of_turn(table: &TurnTable, change: f64, r0: f64) -> Option<Vec<f64>> {
    if let Some(r) = turn_rows(table, change, r0) {
        return Some(r);
    }
    let t = table.exact(change)?;
    let d = table.ship().max_rudder * change.signum();
    let arcs = [RudderArc { duration: t.full, rudder: d }, RudderArc { duration: t.counter, rudder: -d }];
    Some(rows_of(&arcs, ROW_STEP_S))
}

/// The rudder rows that fly `path` at the setup's speed (one a row of
/// [`ROW_STEP_S`]) and the state they end in.
pub fn schedule(setup: &Setup, path: &Path) -> (Vec<f64>, ShipState) {
    let problem = setup.problem;
    let ship = setup.table.ship();
    let v = setup.speed;
    let psi0 = problem.course;
    let mut rows: Vec<f64> = Vec::new();
    let mut x = problem.start;
    let legs = corners(setup, path);
    for (i, &(corner, heading)) in legs.iter().enumerate() {
        let change = wrap_pi(heading - x.psi);
        if change.abs() < NO_TURN && x.r.abs() <= NO_RATE {
            continue;
        }
        let Some(turn) = rows_of_turn(setup.table, change, x.r) else { continue };
        // The first edge's turn starts at once (it was aimed by the lattice);
        // every other corner is rounded, starting on the nearest row.
        if i > 0 || path.first_heading == 0.0 {
            let u1 = Vec2::from_heading(x.psi);
            let u2 = Vec2::from_heading(heading);
            let cr = u1.cross(u2);
            if cr.abs() > 1e-12 {
                let c = x.pos + u1 * ((corner - x.pos).cross(u2) / cr);
                let end = fly_rows(ship, ShipState { pos: Vec2::ZERO, ..x }, v, &turn);
                let before = end.pos.cross(u2) / cr;
                // Never on past the corner itself: where the legs are all but
                // parallel (a small change, own ship off the lattice's line
                // after a replan) their meeting point lies far beyond it.
                let hold = (((c - x.pos).dot(u1) - before) / v).min((corner - x.pos).norm() / v);
                let n = (hold / ROW_STEP_S).round().max(0.0) as usize;
                let straight = vec![0.0; n];
                x = fly_rows(ship, x, v, &straight);
                rows.extend(straight);
            }
        }
        x = fly_rows(ship, x, v, &turn);
        rows.extend(turn);
    }
    if v < setup.v0
        && let Some(end) = path.nodes.last()
    {
        // Hold psi0 at the reduced speed to the lattice's terminal node.
        let hold = (setup.to_world(end.pos) - x.pos).dot(Vec2::from_heading(psi0)) / v;
        let straight = vec![0.0; (hold / ROW_STEP_S).round().max(0.0) as usize];
        x = fly_rows(ship, x, v, &straight);
        rows.extend(straight);
    }
    (rows, x)
}

/// The rows that bring own ship from the problem's start straight back to
/// psi0, steady (none if it is steady on psi0 already): the plan when no
/// target needs more, as the maximum principle's leg-less manoeuvre.
pub fn back_to_course(table: &TurnTable, problem: &crate::plan::Problem) -> Vec<f64> {
    let x = problem.start;
    let change = wrap_pi(problem.course - x.psi);
    if change.abs() < NO_TURN && x.r.abs() <= NO_RATE {
        return Vec::new();
    }
    rows_of_turn(table, change, x.r).unwrap_or_default()
}
