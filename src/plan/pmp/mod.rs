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
//! it meet another domain, a second arc rides that one (on the paper's
//! j = 34, 13 % less path than four legs). For a given arc structure the switching and
//! junction times are found by Newton steps on the junction and
//! stationarity conditions with exact sensitivities ([`shooting`]); the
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

pub mod costate;
pub mod lattice;
pub mod manoeuvre;
pub mod shooting;
pub mod smooth;
pub mod turn;

use super::dp::Dp;
use super::{Method, Plan, Planner, Problem, finish};
use crate::geo::Vec2;
use crate::units::wrap_pi;
use manoeuvre::{Layout, OFF_COURSE, STEADY_RATE, rudder_arcs};
use serde_json::{Map, Value, json};
use shooting::{Outcome, Spec};

/// Most legs a manoeuvre of the search may have (an initial hold and seven
/// legs).
pub const MAX_LEGS: usize = (shooting::MAX_UNKNOWNS - 1) / 2;
/// Most legs a lattice path is read as (the seed's; then as [`MAX_LEGS`]
/// and as four too): dp weaves through a crowd in more legs
/// than the search builds. Read as seven legs, held-out 8011 (38 targets)
/// lost 4155 m where dp loses 3633 m, its solves from dp's legs stalling
/// 9 m short; 2017 to the route fell 15.5 m short where dp keeps every
/// distance. Read as ten, both keep every distance with less path than
/// dp. (The ten-leg plan gets no boundary arc or tail: no room is left.)
pub const SEED_LEGS: usize = (shooting::MAX_SEED_UNKNOWNS - 1) / 2;

/// Tuning of the maximum-principle planner.
#[derive(Debug, Clone, PartialEq)]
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
    /// feasible (the paper's "change of speed").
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
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_legs: 4,
            max_legs_while_short: MAX_LEGS,
            max_iterations: 40,
            speed_factors: vec![1.0, 0.75, 0.5, 0.3],
            margin_m: 2.0,
            starts_per_side: 1,
            samples: 100,
            boundary_arcs: true,
            max_boundary_arcs: manoeuvre::MAX_RIDES,
            tail_leg: true,
            lattice_seed: true,
            mirror_when_short: true,
        }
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
}

impl Pmp {
    pub fn new(settings: Settings) -> Self {
        Pmp { settings, warm: None, lattice: Dp::default() }
    }
}

/// The largest of the escapes' shortfalls `bounds` (normalised): what the
/// best effort falls short by at least.
fn lead(bounds: &[f64]) -> f64 {
    bounds.iter().copied().fold(0.0, f64::max)
}

/// A candidate is better when it ends on the route (return-to-route: the
/// terminal condition is no distance to trade), then when it keeps more
/// distance (to the 0.1 % level), then when it loses less path.
fn better(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    let (ra, rb) = (a.route_miss <= ROUTE_SLACK_M, b.route_miss <= ROUTE_SLACK_M);
    if ra != rb {
        return ra;
    }
    if !ra {
        return a.route_miss < b.route_miss;
    }
    let (fa, fb) = (a.worst <= tol, b.worst <= tol);
    match (fa, fb) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.path_loss < b.path_loss - 1e-6,
        (false, false) => {
            a.worst < b.worst - 1e-9 || (a.worst <= b.worst + 1e-9 && a.path_loss < b.path_loss)
        }
    }
}

/// How many targets set `o` (a touch with a multiplier).
fn shaped_by(o: &Outcome) -> usize {
    o.multipliers.iter().map(|(t, _)| t.target).collect::<std::collections::BTreeSet<usize>>().len()
}

/// Which dp path was smoothed, read in how many legs at most
/// ([`Search::smoothed_read`]).
type SmoothedKey = (u64, u64, usize, usize);

/// A read of dp's path as legs: its layout and unknowns, if it reads.
type Read = Option<(Layout, Vec<f64>)>;

struct Search<'a> {
    problem: &'a Problem,
    required: Vec<f64>,
    /// Each target's normalised distance at t = 0.
    start: Vec<f64>,
    settings: &'a Settings,
    tol: f64,
    margin: f64,
    solves: usize,
    iterations: usize,
    /// Escapes from targets beyond escape (one leg each, at the speed they
    /// were found for): the best effort's first leg is nearly theirs.
    seeds: Vec<Outcome>,
    /// The largest shortfall of the best candidate so far.
    best_worst: Option<f64>,
    /// A replan from last cycle's plan (the daemon's): the graded start is
    /// not tried (`Self::graded`).
    replanning: bool,
    /// dp's lattice paths once planned (at full speed; at its own choice of
    /// speed): the seed may be asked twice in one plan ([`Self::full`]).
    dp_paths: (Option<Plan>, Option<Plan>),
    /// dp's short paths smoothed and read ([`Self::smoothed_read`]), by
    /// the path (its speed's and path loss's bits, its rows) and the most
    /// legs read: the lattice seed and the best effort's reads against
    /// Dreq ask the same paths, and each smoothing costs 4-30 ms.
    smoothed: Vec<(SmoothedKey, Read)>,
}

/// Targets within this many seconds of closing (at both speeds) of their
/// required distance at t = 0 may lie beyond any escape: their own
/// unavoidable shortfall is measured first.
const ESCAPE_HORIZON_S: f64 = 300.0;
/// Sampled guesses refined per side (more than one: the sampled landscape
/// has several basins near the best).
const SAMPLED_STARTS: usize = 2;
/// The second and third stages sample their whole space where the plan
/// keeps every distance among this many targets or more (against one or
/// two, threads between targets are few, and j = 2's plan would cost ten
/// times as long).
const THREADING_TARGETS: usize = 3;
/// Sampled guesses refined per side at the third stage: one (two, and the
/// fourth stage sampled too, find more, but j = 34 then takes 12 ms).
const THIRD_STAGE_SAMPLED_STARTS: usize = 1;
/// Crossing guesses refined per side at the second stage (two find no
/// more on the family, at twice the price).
const CROSSING_STARTS: usize = 1;
/// A plan ends on the route within this many metres: half PROBLEM.md's
/// 50 m, as the rows fly a little apart from the search's flight.
const ROUTE_SLACK_M: f64 = 25.0;
/// How far a warm replan may fall short of this cycle's best escape from
/// a target beyond escape, as a fraction of Ds.
const ESCAPE_SLACK: f64 = 1e-3;
/// An elastic solve still this far (a fraction of Ds) behind the best
/// candidate's largest shortfall after [`GIVE_UP_AFTER`] iterations stops.
const GIVE_UP_BEHIND: f64 = 0.05;
const GIVE_UP_AFTER: usize = 6;
/// Candidates that fall short of the distances asked by no more than this
/// (a fraction of Ds; a tenth of PROBLEM.md's tolerance, within the
/// planning margin) are ranked as keeping them, by path loss: a few
/// decimetres of clearance are not worth kilometres of detour.
const RANKING_TOLERANCE: f64 = 5e-4;
/// PROBLEM.md's tolerance on every distance, as a fraction of Ds.
const FEASIBILITY_TOLERANCE: f64 = 0.005;
/// A boundary arc rides this far (normalised) outside what is asked of its
/// target, so that its own touches are not active constraints.
const RIDE_CLEARANCE: f64 = 1e-4;
/// Newton iterations of a boundary arc's refinement, each phase (its
/// flight is the costliest: the law every 5 s). From the legs' plan, three
/// reach within 0.03 % of eight's path loss on j = 34 and j = 18 (0.24 %
/// on the seeded family) in half the time.
const RIDE_ITERATIONS: usize = 3;
/// Boundary arcs are tried among this many targets or more: against one or
/// two the legs come within 0.1 % of the direct optimum (tests/direct.rs),
/// and the refinement would cost j = 2 as much as its plan again (an arc
/// about its two touches of target 1, 0.09 % less path).
const ARC_TARGETS: usize = 3;
/// Shortest boundary arc guessed, seconds: one about a single touch.
const RIDE_GUESS_S: f64 = 60.0;
/// Single touches given an arc guess where no domain is met twice: those
/// of the largest multipliers. The largest alone missed situation 1002's
/// (three targets): 4.5 % above the direct optimum, 0.14 % with two.
const SINGLE_TOUCH_ARC_GUESSES: usize = 2;
/// Newton iterations of the tail's solve (three unknowns): from its
/// guesses, eight reach within 0.1 % of forty's path loss on j = 34
/// (1248.6 m against 1247.3 m; twelve, 1248.4 m, cost j = 34 1 % more,
/// which its 10 ms did not have to spare once the touch points were apart).
const TAIL_ITERATIONS: usize = 8;
/// How far (normalised) the tail may come inside what a target is asked
/// with the margin, beyond what the plan did: its solve's convergence on
/// an active touch (2 cm of Ds).
const TAIL_SLACK: f64 = 1e-5;
/// Most legs a plan may have for a boundary arc to fit among the unknowns
/// wherever its touches lie (an arc within one leg splits it in two).
const ROOMY_LEGS: usize = (shooting::MAX_UNKNOWNS - 4) / 2;
/// Plans each round of arcs goes on from: the best and the next. From the
/// best alone (greedy), the first arc taken can lead the second round
/// away from a better pair (with two single-touch guesses, situation 2079
/// lost 3.3 % more path that way).
const RIDE_BEAM: usize = 2;
/// The shortest wait on the course (hundreds of seconds) before the first
/// turn for which a graded start is tried.
const GRADED_HOLD: f64 = 1.0;
/// Iterations of a graded start's solve, and of a lattice path's.
const GRADED_ITERATIONS: usize = 160;
/// Fresh starts of the curvature that the solves refining a chosen plan
/// (the graded start's and the lattice seed's, 160 iterations each, and the
/// best effort's two phases) may take where the line search stalls short
/// of a KKT point. On the three seeded families, up to three: 3051 −103 m,
/// 4049 −88 m, 2066 1130.4 → 1127.2 m (within 1 % of dp's 1116.8 m), 3073
/// +12 m (0.09 %) the most lost; in the best effort, 2072 falls 8.3 m short
/// instead of 43.7 m (within PROBLEM.md's tolerance), 4016 with 133 m less
/// path. More gain nothing. In every solve they moved the family's plans
/// both ways (2000–2079 +1.9 %): the search is tuned to its solves as they
/// are.
const RESTARTS: usize = 3;
/// Most legs a lattice path is read as, besides [`MAX_LEGS`]: fewer legs,
/// each joining more of the lattice's, start a solve in another basin.
const LATTICE_FEW_LEGS: usize = 4;
/// Against one or two targets, the lattice seed runs where the encounter
/// on the heading held would end this many seconds on or later
/// (`Search::encounter_end`, `Search::lattice`): j = 2's ends at 556 s.
const LONG_ENCOUNTER_S: f64 = 1000.0;

