//! Targets beyond escape and the best effort: each target's unavoidable
//! shortfall alone, those shortfalls asked instead of Dreq, and when still
//! nothing keeps every distance the largest shortfall first, path loss
//! second (PROBLEM.md).

use super::manoeuvre::{Layout, STEADY_RATE};
use super::shooting::{self, Outcome, SETTING_BAND, Spec};
use super::{RESTARTS, Search, Settings, better};
use crate::plan::Problem;

/// Targets within this many seconds of closing (at both speeds) of their
/// required distance at t = 0 may lie beyond any escape: their own
/// unavoidable shortfall is measured first.
const ESCAPE_HORIZON_S: f64 = 300.0;
/// The hard turn tried before any escape is searched, rad (90 deg: as far
/// away as a turn goes before it gives back what it gained), and how long
/// it is held, hold units (1000 s: past any near target's approach).
const HARD_TURN: f64 = std::f64::consts::FRAC_PI_2;
const HARD_TURN_HOLD: f64 = 10.0;
/// Room above the shortfall the best effort allows a target, normalised
/// (1e-4 Ds): ten times a solve's convergence on an active touch, so that a
/// target held at the allowance does not count as short of it.
const ALLOWANCE_ROOM: f64 = 1e-4;
/// Targets short by more than this share of the largest shortfall are
/// allowed it in the path-loss phase: they share the encounter that sets
/// it, and asked their Dreq they would pull the plan back.
const SHARES_THE_SHORTFALL: f64 = 0.5;
/// How far beyond what a best effort keeps of the targets that set its
/// shortfall another search asks them, normalised (1e-3 Ds): a little, as
/// the search asks its planning margin on top.
const ANOTHER_WAY_ROOM: f64 = 1e-3;

impl<'a> Search<'a> {
    /// Each target's unavoidable shortfall at `speed`, normalised: what the
    /// best manoeuvre against that target alone still lacks (zero for
    /// nearly every target). Asking exactly that of those targets, and Dreq
    /// of the rest, turns the best effort into a regular problem whose
    /// optimum is the lexicographic one of PROBLEM.md (largest shortfall
    /// first, path loss second) whenever the targets' shortfalls do not
    /// interact; when they do, the search still starts from the smaller gap.
    pub(super) fn escape_bounds(&mut self, speed: f64) -> Vec<f64> {
        let mut bounds = vec![0.0; self.problem.targets.len()];
        let mut escapes = vec![None; bounds.len()];
        let mut seeds = Vec::new();
        for (j, bound) in bounds.iter_mut().enumerate() {
            let Some(o) = self.escape(j, speed) else { continue };
            *bound = o.worst.max(0.0);
            if o.worst > 0.0 && o.layout.legs > 0 {
                seeds.push(o.clone());
            }
            escapes[j] = Some(o);
        }
        self.escapes = escapes;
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
        // the search finds no leg at all, and the hold's shortfall would
        // pass for the target's unavoidable one).
        let single = self.escape_problem(j);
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
        sub.deadline = self.deadline;
        // (Cut short as this search is: from its first stage once this one
        // has a plan.)
        sub.armed = self.armed;
        let o = sub.at_speed(speed);
        self.solves += sub.solves;
        self.iterations += sub.iterations;
        Some(o)
    }

    /// Target `j` alone, as its escape is planned: back to the course at the
    /// end, not to the route (see `Self::escape`).
    pub(super) fn escape_problem(&self, j: usize) -> Problem {
        Problem { mode: crate::plan::TerminalMode::ReturnToCourse, ..self.problem.only(j) }
    }

    /// Whether a hard turn either way ([`HARD_TURN`] at once, held
    /// [`HARD_TURN_HOLD`]) keeps
    /// target `j` alone (`single`, the problem of it alone) at what is
    /// asked of it, at `speed`.
    fn turned_away(&self, single: &Problem, j: usize, speed: f64) -> bool {
        let steady = self.problem.start.r.abs() <= STEADY_RATE;
        let mut escape = Spec::new(single, Layout::legs(steady, 1), speed);
        escape.required = vec![self.required[j]];
        [1.0, -1.0].iter().any(|side| {
            let mut z = if steady { vec![0.0] } else { Vec::new() };
            z.extend([side * HARD_TURN, HARD_TURN_HOLD]);
            escape.score(&z).0 <= 0.0
        })
    }

