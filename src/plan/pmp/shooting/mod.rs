//! Newton steps on the conditions of the maximum principle for one arc
//! structure.
//!
//! With the structure fixed ([`super::manoeuvre::Layout`]), the unknowns are
//! the leg headings and hold times — the switching and junction times of the
//! extremal — and the conditions are those of the maximum principle with a
//! state constraint: at each touch point the path meets the domain (`rho =
//! required`), the costate jumps there by a multiplier `nu >= 0` along the
//! outward normal, and between touches the Hamiltonian's stationarity in
//! each switching time holds. In the finite-dimensional form these are the
//! KKT conditions `grad J = sum nu_i grad rho_i`, `rho_i = required`,
//! `nu_i >= 0`, and they are solved by Newton steps on the KKT system with
//! an active set of touches (a sequential quadratic programming iteration),
//! a quasi-Newton (damped BFGS) curvature, a trust region and a line search
//! on an exact-penalty merit. The Jacobians are exact: forward sensitivities
//! of the flown schedule ([`crate::model::sensitivity`]).

use super::manoeuvre::Layout;
use super::touch::Touch;
use crate::plan::{Deadline, Problem};

/// Largest course alteration a leg may take, radians.
pub const MAX_ALTERATION: f64 = 100.0 * std::f64::consts::PI / 180.0;
/// Longest hold of one leg, in hold units (see `HOLD_UNIT`): 4 hours. A
/// return to the route at a small angle is long: crossing back at 7 deg
/// takes three hours, and a shorter cap forces a steeper, longer crossing.
const MAX_HOLD: f64 = 144.0;
/// Most unknowns of a layout the search builds (an initial hold and seven
/// legs).
pub const MAX_UNKNOWNS: usize = 15;
/// Most unknowns the sensitivities carry: a lattice path read as legs
/// may have more than the search builds ([`super::SEED_LEGS`]).
pub const MAX_SEED_UNKNOWNS: usize = 21;
/// Newton iterations of a solve unless asked otherwise: a hard solve from
/// a guess in its basin converges in a few tens.
pub const SOLVE_ITERATIONS: usize = 40;
/// The elastic form's shortfall variable is at most this, normalised (ten
/// times Ds): beyond any shortfall a plan can have.
const MAX_SHORTFALL: f64 = 10.0;

/// Calls `$self.$f::<N>(args)` with N the fewest derivatives that carry
/// the layout's unknowns.
macro_rules! by_unknowns {
    ($self:ident, $f:ident($($arg:expr),*)) => {
        match $self.layout.len() {
            0..=1 => $self.$f::<1>($($arg),*),
            2 => $self.$f::<2>($($arg),*),
            3 => $self.$f::<3>($($arg),*),
            4 => $self.$f::<4>($($arg),*),
            5 => $self.$f::<5>($($arg),*),
            6 => $self.$f::<6>($($arg),*),
            7 => $self.$f::<7>($($arg),*),
            8 => $self.$f::<{ $crate::model::sensitivity::MAX_PARAMS }>($($arg),*),
            9 => $self.$f::<9>($($arg),*),
            10 => $self.$f::<10>($($arg),*),
            11 => $self.$f::<11>($($arg),*),
            12 => $self.$f::<12>($($arg),*),
            13 => $self.$f::<13>($($arg),*),
            14..=$crate::plan::pmp::shooting::MAX_UNKNOWNS => $self.$f::<{ $crate::plan::pmp::shooting::MAX_UNKNOWNS }>($($arg),*),
            _ => $self.$f::<{ $crate::plan::pmp::shooting::MAX_SEED_UNKNOWNS }>($($arg),*),
        }
    };
}

mod eval;
mod kkt;
mod score;
mod sqp;

