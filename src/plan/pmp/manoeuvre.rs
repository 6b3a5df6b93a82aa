//! The extremal's arc structure and its evaluation.
//!
//! By the maximum principle (PROBLEM.md) an optimal path is a chain of
//! straight legs (singular arcs) joined by full-rudder turns, the headings
//! changing where the path meets a moving domain. A [`Layout`] fixes that
//! structure: an optional initial hold, then `legs` legs, each a turn to an
//! alteration from the original course and a hold on it, then the turn back
//! to the original course. The decision vector `z` holds the alterations
//! (radians) and the holds (in [`HOLD_UNIT`] seconds); the switching times
//! of every turn follow from it in closed form ([`super::turn`]), so the
//! terminal conditions psi(tf) = psi0 and r(tf) = 0 hold by construction.
//!
//! Evaluation flies the schedule through the model's RK4 over any
//! [`Scalar`]: in `f64` to measure every target, in `Dual` to get the exact
//! sensitivities of the few constraints that matter.

pub use super::layout::{Layout, MAX_RIDES, Ride, Rides, reflected};
use super::turn::turn;
use crate::geo::Vec2;
use crate::model::RudderArc;
use crate::model::integrate::{StateOf, rk4_held, sin_cos_on};
use crate::model::sensitivity::Scalar;
use crate::plan::Problem;
use crate::units::wrap_pi;
pub use ride::RIDE_PIECE_S;
use ride::{RideLaw, ride_pieces};

/// Seconds in one unit of a hold variable (keeps `z` well scaled).
pub const HOLD_UNIT: f64 = 100.0;
/// RK4 steps per full-rudder arc (fixed for all but long arcs, so the path
/// is smooth in `z`), and the longest step on a long one.
const TURN_STEPS: usize = 6;
const MAX_TURN_STEP_S: f64 = 3.0;
/// Arcs of one leg in a schedule: the turn's two full-rudder arcs and the
/// hold.
const ARCS_PER_LEG: usize = 3;
/// Within this of the course, rad, own ship needs no turn back to it.
const ON_THE_COURSE: f64 = 1e-9;
/// RK4 steps of one arc at most (a bound on a wild guess's arcs), and the
/// longest step on a straight leg that starts with a small rate, s: short
/// against T, so RK4 stays stable.
const MAX_ARC_STEPS: usize = 1000;
const DRIFT_STEP_S: f64 = 5.0;
/// Below this rate of turn (rad/s) own ship counts as steady at t = 0.
pub const STEADY_RATE: f64 = 1e-4;
/// Off the course by more than this (rad), a steady own ship is on a leg
/// of its own.
pub const OFF_COURSE: f64 = 1.0 * std::f64::consts::PI / 180.0;

/// One arc of the schedule: the rudder held (radians) for a duration.
#[derive(Debug, Clone, Copy)]
pub struct Arc<S> {
    pub rudder: f64,
    pub duration: S,
    /// A straight leg (singular arc) rather than a full-rudder arc.
    pub straight: bool,
    /// The arc ends a turn: the closed form puts the rate at zero here, and
    /// the flight takes that exactly rather than RK4's 1e-12 remainder.
    pub ends_at_rest: bool,
    /// A piece of a boundary arc (its rudder the law's, held over the piece).
    pub ride: bool,
}

/// The schedule of arcs for decision vector `z` (of a layout without a
/// boundary arc: one with is scheduled as it is flown, by [`flight`]).
pub fn arcs<S: Scalar>(problem: &Problem, layout: &Layout, z: &[S]) -> Vec<Arc<S>> {
    first_legs(problem, layout, z, layout.legs, Some(layout.legs > 0))
}

/// The initial hold and the first `count` legs of `layout` from own ship's
/// start, then (`back`, as [`push_legs`] takes it) the turn to the course.
fn first_legs<S: Scalar>(
    problem: &Problem,
    layout: &Layout,
    z: &[S],
    count: usize,
    back: Option<bool>,
) -> Vec<Arc<S>> {
    let mut out = Vec::with_capacity(ARCS_PER_LEG * layout.legs + 8);
    if let Some(i) = layout.initial_hold_index() {
        out.push(hold(z[i]));
    }
    let legs = (0..count).map(|k| layout.leg(z, k));
    let (psi, r) = (S::constant(problem.start.psi), S::constant(problem.start.r));
    push_legs(problem, &mut out, psi, r, legs, back);
    out
}

