//! The costates of a solved manoeuvre, computed on their own from the
//! solution, and what the maximum principle says of them.
//!
//! With lambda0 = -1 and the running cost `V0 - V cos(psi - psi0)` (path
//! loss, PROBLEM.md) the position costate is constant between touches and
//! jumps at each touch i by `nu_i grad rho_i` (outward, `nu_i >= 0`); after
//! the last touch it is zero. Here `nu_i` is the touch's KKT multiplier in
//! metres of path loss per unit of normalised clearance. From it:
//! - the Hamiltonian on every straight leg, which must be constant between
//!   touches and 0 after the last (free final time);
//! - the singular-arc condition dH/dpsi = 0 on every leg;
//! - the heading and rate costates through every turn, integrated backward
//!   from the junction with the next leg (where they vanish; at tf they are
//!   the free multipliers of psi(tf) = psi0, r(tf) = 0, chosen so the last
//!   turn joins its leg), the residual of the junction at the turn's start,
//!   and the switching function k l_r / T, whose sign must be the rudder's.
//!
//! The arc structure is imposed (rest-to-rest turns, touches at or between
//! legs), so these are measures of how nearly the solution satisfies the
//! continuous conditions, reported as found, not assumed.

use super::manoeuvre::{Arc, Point, arc_steps, flight};
use super::shooting::Outcome;
use super::touch::Part;
use crate::geo::Vec2;
use crate::plan::Problem;
use serde::Serialize;

/// The maximum principle's conditions checked on a plan (keys as in the
/// plan's JSON diagnostics).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conditions {
    /// The position costate at t = 0.
    pub initial_position_costate: Costate,
    /// The least and largest Hamiltonian over the legs (None: no leg).
    pub hamiltonian_range: Option<[f64; 2]>,
    /// Touches on the straight continuation after tf.
    pub continuation_touches: usize,
    /// Share of the turns' time the switching function has the rudder's
    /// sign (None: no turn).
    pub switching_function_agreement: Option<f64>,
    pub boundary_arcs: Vec<BoundaryArc>,
    pub legs: Vec<Leg>,
    pub turns: Vec<Turn>,
}

/// A position costate, east and north.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Costate {
    pub east: f64,
    pub north: f64,
}

/// Where a boundary arc runs and the largest rudder it takes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundaryArc {
    pub target: u32,
    pub from_s: f64,
    pub to_s: f64,
    pub largest_rudder_deg: f64,
}

/// A straight leg: the Hamiltonian and the singular-arc residual at its
/// ends (constant between touches, zero after the last).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Leg {
    pub from_s: f64,
    pub to_s: f64,
    pub heading_deg: f64,
    pub hamiltonian_start: f64,
    pub hamiltonian_end: f64,
    pub singular_residual_start: f64,
    pub singular_residual_end: f64,
}

/// A full-rudder turn: how much of it the switching function agrees with
/// the rudder, and how nearly its costates join the leg before it (None
/// for the first turn, which starts from the given state).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Turn {
    pub from_s: f64,
    pub to_s: f64,
    pub switching_agreement: Option<f64>,
    pub junction_residual: Option<f64>,
}

/// Shortest normalised offset, normalised units, whose direction is taken
/// as the outward normal (a touch at the domain's centre has none).
const SHORTEST_NORMAL: f64 = 1e-12;

/// One touch's costate jump: time and the jump vector.
struct Jump {
    t: f64,
    jump: Vec2,
}

fn own_at(problem: &Problem, pts: &[Point<f64>], t: f64) -> Vec2 {
    let Some(last) = pts.last() else { return problem.start.pos };
    if t >= last.t || pts.len() < 2 {
        return Vec2::new(last.x.east, last.x.north)
            + Vec2::velocity(problem.speed, problem.course) * (t - last.t);
    }
    let i = pts.partition_point(|p| p.t <= t).clamp(1, pts.len() - 1);
    let (a, b) = (&pts[i - 1], &pts[i]);
    let s = if b.t > a.t { (t - a.t) / (b.t - a.t) } else { 0.0 };
    Vec2::new(a.x.east + (b.x.east - a.x.east) * s, a.x.north + (b.x.north - a.x.north) * s)
}

