//! Scoring a guess without solving: shortfalls per target, path loss and
//! route miss, as the search or as the plan's rows fly it.

use super::super::manoeuvre::{Point, flight, flight_in};
use super::super::touch::to_the_route;
use super::super::touch::{final_deviation, path_loss, touches};
use super::{Scored, Spec, others_short};

impl Spec<'_> {
    /// The flight of `z` as the plan's rows fly it: a boundary arc's law in
    /// row-long pieces (the search's longer steps follow it to metres near
    /// the boundary, but a law chasing it from afar can go elsewhere).
    pub(super) fn flown(&self, z: &[f64]) -> Vec<Point<f64>> {
        flight_in(self.problem, self.speed, &self.layout, z, crate::plan::ROW_STEP_S).1
    }

    /// Each target's largest shortfall at `z`, as the rows fly it.
    pub fn shortfalls(&self, z: &[f64]) -> Vec<f64> {
        self.shortfalls_of(&self.flown(z))
    }

    /// [`Spec::shortfalls`] as the search flies `z` (a boundary arc's law
    /// held over the search's longer pieces): a tenth of the rows' work
    /// where a plan rides a domain, for comparing plans the search found.
    pub fn searched_shortfalls(&self, z: &[f64]) -> Vec<f64> {
        self.shortfalls_of(&flight(self.problem, self.speed, &self.layout, z).1)
    }

    /// [`Spec::shortfalls`] of the flight `pts` (of `z`, however flown).
    pub fn shortfalls_of(&self, pts: &[Point<f64>]) -> Vec<f64> {
        let mut out = vec![f64::NEG_INFINITY; self.problem.targets.len()];
        for t in touches(self.problem, pts) {
            out[t.target] = out[t.target].max(self.required[t.target] - t.rho);
        }
        out
    }

    /// [`Spec::score`] for screening: `None` as soon as a target, visited in
    /// `order`, falls short by more than `cutoff`, or where the path loss
    /// alone is `beaten` (the touches then not scanned).
    pub fn screen(
        &self,
        z: &[f64],
        order: &[usize],
        cutoff: f64,
        beaten: impl Fn(f64) -> bool,
    ) -> Option<(f64, f64)> {
        let (_, pts) = flight(self.problem, self.speed, &self.layout, z);
        let loss = path_loss(self.problem, &pts);
        if beaten(loss) {
            return None;
        }
        let worst = super::super::touch::worst_shortfall(self.problem, &pts, &self.required, order, cutoff)?;
        Some((worst, loss))
    }

    /// How far the flight `pts` ends off the route, metres (0 in
    /// return-to-course).
    pub(super) fn route_miss_of(&self, pts: &[Point<f64>]) -> f64 {
        if !to_the_route(self.problem) {
            return 0.0;
        }
        final_deviation(self.problem, pts).abs()
    }

    /// The largest shortfall and the path loss of `z`, without solving.
    pub fn score(&self, z: &[f64]) -> (f64, f64) {
        self.score_points(&flight(self.problem, self.speed, &self.layout, z).1)
    }

    /// [`Spec::score`] as the plan's rows fly `z`: what candidates with a
    /// boundary arc are ranked by (the same for any other); and how far it
    /// ends off the route, metres (0 in return-to-course).
    pub fn score_rows(&self, z: &[f64]) -> Scored {
        self.score_flown(&self.flown(z))
    }

    /// [`Spec::score_rows`] of `pts`, a flight of this layout as the rows
    /// fly it.
    pub fn score_flown(&self, pts: &[Point<f64>]) -> Scored {
        let short = self.shortfalls_of(pts);
        let worst = short.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Scored {
            worst,
            others: others_short(&short, worst),
            path_loss: path_loss(self.problem, pts),
            route_miss: self.route_miss_of(pts),
        }
    }

    fn score_points(&self, pts: &[Point<f64>]) -> (f64, f64) {
        let worst = touches(self.problem, pts)
            .iter()
            .map(|t| self.required[t.target] - t.rho)
            .fold(f64::NEG_INFINITY, f64::max);
        (worst, path_loss(self.problem, pts))
    }
}
