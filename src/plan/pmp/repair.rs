//! The best effort repaired: where the plan a search ends with still falls
//! short beyond PROBLEM.md's tolerance, its largest shortfall is pushed
//! down from the plan itself, in two ways the stages do not try once a
//! speed and a structure are chosen.
//!
//! - The same structure at each other speed asked: the speed-change branch
//!   picks its speed by the stages' plans, before any best effort, and the
//!   best effort at another speed can lie in a much better basin.
//! - One more leg: each leg split in two, the second half turned a little
//!   either way, the largest shortfall least from there. A crowd that boxes
//!   own ship in is threaded by a path that bends along several domains at
//!   once, which a leg more follows closer.
//!
//! A repair replaces the plan only where it ranks first (`rank.rs`) and
//! its largest shortfall is no larger: it moves the shortfall vector down,
//! never trades the largest shortfall for another level of the order.

use super::manoeuvre::Layout;
use super::rank::lowers_the_largest;
use super::shooting::{MAX_ALTERATION, Outcome};
use super::{MAX_LEGS, Search};
use crate::units::RAD_PER_DEG;

/// Most legs one repair adds, each round one: as many as a plan of the
/// stages' default four legs has room for among [`MAX_LEGS`].
const SPLIT_ROUNDS: usize = MAX_LEGS - 4;
/// Where a leg is split, as a fraction of its hold: halfway, where the
/// path is furthest from both of the leg's turns.
const SPLIT_AT: f64 = 0.5;
/// How far the second half of a split leg is turned either way, deg: a
/// bend a domain's side asks, small beside the stages' branches (15 deg
/// and more), which a plan already chosen has tried.
const SPLIT_TURN_DEG: f64 = 10.0;

impl Search<'_> {
    /// `best`, the plan a search ends with, repaired where it falls short
    /// by more than PROBLEM.md's tolerance: at the other speeds asked,
    /// then a leg more while that lowers its largest shortfall. Only in a
    /// cold search without COLREGs bounds (a replan keeps its warm plan's
    /// structure, and the duties' bounds fix the sides), and each step only
    /// while the deadline allows.
    pub(super) fn repaired(&mut self, best: Outcome) -> Outcome {
        let asked = self.settings.repair_when_short;
        if !asked || best.worst <= self.feasibility || self.replanning || self.limits.is_some() {
            return best;
        }
        let mut best = self.at_the_other_speeds(self.rescored(&best));
        for _ in 0..SPLIT_ROUNDS {
            match self.a_leg_more(&best) {
                Some(o) => best = o,
                None => break,
            }
        }
        best
    }

    /// The best effort of `best`'s structure at each other speed asked,
    /// the first of them that lowers its largest shortfall most.
    fn at_the_other_speeds(&mut self, mut best: Outcome) -> Outcome {
        let v0 = self.problem.speed;
        for f in self.settings.speed_factors.clone() {
            let speed = v0 * f;
            if speed == best.speed || self.out_of_time() {
                continue;
            }
            let start = self.rescored(&Outcome { speed, ..best.clone() });
            let o = self.best_effort(start);
            let o = self.rescored(&o);
            if lowers_the_largest(&o, &best, self.tol) {
                best = o;
            }
        }
        best
    }

    /// `best` with one leg more (each leg split, [`Self::split`]), the
    /// largest shortfall least from each split and the best effort from
    /// the best of them; None where no split lowers the largest shortfall
    /// (or `best` has no room for a leg).
    fn a_leg_more(&mut self, best: &Outcome) -> Option<Outcome> {
        let l = best.layout;
        if l.legs == 0 || l.legs >= MAX_LEGS || !l.rides.is_empty() {
            return None;
        }
        let more = Layout { legs: l.legs + 1, ..l };
        let mut found: Option<Outcome> = None;
        for leg in 0..l.legs {
            for side in [-1.0, 1.0] {
                if self.out_of_time() {
                    return found;
                }
                let z = split(&l, &best.z, leg, side);
                let start = self.rescored(&Outcome { layout: more, z, ..best.clone() });
                let o = self.best_effort(start);
                let o = self.rescored(&o);
                if lowers_the_largest(&o, found.as_ref().unwrap_or(best), self.tol) {
                    found = Some(o);
                }
            }
        }
        found
    }
}

/// `z` (of `layout`) with leg `leg` split at [`SPLIT_AT`] of its hold, the
/// second half turned [`SPLIT_TURN_DEG`] to `side` (+1 starboard).
fn split(layout: &Layout, z: &[f64], leg: usize, side: f64) -> Vec<f64> {
    let (ai, hi) = (layout.alteration_index(leg), layout.hold_index(leg));
    let (a, h) = (z[ai], z[hi]);
    let mut out = z.to_vec();
    out[hi] = h * SPLIT_AT;
    let turned = (a + side * SPLIT_TURN_DEG * RAD_PER_DEG).clamp(-MAX_ALTERATION, MAX_ALTERATION);
    out.splice(hi + 1..hi + 1, [turned, h * (1.0 - SPLIT_AT)]);
    out
}