/// What one solve is asked to do.
#[derive(Debug, Clone)]
pub struct Spec<'a> {
    pub problem: &'a Problem,
    pub layout: Layout,
    /// Speed held during the manoeuvre, m/s.
    pub speed: f64,
    /// Per target, how far below its required clearance it may come
    /// (normalised units): zero unless no plan keeps every distance.
    pub allowance: Vec<f64>,
    /// Carry the largest shortfall as an extra variable, minimised first
    /// (with a heavy weight) and path loss second: the elastic form, whose
    /// steps exist even from an infeasible guess. Without it the touches
    /// are hard constraints.
    pub shortfall_first: bool,
    /// Targets the elastic form asks their distance outright: the shortfall
    /// variable does not relax them (empty: it relaxes every target).
    pub held: Vec<bool>,
    /// Extra clearance planned for, normalised units, so the plan-file rows
    /// keep the required distance too.
    pub margin: f64,
    /// Each target's normalised distance at t = 0 (empty: asked no margin
    /// below the domain's boundary).
    pub start: Vec<f64>,
    pub max_iterations: usize,
    /// Each target's required normalised clearance (`Problem::required`),
    /// computed once.
    pub required: Vec<f64>,
    /// Gives up after this many iterations while the largest shortfall is
    /// still above the given level (a search that has a far better
    /// candidate need not refine a hopeless one to the end).
    pub give_up: Option<(usize, f64)>,
    /// How often the solve may start its curvature afresh where the line
    /// search stalls short of a KKT point (a quasi-Newton model gone bad
    /// along the holds stalls it more often than the problem does).
    pub restarts: usize,
    /// Once it passes, the solve stops where it is (its point is still a
    /// plan, flown and scored like any).
    pub deadline: Deadline<'a>,
    /// Bounds of the unknowns narrower than their own, by index (a COLREGs
    /// duty's side and size of the first alteration, the stand-on hold);
    /// empty: none.
    pub limits: Vec<(usize, f64, f64)>,
}

/// Shortfalls within this of the largest (normalised) set it with that
/// target: PROBLEM.md's feasibility tolerance, 0.5 % of Ds (the domain's
/// nominal radius is Ds for the circle).
pub const SETTING_BAND: f64 = 0.005;

/// [`Outcome::others`] of a plan whose targets fall `short` (each target's
/// largest shortfall) and whose largest shortfall is `worst`.
pub fn others_short(short: &[f64], worst: f64) -> f64 {
    short.iter().copied().filter(|s| *s < worst - SETTING_BAND).fold(0.0, f64::max)
}

/// How a flight scores: its largest shortfall, what the targets that do
/// not set it still lack ([`Outcome::others`]), its path loss, metres, and
/// how far it ends off the route, metres (0 in return-to-course).
#[derive(Debug, Clone, Copy)]
pub struct Scored {
    pub worst: f64,
    pub others: f64,
    pub path_loss: f64,
    pub route_miss: f64,
}

impl Outcome {
    /// Whether every target that does not set the largest shortfall keeps
    /// its Dreq (PROBLEM.md's best effort).
    pub fn keeps_the_rest(&self) -> bool {
        self.others <= SETTING_BAND
    }
}

/// The result of one solve.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub layout: Layout,
    pub z: Vec<f64>,
    pub speed: f64,
    /// Path loss, metres.
    pub path_loss: f64,
    /// Largest shortfall below any required clearance, normalised (<= 0
    /// when every target is kept).
    pub worst: f64,
    /// The largest shortfall of the targets that do not set `worst` (short
    /// by more than [`SETTING_BAND`] less than it), normalised; 0 when each
    /// of them is kept. PROBLEM.md's best effort has them keep their Dreq.
    pub others: f64,
    /// How far the plan ends off the route, metres, in return-to-route
    /// mode (0 in return-to-course).
    pub route_miss: f64,
    /// Active touches and their multipliers (the costate jumps): the best
    /// nonnegative ones at the end (`kkt_check`).
    pub multipliers: Vec<(Touch, f64)>,
    pub iterations: usize,
    /// Norm of the Lagrangian's gradient those multipliers leave at the end.
    pub stationarity: f64,
    /// Stopped at a KKT point, whatever stopped it: every constraint holds
    /// and the stationarity residual is under [`STATIONARY`].
    pub converged: bool,
    pub stop: Stop,
}

/// Why a solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The step vanished where every constraint holds.
    Converged,
    /// The line search found no decrease along the step.
    Stalled,
    /// `max_iterations` steps were taken.
    IterationLimit,
    /// Far behind the best candidate after a few steps (`give_up`).
    GaveUp,
    /// No unknowns: the structure alone fixes the path.
    Fixed,
    /// Not solved: the previous cycle's plan, continued as it was.
    Continued,
    /// The caller's deadline passed.
    Deadline,
}

impl Stop {
    /// The name in a plan's diagnostics.
    pub fn name(self) -> &'static str {
        match self {
            Stop::Converged => "converged",
            Stop::Stalled => "line_search_stalled",
            Stop::IterationLimit => "iteration_limit",
            Stop::GaveUp => "gave_up",
            Stop::Fixed => "fixed",
            Stop::Continued => "continued",
            Stop::Deadline => "deadline",
        }
    }
}

