//! What own ship can turn: bang-bang turns from one steady heading to
//! another (full rudder toward the new heading, then full rudder against it
//! until the rate of turn is zero), and from a rate of turn to a steady
//! heading ([`from_rate`], for replans mid-turn), flown through the one model
//! ([`crate::model::rk4_step`]). The lattice takes from here the heading
//! change reachable within a stage and the shape of every corner; the flying
//! step takes the exact switching times. Knows nothing of targets.
//!
//! The yaw dynamics do not depend on speed, so a turn is computed once at
//! unit speed: its displacement in metres per m/s, and a distance at unit
//! speed is also the time it takes at any speed.

use crate::geo::Vec2;
use crate::model::{ShipParams, ShipState, rk4_step};

/// Integration step of turn shapes, seconds (RK4; far below the model's
/// time constant, so shapes are exact to well under a metre).
const STEP: f64 = 0.05;
/// Spacing of the table in full-rudder time, seconds.
const TABLE_DT: f64 = 0.5;
/// The table ends where a turn reaches this heading change.
const MAX_TABLED: f64 = 150.0 * std::f64::consts::PI / 180.0;
/// Points kept along each tabled turn for drawing its chords.
pub const SHAPE_POINTS: usize = 9;

/// A bang-bang turn to starboard at unit speed (a turn to port is its mirror).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// Heading change, radians (positive).
    pub change: f64,
    /// Seconds at full rudder toward the turn.
    pub full: f64,
    /// Seconds at full rudder against it, until the rate is zero.
    pub counter: f64,
    /// Where the turn ends at unit speed, in the frame of the initial
    /// heading: `east` to starboard, `north` ahead.
    pub disp: Vec2,
}

impl Turn {
    pub fn duration(&self) -> f64 {
        self.full + self.counter
    }

    /// The turn as a rounded corner between two straight legs: how far
    /// before the corner it starts on the incoming leg and how far after it
    /// ends on the outgoing one, at unit speed.
    pub fn corner(&self) -> (f64, f64) {
        corner_of(self.change, self.disp)
    }
}

fn corner_of(change: f64, disp: Vec2) -> (f64, f64) {
    let (s, c) = change.sin_cos();
    if s.abs() < 1e-9 {
        // No turn: the straight displacement is split evenly about the corner.
        return (0.5 * disp.north, 0.5 * disp.north);
    }
    let u1 = Vec2::new(0.0, 1.0);
    let u2 = Vec2::new(s, c);
    let cr = u1.cross(u2);
    (disp.cross(u2) / cr, u1.cross(disp) / cr)
}

/// A turn seen as a rounded corner, at unit speed (distances are seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// Where the turn starts before the corner and ends after it.
    pub before: f64,
    pub after: f64,
    /// How far it cuts inside the corner.
    pub cut: f64,
    /// How long it takes.
    pub duration: f64,
}

impl Corner {
    /// The time the rounded corner saves against the two straight halves
    /// of the corner (never positive).
    pub fn saved(&self) -> f64 {
        (self.duration - self.before - self.after).min(0.0)
    }
}

/// One tabled turn with the shape the lattice needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    pub turn: Turn,
    /// Corner distances before and after (see [`Turn::corner`]).
    pub before: f64,
    pub after: f64,
    /// How far the flown turn cuts inside its corner, at unit speed.
    pub cut: f64,
    /// Points of the turn at equal steps of its duration, unit speed.
    pub shape: [Vec2; SHAPE_POINTS],
}

/// Turns tabled by heading change for one ship: built once per ship.
#[derive(Debug, Clone, PartialEq)]
pub struct TurnTable {
    ship: ShipParams,
    entries: Vec<Entry>,
}

/// Flies full rudder for `full` seconds from steady, then counter rudder
/// until the rate is zero, at unit speed; returns the turn and, when asked,
/// every step point.
fn simulate(ship: &ShipParams, full: f64, mut trace: Option<&mut Vec<(f64, Vec2)>>) -> Turn {
    let delta = ship.max_rudder;
    let mut x = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 };
    let mut t = 0.0;
    if let Some(tr) = trace.as_deref_mut() {
        tr.push((0.0, x.pos));
    }
    let n = (full / STEP).ceil().max(0.0) as usize;
    let dt = if n > 0 { full / n as f64 } else { 0.0 };
    for _ in 0..n {
        x = rk4_step(ship, &x, 1.0, delta, dt);
        t += dt;
        if let Some(tr) = trace.as_deref_mut() {
            tr.push((t, x.pos));
        }
    }
    counter_turn(ship, x, full, t, trace)
}

