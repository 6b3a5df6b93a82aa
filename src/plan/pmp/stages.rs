//! Algorithm 1's stages at one speed: one leg first (turn, hold, return) on
//! both sides from a screened set of initial guesses, then a further leg for
//! the next most dangerous target while one is still violated or a leg pays,
//! and the graded start where the first turn waits long on the course.

use super::manoeuvre::{self, Layout, OFF_COURSE, STEADY_RATE};
use super::shooting::{self, Outcome};
use super::touch::to_the_route;
use super::{GRADED_ITERATIONS, MAX_LEGS, RESTARTS, Search, THREADING_TARGETS, better, shaped_by};
use crate::geo::Vec2;
use crate::units::{RAD_PER_DEG, wrap_pi};

/// Sampled guesses refined per side (more than one: the sampled landscape
/// has several basins near the best).
const SAMPLED_STARTS: usize = 2;
/// Sampled guesses refined per side at the third stage: one (more find
/// more, at the price of a refined solve each in every crowded plan).
const THIRD_STAGE_SAMPLED_STARTS: usize = 1;
/// Crossing guesses refined per side at the second stage (the crossings'
/// basin is one per side: a second start lands in the first's).
const CROSSING_STARTS: usize = 1;
/// Most legs a plan may have for a boundary arc to fit among the unknowns
/// wherever its touches lie (an arc within one leg splits it in two).
const ROOMY_LEGS: usize = (shooting::MAX_UNKNOWNS - 4) / 2;
/// The shortest wait on the course (hundreds of seconds) before the first
/// turn for which a graded start is tried.
const GRADED_HOLD: f64 = 1.0;
/// The graded start's first alteration is the plan's divided by this: a
/// small angle at once gains early the offset a large one gains late.
const GRADED_DIVISOR: f64 = 3.0;

/// The first stage's alterations, deg: a fine step near the course, where
/// most plans lie, to a hard turn across it.
const FIRST_ALTERATIONS_DEG: [f64; 5] = [12.0, 25.0, 40.0, 60.0, 90.0];
/// The first stage's holds, hundreds of seconds: about a minute to 25
/// minutes, doubling or so, as the leg that passes a target grows with
/// its range.
const FIRST_HOLDS: [f64; 5] = [0.4, 1.2, 3.0, 7.0, 15.0];
/// The holds of the leg own ship is already steady on: the first four of
/// [`FIRST_HOLDS`] (trimmed, the leg it is on ends sooner).
const STEADY_LEG_HOLDS: [f64; 4] = [0.4, 1.2, 3.0, 7.0];
/// Longest initial hold sampled, hundreds of seconds: past 8 minutes on
/// the course the closest targets are upon own ship.
const SAMPLED_INITIAL_HOLD: f64 = 5.0;
/// Longest hold of a sampled leg, hundreds of seconds (25 minutes, the
/// first stage's longest).
const SAMPLED_HOLD: f64 = 15.0;
/// A thread's first alteration, deg; its second as a fraction of it; and
/// their holds, hundreds of seconds.
const THREAD_ALTERATIONS_DEG: [f64; 4] = [12.0, 25.0, 40.0, 60.0];
const THREAD_RATIOS: [f64; 2] = [1.0 / 3.0, 2.0 / 3.0];
const THREAD_FIRST_HOLDS: [f64; 3] = [1.2, 3.0, 7.0];
const THREAD_SECOND_HOLDS: [f64; 3] = [3.0, 7.0, 15.0];
/// A crossing's alteration, deg (the second leg as much the other way),
/// and its holds, hundreds of seconds: the first short, the second long.
const CROSSING_ALTERATIONS_DEG: [f64; 3] = [25.0, 45.0, 60.0];
const CROSSING_RATIOS: [f64; 1] = [-1.0];
const CROSSING_FIRST_HOLDS: [f64; 3] = [1.5, 3.0, 6.0];
const CROSSING_SECOND_HOLDS: [f64; 2] = [7.0, 15.0];
/// Where along a leg a new leg branches off (fraction of its hold), and
/// by how much it alters from it, deg: both ways, small to large.
const BRANCH_POINTS: [f64; 2] = [0.35, 0.7];
const BRANCH_ALTERATIONS_DEG: [f64; 6] = [-60.0, -30.0, -15.0, 15.0, 30.0, 60.0];
/// A new last leg: how much it alters from the last, deg, and after what
/// fraction of the last hold.
const LAST_ALTERATIONS_DEG: [f64; 6] = [-40.0, -20.0, 20.0, 40.0, -90.0, 90.0];
const LAST_BRANCH_POINTS: [f64; 3] = [0.25, 0.5, 1.0];
/// The shortest hold a branched leg is given, hundreds of seconds: half a
/// minute, room for the turn onto it to settle.
const SHORTEST_BRANCH_HOLD: f64 = 0.3;
/// A new last leg held long: hundreds of seconds (25 minutes), after half
/// the last hold, for alterations up to [`LONG_LEG_ALTERATION_DEG`].
const LONG_LEG_HOLD: f64 = 15.0;
const LONG_LEG_SPLIT: f64 = 0.5;
const LONG_LEG_ALTERATION_DEG: f64 = 60.0;
/// Within this of the route (m), a return-to-route plan may start with no
/// leg at all.
const ON_THE_ROUTE_M: f64 = 1.0;
/// A further stage pays where it cuts the path loss below this fraction of
/// the stage before's (1 % less: less is within the solves' own spread).
const STAGE_PAYS: f64 = 0.99;
/// A stage that lessens the largest shortfall by more than this,
/// normalised, pays off whatever its path loss.
const STAGE_GAINS: f64 = 1e-6;
/// The beam: the best of a stage on each side branch into the next.
const STAGE_BEAM: usize = 2;

