//! The plan in force and the course to return to, across cycles; and the
//! adapter from a [`World`] to the planner's [`Problem`]. Pure: times are
//! arguments.
//!
//! The reference course psi0 is the configured one, or else remembered
//! from the start of a manoeuvre: while no manoeuvre is in force it follows
//! own heading (the watch steers), and when a plan that alters course is
//! accepted it is frozen until that manoeuvre is over, so every later plan
//! of the same manoeuvre returns to the same course.

use crate::config::Config;
use crate::geo::Vec2;
use crate::model::{Shape, ShipParams, ShipState, Target};
use crate::orders::InForce;
use crate::plan::{Plan, Problem};
use crate::scenario::Mode;
use crate::state::World;

/// A plan accepted at `t0` (its snapshot's time) with the course it
/// returns to.
#[derive(Debug, Clone)]
pub struct Accepted {
    pub plan: Plan,
    pub t0: f64,
    pub reference: f64,
}

impl Accepted {
    /// Whether the plan's manoeuvre is still under way at `now`.
    fn manoeuvring(&self, now: f64) -> bool {
        self.plan.is_manoeuvre() && now - self.t0 < self.plan.return_time
    }
}

/// The planning settings the adapter needs, from the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanSettings {
    pub ship: ShipParams,
    pub mode: Mode,
    pub safe_distance: f64,
    /// Every target's domain exactly (the configuration's `[domain]`).
    pub shape: Shape,
    pub fixed_course: Option<f64>,
    /// Seconds a plan stays in force without a newer one.
    pub valid_s: f64,
}

impl PlanSettings {
    pub fn from_config(c: &Config) -> PlanSettings {
        PlanSettings {
            ship: c.ship,
            mode: c.mode,
            safe_distance: c.safe_distance,
            shape: c.domain,
            fixed_course: c.course,
            valid_s: c.plan_valid_s,
        }
    }
}

/// The plan in force and the reference course.
#[derive(Debug, Clone)]
pub struct Steering {
    settings: PlanSettings,
    last: Option<Accepted>,
}

impl Steering {
    pub fn new(settings: PlanSettings) -> Steering {
        Steering { settings, last: None }
    }

    /// psi0 for a plan starting at `now` with own heading `heading`.
    pub fn reference(&self, heading: f64, now: f64) -> f64 {
        if let Some(c) = self.settings.fixed_course {
            return c;
        }
        match &self.last {
            Some(a) if a.manoeuvring(now) => a.reference,
            _ => heading,
        }
    }

    /// The problem for `world`: own ship at the origin, the planned targets
    /// relative to it; None unless own ship's state is valid.
    pub fn problem(&self, world: &World) -> Option<Problem> {
        let own = world.own.valid()?;
        let s = &self.settings;
        let targets = world
            .targets
            .iter()
            .filter(|t| t.is_planned())
            .filter_map(|t| {
                let vel = t.vel?;
                Some(Target { id: t.id, pos: t.rel, vel, course: vel.bearing() })
            })
            .collect();
        Some(Problem {
            ship: s.ship,
            start: ShipState { pos: Vec2::ZERO, psi: own.heading, r: own.rate },
            speed: own.speed,
            course: self.reference(own.heading, world.now),
            mode: s.mode,
            safe_distance: s.safe_distance,
            domain: s.shape.envelope(),
            shape: s.shape,
            targets,
        })
    }

    /// Puts a plan made for the problem of the snapshot at `t0` in force.
    /// A plan with anything not finite is refused (it never reaches orders).
    pub fn accept(&mut self, plan: Plan, t0: f64, reference: f64) -> bool {
        let finite = plan.rows.iter().all(|s| s.state.is_finite() && s.rudder.is_finite())
            && plan.return_time.is_finite()
            && reference.is_finite();
        if finite {
            self.last = Some(Accepted { plan, t0, reference });
        }
        finite
    }

    /// The plan in force at `now`: the last accepted one, if younger than
    /// the validity limit.
    pub fn in_force(&self, now: f64) -> Option<InForce<'_>> {
        let a = self.last.as_ref()?;
        let elapsed = now - a.t0;
        (elapsed <= self.settings.valid_s && elapsed >= -1.0).then_some(InForce {
            plan: &a.plan,
            elapsed: elapsed.max(0.0),
            reference_course: a.reference,
        })
    }

    pub fn last(&self) -> Option<&Accepted> {
        self.last.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Domain, RudderArc};
    use crate::plan::{Method, finish};

    fn settings(fixed: Option<f64>) -> PlanSettings {
        let c = Config::from_toml("").unwrap();
        PlanSettings { fixed_course: fixed, ..PlanSettings::from_config(&c) }
    }

    fn problem(psi: f64) -> Problem {
        Problem {
            ship: ShipParams::DEFAULT,
            start: ShipState { pos: Vec2::ZERO, psi, r: 0.0 },
            speed: 8.0,
            course: psi,
            mode: Mode::ReturnToCourse,
            safe_distance: 1852.0,
            domain: Domain::Circle { radius: 1852.0 },
            shape: Domain::Circle { radius: 1852.0 }.into(),
            targets: vec![],
        }
    }

    #[test]
    fn reference_is_frozen_during_a_manoeuvre() {
        let mut s = Steering::new(settings(None));
        assert_eq!(s.reference(0.3, 0.0), 0.3);
        let p = problem(0.3);
        let turn =
            finish(&p, Method::Pmp, 8.0, &[RudderArc { duration: 30.0, rudder: 0.2 }], Default::default());
        assert!(s.accept(turn.clone(), 10.0, 0.3));
        // Mid-manoeuvre, heading has changed: psi0 stays.
        assert_eq!(s.reference(0.9, 20.0), 0.3);
        // After its return time it follows the heading again.
        assert_eq!(s.reference(0.9, 10.0 + turn.return_time + 1.0), 0.9);
        // A configured course always wins.
        assert_eq!(Steering::new(settings(Some(1.0))).reference(0.3, 0.0), 1.0);
    }

    #[test]
    fn a_plan_stays_in_force_for_its_validity() {
        let mut s = Steering::new(settings(None));
        assert!(s.in_force(0.0).is_none());
        let hold = finish(&problem(0.0), Method::Hold, 8.0, &[], Default::default());
        s.accept(hold, 5.0, 0.0);
        assert_eq!(s.in_force(7.5).map(|f| f.elapsed), Some(2.5));
        assert!(s.in_force(15.0).is_some());
        assert!(s.in_force(15.1).is_none());
        let mut bad = finish(&problem(0.0), Method::Hold, 8.0, &[], Default::default());
        bad.rows[0].rudder = f64::NAN;
        assert!(!s.accept(bad, 6.0, 0.0));
        assert_eq!(s.last().map(|a| a.t0), Some(5.0));
    }
}
