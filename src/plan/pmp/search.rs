//! The search's state and its one step: a guess solved (elastic, then
//! hard), a batch of guesses screened and the best refined, a candidate
//! rescored against what is asked now. The phases (stages, polish, speed,
//! escape, seed, warm) are `impl` blocks over this state in their own files;
//! the caches (dp's paths, smoothed reads, row flights) are apart in
//! [`Caches`].

use super::manoeuvre::{self, Layout};
use super::rank::{FEASIBILITY_TOLERANCE, RANKING_TOLERANCE, better};
use super::shooting::{self, Outcome, Spec};
use super::{SETTING_BAND, Settings};
use crate::geo::Vec2;
use crate::plan::{Deadline, Plan, Problem, ROW_STEP_S};

/// Which dp path was smoothed, read in how many legs at most
/// ([`Search::smoothed_read`]).
pub(super) type SmoothedKey = (u64, u64, usize, usize);

/// A read of dp's path as legs: its layout and unknowns, if it reads.
pub(super) type Read = Option<(Layout, Vec<f64>)>;

pub(super) struct Search<'a> {
    pub(super) problem: &'a Problem,
    pub(super) required: Vec<f64>,
    /// Each target's normalised distance at t = 0.
    pub(super) start: Vec<f64>,
    pub(super) settings: &'a Settings,
    pub(super) tol: f64,
    /// PROBLEM.md's tolerance (0.5 % of Ds) in the domain's unit, the
    /// unit every shortfall of the search is in: `finish` measures a plan
    /// in metres of the domain's nominal radius, so where that is not Ds
    /// (an ellipse longer than Ds) the same fraction of it is more metres,
    /// and a plan the search took as within the tolerance would be
    /// reported short of it.
    pub(super) feasibility: f64,
    pub(super) margin: f64,
    pub(super) solves: usize,
    pub(super) iterations: usize,
    /// Escapes from targets beyond escape (one leg each, at the speed they
    /// were found for): the best effort's first leg is nearly theirs.
    pub(super) seeds: Vec<Outcome>,
    /// Each target's escape at the speed [`Self::escape_bounds`] last
    /// asked (None where none is needed).
    pub(super) escapes: Vec<Option<Outcome>>,
    /// The largest shortfall of the best candidate so far.
    pub(super) best_worst: Option<f64>,
    /// A replan from last cycle's plan (the daemon's): the graded start is
    /// not tried (`Self::graded`).
    pub(super) replanning: bool,
    /// What the search has computed once and may ask again.
    pub(super) cache: Caches,
    /// The caller's deadline: once it passes, every phase stops where it
    /// is and the best candidate so far is the plan.
    pub(super) deadline: Deadline<'a>,
    /// Whether the deadline is heeded yet: not before the first stage has
    /// solved its candidates (or a warm start has been refined), so that
    /// however early it passes the plan is a solved manoeuvre, not a guess.
    pub(super) armed: bool,
    /// The COLREGs duties as bounds on the unknowns (`rules.rs`): every
    /// spec of the search carries them; None without rules.
    pub(super) limits: Option<super::rules::Limits>,
}

/// What a search computes once and asks again: none of it changes what the
/// search decides, only how often it is computed.
#[derive(Default)]
pub(super) struct Caches {
    /// dp's lattice paths once planned (at full speed; at its own choice of
    /// speed): the seed may be asked twice in one plan ([`Search::full`]).
    pub(super) dp_paths: (Option<Plan>, Option<Plan>),
    /// dp's short paths smoothed and read ([`Search::smoothed_read`]), by
    /// the path (its speed's and path loss's bits, its rows) and the most
    /// legs read: the lattice seed and the best effort's reads against
    /// Dreq ask the same paths, and each smoothing costs milliseconds.
    pub(super) smoothed: Vec<(SmoothedKey, Read)>,
    /// The last few plans flown as their rows fly them
    /// ([`Search::row_flight`]): a replan scores its candidates so, and then
    /// flies the one chosen again for its rows' shortfalls.
    pub(super) row_flights: std::cell::RefCell<Vec<RowFlight>>,
}

/// A plan (its layout, speed and unknowns) flown as its rows fly it: the
/// schedule and the points.
pub(super) struct RowFlight {
    layout: Layout,
    speed: f64,
    z: Vec<f64>,
    flight: std::rc::Rc<Flight>,
}

pub(super) type Flight = (Vec<manoeuvre::Arc<f64>>, Vec<manoeuvre::Point<f64>>);

/// How many row flights [`Search::row_flight`] keeps: a replan's two
/// candidates.
pub(super) const ROW_FLIGHTS_KEPT: usize = 2;

