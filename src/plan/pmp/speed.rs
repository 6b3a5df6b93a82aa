//! The whole search and the paper's speed-change branch: a course
//! alteration at full speed first, a lower speed only where no alteration
//! keeps every distance (or where slowing lets a target beyond escape be
//! escaped by more than PROBLEM.md's tolerance).

use super::manoeuvre::{self, Layout, STEADY_RATE};
use super::rules::Limits;
use super::shooting::{Outcome, Spec};
use super::touch::to_the_route;
use super::{Search, better, lead};
use crate::plan::colregs::judge::SPEED_CHANGE;
use crate::plan::dp::Dp;
use crate::units::RAD_PER_DEG;
/// The slower one-leg search's guesses: alterations, deg (moderate to a
/// right angle: slower, a wider turn costs less path), each held so many
/// hold units (a short and a long leg).
const SLOWER_ALTERATIONS_DEG: [f64; 3] = [30.0, 60.0, 90.0];
const SLOWER_HOLDS: [f64; 2] = [1.0, 4.0];

impl<'a> Search<'a> {
    /// The whole search: course alteration first; a lower speed only when
    /// no alteration keeps every distance (the paper's "change of speed"
    /// branch), searched from the best course-only structure.
    pub(super) fn full(&mut self, dp: &mut Dp) -> Outcome {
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
                // encounter is the same, a little slower); slowing that
                // loses does not (the encounter changed: a target passed
                // ahead at one speed is passed astern at another, and a
                // slower speed still may clear it). Unless the slowest
                // speed gains more than the tolerance on the target that
                // sets the lead (a target stopped close ahead is escaped a
                // little better at each slower speed, by more in all than
                // at any one step); or unless the lead's trend, carried on
                // to the slowest speed, gains more than the tolerance.
                let lead_now = lead(&chosen);
                if lead_now <= self.feasibility || self.out_of_time() {
                    break;
                }
                let b = self.escape_bounds(v0 * f);
                if lead(&b) < lead_now - self.feasibility || lead(&b) <= self.feasibility {
                    (chosen, speed) = (b, v0 * f);
                } else if lead(&b) <= lead_now
                    && !self.trend_gains(lead_now, speed / v0, lead(&b), f)
                    && !self.slowest_gains(&b, lead_now, f)
                {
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
            // every distance.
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

    /// The speed-change branch the COLREGs duties ask (`rules.rs`): the
    /// stages at each speed asked slower than V0 by Rule 8's quarter, the
    /// first that keeps every distance, else the best. No lattice seed and
    /// no best effort: the branch ranks only where it keeps every distance.
    pub(super) fn slower_for_the_rules(&mut self) -> Outcome {
        let v0 = self.problem.speed;
        let mut factors: Vec<f64> =
            self.settings.speed_factors.iter().copied().filter(|&f| Limits::slow_enough(f)).collect();
        if factors.is_empty() {
            factors.push(1.0 - SPEED_CHANGE);
        }
        // The plan in hand is the caller's: the deadline is heeded at once.
        self.armed = true;
        let mut best: Option<Outcome> = None;
        for f in factors {
            if best.is_some() && self.out_of_time() {
                break;
            }
            let o = self.at_speed(v0 * f);
            let kept = o.worst <= self.tol;
            if best.as_ref().is_none_or(|b| better(&o, b, self.tol)) {
                best = Some(o);
            }
            if kept {
                break;
            }
        }
        best.unwrap_or_else(|| self.at_speed(v0 * (1.0 - SPEED_CHANGE)))
    }

    /// The slowest of the speeds asked, as a fraction of V0.
    fn slowest_factor(&self) -> f64 {
        self.settings.speed_factors.iter().copied().fold(1.0, f64::min)
    }

    /// Whether the lead's trend with speed, from `lead_now` at `at` of V0
    /// to `lead` at `f`, carried on to the slowest of the speeds asked,
    /// gains more than the tolerance on `lead_now`: each step a little
    /// under it, the steps together over it.
    fn trend_gains(&self, lead_now: f64, at: f64, lead: f64, f: f64) -> bool {
        let slowest = self.slowest_factor();
        slowest < f && at > f && (lead_now - lead) / (at - f) * (at - slowest) > self.feasibility
    }

    /// Whether the slowest of the speeds asked may gain more than the
    /// tolerance on `lead_now`, where slowing to `f` of V0 gained less
    /// (`bounds` its escapes' limits): the escape from the target that
    /// sets the lead at `f`, flown at the slowest speed as it is, no
    /// solve: a probe, where a solve would cost as much as the escape.
    fn slowest_gains(&self, bounds: &[f64], lead_now: f64, f: f64) -> bool {
        let slowest = self.slowest_factor();
        let Some(j) = (0..bounds.len()).max_by(|&a, &b| bounds[a].total_cmp(&bounds[b])) else {
            return false;
        };
        let Some(Some(escape)) = self.escapes.get(j) else { return false };
        if slowest >= f || escape.layout.is_empty() {
            return false;
        }
        let single = self.escape_problem(j);
        let flown_at = |speed: f64| {
            let mut spec = Spec::new(&single, escape.layout, speed);
            spec.required = vec![self.required[j]];
            spec.score(&escape.z).0
        };
        let gained =
            lead_now - bounds[j] + flown_at(self.problem.speed * f) - flown_at(self.problem.speed * slowest);
        gained > self.feasibility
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
            legs: if to_the_route(self.problem) { 2 } else { 1 },
            rides: manoeuvre::Rides::NONE,
        };
        let deg = RAD_PER_DEG;
        let mut guesses = Vec::new();
        for &side in self.sides() {
            for a in SLOWER_ALTERATIONS_DEG {
                for h in SLOWER_HOLDS {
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

    /// `o`, planned at full speed with each target beyond escape asked its
    /// escape's limit (`bounds`, forgiven as within PROBLEM.md's tolerance);
    /// or, where `o` as flown falls short of Dreq by more than the tolerance
    /// (the planning margin and the ranking tolerance on top of the escape's
    /// shortfall), the first plan at a slower speed whose escapes reach more
    /// that is within it: a plan forgiven its escape's few metres may still
    /// fall short beyond the tolerance as its rows fly, and a slower speed
    /// may keep every distance. (Only there: a plan within the tolerance as
    /// flown keeps its full speed, as a slower one loses much more path.)
    fn within_tolerance(&mut self, o: Outcome, bounds: &[f64]) -> Outcome {
        let v0 = self.problem.speed;
        let beyond = |s: &Self, o: &Outcome| {
            Spec::new(s.problem, o.layout, o.speed).score_rows(&o.z).worst > s.feasibility
        };
        let forgiven = lead(bounds) > 0.0 && lead(bounds) <= self.feasibility;
        if o.speed != v0 || !forgiven || !beyond(self, &o) {
            return o;
        }
        for &f in self.settings.speed_factors.iter().filter(|&&f| f < 1.0) {
            if self.out_of_time() {
                break;
            }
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
                if self.out_of_time() {
                    break;
                }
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
}
