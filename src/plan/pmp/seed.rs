//! The lattice seed: dp's paths (Bellman's method) read as legs, smoothed
//! first where they fall short, and solved by the shooting.

use super::manoeuvre::Layout;
use super::shooting::Outcome;
use super::touch::to_the_route;
use super::{
    GRADED_ITERATIONS, MAX_LEGS, RESTARTS, Read, SEED_LEGS, Search, THREADING_TARGETS, better, lattice,
    smooth,
};
use crate::plan::Plan;
use crate::plan::dp::Dp;

/// Most legs a lattice path is read as, besides [`MAX_LEGS`]: fewer legs,
/// each joining more of the lattice's, start a solve in another basin.
const LATTICE_FEW_LEGS: usize = 4;
/// Against one or two targets, the lattice seed runs where the encounter
/// on the heading held would end this many seconds on or later
/// (`Search::encounter_end`, `Search::lattice`): shorter encounters are
/// the branching's own basins, where the lattice costs many times the
/// search.
const LONG_ENCOUNTER_S: f64 = 1000.0;

impl<'a> Search<'a> {
    /// The lattice seed: dp's global search over a lattice (Bellman's
    /// method) is run, its path read as legs ([`lattice::legs_of`]) at its
    /// speed, solved with many iterations, and kept only if it ranks
    /// better (then refined by boundary arcs and the tail, as the stages'
    /// best is). Branching from one or two legs misses threads through a
    /// crowd that the lattice finds. It runs:
    /// - where the search's best still falls short of a distance asked (a
    ///   slower path of dp's may keep every distance where the stages at
    ///   full speed do not);
    /// - in a cold plan among three targets or more, where threads between
    ///   targets lie in basins the branching does not reach;
    /// - against one or two targets where the encounter is long (ending
    ///   [`LONG_ENCOUNTER_S`] on or later): a crossing far off, a slow
    ///   overtaking, a slow target near its domain from the start have
    ///   basins the branching misses (a small alteration held half an
    ///   hour, a crossing of the course, a long ride along the domain);
    /// - against one or two targets in return-to-route mode, in every cold
    ///   plan: the stages' two-leg first stage (out, and across back) is a
    ///   narrow start for a return to the track;
    /// - against one or two targets where one starts inside Ds: the escape
    ///   from it sets the speed, and the stages' legs at that speed miss
    ///   the lattice's ways round it.
    ///
    /// Not against one or two targets in a short encounter to the course
    /// (the lattice costs many times the search there and its basins are
    /// the branching's); not where a target is beyond escape by more than
    /// PROBLEM.md's tolerance, to the course (the plan is the escape from
    /// it, which the lattice asks more of than the search does); not in a
    /// replan whose warm start stands. Where it runs it costs more than the
    /// search itself.
    pub(super) fn lattice(&mut self, dp: &mut Dp, best: Outcome) -> Outcome {
        if !self.lattice_runs(&best) {
            return best;
        }
        let paths = self.dp_paths(dp, &best);
        let mut best = best;
        let mut seeded = false;
        for path in &paths {
            seeded |= self.seed_from(path, &mut best);
        }
        // The seed's plan refined as the stages' is: boundary arcs, then
        // the tail.
        if seeded {
            let speed = best.speed;
            let mut refined = Some(best.clone());
            self.ride_along(speed, &mut refined, None);
            self.tail(speed, &mut refined);
            return refined.unwrap_or(best);
        }
        best
    }

    /// Whether the lattice seed runs after the search's `best` (see
    /// [`Self::lattice`]).
    fn lattice_runs(&self, best: &Outcome) -> bool {
        let short = best.worst > self.tol;
        let crowd = self.problem.targets.len() >= THREADING_TARGETS;
        // In return-to-route mode against one or two targets, every cold
        // plan (above).
        let route = to_the_route(self.problem);
        // Against one or two targets where one starts inside Ds (above).
        let inside = self.start.iter().any(|&s| s < 1.0);
        let long = route || inside || self.encounter_end(self.problem.speed) > LONG_ENCOUNTER_S;
        // A target beyond escape by more than PROBLEM.md's tolerance is
        // asked less than dp asks it: the plan is the escape from it. Not in
        // return-to-route mode, where the stages branch from fewer guesses
        // and the seed finds shorter ways round at the same shortfall.
        let escape = self.escape_shortfall() > self.feasibility && !route;
        !(!self.settings.lattice_seed || self.out_of_time() || !(short || ((crowd || long) && !escape)))
    }

    /// dp's paths that seed solves after the search's `best`.
    fn dp_paths(&mut self, dp: &mut Dp, best: &Outcome) -> Vec<Plan> {
        let short = best.worst > self.tol;
        // dp's lattice at full speed first; where its path there falls
        // short (or the search's plan does), at its slower speeds too: each
        // path seeds a solve. (Left to choose its speed alone, dp trades a
        // full-speed path a few metres short for a long slow one, which
        // seeds a longer plan; and a slower path may keep every distance
        // where no full-speed one does.)
        let (problem, deadline) = (self.problem, self.heeded());
        // (A lattice cut short by the deadline seeds nothing, and is not
        // kept: its path is the course held.)
        if self.cache.dp_paths.0.is_none() {
            let speeds = std::mem::take(&mut dp.config.speed_fractions);
            let path = dp.plan_by(problem, deadline);
            dp.config.speed_fractions = speeds;
            if self.out_of_time() {
                return Vec::new();
            }
            self.cache.dp_paths.0 = Some(path);
        }
        let Some(fast) = self.cache.dp_paths.0.clone() else { return Vec::new() };
        let mut paths = vec![fast];
        // And where the search's plan is slower (its escapes clear there):
        // dp's full-speed path seeds only full-speed plans.
        if (short || !paths[0].feasible || best.speed != problem.speed) && !self.deadline.passed() {
            if self.cache.dp_paths.1.is_none() {
                let path = dp.plan_by(problem, deadline);
                if self.out_of_time() {
                    return paths;
                }
                self.cache.dp_paths.1 = Some(path);
            }
            if let Some(path) = &self.cache.dp_paths.1
                && path.speed != paths[0].speed
            {
                paths.push(path.clone());
            }
        }
        paths
    }