/// From `x`, reached after `full` seconds of full rudder at time `t`, flies
/// counter rudder until the rate is zero: the turn, and when asked every
/// step point after `x`.
fn counter_turn(
    ship: &ShipParams,
    mut x: ShipState,
    full: f64,
    mut t: f64,
    mut trace: Option<&mut Vec<(f64, Vec2)>>,
) -> Turn {
    let delta = ship.max_rudder;
    let mut counter = 0.0;
    // The rate falls strictly under counter rudder, so it crosses zero once;
    // the crossing is found by bisection within the step that brackets it.
    loop {
        let y = rk4_step(ship, &x, 1.0, -delta, STEP);
        if y.r > 0.0 {
            x = y;
            counter += STEP;
            t += STEP;
            if let Some(tr) = trace.as_deref_mut() {
                tr.push((t, x.pos));
            }
            continue;
        }
        let (mut lo, mut hi) = (0.0, STEP);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if rk4_step(ship, &x, 1.0, -delta, mid).r > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        x = rk4_step(ship, &x, 1.0, -delta, hi);
        counter += hi;
        t += hi;
        if let Some(tr) = trace.as_deref_mut() {
            tr.push((t, x.pos));
        }
        break;
    }
    Turn { change: x.psi, full, counter, disp: x.pos }
}

/// A flown turn and its step points as the lattice tables it.
fn entry(turn: Turn, trace: &[(f64, Vec2)]) -> Entry {
    let (before, after) = turn.corner();
    let corner = Vec2::new(0.0, before);
    let cut = if turn.change > 1e-9 {
        trace.iter().map(|&(_, p)| (p - corner).norm()).fold(f64::INFINITY, f64::min)
    } else {
        0.0
    };
    let dur = turn.duration();
    let shape = std::array::from_fn(|k| {
        let tk = dur * k as f64 / (SHAPE_POINTS - 1) as f64;
        let j = trace.partition_point(|&(t, _)| t < tk).min(trace.len() - 1);
        if j == 0 {
            return trace[0].1;
        }
        let ((t0, p0), (t1, p1)) = (trace[j - 1], trace[j]);
        let w = if t1 > t0 { (tk - t0) / (t1 - t0) } else { 1.0 };
        p0 + (p1 - p0) * w.clamp(0.0, 1.0)
    });
    Entry { turn, before, after, cut, shape }
}

