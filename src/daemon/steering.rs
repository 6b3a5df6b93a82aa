//! The plan in force and the course to return to, across cycles; and the
//! adapter from a [`World`] to the planner's [`Problem`]. Pure: times are
//! arguments.
//!
//! The reference course psi0 is the configured one, or else remembered
//! from the start of a manoeuvre: when a plan that alters course is
//! accepted it is held, so every later plan of the same manoeuvre returns
//! to the same course, until own ship is back on it ([`ON_COURSE_HEADING_DEG`],
//! steady), not merely until the plan's tf: a plan's tf is its model's,
//! whose rudder is there at once, and a short trim's tf is over before the
//! steering gear has moved (the ship would keep whatever heading it then
//! had). Back on it, the course stays held while own heading is within the
//! tolerance of it; only a heading further off with no manoeuvre under way
//! (the watch steers) is followed.
//!
//! So is each target's required distance: Dreq, or the distance the
//! manoeuvre's plan could keep where it falls short, from the first plan of
//! the manoeuvre that saw the target. Measured afresh each cycle from where
//! the ship now is, `min(Ds, d(now))` would take each cycle's slip inward as
//! the new bar, and a ship riding a domain it cannot clear would ratchet in.

use crate::config::Config;
use crate::geo::Vec2;
use crate::model::{Shape, ShipParams, ShipState, Target};
use crate::orders::InForce;
use crate::plan::TerminalMode;
use crate::plan::colregs::{Classifier, OwnShip, rules::Rules};
use crate::plan::problem::{ON_COURSE_HEADING_DEG, ON_COURSE_RATE_DEG_S};
use crate::plan::{Plan, Problem};
use crate::state::World;
use crate::units::wrap_pi;
use std::collections::BTreeMap;

/// Whether `heading` is on `course`, radians: within PROBLEM.md's
/// return-to-course tolerance, the one a plan's tf is judged by. Further
/// off with no manoeuvre under way, the watch steers.
fn on(heading: f64, course: f64) -> bool {
    wrap_pi(heading - course).abs() <= ON_COURSE_HEADING_DEG.to_radians()
}

/// The course held after a manoeuvre: psi0 of every plan while `returning`
/// (own ship not yet back on it) or while own heading is on it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Held {
    course: f64,
    /// A manoeuvre left the course and own ship is not yet back on it,
    /// steady, with no plan's manoeuvre under way.
    returning: bool,
}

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
    pub mode: TerminalMode,
    pub safe_distance: f64,
    /// Every target's domain exactly (the configuration's `[domain]`).
    pub shape: Shape,
    pub fixed_course: Option<f64>,
    /// Seconds a plan stays in force without a newer one.
    pub valid_s: f64,
    /// The COLREGs duties every problem carries (`[colregs]`); None: off.
    pub colregs: Option<crate::plan::colregs::Settings>,
    /// Each target's robust margin (`[robust]`).
    pub robust: crate::config::RobustConfig,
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
            colregs: c.colregs,
            robust: c.robust,
        }
    }
}

/// The plan in force and the reference course.
#[derive(Debug, Clone)]
pub struct Steering {
    settings: PlanSettings,
    last: Option<Accepted>,
    /// The course held since the last manoeuvre (None: none held, psi0
    /// follows own heading).
    held: Option<Held>,
    /// The normalised clearance asked of each target (by id) for the rest
    /// of the manoeuvre in force.
    remembered: BTreeMap<u32, f64>,
    /// The COLREGs classes with their memory across cycles (hysteresis):
    /// updated where a problem is built, which only reads the world.
    classifier: std::cell::RefCell<Classifier>,
}

impl Steering {
    pub fn new(settings: PlanSettings) -> Steering {
        let classifier = Classifier::new(settings.colregs.unwrap_or_default());
        Steering {
            settings,
            last: None,
            held: None,
            remembered: BTreeMap::new(),
            classifier: classifier.into(),
        }
    }

    fn manoeuvring(&self, now: f64) -> bool {
        self.last.as_ref().is_some_and(|a| a.manoeuvring(now))
    }