    /// dp's `path` read as legs and solved; `best` replaced by any solve
    /// that ranks better. Whether one did.
    fn seed_from(&mut self, path: &Plan, best: &mut Outcome) -> bool {
        let mut seeded = false;
        let most_legs = self.seed_legs();
        for (layout, z) in self.lattice_reads(path, most_legs) {
            if self.out_of_time() {
                return seeded;
            }
            let o = self.solve_read(layout, path.speed, &z);
            if better(&o, best, self.tol) {
                *best = o;
                seeded = true;
            }
        }
        // Still behind dp's own path (short, or losing more path than
        // it), its track read as straight legs too: a lattice path
        // zigzags between its grid's directions, and read by heading the
        // zigzag joins into headings the track does not go. (Only while
        // behind: where the read by heading already matches dp, the
        // track's read finds the same plan at the cost of another solve.)
        // Behind it still, where dp's path is short: smoothed first.
        let track =
            |s: &mut Self| -> Read { lattice::track_legs_of(s.problem, &path.rows, path.speed, most_legs) };
        let smoothed = |s: &mut Self| -> Read { s.smoothed_read(path, most_legs) };
        for read in [&track as &dyn Fn(&mut Self) -> Read, &smoothed] {
            let behind = best.worst > self.tol || best.path_loss > path.path_loss;
            if self.out_of_time() {
                break;
            }
            let Some((layout, z)) = behind.then(|| read(self)).flatten() else { continue };
            let o = self.solve_read(layout, path.speed, &z);
            if better(&o, best, self.tol) {
                *best = o;
                seeded = true;
            }
        }
        seeded
    }

    /// A read of dp's path (`layout`, `z`, at `speed`) solved with many
    /// iterations; where it ends short, solved hard from the read, then the
    /// elastic phase carried on from there.
    fn solve_read(&mut self, layout: Layout, speed: f64, z: &[f64]) -> Outcome {
        let mut spec = self.spec(layout, speed);
        spec.max_iterations = GRADED_ITERATIONS;
        spec.restarts = RESTARTS;
        let mut o = self.solve(&spec, z);
        if self.out_of_time() {
            return o;
        }
        // Short still, the hard solve straight from the lattice's legs: the
        // elastic phase's few steps may end far short where the hard solve
        // from the same guess, whose touches start active, keeps every
        // distance.
        if o.worst > self.tol {
            let h = self.solve_one(&spec, z);
            if better(&h, &o, self.tol) {
                o = h;
            }
        }
        // Short even so, the elastic phase carried on from there with all
        // its iterations, and the hard solve from where it ends: the least
        // shortfall first needs more steps than the elastic start gets.
        if o.worst > self.tol && !self.out_of_time() {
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
    /// warm solve after, each of a few Newton steps: too few to refine so
    /// many, and a replan's shortfall would drift from the cold plan's.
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
    /// domains press the legs from both sides it stalls short, several
    /// targets a little short each, and the search keeps a wide detour
    /// instead; a path smoothed clear of the domains first starts the solve
    /// where every distance is kept. Asked only where dp's path is short,
    /// as the smoothing costs a few to tens of milliseconds.
    fn smoothed_read(&mut self, path: &Plan, most_legs: usize) -> Read {
        if path.feasible {
            return None;
        }
        let key = (path.speed.to_bits(), path.path_loss.to_bits(), path.rows.len(), most_legs);
        if let Some((_, read)) = self.cache.smoothed.iter().find(|(k, _)| *k == key) {
            return read.clone();
        }
        let read = smooth::smoothed_within(self.problem, &path.rows, path.speed, self.heeded())
            .and_then(|rows| lattice::track_legs_of(self.problem, &rows, path.speed, most_legs));
        // (A smoothing cut short by the deadline reads nothing, and is not
        // kept.)
        if !self.out_of_time() {
            self.cache.smoothed.push((key, read.clone()));
        }
        read
    }

    /// dp's paths of this plan (where the lattice seed ran), each read as
    /// legs (by heading, by its track, and where it falls short smoothed
    /// first) and solved for the least largest shortfall against what is
    /// asked now.
    pub(super) fn lattice_against_dreq(&mut self) -> Vec<Outcome> {
        let paths: Vec<Plan> =
            [&self.cache.dp_paths.0, &self.cache.dp_paths.1].into_iter().flatten().cloned().collect();
        let most_legs = self.seed_legs();
        let mut out = Vec::new();
        for path in &paths {
            let mut reads = self.lattice_reads(path, most_legs);
            reads.extend(lattice::track_legs_of(self.problem, &path.rows, path.speed, most_legs));
            reads.extend(self.smoothed_read(path, most_legs));
            for (layout, z) in reads {
                if self.out_of_time() {
                    return out;
                }
                let mut spec = self.spec(layout, path.speed);
                spec.shortfall_first = true;
                spec.max_iterations = GRADED_ITERATIONS;
                spec.restarts = RESTARTS;
                out.push(self.solve_one(&spec, &z));
            }
        }
        out
    }
}
