//! The maximum-principle planner (the paper's Algorithm 1, on the corrected
//! problem of PROBLEM.md).
//!
//! The maximum principle fixes the form of an optimal manoeuvre: full-rudder
//! turns (`delta = delta_max sign(l_r)`) between straight legs (singular
//! arcs, `l_r = 0`, r = 0), the legs' headings changing only where the path
//! touches a moving domain, where the position costate jumps outward
//! ([`manoeuvre`], [`turn`]). The distance constraint is of third order, so
//! it is met mostly at isolated touch points: a path along a moving domain
//! touches it at several points, each a constraint of its own, and more
//! legs follow it closer (`Settings::max_legs`). Where the best plan's legs
//! meet one domain again and again, a boundary arc rides it instead: the
//! control that keeps the constraint's third derivative at zero, from the
//! first touch to the last (`Settings::boundary_arcs`); where the legs after
//! it meet another domain, a second arc rides that one. For a given arc
//! structure the switching and junction times are found by Newton steps on
//! the junction and stationarity conditions with exact sensitivities
//! ([`shooting`]); the
//! costates, the Hamiltonian and the switching function of the result are
//! then computed on their own and reported ([`costate`]).
//!
//! The problem is not convex: a target can be passed ahead or astern, to
//! port or to starboard. The driver here is the paper's multi-stage loop:
//! one leg first (turn, hold, return) on both sides from a screened set of
//! initial guesses, then a further leg for the next most dangerous target
//! while one is still violated or a second leg pays, then the speed-change
//! branch when no course alteration keeps every distance; and when nothing
//! keeps every distance, the largest shortfall is minimised first and the
//! path loss second. The previous cycle's solution is the first guess of
//! the next (warm start).
//!
//! The driver is one `Search` (here: what it asks, how a guess is solved and
//! ranked), its parts each in a file of its own: `stages.rs` the stages at
//! one speed, `polish.rs` the boundary arcs and the tail leg of the plan
//! chosen, `speed.rs` the whole search and the speed-change branch,
//! `escape.rs` the targets beyond escape and the best effort, `seed.rs` dp's
//! lattice paths as seeds, `warm.rs` the warm start, `repair.rs` the
//! repair of a plan still short at the end. `Pmp::plan` below runs them,
//! and searches a plan still short again in the mirror image.

pub mod costate;
pub mod lattice;
pub mod layout;
pub mod manoeuvre;
pub mod shooting;
pub mod smooth;
pub mod touch;
pub mod turn;

mod canonical;
mod escape;
mod numeric;
mod polish;
mod rank;
mod repair;
pub mod report;
mod rules;
mod search;
mod seed;
mod speed;
mod stages;
mod warm;

use super::dp::Dp;
use super::{Deadline, Method, Plan, Planner, Problem, finish};
use crate::units::wrap_pi;
use manoeuvre::{Layout, rudder_arcs};
use rank::{ROUTE_SLACK_M, better, lead, ranks_first, shaped_by};
use report::{Diagnostics, Shape};
use search::{Flight, GRADED_ITERATIONS, RESTARTS, Read, Search, THREADING_TARGETS};
use shooting::{Outcome, SETTING_BAND, Spec};

/// Most legs a manoeuvre of the search may have (an initial hold and seven
/// legs).
pub const MAX_LEGS: usize = (shooting::MAX_UNKNOWNS - 1) / 2;
/// Most legs a lattice path is read as (the seed's; then as [`MAX_LEGS`]
/// and as four too): dp weaves through a crowd in more legs than the
/// search builds, and read in as few as the search's, the joined legs cut
/// corners of the lattice's path into domains, where the solves from them
/// stall a little short. (The ten-leg plan gets no boundary arc or tail: no
/// room is left among the unknowns.)
pub const SEED_LEGS: usize = (shooting::MAX_SEED_UNKNOWNS - 1) / 2;

/// Most legs by default: the paper's plans take up to four, and each more
/// costs a stage of solves for little path.
const DEFAULT_MAX_LEGS: usize = 4;
/// Speeds tried by default, fractions of V0: full, the paper's steps down,
/// and dp's slowest (1/4).
const DEFAULT_SPEED_FACTORS: [f64; 5] = [1.0, 0.75, 0.5, 0.3, 0.25];
/// The planning margin by default, metres: the plan files' rows, rudder
/// held a second each, stray from the search's flight by decimetres.
const DEFAULT_MARGIN_M: f64 = 2.0;
/// Guesses sampled per stage by default while no plan keeps every
/// distance: enough to find a basin that keeps them among a crowd.
const DEFAULT_SAMPLES: usize = 100;