fn hold<S: Scalar>(z: S) -> Arc<S> {
    Arc { rudder: 0.0, duration: z * HOLD_UNIT, straight: true, ends_at_rest: false, ride: false }
}

/// Pushes each leg of `legs` (alteration, hold) from `heading` and `rate`:
/// a turn onto it and its hold; then, with `back`, the turn back to the
/// course (`Some(true)`: always; `Some(false)`: only when own ship is still
/// turning or off the course).
fn push_legs<S: Scalar>(
    problem: &Problem,
    out: &mut Vec<Arc<S>>,
    mut heading: S,
    mut rate: S,
    legs: impl Iterator<Item = (S, S)>,
    back: Option<bool>,
) {
    let p = &problem.ship;
    let push_turn = |out: &mut Vec<Arc<S>>, heading: S, rate: S, target: S| {
        // The short way round: headings are not wrapped, changes are.
        let raw = target - heading;
        // Half a circle: the way `raw` goes (wrapped, both ways read +pi,
        // and a plan mirrored about its course turned the other way round:
        // route mode's first guesses cross back through 180 deg at 90).
        let mut short_way = wrap_pi(raw.value());
        if short_way == std::f64::consts::PI {
            short_way = short_way.copysign(raw.value());
        }
        let change = raw + (short_way - raw.value());
        let t = turn(p, rate, change);
        out.push(Arc {
            rudder: t.sign * p.max_rudder,
            duration: t.first,
            straight: false,
            ends_at_rest: false,
            ride: false,
        });
        out.push(Arc {
            rudder: -t.sign * p.max_rudder,
            duration: t.second,
            straight: false,
            ends_at_rest: true,
            ride: false,
        });
    };
    for (alteration, h) in legs {
        let target = alteration + problem.course;
        push_turn(out, heading, rate, target);
        out.push(hold(h));
        heading = target;
        rate = S::constant(0.0);
    }
    let Some(always) = back else { return };
    if always
        || rate.value().abs() > STEADY_RATE
        || wrap_pi(heading.value() - problem.course).abs() > ON_THE_COURSE
    {
        push_turn(out, heading, rate, S::constant(problem.course));
    }
}

/// Schedules and flies the manoeuvre of `layout` and `z` at `speed`: the
/// arcs and every RK4 step point from t = 0. A boundary arc is flown under
/// its control law (`ride::RideLaw`, taken at the start of each piece and
/// held over it, so over `Dual` the legs after it carry how the ride moves
/// them) and recorded as those pieces; the legs after it are scheduled
/// from the state where it ends.
pub fn flight<S: Scalar>(
    problem: &Problem,
    speed: f64,
    layout: &Layout,
    z: &[S],
) -> (Vec<Arc<S>>, Vec<Point<S>>) {
    flight_in(problem, speed, layout, z, RIDE_PIECE_S)
}

/// [`flight`] with a boundary arc flown in pieces of at most `piece_s`: a
/// plan's rows take the law's rudder every row ([`crate::plan::ROW_STEP_S`]),
/// so that the rudder held over each follows the law as the search flew it.
pub fn flight_in<S: Scalar>(
    problem: &Problem,
    speed: f64,
    layout: &Layout,
    z: &[S],
    piece_s: f64,
) -> (Vec<Arc<S>>, Vec<Point<S>>) {
    flight_with_head(problem, speed, layout, (z, |s| s), z, piece_s)
}

