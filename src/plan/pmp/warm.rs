//! The warm start: last cycle's manoeuvre, moved on by one cycle, as the
//! first guess of the daemon's replan.

use super::manoeuvre::{self, Layout, STEADY_RATE};
use super::shooting::{self, Outcome};
use super::{Search, Warm, better};

/// Newton iterations of a replan of legs.
const WARM_ITERATIONS: usize = 12;

impl<'a> Search<'a> {
    /// Last cycle's solution as a guess for this cycle's start, picked up
    /// where the ship now is; an initial hold added or dropped as own ship
    /// now turns or not (once it has started to turn, its hold is over).
    fn warm_guess(&self, w: &Warm) -> (Layout, Vec<f64>) {
        // Fed unshifted, the guess is the same manoeuvre a cycle late, and
        // the replan must first win a cycle back.
        let layout = self.in_this_order(w);
        let shifted = manoeuvre::shifted(&layout, &w.z, &w.sched, self.problem.time - w.time, w.hold_heading);
        let picked_up = shifted.is_some();
        let (layout, z) = shifted.unwrap_or_else(|| (layout, w.z.clone()));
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

    /// `w`'s layout with its boundary arcs' targets as this problem lists
    /// them (by id); as it was where a target is gone.
    fn in_this_order(&self, w: &Warm) -> Layout {
        let place = |k: usize| {
            let id = *w.ids.get(k)?;
            self.problem.targets.iter().position(|t| t.id == id)
        };
        match w.layout.rides.retargeted(place) {
            Some(rides) => Layout { rides, ..w.layout },
            None => w.layout,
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
    pub(super) fn keep_warm_clearance(&mut self, w: &Warm, bounds: &[f64]) {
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
    pub(super) fn warm(&mut self, w: &Warm) -> Outcome {
        let (layout, z) = self.warm_guess(w);
        let mut spec = self.spec(layout, self.problem.speed * w.speed_factor);
        // Last cycle's optimum moved by one cycle: a few Newton steps suffice.
        // A boundary arc's, as many as its refinement took (its flight, the
        // law every 5 s, is the costliest): the next cycle goes on from
        // where this one stopped.
        let steps = if layout.rides.is_empty() { WARM_ITERATIONS } else { super::polish::RIDE_ITERATIONS };
        spec.max_iterations = spec.max_iterations.min(steps);
        let refined = self.solve(&spec, &z);
        let shooting::Scored { worst, others, path_loss, route_miss } =
            spec.score_flown(&self.row_flight(&layout, spec.speed, &z).1);
        let continued = Outcome {
            layout,
            route_miss,
            z,
            speed: spec.speed,
            path_loss,
            worst,
            others,
            multipliers: Vec::new(),
            iterations: 0,
            stationarity: f64::INFINITY,
            converged: false,
            stop: shooting::Stop::Continued,
        };
        let refined = self.rescored(&refined);
        if better(&continued, &refined, self.tol) { continued } else { refined }
    }
}