/// Tuning of the maximum-principle planner. Read from a configuration's
/// `[pmp]` table, the keys left out take [`Settings::daemon`]'s values.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(default = "Settings::daemon", deny_unknown_fields)]
pub struct Settings {
    /// Most legs in a manoeuvre (stages of Algorithm 1), at most
    /// [`MAX_LEGS`].
    pub max_legs: usize,
    /// Most legs while the best plan still falls short of a distance asked
    /// (beyond what its escape explains): Algorithm 1 adds stages until
    /// every target is passed, and a crowd boxing own ship in takes more
    /// than `max_legs` to thread. Never fewer than `max_legs`.
    pub max_legs_while_short: usize,
    /// Newton iterations per solve.
    pub max_iterations: usize,
    /// Speeds tried, as fractions of V0, when no course alteration is
    /// feasible (the paper's "change of speed"). The slowest is dp's
    /// slowest: a target stopped close ahead is escaped further at 1/4
    /// than at 0.3 of V0.
    pub speed_factors: Vec<f64>,
    /// Extra clearance planned for, metres, so the plan-file rows (rudder
    /// held per second) keep the required distance.
    pub margin_m: f64,
    /// Initial guesses refined per side and stage.
    pub starts_per_side: usize,
    /// Guesses sampled over the whole space per stage while no plan keeps
    /// every distance.
    pub samples: usize,
    /// Whether a plan may ride a target's domain on a boundary arc where
    /// its legs meet that domain again and again.
    pub boundary_arcs: bool,
    /// Most boundary arcs in a plan (at most [`manoeuvre::MAX_RIDES`]).
    pub max_boundary_arcs: usize,
    /// Whether the plan's last leg is searched again as a tail of its own
    /// (see `Search::tail`): one leg more than `max_legs` at most.
    pub tail_leg: bool,
    /// Whether a cold plan among three targets or more, or one still short
    /// of a distance asked, is solved again from dp's lattice path (see
    /// `Search::lattice`).
    pub lattice_seed: bool,
    /// Whether a cold plan still short of a distance beyond PROBLEM.md's
    /// tolerance after it all is searched again in the situation's mirror
    /// image, its plan reflected back (see `Pmp::plan`): about twice the
    /// time of such a plan.
    pub mirror_when_short: bool,
    /// Whether a cold plan still short beyond PROBLEM.md's tolerance is
    /// repaired at the end: its structure's best effort at the other
    /// speeds asked, then a leg more while that lowers its largest
    /// shortfall (`repair.rs`).
    pub repair_when_short: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_legs: DEFAULT_MAX_LEGS,
            max_legs_while_short: MAX_LEGS,
            max_iterations: shooting::SOLVE_ITERATIONS,
            speed_factors: DEFAULT_SPEED_FACTORS.to_vec(),
            margin_m: DEFAULT_MARGIN_M,
            starts_per_side: 1,
            samples: DEFAULT_SAMPLES,
            boundary_arcs: true,
            max_boundary_arcs: manoeuvre::MAX_RIDES,
            tail_leg: true,
            lattice_seed: true,
            mirror_when_short: true,
            repair_when_short: true,
        }
    }
}

/// The daemon's planning margin, metres: its plans are flown by a steering
/// gear that lags them, and near a closest approach the lag is metres
/// (`tests/closed_loop_lockstep.rs` flies the loop at 2 m and at 5 m).
pub const DAEMON_MARGIN_M: f64 = 5.0;

impl Settings {
    /// The daemon's settings: the defaults with [`DAEMON_MARGIN_M`] and no
    /// tail leg (with one, the warm replans of the boxed-in lock-step loop
    /// among 50 targets fall short of a target for some cycles).
    pub fn daemon() -> Settings {
        Settings { margin_m: DAEMON_MARGIN_M, tail_leg: false, ..Settings::default() }
    }
}

/// The maximum-principle planner, with the previous cycle's solution kept
/// for a warm start.
#[derive(Debug, Clone, Default)]
pub struct Pmp {
    pub settings: Settings,
    warm: Option<Warm>,
    /// The lattice search whose paths seed a cold plan (it keeps its turn
    /// table between plans).
    lattice: Dp,
    /// The last search's largest shortfall that a target beyond escape
    /// sets by itself (its escape alone lacks as much), metres; 0 where none.
    unavoidable_m: f64,
}