/// The second and third stages sample their whole space where the plan
/// keeps every distance among this many targets or more (against one or
/// two, there is no thread between targets to find, and the samples would
/// cost the plan many times its own time).
pub(super) const THREADING_TARGETS: usize = 3;
/// An elastic solve still this far (a fraction of Ds) behind the best
/// candidate's largest shortfall after [`GIVE_UP_AFTER`] iterations stops.
pub(super) const GIVE_UP_BEHIND: f64 = 0.05;
pub(super) const GIVE_UP_AFTER: usize = 6;
/// Iterations of a graded start's solve, and of a lattice path's.
pub(super) const GRADED_ITERATIONS: usize = 160;
/// Fresh starts of the curvature that the solves refining a chosen plan
/// (the graded start's and the lattice seed's, 160 iterations each, and the
/// best effort's two phases) may take where the line search stalls short
/// of a KKT point (a quasi-Newton model gone bad along the holds stalls a
/// long solve more often than the problem does). Three: beyond, a stall
/// is the problem's own. Only in these long solves: in every solve a fresh
/// start moves the stages' candidates, which the stages' thresholds are
/// set for as they are.
pub(super) const RESTARTS: usize = 3;
/// How much less than its Dreq a target must be asked to count as relaxed,
/// normalised: above rounding, below any bound an escape sets.
const RELAXED_BY: f64 = 1e-12;
/// Newton iterations of the elastic phase before a hard solve: it only
/// has to reach the feasible region (or the least shortfall) roughly.
pub(super) const ELASTIC_ITERATIONS: usize = 25;
/// Room above the k-th kept guess's shortfall, normalised, within which a
/// screened guess is still scored in full: rounding, not a worse guess.
const SCREEN_ROOM: f64 = 1e-9;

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
    pub(super) fn new(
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
            feasibility: FEASIBILITY_TOLERANCE * problem.safe_distance / problem.domain.nominal_radius(),
            margin,
            solves: 0,
            iterations: 0,
            seeds: Vec::new(),
            escapes: Vec::new(),
            best_worst: None,
            replanning: false,
            cache: Caches::default(),
            deadline: Deadline::NONE,
            armed: false,
            limits: None,
        }
    }

    /// The search of a whole plan: every target asked its Dreq, ranked at
    /// [`RANKING_TOLERANCE`], the settings' margin planned beyond.
    pub(super) fn of(problem: &'a Problem, settings: &'a Settings) -> Search<'a> {
        Search::new(
            problem,
            (0..problem.targets.len()).map(|j| problem.required(j)).collect(),
            (0..problem.targets.len()).map(|j| problem.start_clearance(j)).collect(),
            settings,
            RANKING_TOLERANCE,
            settings.margin_m / problem.domain.nominal_radius(),
        )
    }

    /// Sorts outcomes best first (by [`better`]).
    pub(super) fn rank(&self, outcomes: &mut [Outcome]) {
        outcomes.sort_by(|a, b| {
            if better(a, b, self.tol) { std::cmp::Ordering::Less } else { std::cmp::Ordering::Greater }
        });
    }

    pub(super) fn spec(&self, layout: Layout, speed: f64) -> Spec<'a> {
        Spec {
            problem: self.problem,
            layout,
            speed,
            allowance: Vec::new(),
            shortfall_first: false,
            held: Vec::new(),
            margin: self.margin,
            start: self.start.clone(),
            max_iterations: self.settings.max_iterations,
            required: self.required.clone(),
            give_up: None,
            restarts: 0,
            deadline: self.heeded(),
            limits: self.limits.as_ref().map_or_else(Vec::new, |l| l.of_layout(&layout)),
        }
    }

    /// The caller's deadline once the search heeds it (see `armed`), for
    /// the steps that poll it within (a solve's iterations, dp's lattice
    /// stages, the smoothing's steps, a sub-search's).
    pub(super) fn heeded(&self) -> Deadline<'a> {
        if self.armed { self.deadline } else { Deadline::NONE }
    }

    /// Whether the caller's deadline has passed (once the search has a
    /// solved candidate): no further phase starts.
    pub(super) fn out_of_time(&self) -> bool {
        self.armed && self.deadline.passed()
    }

    pub(super) fn solve_one(&mut self, spec: &Spec, z: &[f64]) -> Outcome {
        let o = spec.solve(z);
        self.solves += 1;
        self.iterations += o.iterations;
        o
    }

    /// Solves from `z`: in the elastic form while the guess violates a
    /// distance (its steps exist from anywhere), then with hard touch
    /// constraints from the feasible point it reached (fresh curvature, so
    /// the heavy shortfall weight does not spoil the convergence).
    pub(super) fn solve(&mut self, spec: &Spec, z: &[f64]) -> Outcome {
        let (worst, _) = spec.score(z);
        self.solve_scored(spec, z, worst)
    }

    /// [`Self::solve`] of a guess whose largest shortfall under `spec`,
    /// `worst`, is known (screened).
    pub(super) fn solve_scored(&mut self, spec: &Spec, z: &[f64], worst: f64) -> Outcome {
        let mut start = z.to_vec();
        let mut elastic_result = None;
        if worst > -self.margin {
            let mut elastic = spec.clone();
            elastic.shortfall_first = true;
            // The elastic phase only has to reach the feasible region (or the
            // least shortfall) roughly: the hard solve after it converges.
            elastic.max_iterations = elastic.max_iterations.min(ELASTIC_ITERATIONS);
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
    pub(super) fn refine(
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
        for mut z in guesses {
            // Out of time: the guesses screened so far are refined (each
            // solve then stops at its first step, its guess flown and
            // scored).
            if self.out_of_time() && kept.iter().any(|l| !l.is_empty()) {
                break;
            }
            // A guess outside the duties' bounds is screened where its
            // solve starts: on them.
            if !spec.limits.is_empty() {
                spec.project(&mut z);
            }
            if order.is_empty() {
                let short = spec.shortfalls(&z);
                order = (0..short.len()).collect();
                order.sort_by(|&a, &b| short[b].total_cmp(&short[a]));
            }
            let list = &mut kept[(z[layout.alteration_index(0)].signum() < 0.0) as usize];
            let cutoff =
                if list.len() >= k { list[k - 1].rank.0.max(self.tol) + SCREEN_ROOM } else { f64::INFINITY };
            // A full list whose last keeps every distance (its rank's
            // shortfall the least any has) at no more path loss: the guess
            // would be ranked after it however little short it fell.
            let last = list.last().filter(|_| list.len() >= k).map(|s| s.rank);
            let beaten = |loss: f64| last.is_some_and(|(w, l)| w == self.tol && l <= loss);
            let Some((worst, loss)) = spec.screen(&z, &order, cutoff, beaten) else { continue };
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

    /// `o` measured against the distances asked now, so that candidates
    /// found under different bars compare on one.
    pub(super) fn rescored(&self, o: &Outcome) -> Outcome {
        let spec = self.spec(o.layout, o.speed);
        let shooting::Scored { worst, others, path_loss, route_miss } =
            spec.score_flown(&self.row_flight(&o.layout, o.speed, &o.z).1);
        Outcome { worst, others, path_loss, route_miss, ..o.clone() }
    }

    /// Whether `o`, as its rows fly, keeps every target at its Dreq or
    /// leaves short only those that set its largest shortfall (PROBLEM.md's
    /// best effort, against Dreq itself: a target beyond escape is asked
    /// less in the search).
    pub(super) fn keeps_the_rest_of_dreq(&self, o: &Outcome) -> bool {
        let s = Spec::new(self.problem, o.layout, o.speed)
            .score_flown(&self.row_flight(&o.layout, o.speed, &o.z).1);
        s.worst <= self.tol || s.others <= SETTING_BAND
    }

    /// `z` (of `layout`, at `speed`) as this problem's rows fly it: kept
    /// for the few plans flown last, as a replan asks the same flight again.
    pub(super) fn row_flight(&self, layout: &Layout, speed: f64, z: &[f64]) -> std::rc::Rc<Flight> {
        let mut kept = self.cache.row_flights.borrow_mut();
        let same = |f: &RowFlight| {
            f.layout == *layout
                && f.speed.to_bits() == speed.to_bits()
                && f.z.len() == z.len()
                && f.z.iter().zip(z).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        if let Some(f) = kept.iter().find(|f| same(f)) {
            return f.flight.clone();
        }
        let flight = std::rc::Rc::new(manoeuvre::flight_in(self.problem, speed, layout, z, ROW_STEP_S));
        if kept.len() >= ROW_FLIGHTS_KEPT {
            kept.remove(0);
        }
        kept.push(RowFlight { layout: *layout, speed, z: z.to_vec(), flight: flight.clone() });
        flight
    }
}

/// What the search asks of each target, and when the encounter ends: the
/// state every phase reads.
impl Search<'_> {
    /// Asks `bounds[j]` less of each target (and the planning margin less
    /// of those with a bound: their limit is what their best escape reaches).
    pub(super) fn relax(&mut self, bounds: &[f64]) {
        for (j, b) in bounds.iter().enumerate() {
            if *b > 0.0 {
                self.required[j] = self.problem.required(j) - b - self.margin;
            } else {
                self.required[j] = self.problem.required(j);
            }
        }
    }

    /// Whether some target is asked less than its Dreq (beyond escape).
    pub(super) fn escaping(&self) -> bool {
        self.relaxed().next().is_some()
    }

    /// Each target asked less than its Dreq, with what it is asked.
    fn relaxed(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.required
            .iter()
            .enumerate()
            .filter(|(j, r)| **r < self.problem.required(*j) - RELAXED_BY)
            .map(|(j, r)| (j, *r))
    }

    /// The most that some target is asked less than its Dreq (beyond
    /// escape), normalised, the planning margin aside; 0 when none is.
    pub(super) fn escape_shortfall(&self) -> f64 {
        self.relaxed().map(|(j, r)| self.problem.required(j) - r - self.margin).fold(0.0, f64::max)
    }

    /// When the encounter would end with the heading held at `speed`: the
    /// last time a target that would come within what is asked of it is out
    /// of it again, seconds; 0 where none would come within.
    pub(super) fn encounter_end(&self, speed: f64) -> f64 {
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
}
