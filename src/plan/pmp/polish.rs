//! The chosen plan polished: boundary arcs where its legs meet one domain
//! again and again, and the last leg searched again as a tail of its own.

use super::manoeuvre::{self, Layout, Point, STEADY_RATE};
use super::shooting::{self, Outcome};
use super::touch::to_the_route;
use super::{Search, Settings, THREADING_TARGETS, better};
use crate::geo::Vec2;

/// A boundary arc rides this far (normalised) outside what is asked of its
/// target, so that its own touches are not active constraints.
const RIDE_CLEARANCE: f64 = 1e-4;
/// Newton iterations of a boundary arc's refinement, each phase (its
/// flight is the costliest: the law every 5 s). The arc starts from the
/// legs' touches, close to its optimum: a few steps take it nearly all the
/// way, more cost flights for decimetres.
pub(super) const RIDE_ITERATIONS: usize = 3;
/// Boundary arcs are tried among this many targets or more: against one or
/// two the legs come within 0.1 % of the direct optimum (tests/direct.rs),
/// and an arc's refinement costs about as much again as the plan it
/// refines, for less than that in path.
const ARC_TARGETS: usize = 3;
/// Shortest boundary arc guessed, seconds: one about a single touch.
const RIDE_GUESS_S: f64 = 60.0;
/// Single touches given an arc guess where no domain is met twice: those
/// of the largest multipliers (the largest alone is not always the touch
/// whose domain the optimum rides: the second is tried too).
const SINGLE_TOUCH_ARC_GUESSES: usize = 2;
/// Newton iterations of the tail's solve (three unknowns, a guess near the
/// plan's leg): enough to come within a tenth of a percent of the tail's
/// optimum, at a fifth of the full solve's iterations.
const TAIL_ITERATIONS: usize = 8;
/// How far (normalised) the tail may come inside what a target is asked
/// with the margin, beyond what the plan did: its solve's convergence on
/// an active touch (2 cm of Ds).
const TAIL_SLACK: f64 = 1e-5;
/// Plans each round of arcs goes on from: the best and the next. From the
/// best alone (greedy), the first arc taken can lead the second round
/// away from a better pair.
const RIDE_BEAM: usize = 2;
/// The tail's guesses: its first hold as shares of the last hold (none,
/// or part of it), its alteration as shares of the last leg's (a smaller
/// one held longer), and its second hold as multiples of the last hold
/// (as long, or long enough for a target passing after the return).
const TAIL_HOLD_SHARES: [f64; 2] = [0.0, 0.4];
const TAIL_ALTERATION_SHARES: [f64; 2] = [0.25, 0.5];
const TAIL_HOLD_FACTORS: [f64; 2] = [1.0, 3.0];
/// Shortest second hold of a tail guess, hold units (30 s): long enough
/// that the solve sees the hold's gradient.
const TAIL_SHORTEST_HOLD: f64 = 0.3;
/// Path loss a joined tail must save, metres: a millimetre, so rounding
/// cannot make a tail look better than the plan.
const TAIL_PAYS_M: f64 = 1e-6;
/// Closer than this in time, s, a step point is the one at the start of
/// the last hold.
const STEP_POINT_S: f64 = 1e-6;