impl TurnTable {
    pub fn new(ship: &ShipParams) -> TurnTable {
        // The full-rudder phase is the same for every tabled turn: it is
        // flown once, and each turn's counter phase from where it stands at
        // that turn's full-rudder time (flying each from rest was quadratic
        // in the table's length, and an eighth of a small crowd's cold plan).
        let steps = (TABLE_DT / STEP).round().max(1.0) as usize;
        let dt = TABLE_DT / steps as f64;
        let mut x = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 };
        let mut t = 0.0;
        // The full-rudder phase's points so far, then one turn's counter
        // phase after them.
        let mut trace = vec![(0.0, x.pos)];
        let mut entries = Vec::new();
        for i in 0.. {
            if i > 0 {
                for _ in 0..steps {
                    x = rk4_step(ship, &x, 1.0, ship.max_rudder, dt);
                    t += dt;
                    trace.push((t, x.pos));
                }
            }
            let full_points = trace.len();
            let turn = counter_turn(ship, x, i as f64 * TABLE_DT, t, Some(&mut trace));
            entries.push(entry(turn, &trace));
            trace.truncate(full_points);
            if turn.change >= MAX_TABLED || i > 4000 {
                break;
            }
        }
        TurnTable { ship: *ship, entries }
    }

    pub fn ship(&self) -> &ShipParams {
        &self.ship
    }

    /// The largest heading change tabled, radians.
    pub fn max_tabled(&self) -> f64 {
        self.entries.last().map_or(0.0, |e| e.turn.change)
    }

    /// The corner of a turn by `change` radians (either sign), interpolated
    /// from the table: what the lattice needs of every transition, cheaply.
    pub fn corner(&self, change: f64) -> Option<Corner> {
        let c = change.abs();
        let j = self.entries.partition_point(|e| e.turn.change < c);
        let e = self.entries.get(j)?;
        let of =
            |e: &Entry| Corner { before: e.before, after: e.after, cut: e.cut, duration: e.turn.duration() };
        if j == 0 {
            return Some(of(e));
        }
        let (a, b) = (of(&self.entries[j - 1]), of(e));
        let w = (c - self.entries[j - 1].turn.change) / (e.turn.change - self.entries[j - 1].turn.change);
        let mix = |x: f64, y: f64| x + (y - x) * w;
        Some(Corner {
            before: mix(a.before, b.before),
            after: mix(a.after, b.after),
            cut: mix(a.cut, b.cut),
            duration: mix(a.duration, b.duration),
        })
    }

    /// The turn by `change` radians (either sign; port turns mirrored),
    /// interpolated from the table: close to, but not exactly, what the
    /// model flies (see [`TurnTable::exact`]). None beyond the table.
    pub fn lookup(&self, change: f64) -> Option<Entry> {
        let c = change.abs();
        let j = self.entries.partition_point(|e| e.turn.change < c);
        if j >= self.entries.len() {
            return None;
        }
        let e = if j == 0 {
            self.entries[0]
        } else {
            let (a, b) = (&self.entries[j - 1], &self.entries[j]);
            let w = (c - a.turn.change) / (b.turn.change - a.turn.change);
            let mix = |x: f64, y: f64| x + (y - x) * w;
            let mixv = |x: Vec2, y: Vec2| x + (y - x) * w;
            Entry {
                turn: Turn {
                    change: c,
                    full: mix(a.turn.full, b.turn.full),
                    counter: mix(a.turn.counter, b.turn.counter),
                    disp: mixv(a.turn.disp, b.turn.disp),
                },
                before: mix(a.before, b.before),
                after: mix(a.after, b.after),
                cut: mix(a.cut, b.cut),
                shape: std::array::from_fn(|k| mixv(a.shape[k], b.shape[k])),
            }
        };
        Some(if change < 0.0 { mirror(e) } else { e })
    }

    /// The largest heading change whose corner starts no more than `before`
    /// ahead of the corner and ends no more than `after` past it (unit-speed
    /// distances, that is seconds): what the ship can turn within a stage.
    pub fn max_change(&self, before: f64, after: f64) -> f64 {
        let fits = |e: &Entry| e.before <= before && e.after <= after;
        let j = self.entries.partition_point(fits);
        if j == 0 {
            return 0.0;
        }
        if j >= self.entries.len() {
            return self.max_tabled();
        }
        // Interpolate to the change where the first limit is reached.
        let (a, b) = (&self.entries[j - 1], &self.entries[j]);
        let w = |lim: f64, x: f64, y: f64| if y > x { ((lim - x) / (y - x)).clamp(0.0, 1.0) } else { 1.0 };
        let w = w(before, a.before, b.before).min(w(after, a.after, b.after));
        a.turn.change + (b.turn.change - a.turn.change) * w
    }

    /// The turn by `change` radians (either sign) exactly as the model flies
    /// it: the full-rudder time solved by regula falsi (Illinois) between
    /// the two tabled turns around it, to 1e-10 rad. None beyond the table.
    pub fn exact(&self, change: f64) -> Option<Turn> {
        let c = change.abs();
        if c < 1e-12 {
            return Some(Turn { change: 0.0, full: 0.0, counter: 0.0, disp: Vec2::ZERO });
        }
        let j = self.entries.partition_point(|e| e.turn.change < c);
        if j >= self.entries.len() {
            return None;
        }
        if (self.entries[j].turn.change - c).abs() < 1e-10 {
            let t = self.entries[j].turn;
            return Some(if change < 0.0 { mirror_turn(t) } else { t });
        }
        let lo = if j == 0 {
            Turn { change: 0.0, full: 0.0, counter: 0.0, disp: Vec2::ZERO }
        } else {
            self.entries[j - 1].turn
        };
        let hi = self.entries[j].turn;
        let (mut a, mut fa) = (lo.full, lo.change - c);
        let (mut b, mut fb) = (hi.full, hi.change - c);
        let mut best = hi;
        let mut side = 0i8;
        for _ in 0..60 {
            let x = if fb != fa { b - fb * (b - a) / (fb - fa) } else { 0.5 * (a + b) };
            let x = if x > a.min(b) && x < a.max(b) { x } else { 0.5 * (a + b) };
            let t = simulate(&self.ship, x, None);
            let fx = t.change - c;
            best = t;
            if fx.abs() < 1e-10 {
                break;
            }
            if (fx < 0.0) == (fa < 0.0) {
                a = x;
                fa = fx;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                b = x;
                fb = fx;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        Some(if change < 0.0 { mirror_turn(best) } else { best })
    }
}

fn mirror_turn(t: Turn) -> Turn {
    Turn { change: -t.change, disp: Vec2::new(-t.disp.east, t.disp.north), ..t }
}

fn mirror(e: Entry) -> Entry {
    Entry { turn: mirror_turn(e.turn), shape: e.shape.map(|p| Vec2::new(-p.east, p.north)), ..e }
}

/// A turn that starts with the rate of turn `r0` (own ship mid-turn, as
/// the daemon replans every cycle): full rudder `sign` (1 starboard, -1
/// port) for `full` seconds, then against it for `counter` seconds, until
/// the rate is zero, changing the heading by the `change` asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateTurn {
    pub sign: f64,
    pub full: f64,
    pub counter: f64,
}