/// The previous cycle's solution.
#[derive(Debug, Clone)]
struct Warm {
    layout: Layout,
    z: Vec<f64>,
    /// Speed as a fraction of V0.
    speed_factor: f64,
    /// Its largest shortfall, normalised.
    worst: f64,
    /// The normalised distance it keeps of each target, by target id.
    kept: Vec<(u32, f64)>,
    /// Its problem's clock at t = 0 and its schedule, to pick it up where
    /// the ship now is.
    time: f64,
    sched: Vec<manoeuvre::Arc<f64>>,
    /// Its start heading off the course, rad: the initial hold's.
    hold_heading: f64,
    /// Its problem's target ids in its order: the boundary arcs' targets
    /// are indices, and the next cycle's problem may list the targets
    /// otherwise (the canonical order follows the ranges).
    ids: Vec<u32>,
    /// Its search ran every phase (no deadline cut it short): where not,
    /// it does not stand alone next cycle but competes with a new search.
    complete: bool,
}

impl Pmp {
    pub fn new(settings: Settings) -> Self {
        Pmp { settings, warm: None, lattice: Dp::default(), unavoidable_m: 0.0 }
    }
}

/// How far a warm replan may fall short of this cycle's best escape from
/// a target beyond escape, as a fraction of Ds.
const ESCAPE_SLACK: f64 = 1e-3;

/// A cold search's best in a problem's mirror image, reflected back into
/// the problem (`Pmp::plan`), and what the search took.
struct Mirrored {
    outcome: Outcome,
    solves: usize,
    iterations: usize,
}

/// The whole cold search (stages, lattice seed, best effort) of `problem`'s
/// mirror image ([`Problem::mirrored`]), its plan reflected back
/// ([`manoeuvre::reflected`]).
fn in_the_mirror_image(
    problem: &Problem,
    settings: &Settings,
    lattice: &mut Dp,
    deadline: Deadline,
) -> Mirrored {
    let mirror = problem.mirrored();
    let mut search = Search::of(&mirror, settings);
    search.deadline = deadline;
    // The plan in hand is the caller's: the mirror image's search may be
    // cut short anywhere, its best so far competing with it.
    search.armed = true;
    let full = search.full(lattice);
    let mut best = search.lattice(lattice, full);
    if best.worst > 0.0 && !search.out_of_time() {
        best = search.best_effort(best);
    }
    let z = manoeuvre::reflected(&best.layout, &best.z);
    Mirrored { outcome: Outcome { z, ..best }, solves: search.solves, iterations: search.iterations }
}

impl Planner for Pmp {
    fn method(&self) -> Method {
        Method::Pmp
    }

    fn plan(&mut self, problem: &Problem) -> Plan {
        self.plan_within(problem, Deadline::NONE)
    }

    /// The search's phases in order (warm start, staged search, lattice
    /// seed, best effort, mirror image, repair), each skipped once `deadline` has
    /// passed: the plan is then the best candidate so far, ranked as the
    /// search ranks (every distance kept first, then the least shortfall,
    /// then the least path loss). A plan cut short leaves its warm start
    /// marked so: the next cycle searches again and keeps the better.
    /// The targets are searched by id (`canonical.rs`), and the plan
    /// reported in the caller's order. A cold plan that keeps not every
    /// distance is searched again with the targets nearest first, and the
    /// better best effort (`rank::plan_ranks_first`) is the plan, its
    /// warm start the one kept.
    fn plan_within(&mut self, problem: &Problem, deadline: Deadline<'_>) -> Plan {
        let cold = self.warm.is_none();
        let by_id = canonical::order(problem);
        let plan = self.plan_listed(problem, &by_id, deadline);
        // A shortfall a target beyond escape sets by itself is no order's.
        let unavoidable = self.unavoidable_m + rank::FEASIBILITY_TOLERANCE * problem.safe_distance;
        if plan.feasible || -plan.smallest_margin() <= unavoidable || !cold || deadline.passed() {
            return plan;
        }
        let again = canonical::nearest_first(problem);
        if again == by_id {
            return plan;
        }
        let first_warm = self.warm.take();
        let other = self.plan_listed(problem, &again, deadline);
        if rank::plan_ranks_first(&other, &plan, problem.safe_distance) {
            return other;
        }
        self.warm = first_warm;
        plan
    }
}