/// [`flight_in`] with its head flown over another scalar: the head (the
/// legs before the first boundary arc, and that arc but its last piece)
/// moves with no unknown of a later part, so over `Dual` it carries only
/// zeros for those, and over a `Dual` of the head's unknowns alone it
/// costs a fraction (a plan that rides a domain early spends most of its
/// flight there). `head` is those unknowns (as `z`'s first) and how one of
/// them widens to `S`, every sensitivity it lacks zero.
pub fn flight_with_head<H: Scalar, S: Scalar>(
    problem: &Problem,
    speed: f64,
    layout: &Layout,
    head: (&[H], impl Fn(H) -> S),
    z: &[S],
    piece_s: f64,
) -> (Vec<Arc<S>>, Vec<Point<S>>) {
    let Some(first) =
        layout.rides.get(0).filter(|_| layout.rides.iter().all(|r| r.legs_before <= layout.legs))
    else {
        let sched = arcs(problem, layout, z);
        let pts = fly(problem, speed, &sched);
        return (sched, pts);
    };
    let (head_z, lift) = head;
    // Room for every point at once: a ride's points are large in `Dual`,
    // and growing the vector would copy them.
    let pieces: usize = (0..layout.rides.len())
        .map(|i| {
            (z[layout.ride_index(i)].value() * HOLD_UNIT / piece_s).clamp(0.0, ride::MAX_RIDE_PIECES) as usize
                + 2
        })
        .sum();
    let room = pieces + (ARCS_PER_LEG * layout.legs + 4) * TURN_STEPS;
    let mut head_sched = first_legs(problem, layout, head_z, first.legs_before, None);
    let mut head_pts = Vec::with_capacity(room);
    fly_into(problem, speed, &head_sched, &mut head_pts);
    let Some(&Point { t, x }) = head_pts.last() else { return (Vec::new(), Vec::new()) };
    let mut pieces = ride_pieces(t.value(), z[layout.ride_index(0)] * HOLD_UNIT, piece_s);
    let last = pieces.pop();
    head_sched.reserve(pieces.len());
    let law = RideLaw::new(problem, first, speed);
    let mut at = ride::At { t, x, sc: x.psi.sin_cos() };
    let whole = pieces.iter().map(|p| H::constant(p.value()));
    ride::fly_pieces(problem, &law, whole, &mut at, &mut head_sched, &mut head_pts);
    let mut sched = Vec::with_capacity(head_sched.len() + pieces.len() + ARCS_PER_LEG * layout.legs + 8);
    sched.extend(head_sched.into_iter().map(|a| Arc {
        rudder: a.rudder,
        duration: lift(a.duration),
        straight: a.straight,
        ends_at_rest: a.ends_at_rest,
        ride: a.ride,
    }));
    let mut pts = Vec::with_capacity(room);
    pts.extend(head_pts.into_iter().map(|p| Point { t: lift(p.t), x: lifted(&p.x, &lift) }));
    let mut at = ride::At { t: lift(at.t), x: lifted(&at.x, &lift), sc: (lift(at.sc.0), lift(at.sc.1)) };
    ride::fly_pieces(problem, &law, last.into_iter(), &mut at, &mut sched, &mut pts);
    fly_after_ride(problem, speed, layout, z, 0, at, &mut sched, &mut pts);
    for i in 1..layout.rides.len() {
        let Some(&Point { t, x }) = pts.last() else { break };
        let Some(ride) = layout.rides.get(i) else { break };
        let pieces = ride_pieces(t.value(), z[layout.ride_index(i)] * HOLD_UNIT, piece_s);
        sched.reserve(pieces.len());
        let mut at = ride::At { t, x, sc: x.psi.sin_cos() };
        let law = RideLaw::new(problem, ride, speed);
        ride::fly_pieces(problem, &law, pieces.into_iter(), &mut at, &mut sched, &mut pts);
        fly_after_ride(problem, speed, layout, z, i, at, &mut sched, &mut pts);
    }
    (sched, pts)
}

/// `x` with every scalar widened by `lift`.
fn lifted<H: Scalar, S: Scalar>(x: &StateOf<H>, lift: &impl Fn(H) -> S) -> StateOf<S> {
    StateOf { east: lift(x.east), north: lift(x.north), psi: lift(x.psi), r: lift(x.r) }
}