    /// psi0 for a plan starting at `now` with own heading `heading`.
    pub fn reference(&self, heading: f64, now: f64) -> f64 {
        if let Some(c) = self.settings.fixed_course {
            return c;
        }
        match self.held {
            Some(h) if h.returning || self.manoeuvring(now) || on(heading, h.course) => h.course,
            _ => heading,
        }
    }

    /// The course held once `plan`, made at `t0` for `reference`, is in
    /// force. A plan with rudder holds its reference, and own ship is
    /// returning to it when the plan leaves it (by more than
    /// [`ON_COURSE_HEADING_DEG`]) or does not start back on it (on it and
    /// steady); she stays returning until a plan starts back on it with
    /// the previous plan's manoeuvre over. A course she is not on, with
    /// nothing left to return for, is let go.
    fn held_after(&self, plan: &Plan, t0: f64, reference: f64) -> Option<Held> {
        let under_way = self.manoeuvring(t0);
        let start = plan.rows.first().map(|s| s.state);
        let steady = ON_COURSE_RATE_DEG_S.to_radians();
        let back = start.is_some_and(|x| on(x.psi, reference) && x.r.abs() < steady);
        let leaves = !on(crate::orders::alteration(plan, reference), 0.0);
        let was_returning = self.held.is_some_and(|h| h.returning);
        let returning = (plan.is_manoeuvre() && (leaves || !back)) || (was_returning && (under_way || !back));
        let kept = self.held.is_some_and(|h| start.is_some_and(|x| on(x.psi, h.course)));
        (returning || under_way || kept || plan.is_manoeuvre())
            .then_some(Held { course: reference, returning })
    }

    /// The problem for `world`: own ship at the origin, the planned targets
    /// relative to it; None unless own ship's state is valid.
    pub fn problem(&self, world: &World) -> Option<Problem> {
        let own = world.own.valid()?;
        let s = &self.settings;
        let (targets, margins): (Vec<Target>, Vec<f64>) = world
            .targets
            .iter()
            .filter(|t| t.is_planned())
            .filter_map(|t| {
                let vel = t.vel?;
                let margin = super::margins::margin_of(t, &s.robust);
                Some((Target { id: t.id, pos: t.rel, vel, course: vel.bearing() }, margin))
            })
            .unzip();
        let remembered = self.remembered_for(&targets, world.now);
        let course = self.reference(own.heading, world.now);
        // Classified from the course to return to (an alteration made for
        // a target does not change its class), with last cycle's classes.
        let rules = s.colregs.map(|settings| {
            let me = OwnShip { pos: Vec2::ZERO, course, speed: own.speed };
            let classified = self.classifier.borrow_mut().classify(world.now, &me, &targets);
            Rules::from_classified(&targets, &classified, settings)
        });
        Some(Problem {
            ship: s.ship,
            start: ShipState { pos: Vec2::ZERO, psi: own.heading, r: own.rate },
            speed: own.speed,
            course,
            mode: s.mode,
            safe_distance: s.safe_distance,
            domain: s.shape.envelope(),
            shape: s.shape,
            targets,
            remembered,
            margins: if s.robust.enabled { margins } else { Vec::new() },
            time: world.now,
            rules,
        })
    }

    /// The clearance remembered for each of `targets` while a manoeuvre is
    /// in force at `now` (None: measured afresh).
    fn remembered_for(&self, targets: &[Target], now: f64) -> Vec<Option<f64>> {
        if !self.manoeuvring(now) {
            return Vec::new();
        }
        targets.iter().map(|t| self.remembered.get(&t.id).copied()).collect()
    }