impl Pmp {
    /// [`Self::plan_in_order`] of `problem` with its targets in `order`,
    /// the plan reported in `problem`'s.
    fn plan_listed(&mut self, problem: &Problem, order: &[usize], deadline: Deadline<'_>) -> Plan {
        if canonical::is_identity(order) {
            return self.plan_in_order(problem, deadline);
        }
        let searched = problem.permuted(order);
        let plan = self.plan_in_order(&searched, deadline);
        canonical::in_problem_order(problem, order, plan)
    }

    /// [`Planner::plan_within`] of `problem` in its own order.
    fn plan_in_order(&mut self, problem: &Problem, deadline: Deadline<'_>) -> Plan {
        match problem.rules.as_ref().filter(|r| r.any()) {
            Some(rules) => self.plan_by_the_rules(problem, rules, deadline),
            None => self.plan_searched(problem, deadline, None),
        }
    }
}

impl Pmp {
    /// [`Planner::plan_within`]'s search, every solve held to `limits`
    /// (the COLREGs duties as bounds, `rules.rs`; the mirror image, whose
    /// sides are the other way round, only without them).
    fn plan_searched(
        &mut self,
        problem: &Problem,
        deadline: Deadline<'_>,
        limits: Option<rules::Limits>,
    ) -> Plan {
        let mut search = Search::of(problem, &self.settings);
        search.deadline = deadline;
        search.limits = limits;
        // The rules' speed-change branch stands alone (`rules.rs`).
        let slower = limits.is_some_and(|l| l.slower);
        let (chosen, warm_used) = if slower {
            (Some(search.slower_for_the_rules()), false)
        } else {
            warm_or_cold(self.warm.as_ref(), &mut self.lattice, &mut search)
        };
        let mut best = match chosen {
            Some(o) => o,
            None => return finish(problem, Method::Pmp, problem.speed, &[], Default::default()),
        };
        // (A warm start already carries last cycle's best effort.)
        if best.worst > 0.0 && !warm_used && !slower && !search.out_of_time() {
            best = best_effort_keeping_the_rest(&mut search, best);
        }
        let mut mirror_image = false;
        if best.worst > search.feasibility
            && !search.replanning
            && self.settings.mirror_when_short
            && search.limits.is_none()
            && !search.out_of_time()
        {
            let m = in_the_mirror_image(problem, &self.settings, &mut self.lattice, deadline);
            search.solves += m.solves;
            search.iterations += m.iterations;
            let reflected = search.rescored(&m.outcome);
            if ranks_first(&reflected, &search.rescored(&best), search.tol) {
                best = reflected;
                mirror_image = true;
            }
        }
        let best = search.repaired(best);
        self.unavoidable_m = search.escape_shortfall() * problem.domain.nominal_radius();
        let complete = !deadline.passed();
        let flight = search.row_flight(&best.layout, best.speed, &best.z);
        let (warm, planned_worst) = remembered(problem, &best, &flight, complete);
        self.warm = warm;
        let shape = Shape { warm_used, mirror_image, complete, planned_worst };
        let diag = crate::plan::diagnostics::Diagnostics::Pmp(Box::new(Diagnostics::of(
            problem, &search, &best, &shape,
        )));
        finish(problem, Method::Pmp, best.speed, &rudder_arcs(&flight.0), diag)
    }
}