impl<'a> Search<'a> {
    /// The first stage's guesses: one leg (out and across and back for
    /// return-to-route) on either side.
    fn first_guesses(&self, layout: Layout, route: bool) -> Vec<Vec<f64>> {
        let deg = RAD_PER_DEG;
        let mut guesses = Vec::new();
        // Already steady on a heading of its own (a manoeuvre picked up on
        // its leg): the leg it is on, trimmed, is a guess too. The
        // alterations below start from the course and reach it only by luck.
        let p = self.problem;
        let off = wrap_pi(p.start.psi - p.course);
        if layout.initial_hold && !route && off.abs() > OFF_COURSE {
            for h in STEADY_LEG_HOLDS {
                let mut z = vec![0.0, off, h];
                z.resize(layout.len(), 0.0);
                guesses.push(z);
            }
        }
        for &side in self.sides() {
            for a in FIRST_ALTERATIONS_DEG {
                for h in FIRST_HOLDS {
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
                            hold_limit.min(SAMPLED_INITIAL_HOLD) * u
                        } else if layout.is_hold(d) {
                            SAMPLED_HOLD * u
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
            &THREAD_ALTERATIONS_DEG,
            &THREAD_RATIOS,
            &THREAD_FIRST_HOLDS,
            &THREAD_SECOND_HOLDS,
        )
    }

    /// Two-leg crossings on either side: out by an alteration, held a
    /// little, then across the course by as much the other way, held
    /// longer. Passing ahead of one target and then astern of the next on
    /// the other side is a basin of its own, apart from the threads' (both
    /// legs one side) and from the branching's (a leg added to the one-leg
    /// plan, which passes the first target wide).
    fn crossing_guesses(layout: Layout) -> Vec<Vec<f64>> {
        Self::two_leg_guesses(
            layout,
            &CROSSING_ALTERATIONS_DEG,
            &CROSSING_RATIOS,
            &CROSSING_FIRST_HOLDS,
            &CROSSING_SECOND_HOLDS,
        )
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
        let deg = RAD_PER_DEG;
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
    /// and held [`LONG_LEG_HOLD`] hold units: in a crowd the leg that passes
    /// the last targets is a small alteration held long, which a fraction of
    /// the last hold does not reach. Not where a target is beyond escape
    /// (the plan is the escape and what the rest leave: a long leg there
    /// only leads the later stages away from the escape).
    fn next_guesses(base: &Outcome, long: bool) -> Vec<Vec<f64>> {
        let deg = RAD_PER_DEG;
        let l = base.layout;
        let mut guesses = Vec::new();
        for leg in 0..l.legs - 1 {
            let (ai, hi) = (l.alteration_index(leg), l.hold_index(leg));
            let (a, h) = (base.z[ai], base.z[hi]);
            for hf in BRANCH_POINTS {
                for da in BRANCH_ALTERATIONS_DEG {
                    let mut z = base.z.clone();
                    z[hi] = h * hf;
                    let an = (a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
                    z.splice(hi + 1..hi + 1, [an, (h * (1.0 - hf)).max(SHORTEST_BRANCH_HOLD)]);
                    guesses.push(z);
                }
            }
        }
        // The last leg: part of its hold, then the new leg.
        let (ai, hi) = (l.alteration_index(l.legs - 1), l.hold_index(l.legs - 1));
        let (a, h) = (base.z[ai], base.z[hi]);
        for da in LAST_ALTERATIONS_DEG {
            for hf in LAST_BRANCH_POINTS {
                let mut z = base.z.clone();
                z[hi] = h * hf;
                let an = (a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
                z.extend([an, (h * (1.0 - hf)).max(SHORTEST_BRANCH_HOLD)]);
                guesses.push(z);
            }
            // The new leg held long as well (`long`), by an alteration of
            // [`LONG_LEG_ALTERATION_DEG`] or less: a fraction of the last hold is short where
            // the leg that passes the rest of the targets is long.
            if !long || da.abs() > LONG_LEG_ALTERATION_DEG {
                continue;
            }
            let mut z = base.z.clone();
            z[hi] = h * LONG_LEG_SPLIT;
            let an = (a + da * deg).clamp(-shooting::MAX_ALTERATION, shooting::MAX_ALTERATION);
            z.extend([an, LONG_LEG_HOLD]);
            guesses.push(z);
        }
        guesses
    }

    /// One speed: the multi-stage search over arc structures.
    pub(super) fn at_speed(&mut self, speed: f64) -> Outcome {
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let route = to_the_route(self.problem);
        let mut best: Option<Outcome> = None;
        // The best plan so far with room for a boundary arc among its
        // unknowns, where the best has more legs.
        let mut roomy: Option<Outcome> = None;
        self.best_worst = None;
        // Stage 0: no leg at all (back to the course now, or hold it).
        if !route || self.problem.cross_track(self.problem.start.pos).abs() < ON_THE_ROUTE_M {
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
            // Out of time: the stages so far stand.
            if legs > first_legs && self.out_of_time() {
                break;
            }
            let layout = Layout::legs(steady, legs);
            let guesses = if legs == first_legs {
                self.first_guesses(layout, route)
            } else {
                self.branches(legs, &best, &stage)
            };
            if guesses.is_empty() {
                break;
            }
            let before = best.as_ref().map(|b| (b.worst, b.path_loss));
            stage = self.refine(layout, speed, guesses, self.settings.starts_per_side, &mut best);
            if legs == first_legs {
                self.escapes_first(layout, speed, &mut stage, &mut best);
            } else {
                self.widened(legs - first_legs, layout, speed, &mut stage, &mut best);
            }
            // The first stage's candidates are solved: from here on the
            // deadline may cut the search short.
            self.armed = true;
            let Some(b) = best.as_ref() else { continue };
            if b.layout.legs <= ROOMY_LEGS {
                roomy = Some(b.clone());
            }
            // Another stage only while it helps: a target still violated, or
            // the new leg paid off by more than 1 %.
            let improved =
                before.is_none_or(|(w, l)| b.worst < w - STAGE_GAINS || b.path_loss < STAGE_PAYS * l);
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

    /// Stage k + 1's guesses (`legs` legs) from stage k's candidates
    /// `stage`. A plan that keeps every distance, shaped by one target:
    /// only its own structure is refined further (its boundary followed
    /// closer), not the other side's.
    fn branches(&self, legs: usize, best: &Option<Outcome>, stage: &[Outcome]) -> Vec<Vec<f64>> {
        let long = !self.escaping();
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
    }

    /// The escapes from targets beyond escape start the first stage too.
    fn escapes_first(
        &mut self,
        layout: Layout,
        speed: f64,
        stage: &mut Vec<Outcome>,
        best: &mut Option<Outcome>,
    ) {
        let seeds: Vec<Vec<f64>> = self
            .seeds
            .iter()
            .filter(|o| o.layout == layout && o.speed == speed)
            .map(|o| o.z.clone())
            .collect();
        if !seeds.is_empty() {
            stage.extend(self.refine(layout, speed, seeds, 1, best));
            self.rank(stage);
        }
    }

    /// A later stage (`stage_no` stages after the first) widened beyond its
    /// branches: the whole space of `layout` sampled, and at the second
    /// stage threads and crossings, where branching may miss the basin.
    fn widened(
        &mut self,
        stage_no: usize,
        layout: Layout,
        speed: f64,
        stage: &mut Vec<Outcome>,
        best: &mut Option<Outcome>,
    ) {
        let route = to_the_route(self.problem);
        // Branching did not reach a plan that keeps every distance: look
        // over the whole space of this structure too. And where the plan
        // keeps every distance among three targets or more, at the second
        // and third stages: threading between them may lie in a basin
        // that branching from the legs before does not reach. That holds
        // where a single target shapes the plan as well as where several
        // do (a wide leg away from one target can pass the rest by far,
        // where a thread between them passes close). Not at the third
        // where a target is beyond escape: the plan is the escape from
        // it and what the rest leave, which threads do not change.
        let short = best.as_ref().is_some_and(|b| b.worst > self.tol);
        let second = stage_no == 1;
        let third = stage_no == 2 && !self.escaping();
        let threading = (second || third)
            && self.problem.targets.len() >= THREADING_TARGETS
            && best.as_ref().is_some_and(|b| shaped_by(b) >= 1);
        // In return-to-route mode only while the plan is short: where
        // every distance is kept already, a sampled basin that ranks
        // better by the stage's measure leads the later stages (which
        // must cross back to the track) to longer plans; where the best
        // is short, they find what the two-leg start misses.
        let sampling = if route { short } else { short || threading };
        if sampling {
            let hold_limit = self.hold_limit(speed);
            let sampled = Self::sampled_guesses(layout, self.settings.samples, hold_limit, !short);
            let starts = if short || second { SAMPLED_STARTS } else { THIRD_STAGE_SAMPLED_STARTS };
            stage.extend(self.refine(layout, speed, sampled, starts, best));
            // (Screened apart: in one screening with the samples, a
            // thread that looks best may lead the refinement away from
            // the samples' better basin.)
            // Threads and crossings at the second stage: where the plan
            // keeps every distance among three targets or more, and where
            // it is still short unless a target is beyond escape (the
            // plan is then the escape). A plan still short is the
            // elastic solve's, with no touch to say what shapes it, so
            // branching from it has nothing to follow and the threads'
            // basin is reached only by starting in it.
            let crowd = self.problem.targets.len() >= THREADING_TARGETS;
            let threads_too = crowd && if short { !self.escaping() } else { threading };
            if second && threads_too {
                let threads = Self::thread_guesses(layout);
                stage.extend(self.refine(layout, speed, threads, SAMPLED_STARTS, best));
                // Crossings, screened apart from the threads as well:
                // their guesses fall short by a third of Ds before they
                // are refined, so beside a thread they never screen
                // first. Not where a target is beyond escape, as at the
                // third stage: the plan is the escape and what the rest
                // leave.
                if !self.escaping() {
                    let crossings = Self::crossing_guesses(layout);
                    stage.extend(self.refine(layout, speed, crossings, CROSSING_STARTS, best));
                }
            }
            self.rank(stage);
            stage.truncate(STAGE_BEAM);
        }
    }

    /// Graded: where the best plan of the stages waits on the course
    /// before its first turn, the same plan turning at once by a third of
    /// its first alteration (held for as long as it waited), then on as
    /// before; kept only if it is better. An offset gained early at a small
    /// angle costs less path than the same offset late at a large one. That
    /// basin lies far from the plan's, and the solve crawls towards it (the
    /// line search takes a sixteenth of a step where the touches curve), so
    /// this one solve is given many iterations.
    fn graded(&mut self, speed: f64, best: &mut Option<Outcome>) {
        if self.out_of_time() {
            return;
        }
        let Some(b) = best.clone() else { return };
        let l = b.layout;
        // Not where a target is beyond escape, as the threads: the plan is
        // the escape from it. Not in a replan: its many iterations are a
        // cold plan's, and a replan's full search runs where last cycle's
        // plan no longer stands, within the cycle: a replan that moves to
        // another basin does not stand next cycle, and the full search
        // runs again.
        let roomless = l.legs == 0 || l.legs >= MAX_LEGS || !l.rides.is_empty();
        if !l.initial_hold || roomless || b.z[0] < GRADED_HOLD || self.escaping() || self.replanning {
            return;
        }
        let mut spec = self.spec(Layout::legs(true, l.legs + 1), speed);
        spec.max_iterations = GRADED_ITERATIONS;
        spec.restarts = RESTARTS;
        let (h0, a0) = (b.z[0], b.z[l.alteration_index(0)]);
        let mut z = vec![0.0, a0 / GRADED_DIVISOR, h0];
        z.extend_from_slice(&b.z[1..]);
        let o = self.solve(&spec, &z);
        if better(&o, &b, self.tol) {
            *best = Some(o);
        }
    }
}