/// The legs after boundary arc `i` of `layout`, up to the next arc or to
/// the end (then the turn back), scheduled and flown on from `at`, where
/// the arc ends.
#[allow(clippy::too_many_arguments)]
fn fly_after_ride<S: Scalar>(
    problem: &Problem,
    speed: f64,
    layout: &Layout,
    z: &[S],
    i: usize,
    at: ride::At<S>,
    sched: &mut Vec<Arc<S>>,
    pts: &mut Vec<Point<S>>,
) {
    let Some(ride) = layout.rides.get(i) else { return };
    let until = layout.rides.get(i + 1).map_or(layout.legs, |r| r.legs_before);
    let from = sched.len();
    let after = (ride.legs_before..until).map(|k| layout.leg(z, k));
    sched.reserve(ARCS_PER_LEG * after.len() + 2);
    push_legs(problem, sched, at.x.psi, at.x.r, after, (i + 1 == layout.rides.len()).then_some(true));
    fly_on(problem, speed, &sched[from..], at.t, at.x, pts);
}

/// The manoeuvre of `layout` and `z` (flown as `sched`, its [`arcs`])
/// `elapsed` seconds into it, as a layout and decision vector from there:
/// the leg or the turn under way comes first, the legs before it are
/// dropped, and legs on the course with no hold fill the layout back to its
/// size. Picked up in its initial hold on a heading off the course
/// (`hold_heading`, more than [`OFF_COURSE`] off), the hold becomes a leg of
/// that heading while the layout has room.
/// Either way the leg the ship is on keeps a heading of its own, which a
/// replan can trim: an initial hold would steer whatever heading the ship
/// happens to have. None unless `elapsed` is positive and within the legs.
pub fn shifted(
    layout: &Layout,
    z: &[f64],
    sched: &[Arc<f64>],
    elapsed: f64,
    hold_heading: f64,
) -> Option<(Layout, Vec<f64>)> {
    if elapsed.is_nan() || elapsed <= 0.0 {
        return None;
    }
    if !layout.rides.is_empty() {
        return shifted_ride(layout, z, sched, elapsed);
    }
    let legs = layout.legs;
    let from = |first: usize, head: Vec<f64>| {
        let size = head.len() + 2 * legs;
        let mut out = head;
        for k in first..legs {
            let (a, h) = layout.leg(z, k);
            out.extend([a, h]);
        }
        out.resize(size, 0.0);
        out
    };
    let times = timeline(layout, sched)?;
    if layout.initial_hold && elapsed < times.hold_end {
        let rest = (times.hold_end - elapsed) / HOLD_UNIT;
        // (On the course, the hold is a wait before the first turn.)
        if legs < super::MAX_LEGS && wrap_pi(hold_heading).abs() > OFF_COURSE {
            return Some((Layout::legs(false, legs + 1), from(0, vec![hold_heading, rest])));
        }
        return Some((*layout, from(0, vec![rest])));
    }
    let (k, left) = times.leg_under_way(0..legs, elapsed)?;
    let mut z = from(k, Vec::new());
    if let Some(left) = left {
        z[1] = left;
    }
    Some((Layout::legs(false, legs), z))
}