/// Last cycle's plan, where it still stands; otherwise the cold search
/// (staged search, lattice seed) with last cycle's plan competing.
/// Returns the plan chosen and whether it is the warm start's.
fn warm_or_cold(warm: Option<&Warm>, lattice: &mut Dp, search: &mut Search) -> (Option<Outcome>, bool) {
    let problem = search.problem;
    // A replan starts from last cycle's solution: when it still keeps
    // every distance it kept (the situation moved on by one cycle, not
    // its structure), it is the plan; otherwise the full search runs.
    // A warm plan not good enough to stand alone still competes with the
    // full search's: a cold search in a crowd may find worse than last
    // cycle's manoeuvre continued, and must not replace it.
    let mut warm_candidate = None;
    if let Some(w) = warm {
        search.replanning = true;
        // The same unavoidable shortfalls as the full search would ask.
        let bounds = search.escape_bounds(problem.speed * w.speed_factor);
        let escaping = bounds.iter().any(|b| *b > 0.0);
        search.relax(&bounds);
        search.keep_warm_clearance(w, &bounds);
        // Once the danger is past, no manoeuvre at all (or straight back
        // to the course) beats any warm start.
        let back = search.solve(&search.spec(Layout::legs(false, 0), problem.speed), &[]);
        let o = if back.worst <= 0.0 { back } else { search.warm(w) };
        search.armed = true;
        // Where a target is beyond escape, last cycle's manoeuvre refined
        // may miss this cycle's best escape from it by a little (the two
        // are found apart): within 0.1 % of Ds it stands, and so does
        // one no shorter than last cycle's plan (never more short than
        // that, so a shortfall cannot grow cycle on cycle). A warm plan
        // that falls short where no target is beyond escape is not
        // kept: the full search may find every distance kept. Nor is
        // one whose search was cut short by its deadline: the search
        // runs again, and the better of the two is the plan.
        let stands = o.worst <= 0.0
            || (escaping && (o.worst <= ESCAPE_SLACK || (w.worst > 0.0 && o.worst <= w.worst)));
        if stands && w.complete {
            return (Some(o), true);
        }
        warm_candidate = Some(o);
    }
    if warm_candidate.is_some() && search.out_of_time() {
        return (warm_candidate, true);
    }
    let full = cold(lattice, search);
    match warm_candidate {
        Some(o) if ranks_first(&search.rescored(&o), &search.rescored(&full), search.tol) => (Some(o), true),
        _ => (Some(full), false),
    }
}

/// The cold search: the staged search at each speed, then dp's lattice
/// paths as seeds, and the best effort of a plan short by less than
/// PROBLEM.md's tolerance where a seed replaced it.
fn cold(lattice: &mut Dp, search: &mut Search) -> Outcome {
    let searched = search.full(lattice);
    let full = search.lattice(lattice, searched.clone());
    // The search's plan short by less than PROBLEM.md's tolerance, and a
    // seed's plan that keeps every distance in its place: the best
    // effort from the search's may keep them too, for less path.
    if searched.worst > search.tol
        && searched.worst <= search.feasibility
        && full.z != searched.z
        && !search.out_of_time()
    {
        let effort = search.best_effort(searched);
        if ranks_first(&search.rescored(&effort), &search.rescored(&full), search.tol) {
            return effort;
        }
    }
    full
}

/// Keeps `best` for the next cycle's warm start; returns its largest
/// shortfall as its rows fly (normalised), against the unrelaxed Dreq.
fn remembered(problem: &Problem, best: &Outcome, flight: &Flight, complete: bool) -> (Option<Warm>, f64) {
    // Each target's shortfall as the rows fly, against its unrelaxed
    // Dreq (`Spec::new` asks it), is what the next cycle is asked to
    // keep, and the largest is the plan's as planned.
    let (sched, pts) = (&flight.0, &flight.1);
    let short = Spec::new(problem, best.layout, best.speed).shortfalls_of(pts);
    let planned_worst = short.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let warm = (best.layout.legs > 0).then(|| {
        let kept = problem.targets.iter().zip(short).enumerate();
        Warm {
            layout: best.layout,
            z: best.z.clone(),
            speed_factor: best.speed / problem.speed,
            worst: best.worst,
            kept: kept.map(|(j, (t, s))| (t.id, problem.required(j) - s)).collect(),
            time: problem.time,
            sched: sched.clone(),
            hold_heading: wrap_pi(problem.start.psi - problem.course),
            ids: problem.targets.iter().map(|t| t.id).collect(),
            complete,
        }
    });
    (warm, planned_worst)
}

/// The best effort from `best`, which keeps not every distance: the largest
/// shortfall first, then the path loss; and where that still leaves short
/// targets that do not set its shortfall, another way through that keeps
/// them ranks first, however short of the rest, if it ends on the route as
/// well.
fn best_effort_keeping_the_rest(search: &mut Search, best: Outcome) -> Outcome {
    let best = search.best_effort(best);
    if !search.replanning
        && !search.out_of_time()
        && !search.keeps_the_rest_of_dreq(&best)
        && let Some(o) = search.another_way_keeping_the_rest(&best)
        && search.keeps_the_rest_of_dreq(&o)
        && (o.route_miss <= ROUTE_SLACK_M || o.route_miss <= search.rescored(&best).route_miss)
    {
        return o;
    }
    best
}