    /// No plan keeps every distance: the largest shortfall first, then the
    /// path loss with only the targets that set it allowed that shortfall.
    pub(super) fn best_effort(&mut self, o: Outcome) -> Outcome {
        let base = self.largest_shortfall_first(o);
        let (base, relaxed) = self.against_dreq(base);
        let mut best = self.path_loss_second(base);
        // Still: a plan that keeps them, if one is found, however short of
        // the rest (PROBLEM.md).
        if !best.keeps_the_rest()
            && let Some(o) = self.keeping_the_rest(&best)
        {
            best = o;
        }
        // Reported as the search asks: what the escapes leave is what a
        // replan holds its shortfall to.
        match relaxed {
            Some(asked) => {
                self.required = asked;
                let Outcome { worst, others, .. } = scored(&self.spec(best.layout, best.speed), &best);
                Outcome { worst, others, ..best }
            }
            None => best,
        }
    }

    /// The best effort's first phase: `o`'s largest shortfall least (the
    /// elastic form from `o`), where it is worth gaining.
    fn largest_shortfall_first(&mut self, o: Outcome) -> Outcome {
        // Within the ranking tolerance of the distances asked already, the
        // largest shortfall has nothing left worth gaining.
        if o.worst <= self.tol {
            return o;
        }
        let mut spec = self.spec(o.layout, o.speed);
        spec.shortfall_first = true;
        spec.restarts = RESTARTS;
        let phase1 = self.solve_one(&spec, &o.z);
        if better(&phase1, &o, self.tol) { phase1 } else { o }
    }

    /// `base` still short while targets are asked what their escapes leave:
    /// the largest shortfall against Dreq itself, where that ranks better;
    /// with what was asked before (to restore once the best effort is
    /// done) when the search now asks Dreq.
    fn against_dreq(&mut self, base: Outcome) -> (Outcome, Option<Vec<f64>>) {
        // Short of what the escapes leave too, the shortfalls interact, and
        // a target's unavoidable part is no longer apart from the rest: the
        // largest shortfall against Dreq itself is what PROBLEM.md ranks
        // first (asked what their escapes leave, several targets can each
        // fall a little short of that, and one of them further short of its
        // Dreq than a plan asked Dreq of all would leave any).
        // What the escapes leave, while the best effort asks Dreq instead.
        if !(base.worst > self.tol && self.escaping()) {
            return (base, None);
        }
        let asked = self.required.clone();
        self.relax(&vec![0.0; self.problem.targets.len()]);
        let mut spec = self.spec(base.layout, base.speed);
        let absolute = scored(&spec, &base);
        spec.shortfall_first = true;
        spec.restarts = RESTARTS;
        let mut a = self.solve_one(&spec, &base.z);
        // dp's paths too, read as legs and solved against Dreq: the
        // lattice seed ranked them against what the escapes leave, where
        // a plan boxed in by a little beyond them ranks first, however
        // far beyond Dreq its other targets fall, and a lattice path
        // that is less short against Dreq itself is passed over.
        for o in self.lattice_against_dreq() {
            if better(&o, &a, self.tol) {
                a = o;
            }
        }
        if better(&a, &absolute, self.tol) {
            (a, Some(asked))
        } else {
            self.required = asked;
            (base, None)
        }
    }

    /// The best effort's second phase from `base`: the path loss with the
    /// targets short by more than half its largest shortfall allowed it;
    /// where others are still short, only those that set it allowed it.
    fn path_loss_second(&mut self, base: Outcome) -> Outcome {
        let shortfall = base.worst.max(0.0) + ALLOWANCE_ROOM;
        let mut spec2 = self.spec(base.layout, base.speed);
        let short = spec2.searched_shortfalls(&base.z);
        spec2.restarts = RESTARTS;
        spec2.allowance = short
            .iter()
            .map(|s| if *s > SHARES_THE_SHORTFALL * shortfall { shortfall } else { 0.0 })
            .collect();
        let phase2 = self.solve_one(&spec2, &base.z);
        let mut best = if (phase2.worst <= base.worst + ALLOWANCE_ROOM
            && phase2.path_loss < base.path_loss
            && (phase2.keeps_the_rest() || !base.keeps_the_rest()))
            || better(&phase2, &base, self.tol)
        {
            phase2
        } else {
            base
        };
        // Still short of targets that do not set the largest shortfall: the
        // shortfall allowed only to those that set it, the rest asked Dreq.
        if !best.keeps_the_rest() {
            spec2.allowance =
                short.iter().map(|s| if *s >= shortfall - SETTING_BAND { shortfall } else { 0.0 }).collect();
            let strict = self.solve_one(&spec2, &best.z);
            if better(&strict, &best, self.tol) {
                best = strict;
            }
        }
        best
    }