fn jumps(problem: &Problem, pts: &[Point<f64>], o: &Outcome) -> Vec<Jump> {
    let ds = problem.safe_distance;
    o.multipliers
        .iter()
        .map(|(touch, mu)| {
            let tg = problem.targets[touch.target];
            let rel = own_at(problem, pts, touch.t) - tg.at(touch.t);
            let d = problem.domain;
            let q = d.normalise(rel, tg.course);
            let origin = d.normalise(Vec2::ZERO, tg.course);
            let me = d.normalise(Vec2::new(1.0, 0.0), tg.course) - origin;
            let mn = d.normalise(Vec2::new(0.0, 1.0), tg.course) - origin;
            let qn = q * (1.0 / q.norm().max(SHORTEST_NORMAL));
            // grad rho = M' q / |q|, and nu = mu * Ds (mu is per Ds of loss).
            let grad = Vec2::new(me.dot(qn), mn.dot(qn));
            Jump { t: touch.t, jump: grad * (mu * ds) }
        })
        .collect()
}

fn position_costate(jumps: &[Jump], t: f64) -> Vec2 {
    jumps.iter().filter(|j| j.t > t).fold(Vec2::ZERO, |acc, j| acc + j.jump)
}

/// Closer than this in time, s, two instants are one: a hold of zero
/// length (a bound) has no Hamiltonian, a turn ending this near tf is the
/// last, one starting this near 0 the first.
const SAME_INSTANT_S: f64 = 1e-6;
/// Just inside a leg's ends, s, so the costate read there is the leg's own,
/// not the jump at the touch that ends it.
const INSIDE_LEG_S: f64 = 1e-9;

/// The costate checks of `o`.
pub fn report(problem: &Problem, o: &Outcome) -> Conditions {
    let (sched, pts) = flight(problem, o.speed, &o.layout, &o.z);
    let walk = Walk {
        problem,
        jumps: jumps(problem, &pts, o),
        sched: &sched,
        pts: &pts,
        v0: problem.speed,
        v: o.speed,
        psi0: problem.course,
        tf: sched.iter().map(|a| a.duration).sum(),
    };
    let found = walk.arcs();
    let lam0 = position_costate(&walk.jumps, 0.0);
    let (hmin, hmax) =
        found.h_values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| (a.min(h), b.max(h)));
    let boundary_arcs = (found.boundary.iter().zip(o.layout.rides.iter()))
        .map(|(&(from, to, rudder), r)| BoundaryArc {
            target: problem.targets[r.target].id,
            from_s: from,
            to_s: to,
            largest_rudder_deg: rudder.to_degrees(),
        })
        .collect();
    Conditions {
        initial_position_costate: Costate { east: lam0.east, north: lam0.north },
        hamiltonian_range: hmin.is_finite().then_some([hmin, hmax]),
        continuation_touches: o.multipliers.iter().filter(|(t, _)| t.part == Part::Continuation).count(),
        switching_function_agreement: (found.switching_all > 0.0)
            .then(|| found.switching_ok / found.switching_all),
        boundary_arcs,
        legs: found.legs,
        turns: found.turns,
    }
}

/// What the walk over a plan's arcs reads: the flight, the costate jumps
/// and the speeds and course of the Hamiltonian.
struct Walk<'a> {
    problem: &'a Problem,
    jumps: Vec<Jump>,
    sched: &'a [Arc<f64>],
    pts: &'a [Point<f64>],
    /// Own ship's speed on the route and in the manoeuvre, m/s.
    v0: f64,
    v: f64,
    /// The route's course, rad.
    psi0: f64,
    /// The manoeuvre's end, s.
    tf: f64,
}