/// A guess kept by [`Search::refine`]'s screening: its rank (largest
/// shortfall, at least the ranking tolerance, then path loss) and its
/// largest shortfall as screened.
struct Screened {
    rank: (f64, f64),
    worst: f64,
    z: Vec<f64>,
}

impl<'a> Search<'a> {
    /// A search of `problem`, each target asked `required` (normalised),
    /// nothing solved yet.
    fn new(
        problem: &'a Problem,
        required: Vec<f64>,
        start: Vec<f64>,
        settings: &'a Settings,
        tol: f64,
        margin: f64,
    ) -> Search<'a> {
        Search {
            problem,
            required,
            start,
            settings,
            tol,
            margin,
            solves: 0,
            iterations: 0,
            seeds: Vec::new(),
            best_worst: None,
            replanning: false,
            dp_paths: (None, None),
            smoothed: Vec::new(),
        }
    }

    /// The search of a whole plan: every target asked its Dreq, ranked at
    /// [`RANKING_TOLERANCE`], the settings' margin planned beyond.
    fn of(problem: &'a Problem, settings: &'a Settings) -> Search<'a> {
        Search::new(
            problem,
            (0..problem.targets.len()).map(|j| problem.required(j)).collect(),
            (0..problem.targets.len()).map(|j| problem.start_clearance(j)).collect(),
            settings,
            RANKING_TOLERANCE,
            settings.margin_m / problem.domain.nominal_radius(),
        )
    }

    /// Each target's unavoidable shortfall at `speed`, normalised: what the
    /// best manoeuvre against that target alone still lacks (zero for
    /// nearly every target). Asking exactly that of those targets, and Dreq
    /// of the rest, turns the best effort into a regular problem whose
    /// optimum is the lexicographic one of PROBLEM.md (largest shortfall
    /// first, path loss second) whenever the targets' shortfalls do not
    /// interact; when they do, the search still starts from the smaller gap.
    fn escape_bounds(&mut self, speed: f64) -> Vec<f64> {
        let mut bounds = vec![0.0; self.problem.targets.len()];
        let mut seeds = Vec::new();
        for (j, bound) in bounds.iter_mut().enumerate() {
            let Some(o) = self.escape(j, speed) else { continue };
            *bound = o.worst.max(0.0);
            if o.worst > 0.0 && o.layout.legs > 0 {
                seeds.push(o);
            }
        }
        // (Kept for every speed asked: the search picks its speed's.)
        self.seeds.retain(|o| o.speed != speed);
        self.seeds.extend(seeds);
        bounds
    }

    /// The best escape from target `j` alone at `speed`; None where it is
    /// out of reach within the escape horizon or a hard turn escapes it.
    fn escape(&mut self, j: usize, speed: f64) -> Option<Outcome> {
        let p = self.problem;
        let tg = &p.targets[j];
        let range = (p.start.pos - tg.pos).norm();
        let reach = self.required[j] * p.domain.nominal_radius() + (speed + tg.vel.norm()) * ESCAPE_HORIZON_S;
        if range > reach {
            return None;
        }
        // An escape is one leg, turned away and run: back to the course at
        // its end, not to the route (one leg cannot cross back; asked to,
        // it found no leg at all, and the hold's shortfall was taken as
        // the target's unavoidable one).
        let single = Problem { mode: crate::scenario::Mode::ReturnToCourse, ..p.only(j) };
        // Most near targets are escaped by a hard turn either way.
        if self.turned_away(&single, j, speed) {
            return None;
        }
        // Against one target the escape is one leg: turn away and run
        // (no boundary arc: an escape does not ride the domain it flees).
        let settings = Settings {
            max_legs: 1,
            max_legs_while_short: 1,
            samples: 0,
            boundary_arcs: false,
            ..self.settings.clone()
        };
        let mut sub =
            Search::new(&single, vec![self.required[j]], vec![self.start[j]], &settings, 0.0, self.margin);
        let o = sub.at_speed(speed);
        self.solves += sub.solves;
        self.iterations += sub.iterations;
        Some(o)
    }

    /// When the encounter would end with the heading held at `speed`: the
    /// last time a target that would come within what is asked of it is out
    /// of it again, seconds; 0 where none would come within.
    fn encounter_end(&self, speed: f64) -> f64 {
        let p = self.problem;
        let own = Vec2::velocity(speed, p.start.psi);
        let radius = p.domain.nominal_radius();
        p.targets
            .iter()
            .zip(&self.required)
            .filter_map(|(tg, req)| {
                let (d, w) = (tg.pos - p.start.pos, tg.vel - own);
                let tcpa = -d.dot(w) / w.dot(w);
                let (miss, r) = ((d + w * tcpa).norm(), req * radius);
                let out = tcpa + (r * r - miss * miss).max(0.0).sqrt() / w.norm();
                // (A target keeping pace has no closest approach: NaN here.)
                (out > 0.0 && miss < r).then_some(out)
            })
            .fold(0.0, f64::max)
    }

    /// Whether a hard turn either way (90 deg at once, held 1000 s) keeps
    /// target `j` alone (`single`, the problem of it alone) at what is
    /// asked of it, at `speed`.
    fn turned_away(&self, single: &Problem, j: usize, speed: f64) -> bool {
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let mut escape = Spec::new(single, Layout::legs(steady, 1), speed);
        escape.required = vec![self.required[j]];
        [1.0, -1.0].iter().any(|side| {
            let mut z = if steady { vec![0.0] } else { Vec::new() };
            z.extend([side * std::f64::consts::FRAC_PI_2, 10.0]);
            escape.score(&z).0 <= 0.0
        })
    }

    /// Asks `bounds[j]` less of each target (and the planning margin less
    /// of those with a bound: their limit is what their best escape reaches).
    fn relax(&mut self, bounds: &[f64]) {
        for (j, b) in bounds.iter().enumerate() {
            if *b > 0.0 {
                self.required[j] = self.problem.required(j) - b - self.margin;
            } else {
                self.required[j] = self.problem.required(j);
            }
        }
    }

    /// Whether some target is asked less than its Dreq (beyond escape).
    fn escaping(&self) -> bool {
        self.relaxed().next().is_some()
    }

    /// Each target asked less than its Dreq, with what it is asked.
    fn relaxed(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.required
            .iter()
            .enumerate()
            .filter(|(j, r)| **r < self.problem.required(*j) - 1e-12)
            .map(|(j, r)| (j, *r))
    }

    /// The most that some target is asked less than its Dreq (beyond
    /// escape), normalised, the planning margin aside; 0 when none is.
    fn escape_shortfall(&self) -> f64 {
        self.relaxed().map(|(j, r)| self.problem.required(j) - r - self.margin).fold(0.0, f64::max)
    }

    /// Sorts outcomes best first (by [`better`]).
    fn rank(&self, outcomes: &mut [Outcome]) {
        outcomes.sort_by(|a, b| {
            if better(a, b, self.tol) { std::cmp::Ordering::Less } else { std::cmp::Ordering::Greater }
        });
    }

    fn spec(&self, layout: Layout, speed: f64) -> Spec<'a> {
        Spec {
            problem: self.problem,
            layout,
            speed,
            allowance: Vec::new(),
            shortfall_first: false,
            margin: self.margin,
            start: self.start.clone(),
            max_iterations: self.settings.max_iterations,
            required: self.required.clone(),
            give_up: None,
            restarts: 0,
        }
    }

    fn solve_one(&mut self, spec: &Spec, z: &[f64]) -> Outcome {
        let o = spec.solve(z);
        self.solves += 1;
        self.iterations += o.iterations;
        o
    }

    /// Solves from `z`: in the elastic form while the guess violates a
    /// distance (its steps exist from anywhere), then with hard touch
    /// constraints from the feasible point it reached (fresh curvature, so
    /// the heavy shortfall weight does not spoil the convergence).
    fn solve(&mut self, spec: &Spec, z: &[f64]) -> Outcome {
        let (worst, _) = spec.score(z);
        self.solve_scored(spec, z, worst)
    }

    /// [`Self::solve`] of a guess whose largest shortfall under `spec`,
    /// `worst`, is known (screened).
    fn solve_scored(&mut self, spec: &Spec, z: &[f64], worst: f64) -> Outcome {
        let mut start = z.to_vec();
        let mut elastic_result = None;
        if worst > -self.margin {
            let mut elastic = spec.clone();
            elastic.shortfall_first = true;
            // The elastic phase only has to reach the feasible region (or the
            // least shortfall) roughly: the hard solve after it converges.
            elastic.max_iterations = elastic.max_iterations.min(25);
            elastic.restarts = 0;
            // Far behind the best candidate after a few steps: not this one.
            elastic.give_up = self.best_worst.map(|w| (GIVE_UP_AFTER, w.max(0.0) + GIVE_UP_BEHIND));
            let o = self.solve_one(&elastic, z);
            if o.worst > -0.5 * self.margin {
                return o;
            }
            start = o.z.clone();
            elastic_result = Some(o);
        }
        let mut hard = spec.clone();
        hard.shortfall_first = false;
        let o = self.solve_one(&hard, &start);
        match elastic_result {
            Some(e) if !better(&o, &e, self.tol) => e,
            _ => o,
        }
    }

    /// Screens `guesses` cheaply and refines the best few on each side (of
    /// the first alteration); returns the refined outcomes, best first.
    fn refine(
        &mut self,
        layout: Layout,
        speed: f64,
        guesses: Vec<Vec<f64>>,
        k: usize,
        best: &mut Option<Outcome>,
    ) -> Vec<Outcome> {
        let spec = self.spec(layout, speed);
        let k = k.max(1);
        // The best k guesses on each side, by (largest shortfall, path loss).
        let mut kept: [Vec<Screened>; 2] = [Vec::new(), Vec::new()];
        // Targets visited most dangerous first, so that a hopeless guess is
        // dropped after a target or two.
        let mut order: Vec<usize> = Vec::new();
        for z in guesses {
            if order.is_empty() {
                let short = spec.shortfalls(&z);
                order = (0..short.len()).collect();
                order.sort_by(|&a, &b| short[b].total_cmp(&short[a]));
            }
            let list = &mut kept[(z[layout.alteration_index(0)].signum() < 0.0) as usize];
            let cutoff =
                if list.len() >= k { list[k - 1].rank.0.max(self.tol) + 1e-9 } else { f64::INFINITY };
            let Some((worst, loss)) = spec.screen(&z, &order, cutoff) else { continue };
            let rank = (worst.max(self.tol), loss);
            let at =
                list.partition_point(|s| s.rank.0 < rank.0 || (s.rank.0 == rank.0 && s.rank.1 <= rank.1));
            list.insert(at, Screened { rank, worst, z });
            list.truncate(k);
        }
        let mut refined = Vec::new();
        for list in &kept {
            for g in list {
                // (The screen flew `z` as `Spec::score` would.)
                let o = self.solve_scored(&spec, &g.z, g.worst);
                if best.as_ref().is_none_or(|b| better(&o, b, self.tol)) {
                    *best = Some(o.clone());
                }
                self.best_worst = best.as_ref().map(|b| b.worst);
                refined.push(o);
            }
        }
        self.rank(&mut refined);
        refined
    }

    /// The first stage's guesses: one leg (out and across and back for
    /// return-to-route) on either side.
    fn first_guesses(&self, layout: Layout, route: bool) -> Vec<Vec<f64>> {
        let deg = std::f64::consts::PI / 180.0;
        let mut guesses = Vec::new();
        // Already steady on a heading of its own (a manoeuvre picked up on
        // its leg): the leg it is on, trimmed, is a guess too. The
        // alterations below start from the course and reach it only by luck.
        let p = self.problem;
        let off = wrap_pi(p.start.psi - p.course);
        if layout.initial_hold && !route && off.abs() > OFF_COURSE {
            for h in [0.4, 1.2, 3.0, 7.0] {
                let mut z = vec![0.0, off, h];
                z.resize(layout.len(), 0.0);
                guesses.push(z);
            }
        }
        for side in [1.0, -1.0] {
            for a in [12.0, 25.0, 40.0, 60.0, 90.0] {
                for h in [0.4, 1.2, 3.0, 7.0, 15.0] {
                    let mut z = if layout.initial_hold { vec![0.0] } else { Vec::new() };
                    if route {
                        // Out, across at the same angle the other way, back.
                        z.extend([side * a * deg, h, -side * a * deg, h]);
                    } else {
                        z.extend([side * a * deg, h]);
                    }
                    z.resize(layout.len(), 0.0);
                    guesses.push(z);
                }
            }
        }
        guesses
    }

    /// Guesses spread evenly over the whole space of `layout` (a Halton
    /// sequence: deterministic, so a replay plans the same): where many
    /// targets leave a rugged landscape of the largest shortfall, the basin
    /// of the best plan is found by looking everywhere, not by branching.
    fn sampled_guesses(layout: Layout, n: usize, hold_limit: f64, mirrored: bool) -> Vec<Vec<f64>> {
        // One prime base per dimension, however many legs the layout has.
        let primes: Vec<u32> = (2u32..)
            .filter(|n| (2..*n).take_while(|d| d * d <= *n).all(|d| n % d != 0))
            .take(layout.len())
            .collect();
        let halton = |mut i: u32, b: u32| {
            let (mut f, mut r) = (1.0, 0.0);
            while i > 0 {
                f /= b as f64;
                r += f * (i % b) as f64;
                i /= b;
            }
            r
        };
        // `mirrored`: half the points and their mirror images (every
        // alteration to the other side), so that a situation mirrored about
        // the course is searched the same.
        let count = if mirrored { n.div_ceil(2) } else { n };
        let points: Vec<Vec<f64>> = (1..=count as u32)
            .map(|i| {
                (0..layout.len())
                    .map(|d| {
                        let u = halton(i, primes[d]);
                        if layout.initial_hold_index() == Some(d) {
                            hold_limit.min(5.0) * u
                        } else if layout.is_hold(d) {
                            15.0 * u
                        } else {
                            (2.0 * u - 1.0) * shooting::MAX_ALTERATION
                        }
                    })
                    .collect()
            })
            .collect();
        if !mirrored {
            return points;
        }
        points
            .into_iter()
            .flat_map(|z| {
                let mirror: Vec<f64> =
                    z.iter().enumerate().map(|(d, &x)| if layout.is_hold(d) { x } else { -x }).collect();
                [z, mirror]
            })
            .take(n)
            .collect()
    }

    /// Two-leg threads on either side: out by an alteration, then a smaller
    /// one the same way (a third or two thirds of it), each held a while.
    /// The path that threads between targets is often of this shape, and
    /// its basin is too narrow for the sampled guesses to hit.
    fn thread_guesses(layout: Layout) -> Vec<Vec<f64>> {
        Self::two_leg_guesses(
            layout,
            &[12.0, 25.0, 40.0, 60.0],
            &[1.0 / 3.0, 2.0 / 3.0],
            &[1.2, 3.0, 7.0],
            &[3.0, 7.0, 15.0],
        )
    }

    /// Two-leg crossings on either side: out by an alteration, held a
    /// little, then across the course by as much the other way, held
    /// longer. Passing ahead of one target and then astern of the next on
    /// the other side is a basin of its own, apart from the threads' (both
    /// legs one side) and from the branching's (a leg added to the one-leg
    /// plan, which passes the first target wide): on the seeded family,
    /// 2041 (8 targets) loses 22 % less path, 2019 19 % and 2002 42 %.
    fn crossing_guesses(layout: Layout) -> Vec<Vec<f64>> {
        Self::two_leg_guesses(layout, &[25.0, 45.0, 60.0], &[-1.0], &[1.5, 3.0, 6.0], &[7.0, 15.0])
    }

    /// Two legs on either side, for a two-leg `layout`: out by each
    /// alteration (deg) held `h1`, then `ratio` times it held `h2`.
    fn two_leg_guesses(
        layout: Layout,
        alterations: &[f64],
        ratios: &[f64],
        h1s: &[f64],
        h2s: &[f64],
    ) -> Vec<Vec<f64>> {
        let deg = std::f64::consts::PI / 180.0;
        let mut guesses = Vec::new();
        if layout.legs != 2 {
            return guesses;
        }
        for side in [1.0, -1.0] {
            for &a in alterations {
                for &f in ratios {
                    for &h1 in h1s {
                        for &h2 in h2s {
                            let mut z = if layout.initial_hold { vec![0.0] } else { Vec::new() };
                            z.extend([side * a * deg, h1, side * f * a * deg, h2]);
                            guesses.push(z);
                        }
                    }
                }
            }
        }
        guesses
    }

    /// How long (in hold units) own ship may hold its present heading
    /// before some target comes within its required distance (of its
    /// largest extent): no initial hold is worth sampling past that.
    fn hold_limit(&self, speed: f64) -> f64 {
        let p = self.problem;
        let radius = p.domain.nominal_radius();
        let own = Vec2::velocity(speed, p.start.psi);
        p.targets
            .iter()
            .zip(&self.required)
            .map(|(tg, req)| {
                let (d, w) = (p.start.pos - tg.pos, own - tg.vel);
                let r = req * radius;
                // |d + w t| = r: the first t >= 0.
                let (a, b, c) = (w.dot(w), d.dot(w), d.dot(d) - r * r);
                if c <= 0.0 {
                    return if b < 0.0 { 0.0 } else { f64::INFINITY };
                }
                let disc = b * b - a * c;
                if a == 0.0 || disc < 0.0 || b >= 0.0 { f64::INFINITY } else { (-b - disc.sqrt()) / a }
            })
            .fold(f64::INFINITY, f64::min)
            / manoeuvre::HOLD_UNIT
    }

    /// Stage k + 1's guesses from a stage-k solution: a new leg for the next
    /// target, branching off part-way along any leg of it (the path up to
    /// there kept), or added at its end; with `long`, also added at its end
    /// and held 15 hold units (25 minutes). On the seeded family, 2051 (38
    /// targets) loses 31 % less path by such a fourth leg (5927 -> 4068 m,
    /// 17.5 deg held 25 minutes; dp 3792 m), 2056 (33) 1496 -> 1469 m (dp
    /// 1479 m). Not where a target is beyond escape (the plan is the escape
    /// and what the rest leave): j = 34 plans the same, and 2066's plan
    /// lost 4 % more path.
    fn next_guesses(base: &Outcome, long: bool) -> Vec<Vec<f64>> {
        let deg = std::f64::consts::PI / 180.0;
        let l = base.layout;
        let mut guesses = Vec::new();
        for leg in 0..l.legs - 1 {
            let (ai, hi) = (l.alteration_index(leg), l.hold_index(leg));
            let (a, h) = (base.z[ai], base.z[hi]);
            for hf in [0.35, 0.7] {
                for da in [-60.0, -30.0, -15.0, 15.0, 30.0, 60.0] {
                    let mut z = base.z.clone();
                    z[hi] = h * hf;
                    let an = (a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
                    z.splice(hi + 1..hi + 1, [an, (h * (1.0 - hf)).max(0.3)]);
                    guesses.push(z);
                }
            }
        }
        // The last leg: part of its hold, then the new leg.
        let (ai, hi) = (l.alteration_index(l.legs - 1), l.hold_index(l.legs - 1));
        let (a, h) = (base.z[ai], base.z[hi]);
        for da in [-40.0, -20.0, 20.0, 40.0, -90.0, 90.0] {
            for hf in [0.25, 0.5, 1.0] {
                let mut z = base.z.clone();
                z[hi] = h * hf;
                let an = (a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
                z.extend([an, (h * (1.0 - hf)).max(0.3)]);
                guesses.push(z);
            }
            // The new leg held long as well (`long`), by an alteration of
            // 40 deg or less: a fraction of the last hold is short where
            // the leg that passes the rest of the targets is long.
            if !long || da.abs() > 60.0 {
                continue;
            }
            let mut z = base.z.clone();
            z[hi] = h * 0.5;
            let an = (a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
            z.extend([an, 15.0]);
            guesses.push(z);
        }
        guesses
    }

    /// One speed: the multi-stage search over arc structures.
    fn at_speed(&mut self, speed: f64) -> Outcome {
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let route = self.problem.mode == crate::scenario::Mode::ReturnToRoute;
        let mut best: Option<Outcome> = None;
        // The best plan so far with room for a boundary arc among its
        // unknowns, where the best has more legs.
        let mut roomy: Option<Outcome> = None;
        self.best_worst = None;
        // Stage 0: no leg at all (back to the course now, or hold it).
        if !route || self.problem.cross_track(self.problem.start.pos).abs() < 1.0 {
            let l0 = Layout::legs(false, 0);
            let o = self.solve(&self.spec(l0, speed), &[]);
            if o.worst <= self.tol {
                return o;
            }
            best = Some(o);
        }
        let first_legs = if route { 2 } else { 1 };
        // The best solution of the previous stage on each side: the next
        // stage branches from both (a beam of two).
        let mut stage: Vec<Outcome> = Vec::new();
        let max_legs = self.settings.max_legs.min(MAX_LEGS);
        let max_legs_while_short = self.settings.max_legs_while_short.clamp(max_legs, MAX_LEGS);
        for legs in first_legs..=max_legs_while_short {
            if legs > max_legs && best.as_ref().is_none_or(|b| b.worst <= self.tol) {
                break;
            }
            let layout = Layout::legs(steady, legs);
            let long = !self.escaping();
            let guesses = if legs == first_legs {
                self.first_guesses(layout, route)
            } else {
                // A plan that keeps every distance, shaped by one target: only
                // its own structure is refined further (its boundary followed
                // closer), not the other side's.
                let single = best.as_ref().filter(|b| {
                    let shaping: std::collections::BTreeSet<usize> =
                        b.multipliers.iter().map(|(t, _)| t.target).collect();
                    b.worst <= self.tol && shaping.len() <= 1
                });
                match single {
                    Some(b) if b.layout.legs + 1 == legs => Self::next_guesses(b, long),
                    _ => stage
                        .iter()
                        .filter(|o| o.layout.legs + 1 == legs)
                        .flat_map(|o| Self::next_guesses(o, long))
                        .collect(),
                }
            };
            if guesses.is_empty() {
                break;
            }
            let before = best.as_ref().map(|b| (b.worst, b.path_loss));
            stage = self.refine(layout, speed, guesses, self.settings.starts_per_side, &mut best);
            // The escapes from targets beyond escape start the first stage too.
            if legs == first_legs {
                let seeds: Vec<Vec<f64>> = self
                    .seeds
                    .iter()
                    .filter(|o| o.layout == layout && o.speed == speed)
                    .map(|o| o.z.clone())
                    .collect();
                if !seeds.is_empty() {
                    stage.extend(self.refine(layout, speed, seeds, 1, &mut best));
                    self.rank(&mut stage);
                }
            }
            // Branching did not reach a plan that keeps every distance: look
            // over the whole space of this structure too. And where the plan
            // keeps every distance among three targets or more, at the second
            // and third stages: threading between them may lie in a basin
            // that branching from the legs before does not reach. That holds
            // where a single target shapes the plan as well as where several
            // do (a wide leg away from one target can pass the rest by far:
            // on the seeded family, 2009 loses 84 % less path by a thread at
            // the second stage; 1016 finds dp's basin at the third). Not at
            // the third where a target is beyond escape: the plan is the
            // escape from it and what the rest leave, and threads found
            // nothing better there (j = 34, the family) for a tenth of
            // j = 34's time.
            let short = best.as_ref().is_some_and(|b| b.worst > self.tol);
            let second = legs == first_legs + 1;
            let third = legs == first_legs + 2 && !self.escaping();
            let threading = (second || third)
                && self.problem.targets.len() >= THREADING_TARGETS
                && best.as_ref().is_some_and(|b| shaped_by(b) >= 1);
            // In return-to-route mode only while the plan is short: there
            // the samples and threads cost the route families 10 to 16 %
            // more path where every distance is kept already, while where
            // the best is short they find what the two-leg start misses
            // (held out, 8079: 790 m short, dp 183 m; now every distance
            // kept; 3067: 425 m short, now 7 m).
            let sampling = if route { short } else { short || threading };
            if legs > first_legs && sampling {
                let hold_limit = self.hold_limit(speed);
                let sampled = Self::sampled_guesses(layout, self.settings.samples, hold_limit, !short);
                let starts = if short || second { SAMPLED_STARTS } else { THIRD_STAGE_SAMPLED_STARTS };
                stage.extend(self.refine(layout, speed, sampled, starts, &mut best));
                // (Screened apart: in one screening with the samples, a
                // thread that looks best may lead the refinement away from
                // the samples' better basin.)
                // Threads and crossings at the second stage: where the plan
                // keeps every distance among three targets or more, and where
                // it is still short unless a target is beyond escape (the
                // plan is then the escape). A plan still short is the
                // elastic solve's, with no touch to say what shapes it. On
                // the seeded family, 2067 (30 targets) loses 62 % less path
                // by a thread (52 deg for 7 minutes, then 16 deg for 27:
                // dp's basin), and 2014 (19) keeps every distance, with less
                // than half dp's path, where it fell 473 m short.
                let crowd = self.problem.targets.len() >= THREADING_TARGETS;
                let threads_too = crowd && if short { !self.escaping() } else { threading };
                if second && threads_too {
                    let threads = Self::thread_guesses(layout);
                    stage.extend(self.refine(layout, speed, threads, SAMPLED_STARTS, &mut best));
                    // Crossings, screened apart from the threads as well:
                    // their guesses fall short by a third of Ds before they
                    // are refined, so beside a thread they never screen
                    // first. Not where a target is beyond escape, as at the
                    // third stage: the plan is the escape and what the rest
                    // leave (on the family's 2066 a crossing there led the
                    // later stages to 2 % more path).
                    if !self.escaping() {
                        let crossings = Self::crossing_guesses(layout);
                        stage.extend(self.refine(layout, speed, crossings, CROSSING_STARTS, &mut best));
                    }
                }
                self.rank(&mut stage);
                stage.truncate(2);
            }
            let Some(b) = best.as_ref() else { continue };
            if b.layout.legs <= ROOMY_LEGS {
                roomy = Some(b.clone());
            }
            // Another stage only while it helps: a target still violated, or
            // the new leg paid off by more than 1 %.
            let improved = before.is_none_or(|(w, l)| b.worst < w - 1e-6 || b.path_loss < 0.99 * l);
            if b.worst <= self.tol && !improved && legs > first_legs {
                break;
            }
            // (With one target too: where the path touches it twice, at the
            // return and on the continuation, a further leg follows its
            // boundary closer — 2 % less path loss when overtaking.)
        }
        self.graded(speed, &mut best);
        self.ride_along(speed, &mut best, roomy);
        self.tail(speed, &mut best);
        best.unwrap_or_else(|| {
            let l0 = Layout::legs(false, 0);
            self.spec(l0, speed).solve(&[])
        })
    }

    /// Graded: where the best plan of the stages waits on the course
    /// before its first turn, the same plan turning at once by a third of
    /// its first alteration (held for as long as it waited), then on as
    /// before; kept only if it is better. An offset gained early at a small
    /// angle costs less path than the same offset late at a large one. That
    /// basin lies far from the plan's, and the solve crawls towards it (the
    /// line search takes a sixteenth of a step where the touches curve), so
    /// this one solve is given many iterations. On the seeded family's 2032
    /// (25 targets, the same sides of the same four targets) pmp lost
    /// 555.5 m, holding the course some 6 minutes, then 21 deg, 7 deg,
    /// 5 deg; from the guess of 7 deg at once it now turns 12 deg at once,
    /// then 20 deg, 6 deg: 484.5 m, where dp loses 485.8 m. (Two thirds of
    /// the alteration as the guess found nothing better.)
    fn graded(&mut self, speed: f64, best: &mut Option<Outcome>) {
        let Some(b) = best.clone() else { return };
        let l = b.layout;
        // Not where a target is beyond escape, as the threads: the plan is
        // the escape from it. Not in a replan: its many iterations are a
        // cold plan's, and a replan's full search runs where last cycle's
        // plan no longer stands, within the cycle (with it, the daemon's
        // replans through j = 34 lost less path but fell back to the full
        // search more often, and kept the boundary arc warm less often).
        let roomless = l.legs == 0 || l.legs >= MAX_LEGS || !l.rides.is_empty();
        if !l.initial_hold || roomless || b.z[0] < GRADED_HOLD || self.escaping() || self.replanning {
            return;
        }
        let mut spec = self.spec(Layout::legs(true, l.legs + 1), speed);
        spec.max_iterations = GRADED_ITERATIONS;
        spec.restarts = RESTARTS;
        let (h0, a0) = (b.z[0], b.z[l.alteration_index(0)]);
        let mut z = vec![0.0, a0 / 3.0, h0];
        z.extend_from_slice(&b.z[1..]);
        let o = self.solve(&spec, &z);
        if better(&o, &b, self.tol) {
            *best = Some(o);
        }
    }

    /// Boundary arcs: where the best plan meets one target's domain at
    /// several points on the manoeuvre (legs as a polygon along a moving
    /// domain), the same plan with a boundary arc from the first touch to
    /// the last, the legs between them dropped, is refined too; where no
    /// domain is met more than once, arcs about the touches that shape the
    /// plan most. Then the same again after each of the two best plans
    /// with an arc, for a second.
    fn ride_along(&mut self, speed: f64, best: &mut Option<Outcome>, roomy: Option<Outcome>) {
        if !self.settings.boundary_arcs {
            return;
        }
        let Some(b) = best.clone() else { return };
        let mut beam = vec![b];
        // Where the stages' best took every leg there is, no arc fits among
        // its unknowns: the best plan that had room starts a beam too (the
        // seventh leg can gain a few decimetres and shut the arcs out: on
        // the family's boxed-in 2008, 225 m short with seven legs, 5.8 m
        // with an arc from the five-leg plan).
        beam.extend(roomy.filter(|r| r.layout != beam[0].layout));
        for _ in 0..self.settings.max_boundary_arcs.min(manoeuvre::MAX_RIDES) {
            let mut next = Vec::new();
            for b in &beam {
                for (layout, z) in self.ride_guesses(speed, b) {
                    let mut spec = self.spec(layout, speed);
                    spec.max_iterations = spec.max_iterations.min(RIDE_ITERATIONS);
                    // Ranked as its rows fly it.
                    let solved = self.solve(&spec, &z);
                    let o = self.rescored(&solved);
                    // Not at the price of a distance the legs kept (the ranking
                    // tolerance would let a ride's rows dip below it).
                    let kept = o.worst <= 0.0 || o.worst <= b.worst;
                    if !kept || !better(&o, b, self.tol) {
                        continue;
                    }
                    if best.as_ref().is_none_or(|best| better(&o, best, self.tol)) {
                        *best = Some(o.clone());
                    }
                    next.push(o);
                }
            }
            if next.is_empty() {
                return;
            }
            self.rank(&mut next);
            next.truncate(RIDE_BEAM);
            beam = next;
        }
    }

    /// The tail: the best plan's last leg, from the start of its hold,
    /// searched again as a problem of its own — hold, a smaller alteration
    /// held, then back to the course. Where a target passes close after
    /// the return (a touch on the continuation, as on j = 34), holding a
    /// few degrees off the course until it has passed loses less path than
    /// the wide last leg that clears it from the course: j = 34 1307 m →
    /// 1260 m. The legs and arcs before it are kept as they are: the
    /// stages stop at `max_legs` (or where a leg no longer pays 1 %), and a
    /// full re-solve with one more leg after the arcs costs eighty times
    /// as much for the same plan. (Against one or two targets, the legs are
    /// within 1 % of the direct optimum already, and j = 2 would pay half
    /// its time.)
    fn tail(&mut self, speed: f64, best: &mut Option<Outcome>) {
        let p = self.problem;
        // Only a plan that keeps every distance asked: a best effort's
        // shortfalls are the search's to trade (`best_effort`), not the
        // tail's.
        let Some(b) = best.clone().filter(|b| b.worst <= 0.0) else { return };
        let l = b.layout;
        let route = p.mode == crate::scenario::Mode::ReturnToRoute;
        // (Escapes, planned with one leg, have no tail; an arc after the
        // last leg leaves none to search.)
        let ends_on_arc = l.rides.last().is_some_and(|r| r.legs_before >= l.legs);
        if !self.settings.tail_leg
            || l.legs == 0
            || route
            || ends_on_arc
            || self.settings.max_legs < 2
            || p.targets.len() < THREADING_TARGETS
            || l.len() + 2 > shooting::MAX_UNKNOWNS
        {
            return;
        }
        let (sched, pts) = manoeuvre::flight(p, speed, &l, &b.z);
        let Some(tl) = manoeuvre::timeline(&l, &sched) else { return };
        let last = l.legs - 1;
        let hold_start = tl.legs[last][1];
        // The turn onto the last leg ends at rest on a step point.
        let Some(at) = pts.iter().find(|q| (q.t - hold_start).abs() < 1e-6) else { return };
        if at.x.r.abs() > STEADY_RATE {
            return;
        }
        let own = crate::model::ShipState { pos: Vec2::new(at.x.east, at.x.north), psi: at.x.psi, r: at.x.r };
        let sub = p.later(hold_start, own, &self.required);
        let settings = Settings { max_iterations: TAIL_ITERATIONS, ..self.settings.clone() };
        let start = (0..sub.targets.len()).map(|j| sub.start_clearance(j)).collect();
        let mut search = Search::new(&sub, self.required.clone(), start, &settings, self.tol, self.margin);
        // Hold a part of the last hold, alter to a fraction of the last
        // leg's alteration, hold about as long as it did or longer.
        let (a, h) = l.leg(&b.z, last);
        let mut guesses = Vec::new();
        for h0 in [0.0, 0.4] {
            for f in [0.25, 0.5] {
                for h1 in [1.0, 3.0] {
                    guesses.push(vec![h0 * h, f * a, (h1 * h).max(0.3)]);
                }
            }
        }
        let mut found = None;
        search.refine(Layout::legs(true, 1), speed, guesses, 1, &mut found);
        self.solves += search.solves;
        self.iterations += search.iterations;
        let Some(o) = found else { return };
        // The plan with its last hold cut where the tail's starts, the
        // tail's leg after it (the arcs' durations stay last).
        let hi = l.hold_index(last);
        let mut z = b.z.clone();
        z[hi] = o.z[0];
        z.splice(hi + 1..hi + 1, o.z[1..].iter().copied());
        let layout = Layout { legs: l.legs + 1, ..l };
        let spec = self.spec(layout, speed);
        // Less path at no distance's price: no target comes inside what it
        // is asked unless it already did, and then no deeper (the largest
        // shortfall alone would let another target take up to it).
        // (Measured against what the search asks, the planning margin
        // with it: the margin is what keeps the rows' distances; and both
        // as the search flies them, as it found them.)
        let before = self.spec(l, speed).shortfalls_of(&pts);
        let kept = spec.searched_shortfalls(&z).iter().zip(&before).enumerate().all(|(j, (c, s))| {
            let extra = spec.wanted(j) - self.required[j];
            c + extra <= (s + extra).max(0.0) + TAIL_SLACK
        });
        if !kept {
            return;
        }
        // Ranked as its rows fly it, as every candidate is.
        let (worst, path_loss, route_miss) = spec.score_rows(&z);
        if path_loss < b.path_loss - 1e-6 && worst <= 0.0 {
            // Each part solved on its own: whether the joined plan is a KKT
            // point of its structure, and its costate jumps, are checked on
            // it (the plan's first part was optimal with the jumps of
            // touches that the tail may no longer meet).
            let (multipliers, stationarity, converged) = spec.kkt_at(&z);
            *best = Some(Outcome {
                layout,
                route_miss,
                z,
                speed: b.speed,
                path_loss,
                worst,
                multipliers,
                iterations: b.iterations + o.iterations,
                stationarity,
                converged,
                // Why the part that did not converge stopped, if one did not.
                stop: if b.converged { o.stop } else { b.stop },
            });
        }
    }

    /// [`Self::ride_along`]'s guesses from `b`: per target touched on the
    /// manoeuvre after `b`'s last arc (see there which), the legs up to its
    /// first touch, an arc to its last (or about a single touch), and the
    /// legs from there.
    fn ride_guesses(&self, speed: f64, b: &Outcome) -> Vec<(Layout, Vec<f64>)> {
        let l = b.layout;
        if l.legs == 0 || l.rides.len() >= manoeuvre::MAX_RIDES || self.problem.targets.len() < ARC_TARGETS {
            return Vec::new();
        }
        let (sched, _) = manoeuvre::flight(self.problem, speed, &l, &b.z);
        let Some(tl) = manoeuvre::timeline(&l, &sched) else { return Vec::new() };
        let (times, ride_end) = (&tl.legs, tl.ride_end());
        let first_leg = l.rides.last().map_or(0, |r| r.legs_before);
        let leg_of = |t: f64| (first_leg..l.legs).rev().find(|&k| times[k][0] <= t).unwrap_or(first_leg);
        // Each target not ridden yet with its touches on the manoeuvre after
        // the last arc, and their multipliers' sum: every one touched
        // again and again, and of those touched once (where none is touched
        // twice), the two that shape the plan most.
        let mut touched: std::collections::BTreeMap<usize, (Vec<f64>, f64)> = Default::default();
        for (t, mu) in &b.multipliers {
            if t.part == manoeuvre::Part::Manoeuvre
                && t.t > ride_end
                && l.rides.iter().all(|r| r.target != t.target)
            {
                let e = touched.entry(t.target).or_default();
                e.0.push(t.t);
                e.1 += mu;
            }
        }
        let polygon = touched.values().any(|(ts, _)| ts.len() > 1);
        let mut singles: Vec<(usize, f64)> = if polygon {
            Vec::new()
        } else {
            touched.iter().filter(|(_, (ts, _))| ts.len() == 1).map(|(&j, (_, mu))| (j, *mu)).collect()
        };
        singles.sort_by(|a, b| b.1.total_cmp(&a.1));
        let once: Vec<usize> = singles.iter().take(SINGLE_TOUCH_ARC_GUESSES).map(|s| s.0).collect();
        let mut guesses = Vec::new();
        for (j, (touches, _)) in touched {
            if touches.len() < 2 && !once.contains(&j) {
                continue;
            }
            let mut first = touches.iter().copied().fold(f64::INFINITY, f64::min);
            let mut last = touches.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            // A single touch: an arc about it.
            let short = (RIDE_GUESS_S - (last - first)).max(0.0) / 2.0;
            (first, last) = ((first - short).max(ride_end), last + short);
            let (kf, kl) = (leg_of(first), leg_of(last));
            let legs = kf + 1 + (l.legs - kl);
            if l.initial_hold as usize + 2 * legs + l.rides.len() + 1 > shooting::MAX_UNKNOWNS {
                continue;
            }
            let mut z: Vec<f64> = l.initial_hold_index().map(|i| b.z[i]).into_iter().collect();
            for k in 0..kf {
                let (a, h) = l.leg(&b.z, k);
                z.extend([a, h]);
            }
            let unit = manoeuvre::HOLD_UNIT;
            z.extend([b.z[l.alteration_index(kf)], ((first - times[kf][1]) / unit).max(0.0)]);
            z.extend([b.z[l.alteration_index(kl)], ((times[kl][2] - last) / unit).max(0.0)]);
            for k in kl + 1..l.legs {
                let (a, h) = l.leg(&b.z, k);
                z.extend([a, h]);
            }
            z.extend((0..l.rides.len()).map(|i| b.z[l.ride_index(i)]));
            z.push((last - first) / unit);
            let rho = self.spec(l, speed).wanted(j) + RIDE_CLEARANCE;
            let Some(rides) = l.rides.then(manoeuvre::Ride { legs_before: kf + 1, target: j, rho }) else {
                continue;
            };
            guesses.push((Layout { initial_hold: l.initial_hold, legs, rides }, z));
        }
        guesses
    }

    /// Last cycle's solution as a guess for this cycle's start, picked up
    /// where the ship now is; an initial hold added or dropped as own ship
    /// now turns or not (once it has started to turn, its hold is over).
    fn warm_guess(&self, w: &Warm) -> (Layout, Vec<f64>) {
        // Fed unshifted, the guess is the same manoeuvre a cycle late, and
        // the replan must first win a cycle back.
        let shifted =
            manoeuvre::shifted(&w.layout, &w.z, &w.sched, self.problem.time - w.time, w.hold_heading);
        let picked_up = shifted.is_some();
        let (layout, z) = shifted.unwrap_or_else(|| (w.layout, w.z.clone()));
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        match (layout.initial_hold, steady) {
            (true, false) => (Layout { initial_hold: false, ..layout }, z[1..].to_vec()),
            // Picked up on a leg, the ship is on it: no hold before it (one
            // would be picked up next cycle as a leg of its own, and the
            // layout would grow by a leg a cycle).
            (false, true) if !picked_up => {
                let mut z2 = vec![0.0];
                z2.extend_from_slice(&z);
                (Layout { initial_hold: true, ..layout }, z2)
            }
            _ => (layout, z),
        }
    }

    /// Raises the distance asked of each target beyond escape to what last
    /// cycle's plan kept of it (at most its Dreq). The escape is one leg; a
    /// plan riding the domain in several keeps more. Asked only the one-leg
    /// escape's distance from where the ship now is, a replan would trade
    /// the difference for path loss, and the next cycle's escape, from
    /// nearer, would reach less again: each cycle a little closer. (What
    /// last cycle's plan kept, not what it keeps flown from here: the two
    /// differ by the cycle's slip, which the bar must not take in.) The
    /// planning margin on top pushes the replan back out by as much.
    fn keep_warm_clearance(&mut self, w: &Warm, bounds: &[f64]) {
        for (j, b) in bounds.iter().enumerate() {
            let id = self.problem.targets[j].id;
            if let (true, Some(&(_, kept))) = (*b > 0.0, w.kept.iter().find(|k| k.0 == id)) {
                let dreq = self.problem.required(j);
                self.required[j] = self.required[j].max(kept.min(dreq));
            }
        }
    }

    /// Last cycle's solution, re-solved for this cycle's situation; or, when
    /// the re-solve came out worse (its merit traded a distance for path
    /// loss), last cycle's manoeuvre continued as it stands.
    fn warm(&mut self, w: &Warm) -> Outcome {
        let (layout, z) = self.warm_guess(w);
        let mut spec = self.spec(layout, self.problem.speed * w.speed_factor);
        // Last cycle's optimum moved by one cycle: a few Newton steps suffice.
        spec.max_iterations = spec.max_iterations.min(12);
        let refined = self.solve(&spec, &z);
        let (worst, path_loss, route_miss) = spec.score_rows(&z);
        let continued = Outcome {
            layout,
            route_miss,
            z,
            speed: spec.speed,
            path_loss,
            worst,
            multipliers: Vec::new(),
            iterations: 0,
            stationarity: f64::INFINITY,
            converged: false,
            stop: shooting::Stop::Continued,
        };
        let refined = self.rescored(&refined);
        if better(&continued, &refined, self.tol) { continued } else { refined }
    }

    /// `o` measured against the distances asked now, so that candidates
    /// found under different bars compare on one.
    fn rescored(&self, o: &Outcome) -> Outcome {
        let spec = self.spec(o.layout, o.speed);
        let (worst, path_loss, route_miss) = spec.score_rows(&o.z);
        Outcome { worst, path_loss, route_miss, ..o.clone() }
    }

    /// The speed-change branch: the best course-only structure and a fresh
    /// one-leg search, both at `speed`.
    fn slower(&mut self, speed: f64, full: &Outcome) -> Outcome {
        let mut best = None;
        if !full.layout.is_empty() {
            let spec = self.spec(full.layout, speed);
            best = Some(self.solve(&spec, &full.z));
        }
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let layout = Layout {
            initial_hold: steady,
            legs: if self.problem.mode == crate::scenario::Mode::ReturnToRoute { 2 } else { 1 },
            rides: manoeuvre::Rides::NONE,
        };
        let deg = std::f64::consts::PI / 180.0;
        let mut guesses = Vec::new();
        for side in [1.0, -1.0] {
            for a in [30.0, 60.0, 90.0] {
                for h in [1.0, 4.0] {
                    let mut z: Vec<f64> = if steady { vec![0.0] } else { Vec::new() };
                    z.extend([side * a * deg, h]);
                    if layout.legs == 2 {
                        z.extend([-side * a * deg, h]);
                    }
                    guesses.push(z);
                }
            }
        }
        self.refine(layout, speed, guesses, self.settings.starts_per_side, &mut best);
        best.unwrap_or_else(|| full.clone())
    }

    /// The whole search: course alteration first; a lower speed only when
    /// no alteration keeps every distance (the paper's "change of speed"
    /// branch), searched from the best course-only structure.
    fn full(&mut self, dp: &mut Dp) -> Outcome {
        let v0 = self.problem.speed;
        // A target beyond escape sets the best effort's largest shortfall by
        // itself: found first, at the speed (of the paper's branch) where it
        // is smallest, and asked of that target alone; the rest keep Dreq.
        let mut bounds = self.escape_bounds(v0);
        if lead(&bounds) > 0.0 {
            let mut speed = v0;
            let mut chosen = bounds.clone();
            for &f in self.settings.speed_factors.iter().filter(|&&f| f < 1.0) {
                // Slower only where it gains more than the feasibility
                // tolerance (0.5 % of Ds): a few metres are not worth a long
                // detour at half speed. Or where it clears every target
                // while this speed falls short by more than the tolerance
                // forgives. Slowing that gains too little ends the look (the
                // encounter is the same, a little slower: j = 34's target 13
                // is 15.4 m short at full speed, 13.6 m at 3/4); slowing that
                // loses does not (the encounter changed: on the seeded
                // family's 2050 the escape at full speed fell 14 m short, at
                // 3/4 speed 48 m, at half speed none).
                let lead_now = lead(&chosen);
                if lead_now <= FEASIBILITY_TOLERANCE {
                    break;
                }
                let b = self.escape_bounds(v0 * f);
                if lead(&b) < lead_now - FEASIBILITY_TOLERANCE || lead(&b) <= FEASIBILITY_TOLERANCE {
                    (chosen, speed) = (b, v0 * f);
                } else if lead(&b) <= lead_now {
                    break;
                }
            }
            self.relax(&chosen);
            let o = self.at_speed(speed);
            if o.worst <= self.tol {
                return self.within_tolerance(o, &chosen);
            }
            // The other targets' shortfalls add to the escape's at full
            // speed (boxed in): the speed-change branch from there.
            if speed == v0 {
                return self.slow_down(o);
            }
            // At the lower speed the escapes ask less, and the stages found
            // no plan keeping what they ask: dp's lattice may (its threads
            // are the seed's). Ranked there, not against the full speed's
            // larger shortfalls: those forgive a plan short where one keeps
            // every distance. (Seeded family to the route: 2045 and 2050
            // fell 17 and 14 m short at full speed, where dp's path at half
            // speed, and pmp's from it, keep every distance.)
            let o = self.lattice(dp, o);
            if o.worst <= self.tol {
                return o;
            }
            // The shortfalls interact at the lower speed: the course-only
            // gaps, and the general best effort from there.
            self.relax(&bounds);
        } else {
            bounds.clear();
        }
        let full = self.at_speed(v0);
        self.slow_down(full)
    }

    /// `o`, planned at full speed with each target beyond escape asked its
    /// escape's limit (`bounds`, forgiven as within PROBLEM.md's tolerance);
    /// or, where `o` as flown falls short of Dreq by more than the tolerance
    /// (the planning margin and the ranking tolerance on top of the escape's
    /// shortfall), the first plan at a slower speed whose escapes reach more
    /// that is within it. Held out, 10033: the escape from a target inside
    /// Ds fell 8.4 m short at full speed, and the plan 11.0 m short as
    /// flown; at 3/4 speed every distance is kept. (Asked of every plan
    /// forgiven a lead, the slower speeds cost 2043 2.5 times its path,
    /// where its plan at full speed is within the tolerance.)
    fn within_tolerance(&mut self, o: Outcome, bounds: &[f64]) -> Outcome {
        let v0 = self.problem.speed;
        let beyond = |s: &Self, o: &Outcome| {
            Spec::new(s.problem, o.layout, o.speed).score_rows(&o.z).0 > FEASIBILITY_TOLERANCE
        };
        let forgiven = lead(bounds) > 0.0 && lead(bounds) <= FEASIBILITY_TOLERANCE;
        if o.speed != v0 || !forgiven || !beyond(self, &o) {
            return o;
        }
        for &f in self.settings.speed_factors.iter().filter(|&&f| f < 1.0) {
            let b = self.escape_bounds(v0 * f);
            if lead(&b) >= lead(bounds) {
                continue;
            }
            self.relax(&b);
            let slower = self.at_speed(v0 * f);
            if slower.worst <= self.tol && !beyond(self, &slower) {
                return slower;
            }
        }
        self.relax(bounds);
        o
    }

    /// The speed-change branch from the best plan at full speed, while it
    /// falls short: slower while slowing helps.
    fn slow_down(&mut self, full: Outcome) -> Outcome {
        let mut chosen = full.clone();
        if full.worst > 0.0 {
            for &f in self.settings.speed_factors.iter().filter(|&&f| f < 1.0) {
                let o = self.slower(self.problem.speed * f, &full);
                let (feasible, gained) = (o.worst <= 0.0, better(&o, &chosen, 0.0));
                if gained {
                    chosen = o;
                }
                // Slowing further is tried only while slowing helps.
                if feasible || !gained {
                    break;
                }
            }
        }
        chosen
    }

    /// The lattice seed: dp's global search over a lattice (Bellman's
    /// method) is run, its path read as legs ([`lattice::legs_of`]) at its
    /// speed, solved with many iterations, and kept only if it ranks
    /// better (then refined by boundary arcs and the tail, as the stages'
    /// best is). Branching from one or two legs misses threads through a
    /// crowd that the lattice finds.
    /// - Where the search's best still falls short of a distance asked: on
    ///   held-out seeded situations, 3073 (32 targets) fell 327 m short at
    ///   full speed where dp's path at half speed keeps every distance; the
    ///   shooting from it keeps them too, at 14.0 km of path (dp 14.1 km).
    /// - In a cold plan among three targets or more: on the three seeded
    ///   families, dp lost more than 1 % less path than pmp on 40 of 240
    ///   situations where both keep every distance, and on 1 with the seed
    ///   (among them 2060: 1341 -> 906 m, dp 916 m; 4078: 1850 -> 510 m,
    ///   dp 511 m).
    /// - Against one or two targets, where the encounter is long (ending
    ///   [`LONG_ENCOUNTER_S`] on or later): a crossing far off, a slow
    ///   overtaking, a slow target near its domain from the start have
    ///   basins the branching misses (a small alteration held half an
    ///   hour, a crossing of the course, a long ride along the domain). On
    ///   two seeded families of 160 such situations each (`tests/pmp.rs`),
    ///   dp lost more than 1 % less path on 8 and on 3, up to 8 times less
    ///   (5113: 1512 -> 179 m with the seed, dp 180 m); with the seed on
    ///   none.
    /// - Against one or two targets in return-to-route mode, in every cold
    ///   plan: j = 2 lost 1955 m of path where dp loses 1251 m (with the
    ///   seed 1250 m, in 37 ms instead of 6 ms), and of a family of 160 such
    ///   situations dp lost more than 1 % less on 3 (5004 15 %), with the
    ///   seed on 1 (5012, 1.6 %).
    /// - Not against one or two targets in a short encounter, to the
    ///   course: dp would cost j = 2 17 times its plan, and the families
    ///   find nothing better there.
    /// - Not where a target is beyond escape by more than PROBLEM.md's
    ///   tolerance, to the course: the plan is the escape from it, asked
    ///   less than dp asks it (on j = 34 the seed finds the same plan at
    ///   three times the time). To the route it runs there too.
    /// - Not in a replan whose warm start stands (its full search runs as a
    ///   cold plan's, seed and all).
    ///
    /// Where it runs it costs more than the search: j = 18 12 -> 19 ms, the
    /// seeded family's 80 plans 1.4 -> 4.8 s, at most 162 ms for one.
    fn lattice(&mut self, dp: &mut Dp, best: Outcome) -> Outcome {
        let short = best.worst > self.tol;
        let crowd = self.problem.targets.len() >= THREADING_TARGETS;
        // In return-to-route mode against one or two targets, every cold
        // plan: the search's two-leg first stage (out, and across back) misses
        // the plans dp finds (j = 2: 1955 m of path where dp loses 1251 m).
        let route = self.problem.mode == crate::scenario::Mode::ReturnToRoute;
        let long = route || self.encounter_end(self.problem.speed) > LONG_ENCOUNTER_S;
        // A target beyond escape by more than PROBLEM.md's tolerance is
        // asked less than dp asks it: the plan is the escape from it. Not in
        // return-to-route mode, where the stages branch from fewer guesses:
        // there the seed finds shorter ways round at the same shortfall
        // (2061: 2564 -> 726 m, 114.5 m short as dp, which loses 635 m;
        // 4011 13.1 -> 4.9 km).
        let escape = self.escape_shortfall() > FEASIBILITY_TOLERANCE && !route;
        if !self.settings.lattice_seed || !(short || ((crowd || long) && !escape)) {
            return best;
        }
        // dp's lattice at full speed first; where its path there falls
        // short (or the search's plan does), at its slower speeds too: each
        // path seeds a solve. (With dp choosing its speed alone, a full-
        // speed path a few metres short gave way to a long slow one, and
        // 4005 lost 7.5 km where the full-speed seed loses 1.8 km; at full
        // speed only, 4038 lost 10.9 km, 0.6 m short, where dp's slower path
        // seeds 6.9 km that keep every distance.)
        let problem = self.problem;
        let fast = self.dp_paths.0.get_or_insert_with(|| {
            let speeds = std::mem::take(&mut dp.config.speed_fractions);
            let path = dp.plan(problem);
            dp.config.speed_fractions = speeds;
            path
        });
        let mut paths = vec![fast.clone()];
        // And where the search's plan is slower (its escapes clear there):
        // dp's full-speed path within the tolerance seeds only full-speed
        // plans (held out, 10033 at 3/4 speed: 6583 m of path, dp 5997 m;
        // seeded by dp's path at that speed, 5940 m).
        if short || !fast.feasible || best.speed != problem.speed {
            let path = self.dp_paths.1.get_or_insert_with(|| dp.plan(problem));
            if path.speed != paths[0].speed {
                paths.push(path.clone());
            }
        }
        let mut best = best;
        let mut seeded = false;
        for path in &paths {
            let most_legs = self.seed_legs();
            for (layout, z) in self.lattice_reads(path, most_legs) {
                let o = self.solve_read(layout, path.speed, &z);
                if better(&o, &best, self.tol) {
                    best = o;
                    seeded = true;
                }
            }
            // Still behind dp's own path (short, or losing more path than
            // it), its track read as straight legs too: a lattice path
            // zigzags between its grid's directions, and read by heading the
            // zigzag joins into headings the track does not go. Held out,
            // 12032 (25 targets): the reads by heading solved to 3738 m of
            // path where dp's path loses 3460 m; from its track, 3470 m. On
            // the seeded family's 2011 (38) the track of dp's full-speed
            // path, 3491 m and short, seeds 4191 m keeping every distance
            // (7398 m before; dp's own plan 9088 m). (Asked in every seeded
            // plan, it cost j = 18 half as much again, for the same plan.)
            // Behind it still, where dp's path is short: smoothed first.
            let track = |s: &mut Self| -> Read {
                lattice::track_legs_of(s.problem, &path.rows, path.speed, most_legs)
            };
            let smoothed = |s: &mut Self| -> Read { s.smoothed_read(path, most_legs) };
            for read in [&track as &dyn Fn(&mut Self) -> Read, &smoothed] {
                let behind = best.worst > self.tol || best.path_loss > path.path_loss;
                let Some((layout, z)) = behind.then(|| read(self)).flatten() else { continue };
                let o = self.solve_read(layout, path.speed, &z);
                if better(&o, &best, self.tol) {
                    best = o;
                    seeded = true;
                }
            }
        }
        // The seed's plan refined as the stages' is: boundary arcs, then
        // the tail (on the three seeded families, 0.1 % less path in all
        // and up to 2.7 % on one plan, none worse).
        if seeded {
            let speed = best.speed;
            let mut refined = Some(best.clone());
            self.ride_along(speed, &mut refined, None);
            self.tail(speed, &mut refined);
            return refined.unwrap_or(best);
        }
        best
    }

    /// A read of dp's path (`layout`, `z`, at `speed`) solved with many
    /// iterations; where it ends short, solved hard from the read, then the
    /// elastic phase carried on from there.
    fn solve_read(&mut self, layout: Layout, speed: f64, z: &[f64]) -> Outcome {
        let mut spec = self.spec(layout, speed);
        spec.max_iterations = GRADED_ITERATIONS;
        spec.restarts = RESTARTS;
        let mut o = self.solve(&spec, z);
        // Short still, the hard solve straight from the lattice's legs: the
        // elastic phase's few steps may end far short (4017 to the route:
        // 195 m, where the hard solve from the same guess keeps every
        // distance with 3068 m of path; it lost 23.3 km, dp 3346 m). In
        // course mode 2073 now keeps every distance (237 m short before, dp
        // 611 m).
        if o.worst > self.tol {
            let h = self.solve_one(&spec, z);
            if better(&h, &o, self.tol) {
                o = h;
            }
        }
        // Short even so, the elastic phase carried on from there with all
        // its iterations, and the hard solve from where it ends (2022 to the
        // course: 8873 -> 5037 m of path, at dp's 18.6 m short; 3027 to the
        // route 191 -> 123 m short).
        if o.worst > self.tol {
            let mut elastic = spec.clone();
            elastic.shortfall_first = true;
            let e = self.solve_one(&elastic, &o.z);
            let h = self.solve_one(&spec, &e.z);
            for c in [e, h] {
                if better(&c, &o, self.tol) {
                    o = c;
                }
            }
        }
        o
    }

    /// The most legs dp's path is read in: [`SEED_LEGS`] in a cold plan,
    /// [`MAX_LEGS`] in a replan (the daemon's): each cycle refines last
    /// cycle's layout, and ten legs would carry 21 unknowns through every
    /// warm solve after. (Through j = 34's replans, a ten-leg read at 20 s
    /// led to a warm replan 3.1 m short where a cold plan falls 0.3 m short.)
    fn seed_legs(&self) -> usize {
        if self.replanning { MAX_LEGS } else { SEED_LEGS }
    }

    /// dp's `path` read as legs by heading: in at most `most_legs`,
    /// [`MAX_LEGS`] and [`LATTICE_FEW_LEGS`] (each layout once).
    fn lattice_reads(&self, path: &Plan, most_legs: usize) -> Vec<(Layout, Vec<f64>)> {
        let mut reads: Vec<(Layout, Vec<f64>)> = Vec::new();
        for most in [most_legs, MAX_LEGS, LATTICE_FEW_LEGS] {
            let Some(read) = lattice::legs_of(self.problem, &path.rows, most) else { continue };
            if reads.iter().all(|r| r.0 != read.0) {
                reads.push(read);
            }
        }
        reads
    }

    /// dp's path, where it falls short, smoothed clear of the domains
    /// ([`smooth`]) and its track read as legs. The shooting from the
    /// lattice's own legs minimises the largest shortfall first, and where
    /// domains press the legs from both sides it stalls short: on the
    /// seeded 1008 (40 targets) six targets 40 m short each, and pmp held a
    /// wide detour of 10 101 m where the direct method from dp's plan keeps
    /// every distance at 5344 m; from the smoothed path's legs, 5068 m. On
    /// the held-out families 8000-15000 (640 situations in each mode) no
    /// plan falls short that kept every distance, 13 fall less short (15061
    /// to the route 237.7 -> 97.6 m, 12017 104.6 -> 39.1 m) and 32 lose
    /// less path (12016 to the route 11.7 -> 4.3 km); 15056 to the route,
    /// beside a target beyond escape, falls 1.6 m more short with less
    /// path. The paper's three situations and the benchmarks' crowds never
    /// ask it.
    fn smoothed_read(&mut self, path: &Plan, most_legs: usize) -> Read {
        if path.feasible {
            return None;
        }
        let key = (path.speed.to_bits(), path.path_loss.to_bits(), path.rows.len(), most_legs);
        if let Some((_, read)) = self.smoothed.iter().find(|(k, _)| *k == key) {
            return read.clone();
        }
        let read = smooth::smoothed(self.problem, &path.rows, path.speed)
            .and_then(|rows| lattice::track_legs_of(self.problem, &rows, path.speed, most_legs));
        self.smoothed.push((key, read.clone()));
        read
    }

    /// dp's paths of this plan (where the lattice seed ran), each read as
    /// legs (by heading, by its track, and where it falls short smoothed
    /// first) and solved for the least largest shortfall against what is
    /// asked now.
    fn lattice_against_dreq(&mut self) -> Vec<Outcome> {
        let paths: Vec<Plan> = [&self.dp_paths.0, &self.dp_paths.1].into_iter().flatten().cloned().collect();
        let most_legs = self.seed_legs();
        let mut out = Vec::new();
        for path in &paths {
            let mut reads = self.lattice_reads(path, most_legs);
            reads.extend(lattice::track_legs_of(self.problem, &path.rows, path.speed, most_legs));
            reads.extend(self.smoothed_read(path, most_legs));
            for (layout, z) in reads {
                let mut spec = self.spec(layout, path.speed);
                spec.shortfall_first = true;
                spec.max_iterations = GRADED_ITERATIONS;
                spec.restarts = RESTARTS;
                out.push(self.solve_one(&spec, &z));
            }
        }
        out
    }

    /// No plan keeps every distance: the largest shortfall first, then the
    /// path loss with only the targets that set it allowed that shortfall.
    fn best_effort(&mut self, o: Outcome) -> Outcome {
        // Within the ranking tolerance of the distances asked already, the
        // largest shortfall has nothing left worth gaining.
        let mut base = if o.worst <= self.tol {
            o
        } else {
            let mut spec = self.spec(o.layout, o.speed);
            spec.shortfall_first = true;
            spec.restarts = RESTARTS;
            let phase1 = self.solve_one(&spec, &o.z);
            if better(&phase1, &o, self.tol) { phase1 } else { o }
        };
        // Short of what the escapes leave too, the shortfalls interact, and
        // a target's unavoidable part is no longer apart from the rest: the
        // largest shortfall against Dreq itself is what PROBLEM.md ranks
        // first. (2022: targets 10 and 21 start inside Ds; asked what their
        // escapes leave, five targets fell 15.3 m short of that and 21 so
        // 24.4 m short of its Dreq; against Dreq the largest is 19.0 m, and
        // dp's plan falls 18.6 m short.)
        // What the escapes leave, while the best effort asks Dreq instead.
        let mut relaxed = None;
        if base.worst > self.tol && self.escaping() {
            let asked = self.required.clone();
            self.relax(&vec![0.0; self.problem.targets.len()]);
            let mut spec = self.spec(base.layout, base.speed);
            let (worst, path_loss) = spec.score(&base.z);
            let absolute = Outcome { worst, path_loss, ..base.clone() };
            spec.shortfall_first = true;
            spec.restarts = RESTARTS;
            let mut a = self.solve_one(&spec, &base.z);
            // dp's paths too, read as legs and solved against Dreq: the
            // lattice seed ranked them against what the escapes leave, where
            // a plan boxed in by a little beyond them ranks first, however
            // far beyond Dreq its other targets fall. (Held out, 9051: a
            // target beyond escape by 339.8 m, and three more that no way
            // past it keeps at Dreq; pmp fell 358.8 m short where dp's path
            // falls 339.7 m short.)
            for o in self.lattice_against_dreq() {
                if better(&o, &a, self.tol) {
                    a = o;
                }
            }
            if better(&a, &absolute, self.tol) {
                base = a;
                relaxed = Some(asked);
            } else {
                self.required = asked;
            }
        }
        let shortfall = base.worst.max(0.0) + 1e-4;
        let p = self.problem;
        let (_, pts) = manoeuvre::flight(p, base.speed, &base.layout, &base.z);
        let t = manoeuvre::touches(p, &pts);
        let mut spec2 = self.spec(base.layout, base.speed);
        spec2.restarts = RESTARTS;
        spec2.allowance = (0..p.targets.len())
            .map(|j| {
                let short = t
                    .iter()
                    .filter(|x| x.target == j)
                    .map(|x| self.required[j] - x.rho)
                    .fold(f64::NEG_INFINITY, f64::max);
                if short > 0.5 * shortfall { shortfall } else { 0.0 }
            })
            .collect();
        let phase2 = self.solve_one(&spec2, &base.z);
        let best = if phase2.worst <= base.worst + 1e-4 && phase2.path_loss < base.path_loss {
            phase2
        } else {
            base
        };
        // Reported as the search asks: what the escapes leave is what a
        // replan holds its shortfall to.
        match relaxed {
            Some(asked) => {
                self.required = asked;
                let (worst, _) = self.spec(best.layout, best.speed).score(&best.z);
                Outcome { worst, ..best }
            }
            None => best,
        }
    }
}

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
fn in_the_mirror_image(problem: &Problem, settings: &Settings, lattice: &mut Dp) -> Mirrored {
    let mirror = problem.mirrored();
    let mut search = Search::of(&mirror, settings);
    let full = search.full(lattice);
    let mut best = search.lattice(lattice, full);
    if best.worst > 0.0 {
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
        let ds = problem.safe_distance;
        let mut search = Search::of(problem, &self.settings);
        // A replan starts from last cycle's solution: when it still keeps
        // every distance it kept (the situation moved on by one cycle, not
        // its structure), it is the plan; otherwise the full search runs.
        let mut chosen = None;
        let mut warm_used = false;
        // A warm plan not good enough to stand alone still competes with the
        // full search's: a cold search in a crowd may find worse than last
        // cycle's manoeuvre continued, and must not replace it.
        let mut warm_candidate = None;
        if let Some(w) = self.warm.clone() {
            search.replanning = true;
            // The same unavoidable shortfalls as the full search would ask.
            let bounds = search.escape_bounds(problem.speed * w.speed_factor);
            let escaping = bounds.iter().any(|b| *b > 0.0);
            search.relax(&bounds);
            search.keep_warm_clearance(&w, &bounds);
            // Once the danger is past, no manoeuvre at all (or straight back
            // to the course) beats any warm start.
            let back = search.solve(&search.spec(Layout::legs(false, 0), problem.speed), &[]);
            let o = if back.worst <= 0.0 { back } else { search.warm(&w) };
            // Where a target is beyond escape, last cycle's manoeuvre refined
            // may miss this cycle's best escape from it by a little (the two
            // are found apart): within 0.1 % of Ds it stands, and so does
            // one no shorter than last cycle's plan (never more short than
            // that, so a shortfall cannot grow cycle on cycle).
            // (A warm plan that falls short where no target is beyond escape
            // is not kept: the full search may find every distance kept.)
            if o.worst <= 0.0
                || (escaping && (o.worst <= ESCAPE_SLACK || (w.worst > 0.0 && o.worst <= w.worst)))
            {
                chosen = Some(o);
                warm_used = true;
            } else {
                warm_candidate = Some(o);
            }
        }
        if chosen.is_none() {
            let full = search.full(&mut self.lattice);
            let full = search.lattice(&mut self.lattice, full);
            chosen = Some(match warm_candidate {
                Some(o) if better(&search.rescored(&o), &search.rescored(&full), search.tol) => {
                    warm_used = true;
                    o
                }
                _ => full,
            });
        }
        let mut best = match chosen {
            Some(o) => o,
            None => return finish(problem, Method::Pmp, problem.speed, &[], Map::new()),
        };
        // (A warm start already carries last cycle's best effort.)
        if best.worst > 0.0 && !warm_used {
            best = search.best_effort(best);
        }
        // Short still beyond PROBLEM.md's tolerance, in a cold plan: the
        // whole search again in the mirror image, its plan reflected back.
        // The search is not symmetric about the course (the order it
        // branches in, which of two equal plans it keeps, dp's lattice),
        // and where it falls short its greedy stages part far: mirrored
        // about own course 000, seeded 3051 (38 targets) fell 408.6 m short
        // one way and kept every distance the other; held out, 9022 (35)
        // fell 379.5 m short and its mirror image keeps every distance. On
        // 1760 family plans in both modes, 10 short now keep every distance
        // and 20 fall less short, none more; those plans take about twice
        // as long (the families' 240 plans to the course 28 -> 34 s, to the
        // route 58 -> 87 s). Asked both ways, a plan short either way is
        // the same plan mirrored. (Not in a replan: there last cycle's
        // manoeuvre stands or the search runs once, within the cycle.)
        let mut mirror_image = false;
        if best.worst > FEASIBILITY_TOLERANCE && !search.replanning && self.settings.mirror_when_short {
            let m = in_the_mirror_image(problem, &self.settings, &mut self.lattice);
            search.solves += m.solves;
            search.iterations += m.iterations;
            let reflected = search.rescored(&m.outcome);
            if better(&reflected, &search.rescored(&best), search.tol) {
                best = reflected;
                mirror_image = true;
            }
        }
        // The plan as its rows fly it, once: each target's shortfall there
        // against its unrelaxed Dreq (`Spec::new` asks it) is what the next
        // cycle is asked to keep, and the largest is the plan's as planned.
        let (sched, pts) =
            manoeuvre::flight_in(problem, best.speed, &best.layout, &best.z, super::ROW_STEP_S);
        let short = Spec::new(problem, best.layout, best.speed).shortfalls_of(&pts);
        let planned_worst = short.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.warm = (best.layout.legs > 0).then(|| {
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
            }
        });
        let mut diag = Map::new();
        diag.insert(
            "layout".into(),
            json!({
                "initial_hold": best.layout.initial_hold,
                "legs": best.layout.legs,
                "boundary_arcs": best.layout.rides.iter().enumerate().map(|(i, r)| json!({
                    "target": problem.targets[r.target].id,
                    "legs_before": r.legs_before,
                    "distance_m": r.rho * problem.domain.nominal_radius(),
                    "duration_s": best.z[best.layout.ride_index(i)] * manoeuvre::HOLD_UNIT,
                })).collect::<Vec<Value>>(),
            }),
        );
        diag.insert("solves".into(), json!(search.solves));
        diag.insert("warm_start".into(), json!(warm_used));
        diag.insert("mirror_image".into(), json!(mirror_image));
        diag.insert("iterations".into(), json!(search.iterations));
        diag.insert("converged".into(), json!(best.converged));
        diag.insert("stop".into(), json!(best.stop.name()));
        diag.insert("stationarity_residual".into(), json!(best.stationarity));
        diag.insert("planned_worst_shortfall_m".into(), json!(planned_worst.max(0.0) * ds));
        let constraining: Vec<Value> = best
            .multipliers
            .iter()
            .map(|(t, nu)| {
                json!({
                    "target": problem.targets[t.target].id,
                    "part": match t.part { manoeuvre::Part::Manoeuvre => "manoeuvre", manoeuvre::Part::Continuation => "continuation" },
                    "t_s": t.t,
                    "multiplier": nu,
                })
            })
            .collect();
        diag.insert("constraining_targets".into(), Value::Array(constraining));
        costate::report(problem, &best, &mut diag);
        finish(problem, Method::Pmp, best.speed, &rudder_arcs(&sched), diag)
    }
}