/// Flies rudder `d` from `x` until the rate of turn crosses zero (found
/// by bisection in the last step); the state and the time taken. None if
/// it does not within an hour (it always does: under a rudder the rate
/// tends to that rudder's steady rate, of the other sign).
fn until_rest(ship: &ShipParams, mut x: ShipState, d: f64) -> Option<(ShipState, f64)> {
    let moving = |r: f64| if d < 0.0 { r > 0.0 } else { r < 0.0 };
    let mut t = 0.0;
    while moving(x.r) {
        let y = rk4_step(ship, &x, 1.0, d, STEP);
        if moving(y.r) {
            x = y;
            t += STEP;
            if t > 3600.0 {
                return None;
            }
            continue;
        }
        let (mut lo, mut hi) = (0.0, STEP);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if moving(rk4_step(ship, &x, 1.0, d, mid).r) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        return Some((ShipState { r: 0.0, ..rk4_step(ship, &x, 1.0, d, hi) }, t + hi));
    }
    Some((x, t))
}

/// The bang-bang turn by `change` radians from the rate `r0` (rad/s):
/// toward the side the heading must still go after braking at once, full
/// rudder for the time found by bisection (to 1e-9 s), then against it
/// until the rate is zero. None for a change not reached within an hour.
pub fn from_rate(ship: &ShipParams, change: f64, r0: f64) -> Option<RateTurn> {
    let m = ship.max_rudder;
    let at = ShipState { pos: Vec2::ZERO, psi: 0.0, r: r0 };
    // Braking now (full rudder against the rate) stops the heading here.
    let (stopped, _) = until_rest(ship, at, -m * r0.signum())?;
    let sign = if change >= stopped.psi { 1.0 } else { -1.0 };
    // Solved as a turn to starboard (the model is odd in rate and rudder).
    let (c, r0) = (change * sign, r0 * sign);
    let at = ShipState { r: r0, ..at };
    // The heading at rest and the counter time after `t1` s of full rudder.
    let end = |t1: f64| -> Option<(f64, f64)> {
        let n = (t1 / STEP).ceil().max(0.0) as usize;
        let mut x = at;
        for _ in 0..n {
            x = rk4_step(ship, &x, 1.0, m, t1 / n as f64);
        }
        let (y, counter) = until_rest(ship, x, -m)?;
        Some((y.psi, counter))
    };
    // Full rudder at least until the rate has turned to starboard.
    let (_, mut lo) = until_rest(ship, at, m)?;
    let mut hi = lo + 1.0;
    while end(hi)?.0 < c {
        lo = hi;
        hi = lo + 2.0 * (hi - lo).max(1.0);
        if hi > 3600.0 {
            return None;
        }
    }
    while hi - lo > 1e-9 {
        let mid = 0.5 * (lo + hi);
        if end(mid)?.0 < c {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (_, counter) = end(hi)?;
    Some(RateTurn { sign, full: hi, counter })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{RudderArc, fly};

    #[test]
    fn exact_turns_end_steady_on_the_new_heading() {
        let ship = ShipParams::DEFAULT;
        let table = TurnTable::new(&ship);
        for deg in [0.5, 7.0, 30.0, 63.3, 90.0, -45.0] {
            let want = f64::to_radians(deg);
            let t = table.exact(want).unwrap();
            // Fly the switching times through the model at 7 m/s.
            let d = ship.max_rudder * want.signum();
            let arcs =
                [RudderArc { duration: t.full, rudder: d }, RudderArc { duration: t.counter, rudder: -d }];
            let start = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 };
            let end = fly(&ship, start, 7.0, &arcs, 0.01).last().unwrap().state;
            assert!((end.psi - want).abs() < 1e-6, "{deg}: heading {}", end.psi.to_degrees());
            assert!(end.r.abs() < 1e-6, "{deg}: rate {}", end.r);
            assert!((end.pos - t.disp * 7.0).norm() < 0.05, "{deg}: {:?} vs {:?}", end.pos, t.disp * 7.0);
            // The table's interpolation is close to the exact turn.
            let e = table.lookup(want).unwrap();
            assert!((e.turn.disp - t.disp).norm() < 0.05 && (e.turn.full - t.full).abs() < 0.05, "{deg}");
        }
    }

    #[test]
    fn tabled_turns_are_the_turns_flown_from_rest() {
        // The table flies the full-rudder phase once for all its turns: each
        // must be the turn flown from rest on its own, shape and all.
        let ship = ShipParams::DEFAULT;
        let table = TurnTable::new(&ship);
        assert!(table.max_tabled() >= MAX_TABLED && table.entries.len() > 100);
        for (i, e) in table.entries.iter().enumerate() {
            let mut trace = Vec::new();
            let alone = entry(simulate(&ship, i as f64 * TABLE_DT, Some(&mut trace)), &trace);
            let t = (e.turn, alone.turn);
            assert!(
                (t.0.change - t.1.change).abs() < 1e-9 && (t.0.full - t.1.full).abs() < 1e-12,
                "{i}: {t:?}"
            );
            assert!(
                (t.0.counter - t.1.counter).abs() < 1e-9 && (t.0.disp - t.1.disp).norm() < 1e-9,
                "{i}: {t:?}"
            );
            let (c, a) = ((e.before, e.after, e.cut), (alone.before, alone.after, alone.cut));
            assert!(
                (c.0 - a.0).abs() < 1e-9 && (c.1 - a.1).abs() < 1e-9 && (c.2 - a.2).abs() < 1e-9,
                "{i}: {c:?} {a:?}"
            );
            for (p, q) in e.shape.iter().zip(&alone.shape) {
                assert!((*p - *q).norm() < 1e-9, "{i}: shape {p:?} vs {q:?}");
            }
        }
    }

    #[test]
    fn corners_of_a_circular_arc() {
        // A circle of radius R turning by c: both corner distances R tan(c/2).
        let (r, c) = (100.0, 0.8f64);
        let disp = Vec2::new(r * (1.0 - c.cos()), r * c.sin());
        let (b, a) = corner_of(c, disp);
        assert!((b - r * (c / 2.0).tan()).abs() < 1e-9 && (a - b).abs() < 1e-9);
    }

    #[test]
    fn reachable_change_grows_with_room() {
        let table = TurnTable::new(&ShipParams::DEFAULT);
        let small = table.max_change(10.0, 10.0);
        let large = table.max_change(30.0, 30.0);
        assert!(small > 0.0 && large > small, "{small} {large}");
        // A turn that fits is no larger than the room it was given.
        let e = table.lookup(large).unwrap();
        assert!(e.before <= 30.0 + 1e-6 && e.after <= 30.0 + 1e-6);
        assert!(table.lookup(2.7).is_none() && table.exact(-2.7).is_none());
    }
}
