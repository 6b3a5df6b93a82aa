//! The duties of a problem's targets as a planner holds its plan to them:
//! each target's class and duty at t = 0 ([`Rules`], carried by
//! [`crate::plan::Problem::rules`]), and what they ask of the manoeuvre's
//! first alteration and of its start ([`Rules::first_turn`],
//! [`Rules::stand_on_until`], [`Rules::hold_asked`]).
//!
//! Where duties meet a danger or each other (docs/colregs.md, "Where duties
//! meet"): a vessel that must keep out of the way of one target does so
//! though she stands on for another ([`Rules::keeps_out_of_the_way`]), and
//! the stand-on vessel may act before her hold ends where holding that long
//! would bring a target within its Dreq ([`hold_breaks_dreq`]).

use super::{Act, Classified, Encounter, OwnShip, Settings, Side, Turn, classify};
use crate::model::Target;
use crate::plan::Problem;

/// How long before a stand-on target's CPA on the courses held own ship
/// keeps her course and speed, seconds: Rule 17(a)(ii) lets her act once
/// it is apparent the give-way vessel is not acting, and a give-way vessel
/// acting in ample time (Rule 16) has turned 12 min before the CPA (4.8 nm
/// at a 24 kn closing speed); until then her course and speed are the
/// give-way vessel's to count on.
pub const STAND_ON_HOLD_S: f64 = 720.0;
/// A held course brings a target within its Dreq when it comes nearer
/// than Dreq by more than this, a fraction of Ds: PROBLEM.md's tolerance
/// on every distance (0.5 %), so that a hold the tolerance forgives is a
/// safe hold.
pub const HOLD_TOLERANCE: f64 = 0.005;
/// The step the held course is followed at, seconds: a plan file's row.
const HOLD_STEP_S: f64 = 1.0;

/// Whether own ship, holding her course at V0 from t = 0 until `until`
/// (seconds), would bring some target of `problem` within its Dreq (less
/// [`HOLD_TOLERANCE`]) by then: Rule 17(a)(ii) and 17(b) keep the stand-on
/// vessel's course only "while that is safe", and Rule 2(b) lets no rule
/// hold her into a danger. Where it would, acting before the hold ends
/// keeps the rule.
pub fn hold_breaks_dreq(problem: &Problem, until: f64) -> bool {
    first_within_dreq(problem, until).is_some()
}

/// The first time, on `HOLD_STEP_S`'s steps up to `until`, that holding
/// the course at V0 from t = 0 brings some target within its Dreq (less
/// [`HOLD_TOLERANCE`]); None where it brings none by then.
pub fn first_within_dreq(problem: &Problem, until: f64) -> Option<f64> {
    let tol = HOLD_TOLERANCE * problem.safe_distance / problem.shape.nominal_radius();
    let v = problem.course_dir() * problem.speed;
    let mut t = 0.0;
    while t <= until {
        let own = problem.start.pos + v * t;
        let near = problem
            .targets
            .iter()
            .enumerate()
            .any(|(j, tg)| problem.shape.gauge(own - tg.at(t), tg.course) < problem.required(j) - tol);
        if near {
            return Some(t);
        }
        t += HOLD_STEP_S;
    }
    None
}

/// Each target's class and duty, once, at the start of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Rules {
    pub settings: Settings,
    /// Per target of the problem, in its order: its class and duty, None
    /// where there is no risk of collision with it.
    pub duties: Vec<Option<Classified>>,
}

impl Rules {
    /// The duties of `targets` seen from `own` with no memory (a scenario
    /// file, a plan on the command line).
    pub fn classified(own: &OwnShip, targets: &[Target], settings: Settings) -> Rules {
        let duties = targets
            .iter()
            .map(|tg| {
                classify(own, tg, &settings).map(|encounter| Classified {
                    target_id: tg.id,
                    encounter,
                    duty: encounter.duty(&settings),
                    geometry: super::Geometry::of(own, tg),
                })
            })
            .collect();
        Rules { settings, duties }
    }

    /// The duties of `targets` from a classifier's answer (the daemon's,
    /// with its memory): by target id, None for a target it left out.
    pub fn from_classified(targets: &[Target], classified: &[Classified], settings: Settings) -> Rules {
        let duties =
            targets.iter().map(|tg| classified.iter().find(|c| c.target_id == tg.id).copied()).collect();
        Rules { settings, duties }
    }

    /// The duties of `problem`'s targets at t = 0 with no memory, own ship
    /// on the course she returns to, a risk of collision judged against
    /// the problem's Ds.
    pub fn of_problem(problem: &crate::plan::Problem, settings: Settings) -> Rules {
        let own = OwnShip { pos: problem.start.pos, course: problem.course, speed: problem.speed };
        let settings = Settings { safe_distance: problem.safe_distance, ..settings };
        Rules::classified(&own, &problem.targets, settings)
    }