/// What the walk finds, arc by arc.
#[derive(Default)]
struct Found {
    legs: Vec<Leg>,
    turns: Vec<Turn>,
    /// Each leg's Hamiltonian at its start and end.
    h_values: Vec<f64>,
    /// Time the switching function has the rudder's sign, and all the
    /// turns' time with the rudder over, s.
    switching_ok: f64,
    switching_all: f64,
    /// The boundary arcs: where each runs, and the rudder it takes.
    boundary: Vec<(f64, f64, f64)>,
}

impl Walk<'_> {
    /// The Hamiltonian on a straight leg at heading `psi`, costate `lam`.
    fn hamiltonian_leg(&self, lam: Vec2, psi: f64) -> f64 {
        let (v0, v, psi0) = (self.v0, self.v, self.psi0);
        -(v0 - v * (psi - psi0).cos()) + v * lam.dot(Vec2::from_heading(psi))
    }

    /// The Hamiltonian's derivative in the heading.
    fn dh_dpsi(&self, lam: Vec2, psi: f64) -> f64 {
        let (v, psi0) = (self.v, self.psi0);
        -v * (psi - psi0).sin() + v * (lam.east * psi.cos() - lam.north * psi.sin())
    }

    /// Walks the arcs: straight legs give H and the singular residual, turns
    /// are integrated backward for the switching function.
    fn arcs(&self) -> Found {
        let pts = self.pts;
        let mut found = Found::default();
        let mut t0 = 0.0;
        let mut turn_start: Option<f64> = None;
        let mut idx = 0;
        let mut on_arc = false;
        for a in self.sched {
            let t1 = t0 + a.duration;
            if a.ride {
                // One RK4 step a piece. On the boundary the constraint's
                // multiplier is a density rather than a jump: not a turn's
                // switching function, and no leg's Hamiltonian.
                idx += 1;
                if !on_arc {
                    found.boundary.push((t0, t1, 0.0));
                }
                on_arc = true;
                if let Some(b) = found.boundary.last_mut() {
                    (b.1, b.2) = (t1, b.2.max(a.rudder.abs()));
                }
                turn_start = None;
                t0 = t1;
                continue;
            }
            on_arc = false;
            let steps = arc_steps(a, pts.get(idx).map_or(0.0, |q| q.x.r));
            let seg = &pts[idx.min(pts.len() - 1)..(idx + steps + 1).min(pts.len())];
            idx += steps;
            if a.straight {
                // A hold of zero length (a bound) has no Hamiltonian to speak of.
                if a.duration > SAME_INSTANT_S {
                    let psi = seg.first().map_or(self.psi0, |q| q.x.psi);
                    let leg = self.leg(t0, t1, psi);
                    found.h_values.extend([leg.hamiltonian_start, leg.hamiltonian_end]);
                    found.legs.push(leg);
                }
                turn_start = None;
            } else {
                turn_start.get_or_insert(t0);
            }
            t0 = t1;
            // At the end of a turn (next arc straight or the end), integrate the
            // heading and rate costates backward through it from zero.
            if a.ends_at_rest
                && let Some(ts) = turn_start.take()
            {
                let (turn, agree, total) = self.turn(ts, t1);
                found.switching_ok += agree;
                found.switching_all += total;
                found.turns.push(turn);
            }
        }
        found
    }

    /// A straight leg from `t0` to `t1` at heading `psi`.
    fn leg(&self, t0: f64, t1: f64, psi: f64) -> Leg {
        let jumps = &self.jumps;
        let v = self.v;
        let (la, lb) =
            (position_costate(jumps, t0 + INSIDE_LEG_S), position_costate(jumps, t1 - INSIDE_LEG_S));
        let (ha, hb) = (self.hamiltonian_leg(la, psi), self.hamiltonian_leg(lb, psi));
        Leg {
            from_s: t0,
            to_s: t1,
            heading_deg: crate::units::Degrees::course_from_radians(psi).0,
            hamiltonian_start: ha,
            hamiltonian_end: hb,
            singular_residual_start: self.dh_dpsi(la, psi) / v,
            singular_residual_end: self.dh_dpsi(lb, psi) / v,
        }
    }

    /// The turn from `ts` to `t1`, with the time its switching function
    /// agrees with the rudder and the time the rudder is over, s.
    fn turn(&self, ts: f64, t1: f64) -> (Turn, f64, f64) {
        let pts = self.pts;
        let (first, last) = (
            pts.partition_point(|q| q.t < ts - INSIDE_LEG_S),
            pts.partition_point(|q| q.t <= t1 + INSIDE_LEG_S).saturating_sub(1),
        );
        let is_last = t1 >= self.tf - SAME_INSTANT_S;
        let is_first = ts <= SAME_INSTANT_S;
        // The end of the manoeuvre is a terminal constraint (psi, r fixed):
        // l_psi(tf), l_r(tf) are free and set so the turn joins the leg
        // before it (l_psi = l_r = 0 there). Every other turn ends on a
        // singular leg, where both vanish.
        let end = if is_last && !is_first {
            let a0 = self.backward(first, last, (0.0, 0.0));
            let a1 = self.backward(first, last, (1.0, 0.0));
            let a2 = self.backward(first, last, (0.0, 1.0));
            let m = nalgebra::Matrix2::new(a1.0 - a0.0, a2.0 - a0.0, a1.1 - a0.1, a2.1 - a0.1);
            m.lu().solve(&nalgebra::Vector2::new(-a0.0, -a0.1)).map_or((0.0, 0.0), |x| (x[0], x[1]))
        } else {
            (0.0, 0.0)
        };
        let (l_psi0, l_r0, agree, total) = self.backward(first, last, end);
        let turn = Turn {
            from_s: ts,
            to_s: t1,
            switching_agreement: (total > 0.0).then(|| agree / total),
            // The first turn starts from the given initial state (its
            // costates are free there); any other must join its leg.
            junction_residual: (!is_first).then(|| l_psi0.hypot(l_r0)),
        };
        (turn, agree, total)
    }

    /// (l_psi, l_r) obey a linear ODE backward from the turn's end (points
    /// `first..=last`, from `end`); returns their values at the turn's
    /// start and the time on which the switching function k l_r / T has the
    /// rudder's sign, and the time the rudder is over.
    fn backward(&self, first: usize, last: usize, end: (f64, f64)) -> (f64, f64, f64, f64) {
        let (pts, p) = (self.pts, &self.problem.ship);
        let (mut l_psi, mut l_r) = end;
        let (mut agree, mut total) = (0.0, 0.0);
        for i in (first + 1..=last).rev() {
            let (qa, qb) = (&pts[i - 1], &pts[i]);
            let dt = qb.t - qa.t;
            let mid = 0.5 * (qa.t + qb.t);
            let lam = position_costate(&self.jumps, mid);
            let mid_psi = 0.5 * (qa.x.psi + qb.x.psi);
            let mid_r = 0.5 * (qa.x.r + qb.x.r);
            // l_psi' = -dH/dpsi, l_r' = -l_psi + l_r (1 + 2a|r|)/T.
            let d_psi = -self.dh_dpsi(lam, mid_psi);
            let g = (1.0 + 2.0 * p.nonlinearity * mid_r.abs()) / p.time_constant;
            l_psi -= d_psi * dt;
            l_r -= (-l_psi + l_r * g) * dt;
            let rudder = sched_rudder_at(self.sched, mid);
            if rudder != 0.0 {
                total += dt;
                if l_r * rudder > 0.0 {
                    agree += dt;
                }
            }
        }
        (l_psi, l_r, agree, total)
    }
}

fn sched_rudder_at(sched: &[Arc<f64>], t: f64) -> f64 {
    let mut t0 = 0.0;
    for a in sched {
        if t < t0 + a.duration {
            return a.rudder;
        }
        t0 += a.duration;
    }
    0.0
}