/// Stationarity residual under which a solve's end is a KKT point: less
/// than 1e-3 Ds of path loss per radian of alteration or per hold unit, to
/// first order, left unexplained by nonnegative costate jumps.
pub const STATIONARY: f64 = 1e-3;

impl<'a> Spec<'a> {
    /// A hard-constrained solve of `layout` at `speed` with default settings.
    pub fn new(problem: &'a Problem, layout: Layout, speed: f64) -> Spec<'a> {
        Spec {
            problem,
            layout,
            speed,
            allowance: Vec::new(),
            shortfall_first: false,
            held: Vec::new(),
            margin: 0.0,
            start: Vec::new(),
            max_iterations: SOLVE_ITERATIONS,
            give_up: None,
            restarts: 0,
            required: (0..problem.targets.len()).map(|j| problem.required(j)).collect(),
            deadline: Deadline::NONE,
            limits: Vec::new(),
        }
    }

    fn n(&self) -> usize {
        self.layout.len() + self.shortfall_first as usize
    }

    fn own_bounds(&self, i: usize) -> (f64, f64) {
        if i >= self.layout.len() {
            (0.0, MAX_SHORTFALL)
        } else if self.layout.is_hold(i) {
            (0.0, MAX_HOLD)
        } else {
            (-MAX_ALTERATION, MAX_ALTERATION)
        }
    }

    /// [`Self::own_bounds`] narrowed by [`Self::limits`].
    fn bounds(&self, i: usize) -> (f64, f64) {
        let (mut lo, mut hi) = self.own_bounds(i);
        for l in self.limits.iter().filter(|l| l.0 == i) {
            lo = lo.max(l.1);
            hi = hi.min(l.2).max(lo);
        }
        (lo, hi)
    }

    pub(super) fn project(&self, z: &mut [f64]) {
        for (i, x) in z.iter_mut().enumerate() {
            let (lo, hi) = self.bounds(i);
            *x = x.clamp(lo, hi);
        }
    }

    /// How much of the elastic form's shortfall `s` target `j` is allowed.
    fn slack(&self, j: usize, s: f64) -> f64 {
        if self.held.get(j).copied().unwrap_or(false) { 0.0 } else { s }
    }

    pub fn wanted(&self, j: usize) -> f64 {
        let req = self.required[j];
        // A target inside its (grown) domain at t = 0 must only come no
        // closer: its start is on the limit, so no margin can be asked
        // there. Asked less than its distance now (a requirement remembered
        // or relaxed), it is asked as much of the margin as the start leaves.
        let room = self.start.get(j).map_or(0.0, |g| (g - req).max(0.0));
        let margin = if req >= self.problem.asked(j) { self.margin } else { self.margin.min(room) };
        req + margin - self.allowance.get(j).copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::model::Target;

    /// The margin asked of each target: all of it at Ds; none for a target
    /// inside its domain whose start is its limit; as much as the start
    /// leaves for one asked less than its present distance (a remembered or
    /// relaxed bar), so that a replan has room above its bar for a cycle's
    /// slip.
    #[test]
    fn the_margin_is_what_the_start_leaves() {
        let tg = |north| Target::new(1, Vec2::new(0.0, north), 0.0, 0.0);
        let p = Problem::north_at_10(vec![tg(5000.0), tg(1500.0), tg(1500.0), tg(1500.0)], 1852.0);
        let mut spec = Spec::new(&p, Layout::legs(false, 1), 10.0);
        spec.margin = 0.002;
        spec.start = (0..4).map(|j| p.start_clearance(j)).collect();
        let g = 1500.0 / 1852.0;
        spec.required = vec![1.0, g, g - 0.001, g - 0.01];
        let wanted: Vec<f64> = (0..4).map(|j| spec.wanted(j) - spec.required[j]).collect();
        assert!((wanted[0] - 0.002).abs() < 1e-12, "{}", wanted[0]);
        assert!(wanted[1].abs() < 1e-12, "{}", wanted[1]);
        assert!((wanted[2] - 0.001).abs() < 1e-12, "{}", wanted[2]);
        assert!((wanted[3] - 0.002).abs() < 1e-12, "{}", wanted[3]);
    }
}