    /// The rules of target `j` alone.
    pub fn only(&self, j: usize) -> Rules {
        Rules { settings: self.settings, duties: vec![self.duties.get(j).copied().flatten()] }
    }

    /// Whether any target carries a duty.
    pub fn any(&self) -> bool {
        self.duties.iter().any(Option::is_some)
    }

    fn each(&self) -> impl Iterator<Item = &Classified> {
        self.duties.iter().flatten()
    }

    /// The side the first alteration must take to honour every duty's
    /// turn: None where every side will do, or where the duties ask both
    /// (a conflict no side honours: the ranking then counts the breach).
    pub fn first_turn(&self) -> Option<Side> {
        let (mut port, mut starboard) = (true, true);
        for c in self.each() {
            port &= c.duty.turn.allows(Side::Port);
            starboard &= c.duty.turn.allows(Side::Starboard);
        }
        match (port, starboard) {
            (false, true) => Some(Side::Starboard),
            (true, false) => Some(Side::Port),
            _ => None,
        }
    }

    /// Until when own ship keeps course and speed for her stand-on targets,
    /// seconds from t = 0: the earliest of their CPAs less
    /// [`STAND_ON_HOLD_S`], 0 with none (or one already that near).
    pub fn stand_on_until(&self) -> f64 {
        self.each()
            .filter(|c| c.duty.stands_on())
            .map(|c| c.geometry.cpa.tcpa - STAND_ON_HOLD_S)
            .reduce(f64::min)
            .map_or(0.0, |t| t.max(0.0))
    }

    /// Whether own ship must keep out of the way of some target with a
    /// risk of collision: as give-way vessel (Rule 15), overtaking (Rule
    /// 13(a): "shall keep out of the way"), or in a head-on situation (Rule
    /// 14(a): each alters). Rule 17 speaks of "one of two vessels": a
    /// stand-on duty to another target does not release her from this one,
    /// and toward that target her duty is then Rule 17(c)'s alone (not to
    /// port for a vessel on her own port side), not to keep her course.
    pub fn keeps_out_of_the_way(&self) -> bool {
        self.each().any(|c| c.duty.act == Act::GiveWay)
    }

    /// The initial hold the duties ask of `problem`'s plan, seconds from
    /// t = 0: [`Self::stand_on_until`], or none where own ship keeps out of
    /// the way of another target ([`Self::keeps_out_of_the_way`]) or where
    /// holding that long would bring a target within its Dreq
    /// ([`hold_breaks_dreq`]).
    pub fn hold_asked(&self, problem: &Problem) -> f64 {
        let until = self.stand_on_until();
        if until <= 0.0 || self.keeps_out_of_the_way() || hold_breaks_dreq(problem, until) {
            return 0.0;
        }
        until
    }

    /// Whether the duties themselves ask both sides of the first
    /// alteration (every plan breaks one).
    pub fn sides_conflict(&self) -> bool {
        let restricts = |s: Side| self.each().any(|c| !c.duty.turn.allows(s));
        restricts(Side::Port) && restricts(Side::Starboard)
    }
}

/// The turn restriction of an encounter as words for an advisory: the
/// side own ship alters to, where the rule names one.
pub fn side_words(turn: Turn) -> Option<&'static str> {
    match turn {
        Turn::Starboard | Turn::NotToPort => Some("STBD"),
        Turn::NotTowards(Side::Starboard) => Some("PORT"),
        Turn::NotTowards(Side::Port) => Some("STBD"),
        Turn::Either => None,
    }
}

/// The advisory's verb for an encounter: what own ship is to do.
pub fn duty_words(encounter: Encounter) -> &'static str {
    match encounter {
        Encounter::HeadOn => "HEAD ON",
        Encounter::CrossingGiveWay | Encounter::Overtaking => "GIVE WAY",
        Encounter::CrossingStandOn | Encounter::Overtaken => "STAND ON",
        Encounter::RestrictedForward | Encounter::RestrictedAbaft(_) | Encounter::RestrictedOvertaking => {
            "AVOID"
        }
    }
}