/// [`shifted`] for a layout with boundary arcs: on a leg, the leg under
/// way and the rest (the legs and arcs passed dropped); on an arc, what is
/// left of it first, then the rest; past the last arc, the legs after it,
/// as [`shifted`] picks up legs.
fn shifted_ride(layout: &Layout, z: &[f64], sched: &[Arc<f64>], elapsed: f64) -> Option<(Layout, Vec<f64>)> {
    // (None for an arc after more legs than the layout has.)
    let times = timeline(layout, sched)?;
    if elapsed < times.hold_end {
        let mut z2 = z.to_vec();
        z2[0] = (times.hold_end - elapsed) / HOLD_UNIT;
        return Some((*layout, z2));
    }
    // Legs `from` on (the first with `left` of its hold, if given), and the
    // arcs from `first_ride` on (the first with `tau_left`, if given).
    let rest = |from: usize, left: Option<f64>, first_ride: usize, tau_left: Option<f64>| {
        let mut out: Vec<f64> = (from..layout.legs)
            .flat_map(|k| {
                let (a, h) = layout.leg(z, k);
                [a, h]
            })
            .collect();
        if let Some(left) = left {
            out[1] = left;
        }
        let mut rides = Rides::NONE;
        for (i, r) in layout.rides.iter().enumerate().skip(first_ride) {
            rides = rides.then(Ride { legs_before: r.legs_before - from, ..*r })?;
            out.push(if i == first_ride {
                tau_left.unwrap_or(z[layout.ride_index(i)])
            } else {
                z[layout.ride_index(i)]
            });
        }
        Some((Layout { initial_hold: false, legs: out.len().saturating_sub(rides.len()) / 2, rides }, out))
    };
    // Legs, an arc, legs, ...: the first part not over yet.
    let mut leg = 0;
    for (i, (ride, &end)) in layout.rides.iter().zip(&times.ride_ends).enumerate() {
        if let Some((k, left)) = times.leg_under_way(leg..ride.legs_before, elapsed) {
            return rest(k, left, i, None);
        }
        leg = ride.legs_before;
        if elapsed < end {
            return rest(leg, None, i, Some((end - elapsed) / HOLD_UNIT));
        }
    }
    let (k, left) = times.leg_under_way(leg..layout.legs, elapsed)?;
    rest(k, left, layout.rides.len(), None)
}

/// When each part of a manoeuvre ends, seconds: the walk over a schedule's
/// segments that picking a plan up part way and placing arc guesses share.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// The end of the initial hold (0 without one).
    pub hold_end: f64,
    /// Each leg's turn start, hold start and hold end.
    pub legs: Vec<[f64; 3]>,
    /// Each boundary arc's end.
    pub ride_ends: Vec<f64>,
}

impl Timeline {
    /// When the last boundary arc ends (0 without one).
    pub fn ride_end(&self) -> f64 {
        self.ride_ends.last().copied().unwrap_or(0.0)
    }

    /// The first of `legs` not over at `elapsed`, with what is left of its
    /// hold in hold units if the turn onto it is done; None if all are.
    fn leg_under_way(&self, legs: std::ops::Range<usize>, elapsed: f64) -> Option<(usize, Option<f64>)> {
        legs.into_iter().find_map(|k| {
            let [_, hold_start, hold_end] = *self.legs.get(k)?;
            if elapsed < hold_start {
                Some((k, None))
            } else if elapsed < hold_end {
                Some((k, Some((hold_end - elapsed) / HOLD_UNIT)))
            } else {
                None
            }
        })
    }
}

/// The [`Timeline`] of `layout` flown as `sched`; None if `sched` is not
/// `layout`'s.
pub fn timeline(layout: &Layout, sched: &[Arc<f64>]) -> Option<Timeline> {
    let hold_end = if layout.initial_hold { sched.first()?.duration } else { 0.0 };
    let (mut t, mut at) = (hold_end, layout.initial_hold as usize);
    let mut legs = Vec::with_capacity(layout.legs);
    let mut ride_ends = Vec::with_capacity(layout.rides.len());
    let mut rides = layout.rides.iter().peekable();
    for k in 0..=layout.legs {
        while rides.next_if(|r| r.legs_before == k).is_some() {
            let pieces = sched.get(at..)?.iter().take_while(|a| a.ride);
            let (n, d) = pieces.fold((0, 0.0), |(n, d), a| (n + 1, d + a.duration));
            (at, t) = (at + n, t + d);
            ride_ends.push(t);
        }
        if k == layout.legs {
            break;
        }
        let leg = sched.get(at..at + ARCS_PER_LEG)?;
        let hold_start = t + leg[0].duration + leg[1].duration;
        legs.push([t, hold_start, hold_start + leg[2].duration]);
        (at, t) = (at + ARCS_PER_LEG, hold_start + leg[2].duration);
    }
    // Every arc placed: none rides after more legs than the layout has.
    (ride_ends.len() == layout.rides.len()).then_some(Timeline { hold_end, legs, ride_ends })
}

