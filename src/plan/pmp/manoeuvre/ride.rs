//! A boundary arc flown: its pieces and the control law that keeps own
//! ship on the domain it rides.

use super::{Arc, Point, Ride, domain_map};
use crate::geo::Vec2;
use crate::model::integrate::{StateOf, rk4_held, sin_cos_on};
use crate::model::sensitivity::Scalar;
use crate::plan::Problem;

/// Longest piece of a boundary arc over which the law's rudder is held
/// (and one RK4 step), seconds.
pub const RIDE_PIECE_S: f64 = 5.0;
/// Bandwidth of the ride's law, 1/s: the distance's error, its rate and
/// its acceleration decay as a triple pole here (entering the boundary
/// from a tangent approach, and against the integration's drift).
const RIDE_BANDWIDTH: f64 = 0.05;
/// Most pieces of one boundary arc: a bound on a wild guess's ride (1e5
/// pieces of 5 s is six days), not on any plan.
pub(super) const MAX_RIDE_PIECES: f64 = 1e5;
/// A row's time within this of the arc's end, s, is its end: no piece of
/// rounding's length.
const ROW_CUT_S: f64 = 1e-9;
/// Where the ride's law has no control over the distance's third
/// derivative (under this), full rudder toward the wanted sign.
const NO_CONTROL: f64 = 1e-12;

/// The pieces of a boundary arc of `tau` seconds from time `start`: in
/// the search, pieces of [`RIDE_PIECE_S`] and the rest; for a plan's rows
/// (`piece_s` a row), cut on the rows' own times, so that every row but
/// the first and last of the arc holds one piece's rudder and flies it as
/// the plan was scored. Every piece but the last is a constant.
pub(super) fn ride_pieces<S: Scalar>(start: f64, tau: S, piece_s: f64) -> Vec<S> {
    if piece_s < RIDE_PIECE_S {
        let end = start + tau.value().max(0.0);
        let mut cuts = Vec::with_capacity((tau.value().max(0.0) / piece_s).min(MAX_RIDE_PIECES) as usize + 2);
        cuts.push(start);
        let mut c = (start / piece_s).floor() * piece_s + piece_s;
        while c < end - ROW_CUT_S {
            cuts.push(c);
            c += piece_s;
        }
        let mut out: Vec<S> = cuts.windows(2).map(|w| S::constant(w[1] - w[0])).collect();
        // The last piece takes what is left, so the arc keeps its duration.
        let last = cuts.last().map_or(start, |c| *c);
        out.push(tau + S::constant(start - last));
        return out;
    }
    // Whole pieces, then what is left: the flight is continuous in `tau`
    // (equal pieces would jump where their count changes, the law's rudder
    // held from other states).
    let whole = (tau.value().max(0.0) / piece_s).floor().min(MAX_RIDE_PIECES) as usize;
    let mut out = vec![S::constant(piece_s); whole];
    out.push(tau + (-(whole as f64 * piece_s)));
    out
}

/// The rudder that keeps own ship on target `ride.target`'s domain at
/// `ride.rho`, with what it needs of the target and the ship worked out
/// once for the arc. With `h = |q|^2 - rho^2` (q own ship in the domain's
/// unit measure), `h''' = A + B delta`: the constraint is of third order.
/// The boundary arc's control makes `h''' = -(3w h'' + 3w^2 h' + w^3 h)`,
/// which is `h''' = 0` on the boundary and pulls a path that arrives near
/// it onto it.
pub(super) struct RideLaw {
    ride: Ride,
    pos: Vec2,
    vel: Vec2,
    map: (Vec2, Vec2, Vec2),
    speed: f64,
    nonlinearity: f64,
    time_constant: f64,
    max_rudder: f64,
    /// The rudder's gain on the rate's rate times the speed, 1/s^2.
    gain: f64,
}