/// A test situation both the judge's and the pmp search's tests use: own
/// ship north at 6 m/s, one target meeting her 9 km ahead in 25 min on
/// `course_deg` at her speed, the duties classified.
#[cfg(test)]
pub(crate) fn meeting_ahead(course_deg: f64) -> crate::plan::Problem {
    use crate::geo::Vec2;
    let v = 6.0;
    let vel = Vec2::velocity(v, course_deg.to_radians());
    let tg = crate::model::Target {
        id: 1,
        pos: Vec2::new(0.0, 9000.0) - vel * 1500.0,
        vel,
        course: course_deg.to_radians(),
    };
    let mut p = crate::plan::Problem::north_at_10(vec![tg], 1852.0);
    p.speed = v;
    let own = super::OwnShip { pos: Vec2::ZERO, course: 0.0, speed: v };
    p.rules = Some(Rules::classified(&own, &p.targets, super::Settings::default()));
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::units::Knots;
    use std::f64::consts::PI;

    /// Own ship north at 12 kn; targets meeting her 5 nm ahead in 25 min
    /// from the directions the Imazu situations use.
    fn picture(courses: &[f64]) -> (OwnShip, Vec<Target>) {
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: Knots(12.0).mps() };
        let meet = Vec2::new(0.0, own.speed * 1500.0);
        let targets = courses
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let vel = Vec2::velocity(own.speed, c.to_radians());
                Target { id: i as u32 + 1, pos: meet - vel * 1500.0, vel, course: c.to_radians() }
            })
            .collect();
        (own, targets)
    }

    #[test]
    fn give_way_asks_starboard_and_stand_on_asks_a_hold() {
        let s = Settings::default();
        // Crossing from starboard (course 270): starboard, no hold.
        let (own, tg) = picture(&[270.0]);
        let r = Rules::classified(&own, &tg, s);
        assert_eq!(r.first_turn(), Some(Side::Starboard));
        assert_eq!(r.stand_on_until(), 0.0);
        // Crossing from port (course 090): hold until 12 min before the
        // CPA at 25 min, then not to port.
        let (own, tg) = picture(&[90.0]);
        let r = Rules::classified(&own, &tg, s);
        assert!((r.stand_on_until() - (1500.0 - STAND_ON_HOLD_S)).abs() < 1e-6, "{}", r.stand_on_until());
        assert_eq!(r.first_turn(), Some(Side::Starboard));
        // Overtaking (course 000 at 5 kn ahead): either side.
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: Knots(12.0).mps() };
        let slow = Target::new(1, Vec2::new(0.0, 3000.0), Knots(5.0).mps(), 0.0);
        let r = Rules::classified(&own, &[slow], s);
        assert_eq!(r.first_turn(), None);
        assert!(!r.sides_conflict());
        // Nothing at risk: no duty at all.
        let clear = Target::new(2, Vec2::new(20000.0, 0.0), 1.0, PI);
        assert!(!Rules::classified(&own, &[clear], s).any());
    }

    #[test]
    fn restricted_visibility_can_ask_both_sides() {
        let s = Settings { restricted_visibility: true, ..Settings::default() };
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: 6.0 };
        // Abaft the starboard beam, closing (not towards it: port); and
        // ahead (not to port): no side honours both.
        let abaft = Target::new(1, Vec2::new(3000.0, -1000.0), 10.0, 300f64.to_radians());
        let ahead = Target::new(2, Vec2::new(0.0, 8000.0), 6.0, PI);
        let r = Rules::classified(&own, &[abaft, ahead], s);
        assert!(r.duties.iter().all(Option::is_some), "{r:?}");
        assert!(r.sides_conflict());
        assert_eq!(r.first_turn(), None);
        // The daemon's answer maps by id, in the problem's order.
        let c: Vec<Classified> = r.duties.iter().rev().flatten().copied().collect();
        let back = Rules::from_classified(&[abaft, ahead], &c, s);
        assert_eq!(back, r);
        assert_eq!(back.only(1).duties, vec![r.duties[1]]);
    }

    #[test]
    fn the_hold_is_asked_only_of_a_vessel_with_no_one_to_keep_out_of_the_way_of() {
        let mut p = meeting_ahead(90.0);
        let r = p.rules.clone().unwrap();
        assert!(!r.keeps_out_of_the_way());
        assert!((r.hold_asked(&p) - (1500.0 - STAND_ON_HOLD_S)).abs() < 1e-6);
        // A crosser from starboard too: she keeps out of its way at once.
        let vel = Vec2::velocity(6.0, 1.5 * PI);
        p.targets.push(Target { id: 2, pos: Vec2::new(0.0, 10000.0) - vel * 1650.0, vel, course: 1.5 * PI });
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: p.speed };
        let r = Rules::classified(&own, &p.targets, Settings::default());
        assert!(r.keeps_out_of_the_way() && r.stand_on_until() > 0.0);
        assert_eq!(r.hold_asked(&p), 0.0);
    }
}