    /// Puts a plan made for the problem of the snapshot at `t0` in force.
    /// A plan with anything not finite is refused (it never reaches orders).
    pub fn accept(&mut self, plan: Plan, t0: f64, reference: f64) -> bool {
        let finite = plan.rows.iter().all(|s| s.state.is_finite() && s.rudder.is_finite())
            && plan.return_time.is_finite()
            && reference.is_finite();
        if !finite {
            return false;
        }
        self.held = self.held_after(&plan, t0, reference);
        if !self.manoeuvring(t0) || !plan.is_manoeuvre() {
            self.remembered.clear();
        }
        if plan.is_manoeuvre() {
            let scale = self.settings.shape.nominal_radius();
            for p in &plan.passings {
                // Dreq, or less where the plan falls short (the escape's best).
                let kept = p.kept() / scale;
                if kept.is_finite() {
                    self.remembered.entry(p.target_id).or_insert(kept.max(0.0));
                }
            }
        }
        self.last = Some(Accepted { plan, t0, reference });
        true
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
            mode: TerminalMode::ReturnToCourse,
            safe_distance: 1852.0,
            domain: Domain::Circle { radius: 1852.0 },
            shape: Domain::Circle { radius: 1852.0 }.into(),
            targets: vec![],
            remembered: Vec::new(),
            margins: Vec::new(),
            time: 0.0,
            rules: None,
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
        // After its return time, off the course, psi0 stays until own ship
        // is back on it; back, a heading far off is the watch's.
        let tf = 10.0 + turn.return_time;
        assert_eq!(s.reference(0.9, tf + 1.0), 0.3);
        assert!(s.accept(finish(&p, Method::Pmp, 8.0, &[], Default::default()), tf + 1.0, 0.3));
        assert_eq!(s.reference(0.9, tf + 2.0), 0.9);
        // A configured course always wins.
        assert_eq!(Steering::new(settings(Some(1.0))).reference(0.3, 0.0), 1.0);
    }

    /// A plan from own ship at heading `psi` turning at `r` (rad/s), held
    /// to `course`: `rudder` for `seconds`.
    fn trim(psi: f64, r: f64, course: f64, rudder: f64, seconds: f64) -> Plan {
        let p = Problem { start: ShipState { pos: Vec2::ZERO, psi, r }, course, ..problem(course) };
        finish(&p, Method::Pmp, 8.0, &[RudderArc { duration: seconds, rudder }], Default::default())
    }

    /// A manoeuvre's tf is its model's: the steering gear lags it, and the
    /// plan after it may be a trim whose tf (half a second) is over before
    /// the next cycle. Until own ship is back on the course she left
    /// (within [`ON_COURSE_HEADING_DEG`], steady), that course stays psi0; back
    /// on it, it stays psi0 while her heading is within the tolerance;
    /// only further off with no manoeuvre under way does psi0 follow her
    /// heading.
    #[test]
    fn the_course_left_stays_psi0_until_own_ship_is_back_on_it() {
        let deg = |d: f64| d.to_radians();
        let c = deg(130.0);
        let mut s = Steering::new(settings(None));
        let turn = trim(c, 0.0, c, 0.3, 60.0);
        assert!(s.accept(turn.clone(), 0.0, c));
        let after = turn.return_time + 1.0;
        // Past the plan's tf, 3 deg off and swinging back: a trim of half a
        // second is the plan, and psi0 stays.
        assert_eq!(s.reference(c + deg(3.0), after), c);
        let short = trim(c + deg(3.0), -deg(0.2), c, -0.05, 0.5);
        assert!(short.is_manoeuvre() && short.return_time <= 1.0);
        assert!(s.accept(short, after, c));
        for k in 1..5 {
            assert_eq!(s.reference(c + deg(3.0), after + k as f64), c, "{k} s after the trim");
        }
        // On the course (0.2 deg off) but still turning past it: returning.
        assert!(s.accept(trim(c + deg(0.2), -deg(0.1), c, 0.02, 0.5), after + 1.0, c));
        assert_eq!(s.reference(c - deg(1.5), after + 3.0), c);
        // On it and steady, the previous trim over: back. psi0 stays the
        // course while the heading is within the tolerance of it...
        assert!(s.accept(trim(c + deg(0.1), 0.0, c, -0.01, 0.5), after + 2.0, c));
        assert_eq!(s.reference(c + deg(0.9), after + 4.0), c);
        // ... and a trim accepted back on it keeps it.
        assert!(s.accept(trim(c - deg(0.4), deg(0.01), c, 0.01, 0.5), after + 3.0, c));
        assert_eq!(s.reference(c - deg(0.8), after + 5.0), c);
        // Steered 2 deg off with no manoeuvre under way: the watch steers.
        assert_eq!(s.reference(c + deg(2.0), after + 6.0), c + deg(2.0));
        let hold = finish(&problem(c + deg(2.0)), Method::Pmp, 8.0, &[], Default::default());
        assert!(s.accept(hold, after + 6.0, c + deg(2.0)));
        assert_eq!(s.reference(c + deg(0.5), after + 7.0), c + deg(0.5));
    }