    /// A plan as PROBLEM.md's best effort has it, from `o`, which leaves
    /// targets short that do not set its largest shortfall: every target
    /// either sets the largest shortfall or keeps its Dreq, and of such
    /// plans the largest shortfall least, then the path loss. None when no
    /// round finds one. (The literal rule can cost the targets that set it:
    /// keeping every other target at its Dreq may leave those that set the
    /// shortfall further short than a plan that lets others fall short.)
    ///
    /// Each round: the targets that do not set the shortfall brought to
    /// their Dreq, those that set it allowed a little more of it; from
    /// there, the shortfall of those that set it least (the elastic form
    /// relaxing only them), the rest asked their Dreq outright; and from
    /// there, the shortfall each then sets allowed as a hard constraint.
    /// A target asked its Dreq and still short joins those that set it for
    /// the next round, and one that sets nothing is asked its Dreq.
    pub(super) fn keeping_the_rest(&mut self, o: &Outcome) -> Option<Outcome> {
        let mut spec = self.spec(o.layout, o.speed);
        spec.shortfall_first = true;
        spec.restarts = RESTARTS;
        let (mut z, mut worst) = (o.z.clone(), o.worst);
        let mut held: Vec<bool> =
            spec.searched_shortfalls(&o.z).iter().map(|s| *s < worst - SETTING_BAND).collect();
        let mut found: Option<Outcome> = None;
        let tol = self.tol;
        let mut consider = |a: &Outcome| {
            let first = found.as_ref().is_none_or(|f| better(a, f, tol));
            if a.keeps_the_rest() && first {
                found = Some(a.clone());
            }
            a.keeps_the_rest()
        };
        for _ in 0..KEEPING_ROUNDS {
            if self.out_of_time() {
                break;
            }
            let mut apart = spec.clone();
            apart.held = held.iter().map(|h| !h).collect();
            apart.allowance =
                held.iter().map(|h| if *h { 0.0 } else { worst.max(0.0) + KEEPING_ROOM }).collect();
            let a = self.solve_one(&apart, &z);
            consider(&a);
            spec.held = held.clone();
            let b = self.solve_one(&spec, &a.z);
            if consider(&b) {
                break;
            }
            let short = spec.searched_shortfalls(&b.z);
            (z, worst) = (b.z, b.worst);
            let mut strict = self.spec(o.layout, o.speed);
            strict.restarts = RESTARTS;
            strict.allowance = short
                .iter()
                .map(|s| if *s >= worst - SETTING_BAND { worst + ALLOWANCE_ROOM } else { 0.0 })
                .collect();
            if consider(&self.solve_one(&strict, &z)) {
                break;
            }
            let next: Vec<bool> = (short.iter().zip(&held))
                .map(|(s, h)| if *h { *s <= SETTING_BAND } else { *s < worst - SETTING_BAND })
                .collect();
            if next == held {
                break;
            }
            held = next;
        }
        found
    }
}

impl Search<'_> {
    /// Where the best effort `best` still leaves targets short that do not
    /// set its largest shortfall, and no solve near it keeps them: the
    /// staged search once more, at its speed, with the targets that set it
    /// asked only what `best` keeps of them and the rest their Dreq; its
    /// plan, or the one [`Self::keeping_the_rest`] finds from it, as this
    /// search measures it: another way through, which the staged search
    /// asked the relaxed bars from the start may find where solves from the
    /// best effort stay in its basin. (A whole search: for a cold plan only.)
    pub(super) fn another_way_keeping_the_rest(&mut self, best: &Outcome) -> Option<Outcome> {
        let short = Spec::new(self.problem, best.layout, best.speed).searched_shortfalls(&best.z);
        let worst = short.iter().copied().fold(0.0, f64::max);
        // (A little beyond what `best` keeps: the search asks a margin.)
        let bounds: Vec<f64> = short
            .iter()
            .map(|s| if *s >= worst - SETTING_BAND { s + ANOTHER_WAY_ROOM } else { 0.0 })
            .collect();
        let mut other = Search::of(self.problem, self.settings);
        other.deadline = self.deadline;
        other.armed = self.armed;
        other.relax(&bounds);
        let o = other.at_speed(best.speed);
        self.solves += other.solves;
        self.iterations += other.iterations;
        let o = self.rescored(&o);
        if o.keeps_the_rest() {
            return Some(o);
        }
        self.keeping_the_rest(&o).map(|k| self.rescored(&k))
    }
}

/// Rounds of [`Search::keeping_the_rest`], and how much more than the
/// largest shortfall its first solve allows the targets that set it
/// (normalised: 5 % of Ds).
const KEEPING_ROUNDS: usize = 3;
const KEEPING_ROOM: f64 = 0.05;

/// `o` measured against what `spec` asks, as the search flies it.
fn scored(spec: &Spec, o: &Outcome) -> Outcome {
    let short = spec.searched_shortfalls(&o.z);
    let worst = short.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (_, path_loss) = spec.score(&o.z);
    Outcome { worst, others: shooting::others_short(&short, worst), path_loss, ..o.clone() }
}