impl<'a> Search<'a> {
    /// Boundary arcs: where the best plan meets one target's domain at
    /// several points on the manoeuvre (legs as a polygon along a moving
    /// domain), the same plan with a boundary arc from the first touch to
    /// the last, the legs between them dropped, is refined too; where no
    /// domain is met more than once, arcs about the touches that shape the
    /// plan most. Then the same again after each of the two best plans
    /// with an arc, for a second.
    pub(super) fn ride_along(&mut self, speed: f64, best: &mut Option<Outcome>, roomy: Option<Outcome>) {
        if !self.settings.boundary_arcs || self.out_of_time() {
            return;
        }
        let Some(b) = best.clone() else { return };
        let mut beam = vec![b];
        // Where the stages' best took every leg there is, no arc fits among
        // its unknowns: the best plan that had room starts a beam too (the
        // last legs can gain a few decimetres and shut the arcs out, where
        // an arc from a plan of fewer legs would gain much more).
        beam.extend(roomy.filter(|r| r.layout != beam[0].layout));
        for _ in 0..self.settings.max_boundary_arcs.min(manoeuvre::MAX_RIDES) {
            if self.out_of_time() {
                return;
            }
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
    /// the return (a touch on the continuation), holding a few degrees off
    /// the course until it has passed loses less path than the wide last
    /// leg that clears it from the course. The legs and arcs before it are
    /// kept as they are: the stages stop at `max_legs` (or where a leg no
    /// longer pays 1 %), and a full re-solve with one more leg after the
    /// arcs costs many times as much for the same plan. (Against one or two
    /// targets the legs are within 1 % of the direct optimum already.)
    pub(super) fn tail(&mut self, speed: f64, best: &mut Option<Outcome>) {
        // Only a plan that keeps every distance asked: a best effort's
        // shortfalls are the search's to trade (`best_effort`), not the
        // tail's.
        let Some(b) = best.clone().filter(|b| b.worst <= 0.0) else { return };
        if !self.tail_fits(&b.layout) {
            return;
        }
        let Some((o, pts)) = self.tail_search(speed, &b) else { return };
        if let Some(joined) = self.tail_joined(speed, &b, &o, &pts) {
            *best = Some(joined);
        }
    }

    /// Whether a plan of `l` has a tail to search.
    fn tail_fits(&self, l: &Layout) -> bool {
        let p = self.problem;
        // (Escapes, planned with one leg, have no tail; an arc after the
        // last leg leaves none to search.)
        let ends_on_arc = l.rides.last().is_some_and(|r| r.legs_before >= l.legs);
        !(!self.settings.tail_leg
            || self.out_of_time()
            || l.legs == 0
            || to_the_route(p)
            || ends_on_arc
            || self.settings.max_legs < 2
            || p.targets.len() < THREADING_TARGETS
            || l.len() + 2 > shooting::MAX_UNKNOWNS)
    }

    /// The tail of `b` searched as a problem of its own from the start of
    /// its last hold: the tail's best, and `b` as the search flies it.
    fn tail_search(&mut self, speed: f64, b: &Outcome) -> Option<(Outcome, Vec<Point<f64>>)> {
        let (p, l) = (self.problem, b.layout);
        let (sched, pts) = manoeuvre::flight(p, speed, &l, &b.z);
        let tl = manoeuvre::timeline(&l, &sched)?;
        let last = l.legs - 1;
        let hold_start = tl.legs[last][1];
        // The turn onto the last leg ends at rest on a step point.
        let at = pts.iter().find(|q| (q.t - hold_start).abs() < STEP_POINT_S)?;
        if at.x.r.abs() > STEADY_RATE {
            return None;
        }
        let own = crate::model::ShipState { pos: Vec2::new(at.x.east, at.x.north), psi: at.x.psi, r: at.x.r };
        let sub = p.later(hold_start, own, &self.required);
        let settings = Settings { max_iterations: TAIL_ITERATIONS, ..self.settings.clone() };
        let start = (0..sub.targets.len()).map(|j| sub.start_clearance(j)).collect();
        let mut search = Search::new(&sub, self.required.clone(), start, &settings, self.tol, self.margin);
        search.deadline = self.deadline;
        search.armed = self.armed;
        // Hold a part of the last hold, alter to a fraction of the last
        // leg's alteration, hold about as long as it did or longer.
        let (a, h) = l.leg(&b.z, last);
        let mut guesses = Vec::new();
        for h0 in TAIL_HOLD_SHARES {
            for f in TAIL_ALTERATION_SHARES {
                for h1 in TAIL_HOLD_FACTORS {
                    guesses.push(vec![h0 * h, f * a, (h1 * h).max(TAIL_SHORTEST_HOLD)]);
                }
            }
        }
        let mut found = None;
        search.refine(Layout::legs(true, 1), speed, guesses, 1, &mut found);
        self.solves += search.solves;
        self.iterations += search.iterations;
        Some((found?, pts))
    }

    /// `b` with its last hold cut where the tail `o` starts and the tail's
    /// leg after it (the arcs' durations stay last), where that loses less
    /// path at no distance's price; `pts` is `b` as the search flies it.
    fn tail_joined(&self, speed: f64, b: &Outcome, o: &Outcome, pts: &[Point<f64>]) -> Option<Outcome> {
        let l = b.layout;
        let hi = l.hold_index(l.legs - 1);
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
        let before = self.spec(l, speed).shortfalls_of(pts);
        let kept = spec.searched_shortfalls(&z).iter().zip(&before).enumerate().all(|(j, (c, s))| {
            let extra = spec.wanted(j) - self.required[j];
            c + extra <= (s + extra).max(0.0) + TAIL_SLACK
        });
        if !kept {
            return None;
        }
        // Ranked as its rows fly it, as every candidate is.
        let shooting::Scored { worst, others, path_loss, route_miss } = spec.score_rows(&z);
        if !(path_loss < b.path_loss - TAIL_PAYS_M && worst <= 0.0) {
            return None;
        }
        // Each part solved on its own: whether the joined plan is a KKT
        // point of its structure, and its costate jumps, are checked on
        // it (the plan's first part was optimal with the jumps of
        // touches that the tail may no longer meet).
        let (multipliers, stationarity, converged) = spec.kkt_at(&z);
        Some(Outcome {
            layout,
            route_miss,
            z,
            speed: b.speed,
            path_loss,
            worst,
            others,
            multipliers,
            iterations: b.iterations + o.iterations,
            stationarity,
            converged,
            // Why the part that did not converge stopped, if one did not.
            stop: if b.converged { o.stop } else { b.stop },
        })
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
            if t.part == super::touch::Part::Manoeuvre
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
}