    /// The course a manoeuvre leaves is held whatever its plan's tf, even
    /// one no longer than a cycle: it is let go only for a heading off it
    /// with own ship back and no manoeuvre under way.
    #[test]
    fn a_manoeuvre_shorter_than_a_cycle_holds_its_course() {
        let deg = |d: f64| d.to_radians();
        let c = deg(40.0);
        let mut s = Steering::new(settings(None));
        // Half a second of rudder from 0.5 deg off, turning at 0.3 deg/s.
        let flick = trim(c + deg(0.5), deg(0.3), c, -0.1, 0.5);
        assert!(s.accept(flick.clone(), 10.0, c));
        assert!(10.0 + flick.return_time < 11.0);
        // A second later she has swung 1.5 deg off: still returning.
        assert_eq!(s.reference(c + deg(1.5), 11.0), c);
        assert!(s.accept(trim(c + deg(1.5), deg(0.1), c, -0.2, 2.0), 11.0, c));
        assert_eq!(s.reference(c + deg(1.2), 14.0), c);
    }

    /// Target 7 starts inside Ds (0.9 Ds) and the manoeuvre's first plan
    /// passes it 10 m nearer still (it cannot do better); target 8 is kept
    /// at Ds. Both are remembered for the rest of the manoeuvre, a target
    /// first seen later is measured afresh, and once the manoeuvre is over
    /// everything is measured afresh again.
    #[test]
    fn required_distances_are_remembered_for_the_manoeuvre() {
        use crate::plan::Passing;
        let ds = 1852.0;
        let mut s = Steering::new(settings(None));
        let p = problem(0.0);
        let mut turn =
            finish(&p, Method::Pmp, 8.0, &[RudderArc { duration: 30.0, rudder: 0.2 }], Default::default());
        let passing = |id, required: f64, margin| Passing {
            target_id: id,
            min_distance: 0.0,
            at: 60.0,
            required,
            margin,
        };
        turn.passings = vec![passing(7, 0.9 * ds, -10.0), passing(8, ds, 40.0)];
        assert!(s.accept(turn.clone(), 0.0, 0.0));
        let tg = |id| Target { id, pos: Vec2::new(0.0, 1000.0), vel: Vec2::ZERO, course: 0.0 };
        let targets = [tg(8), tg(9), tg(7)];
        let asked = s.remembered_for(&targets, 20.0);
        assert_eq!(asked.len(), 3);
        assert!((asked[0].unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(asked[1], None);
        assert!((asked[2].unwrap() - (0.9 * ds - 10.0) / ds).abs() < 1e-12);
        // A later plan of the same manoeuvre passing target 7 nearer does not
        // lower what is asked of it.
        let mut later = turn.clone();
        later.passings = vec![passing(7, 0.85 * ds, -30.0)];
        assert!(s.accept(later, 10.0, 0.0));
        assert!((s.remembered_for(&targets, 20.0)[2].unwrap() - (0.9 * ds - 10.0) / ds).abs() < 1e-12);
        // After the manoeuvre, measured afresh.
        assert!(s.remembered_for(&targets, 10.0 + turn.return_time + 1.0).is_empty());
        // A new manoeuvre remembers anew.
        let t1 = 10.0 + turn.return_time + 1.0;
        let mut next = turn.clone();
        next.passings = vec![passing(7, 0.5 * ds, 0.0)];
        assert!(s.accept(next, t1, 0.0));
        assert_eq!(s.remembered_for(&targets, t1 + 1.0), vec![None, None, Some(0.5)]);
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