impl RideLaw {
    pub(super) fn new(problem: &Problem, ride: &Ride, speed: f64) -> RideLaw {
        let p = &problem.ship;
        let tg = problem.targets[ride.target];
        RideLaw {
            ride: *ride,
            pos: tg.pos,
            vel: tg.vel,
            map: domain_map(problem, ride.target),
            speed,
            nonlinearity: p.nonlinearity,
            time_constant: p.time_constant,
            max_rudder: p.max_rudder,
            gain: speed * p.gain / p.time_constant,
        }
    }

    /// The law's rudder at state `x` and time `t`, `(s, c)` the sine and
    /// cosine of own heading. Unclamped (the integrator clamps).
    pub(super) fn rudder<S: Scalar>(&self, x: &StateOf<S>, (s, c): (S, S), t: S) -> S {
        let (map, tg_pos, tg_vel, speed) = (&self.map, self.pos, self.vel, self.speed);
        let lin = |e: S, n: S| (e * map.1.east + n * map.2.east, e * map.1.north + n * map.2.north);
        let dot = |a: (S, S), b: (S, S)| a.0 * b.0 + a.1 * b.1;
        let q = super::unit(
            map,
            x.east - t * tg_vel.east + (-tg_pos.east),
            x.north - t * tg_vel.north + (-tg_pos.north),
        );
        let r = x.r;
        // Own velocity relative to the target, its acceleration, and the part
        // of the acceleration's rate that does not depend on the rudder.
        let qv = lin(s * speed + (-tg_vel.east), c * speed + (-tg_vel.north));
        let qa = lin(c * r * speed, -(s * r * speed));
        let drift = (-r - r * r.abs() * self.nonlinearity) * (1.0 / self.time_constant);
        let qj = lin((c * drift - s * r * r) * speed, (-(s * drift) - c * r * r) * speed);
        let g = self.gain;
        let qb = lin(c * g, -(s * g));
        let rho = self.ride.rho;
        let h = dot(q, q) + (-rho * rho);
        let h1 = dot(q, qv) * 2.0;
        let h2 = dot(qv, qv) * 2.0 + dot(q, qa) * 2.0;
        let a = dot(qv, qa) * 6.0 + dot(q, qj) * 2.0;
        let b = dot(q, qb) * 2.0;
        let w = RIDE_BANDWIDTH;
        let want = -(a + h2 * (3.0 * w) + h1 * (3.0 * w * w) + h * (w * w * w));
        if b.value().abs() < NO_CONTROL {
            return S::constant(self.max_rudder.copysign(want.value() * b.value().signum()));
        }
        want / b
    }
}

/// Where a flight is: its time, state and the sine and cosine of its
/// heading.
pub(super) struct At<S> {
    pub(super) t: S,
    pub(super) x: StateOf<S>,
    pub(super) sc: (S, S),
}

/// Flies `pieces` of a boundary arc under `law` from `at`, pushing each
/// piece to `sched` and its end point to `pts`: the law's rudder taken at
/// each piece's start and held over it (a smooth function of z over
/// `Dual`), in the search's pieces and in the rows', as the rows hold it.
pub(super) fn fly_pieces<S: Scalar>(
    problem: &Problem,
    law: &RideLaw,
    pieces: impl Iterator<Item = S>,
    at: &mut At<S>,
    sched: &mut Vec<Arc<S>>,
    pts: &mut Vec<Point<S>>,
) {
    let limit = problem.ship.max_rudder;
    for dt in pieces {
        let rudder = law.rudder(&at.x, at.sc, at.t);
        let next = rk4_held(&problem.ship, &at.x, at.sc, law.speed, rudder, dt);
        at.sc = sin_cos_on(at.sc, at.x.psi, next.psi);
        at.x = next;
        at.t = at.t + dt;
        pts.push(Point { t: at.t, x: at.x });
        let applied = rudder.value().clamp(-limit, limit);
        sched.push(Arc { rudder: applied, duration: dt, straight: false, ends_at_rest: false, ride: true });
    }
}
