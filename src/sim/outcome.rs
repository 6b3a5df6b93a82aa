//! What a run achieved, measured on the simulated world itself (true
//! positions, not what the sensors said): each target's closest approach,
//! the path loss, and whether own ship came back to its course. The figures
//! are those of PROBLEM.md, so a run compares directly with a plan. Pure.

use super::simulation::Simulation;
use crate::geo::cpa;
use crate::units::wrap_pi;

use crate::plan::problem::{ON_COURSE_HEADING_DEG, ON_COURSE_RATE_DEG_S};

/// One target's closest approach in a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passed {
    pub target_id: u32,
    /// Smallest true distance, metres.
    pub min_distance: f64,
    /// When, seconds of simulated time.
    pub at: f64,
    /// The closest approach still to come if own ship holds its heading and
    /// speed from the end of the run (`geo::cpa`), metres; infinite when the
    /// target is already opening.
    pub ahead: f64,
}

impl Passed {
    /// The closest approach over the run and its straight continuation.
    pub fn closest(&self) -> f64 {
        self.min_distance.min(self.ahead)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Seconds of simulated time run.
    pub duration: f64,
    pub passings: Vec<Passed>,
    /// J = V0 t - along-track progress, metres, to the end of the run.
    pub path_loss: f64,
    /// Cross-track offset at the end, positive to starboard, metres.
    pub final_deviation: f64,
    /// Heading minus the original course at the end, radians in (-pi, pi].
    pub final_heading_error: f64,
    /// Rate of turn at the end, rad/s.
    pub final_rate: f64,
    /// The largest heading deviation from the original course, radians.
    pub largest_alteration: f64,
    /// When own ship was last off course (heading more than 1 deg off),
    /// seconds; None if it never left its course.
    pub back_on_course_at: Option<f64>,
}

impl Outcome {
    pub fn of(sim: &Simulation) -> Outcome {
        let course = sim.initial_course();
        let own = sim.own();
        let dir = crate::geo::Vec2::from_heading(course);
        let off = |psi: f64| wrap_pi(psi - course);
        let tol = ON_COURSE_HEADING_DEG.to_radians();
        let track = sim.track();
        let largest_alteration = track.iter().map(|p| off(p.state.psi).abs()).fold(0.0, f64::max);
        let back_on_course_at = track.iter().rev().find(|p| off(p.state.psi).abs() > tol).map(|p| p.t + 1.0);
        Outcome {
            duration: sim.time(),
            passings: sim
                .closest_approaches()
                .into_iter()
                .zip(sim.target_positions().into_iter().zip(sim.target_velocities()))
                .map(|((target_id, min_distance, at), ((_, pos), vel))| {
                    let c = cpa(pos - own.pos, vel - crate::geo::Vec2::velocity(sim.own_speed(), own.psi));
                    let ahead = if c.tcpa > 0.0 { c.distance } else { f64::INFINITY };
                    Passed { target_id, min_distance, at, ahead }
                })
                .collect(),
            path_loss: sim.own_speed() * sim.time() - own.pos.dot(dir),
            final_deviation: own.pos.east * course.cos() - own.pos.north * course.sin(),
            final_heading_error: off(own.psi),
            final_rate: own.r,
            largest_alteration,
            back_on_course_at,
        }
    }

    /// Heading within 1 deg of the original course at the end of the run
    /// (whatever the rate: a closed loop trims small errors with short
    /// turns, so its rate at one instant says little).
    pub fn on_course(&self) -> bool {
        self.final_heading_error.abs() <= ON_COURSE_HEADING_DEG.to_radians()
    }

    /// Steady on the original course at the end of the run: heading within
    /// 1 deg and rate within 0.05 deg/s, the terminal condition of a plan.
    pub fn back_on_course(&self) -> bool {
        self.final_heading_error.abs() <= ON_COURSE_HEADING_DEG.to_radians()
            && self.final_rate.abs() <= ON_COURSE_RATE_DEG_S.to_radians()
    }

    /// The smallest closest approach of any target over the run and its
    /// straight continuation, metres (infinite with none).
    pub fn smallest_distance(&self) -> f64 {
        self.passings.iter().map(Passed::closest).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::scenario::Scenario;
    use crate::sim::SimOptions;
    use crate::units::Degrees;

    #[test]
    fn a_turn_and_back_is_measured_like_a_plan() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
        let s = Scenario::load(std::path::Path::new(path)).unwrap();
        let mut sim = Simulation::new(&s, SimOptions::default());
        let held = Outcome::of(&sim);
        assert!(held.back_on_course() && held.on_course() && held.path_loss == 0.0);
        assert!(held.back_on_course_at.is_none());
        // 30 s of 20 deg starboard, 30 s of 20 deg port, then steady again.
        sim.command_rudder(Degrees(20.0).radians());
        sim.step(30.0);
        sim.command_rudder(Degrees(-20.0).radians());
        sim.step(30.0);
        sim.command_rudder(0.0);
        sim.step(5.0);
        let mid = Outcome::of(&sim);
        assert!(mid.largest_alteration > Degrees(20.0).radians());
        assert!(mid.final_deviation > 0.0 && mid.path_loss > 0.0);
        // The path loss is exactly V0 t minus the progress along 000.
        assert!((mid.path_loss - (s.own_speed * 65.0 - sim.own().pos.north)).abs() < 1e-9);
        assert_eq!(mid.passings.len(), 2);
        assert!(mid.smallest_distance() > 0.0);
        // At 65 s both targets are still closing: what is ahead counts.
        let c = cpa(
            s.targets[0].at(65.0) - sim.own().pos,
            s.targets[0].vel - Vec2::velocity(s.own_speed, sim.own().psi),
        );
        assert!((mid.passings[0].ahead - c.distance).abs() < 1e-9 && c.tcpa > 0.0);
        assert!(mid.passings[0].closest() <= mid.passings[0].min_distance);
    }
}