/// The schedule as rudder arcs for [`crate::plan::finish`].
pub fn rudder_arcs(arcs: &[Arc<f64>]) -> Vec<RudderArc> {
    arcs.iter().map(|a| RudderArc { duration: a.duration.max(0.0), rudder: a.rudder }).collect()
}

/// A point of the flown schedule.
#[derive(Debug, Clone, Copy)]
pub struct Point<S> {
    pub t: S,
    pub x: StateOf<S>,
}

/// RK4 steps for `a` when it starts at rate `r`: a straight leg at rest is
/// exact in one step; one that starts with a (small) rate needs steps short
/// against T for RK4 to stay stable; a turn takes a fixed number.
pub fn arc_steps<S: Scalar>(a: &Arc<S>, r: f64) -> usize {
    if !a.straight {
        // A long turn (most of 180 deg) needs shorter steps: RK4 over 9 s
        // of full rudder misses the closed form's heading by 2 deg.
        TURN_STEPS.max((a.duration.value() / MAX_TURN_STEP_S).ceil() as usize).min(MAX_ARC_STEPS)
    } else if r == 0.0 {
        1
    } else {
        (a.duration.value() / DRIFT_STEP_S).ceil().clamp(1.0, MAX_ARC_STEPS as f64) as usize
    }
}

/// Flies the schedule at `speed`: every RK4 step point, starting at t = 0.
pub fn fly<S: Scalar>(problem: &Problem, speed: f64, arcs: &[Arc<S>]) -> Vec<Point<S>> {
    let mut out = Vec::with_capacity(arcs.len() * TURN_STEPS + 1);
    fly_into(problem, speed, arcs, &mut out);
    out
}

/// [`fly`] into `out`.
fn fly_into<S: Scalar>(problem: &Problem, speed: f64, arcs: &[Arc<S>], out: &mut Vec<Point<S>>) {
    let s = problem.start;
    let x = StateOf {
        east: S::constant(s.pos.east),
        north: S::constant(s.pos.north),
        psi: S::constant(s.psi),
        r: S::constant(s.r),
    };
    let t = S::constant(0.0);
    out.push(Point { t, x });
    fly_on(problem, speed, arcs, t, x, out);
}

/// Flies `arcs` on from state `x` at time `t`, pushing every step point.
fn fly_on<S: Scalar>(
    problem: &Problem,
    speed: f64,
    arcs: &[Arc<S>],
    mut t: S,
    mut x: StateOf<S>,
    out: &mut Vec<Point<S>>,
) {
    let mut sc = x.psi.sin_cos();
    for a in arcs {
        let n = arc_steps(a, x.r.value());
        let dt = a.duration * (1.0 / n as f64);
        let rudder = S::constant(a.rudder);
        for _ in 0..n {
            let next = rk4_held(&problem.ship, &x, sc, speed, rudder, dt);
            sc = sin_cos_on(sc, x.psi, next.psi);
            x = next;
            t = t + dt;
            out.push(Point { t, x });
        }
        if a.ends_at_rest {
            x.r = S::constant(0.0);
            if let Some(last) = out.last_mut() {
                last.x.r = x.r;
            }
        }
    }
}

/// The affine domain map of target `j` as (offset, east column, north column).
pub(super) fn domain_map(problem: &Problem, j: usize) -> (Vec2, Vec2, Vec2) {
    let c = problem.targets[j].course;
    let d = problem.domain;
    let o = d.normalise(Vec2::ZERO, c);
    (o, d.normalise(Vec2::new(1.0, 0.0), c) - o, d.normalise(Vec2::new(0.0, 1.0), c) - o)
}

/// A point in target-relative coordinates mapped into the domain's unit
/// measure by `map` ([`domain_map`]).
pub(super) fn unit<S: Scalar>(map: &(Vec2, Vec2, Vec2), e: S, n: S) -> (S, S) {
    let (o, me, mn) = map;
    (e * me.east + n * mn.east + o.east, e * me.north + n * mn.north + o.north)
}

mod ride;
#[cfg(test)]
mod tests;
