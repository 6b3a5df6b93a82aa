//! COLREGs encounter classification: which rule of the International
//! Regulations for Preventing Collisions at Sea (1972, as amended) governs
//! each target with a risk of collision, seen from own ship, and what that
//! rule asks of own ship ([`duty`]).
//!
//! Pure geometry: own ship and a target in, a class out. The CPA is the one
//! of [`crate::geo::cpa`]. The sectors and tolerances are the constants
//! below, each with its source; [`Classifier`] adds the memory that keeps a
//! target in its class while its geometry wanders near a boundary, and
//! takes `now` only to forget targets no longer seen.
//!
//! Own ship's `course` is the course she is steering to (the planner's
//! psi0), not her heading halfway through a turn: an alteration made for a
//! target must not change which rule that target falls under.

pub mod duty;
pub mod judge;
pub mod rules;

pub use duty::{Act, Duty, Rule, Side, Turn};

use crate::geo::{Cpa, Vec2, cpa};
use crate::model::Target;
use crate::units::wrap_pi;
use std::collections::HashMap;
use std::f64::consts::PI;

/// Degrees to radians in a constant expression.
const DEG: f64 = PI / 180.0;

/// "More than 22.5 degrees abaft her beam" (Rule 13(b)), measured from the
/// bow: 90 + 22.5 deg. The arc of the sternlight (Rule 21(d): 135 deg, 67.5
/// deg each side of dead astern) has the same edge.
pub const ABAFT_THE_BEAM: f64 = 112.5 * DEG;
/// The beam itself, 90 deg from the bow: Rule 19(d)'s "forward of the beam"
/// and "abeam or abaft the beam".
pub const BEAM: f64 = 90.0 * DEG;
/// Head-on (Rule 14(b)): the target "ahead or nearly ahead", within this of
/// own ship's bow. A sidelight shows no more than 1 to 3 deg across the bow
/// (Annex I, 9(a)(i)), so both sidelights are seen only within a few
/// degrees of ahead; 6 deg is the cone used by Tam and Bucknall (2010,
/// "Collision risk assessment for ships", J. Mar. Sci. Technol. 15), among
/// the published choices of 5 to 15 deg. Rule 14(c) settles the doubt near
/// the edge in favour of head-on; the hysteresis below widens it in practice.
pub const HEAD_ON_BEARING: f64 = 6.0 * DEG;
/// Head-on (Rule 14(a)): "reciprocal or nearly reciprocal courses", the
/// courses' difference within this of 180 deg (the same 6 deg, by the same
/// reasoning: the masthead lights "in a line or nearly in a line").
pub const HEAD_ON_RECIPROCAL: f64 = 6.0 * DEG;
/// How far past a sector boundary a target's geometry must go before its
/// remembered class gives way to another, radians: 2 deg is above an ARPA's
/// cycle-to-cycle bearing jitter (the standard allows 2 deg at 95 %, mostly
/// bias) and small beside every sector.
pub const HYSTERESIS: f64 = 2.0 * DEG;
/// How far past the risk limits (CPA against Ds, TCPA against the horizon),
/// as a fraction of each, a target with a class must go to lose it: 5 %
/// of Ds is 93 m at 1 nm, above an ARPA's CPA jitter on a mature track.
pub const RISK_HYSTERESIS: f64 = 0.05;
/// The look-ahead for a risk of collision, seconds: 30 min, the longest
/// TCPA limit commonly set for an ARPA's CPA/TCPA alarm; farther ahead a
/// straight-line CPA says little.
pub const HORIZON_S: f64 = 1800.0;
/// Rule 8(b)'s alteration "large enough to be readily apparent to another
/// vessel observing visually or by radar", radians: 30 deg, the figure
/// usually taught (a succession of small alterations is to be avoided).
pub const MIN_ALTERATION: f64 = 30.0 * DEG;
/// A target unseen this long is forgotten by the [`Classifier`], seconds:
/// two minutes outlasts a few missed ARPA scans or AIS reports, and a
/// target back after longer is a new encounter.
pub const MEMORY_S: f64 = 120.0;

/// How the classifier judges, every figure SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Ds, metres: a CPA below it is a risk of collision.
    pub safe_distance: f64,
    /// The look-ahead for a risk of collision, seconds.
    pub horizon: f64,
    /// The class margin of [`HYSTERESIS`], radians.
    pub hysteresis: f64,
    /// The risk margin of [`RISK_HYSTERESIS`], a fraction.
    pub risk_hysteresis: f64,
    /// Rule 19: in or near an area of restricted visibility, the vessels
    /// not in sight of one another: no give-way and no stand-on.
    pub restricted_visibility: bool,
    /// Rule 8's least alteration, radians.
    pub min_alteration: f64,
    /// Whether the planner may keep out of the way by slowing alone (Rule
    /// 8(e)) where its course-only plan breaks a give-way duty: only where
    /// the plan's speed is carried out, as in an offline plan read by a
    /// watch officer. Off by default: the daemon orders rudder and heading,
    /// never speed, so a plan of its held to the rules keeps her speed
    /// unless nothing else keeps every distance. (The judge counts a
    /// slowing as an action either way.)
    pub slowing: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            safe_distance: crate::units::METRES_PER_NM,
            horizon: HORIZON_S,
            hysteresis: HYSTERESIS,
            risk_hysteresis: RISK_HYSTERESIS,
            restricted_visibility: false,
            min_alteration: MIN_ALTERATION,
            slowing: false,
        }
    }
}

/// Own ship as the rules see her: where she is, her course (to steer, see
/// the module's note) and her speed over ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShip {
    pub pos: Vec2,
    /// Radians clockwise from north.
    pub course: f64,
    /// m/s.
    pub speed: f64,
}

impl OwnShip {
    pub fn velocity(&self) -> Vec2 {
        Vec2::velocity(self.speed, self.course)
    }
}

/// The encounter a target is in, from own ship's side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Encounter {
    /// Rule 14: meeting on reciprocal or nearly reciprocal courses.
    HeadOn,
    /// Rule 15: crossing, the target on own ship's starboard side: own ship
    /// keeps out of the way.
    CrossingGiveWay,
    /// Rules 15 and 17: crossing, the target on own ship's port side: own
    /// ship stands on.
    CrossingStandOn,
    /// Rule 13: own ship overtaking the target (coming up from more than
    /// 22.5 deg abaft its beam): own ship keeps out of the way.
    Overtaking,
    /// Rules 13 and 17: the target overtaking own ship: own ship stands on.
    Overtaken,
    /// Rule 19(d)(i): restricted visibility, the target forward of the beam
    /// and not being overtaken by own ship.
    RestrictedForward,
    /// Rule 19(d)(ii): restricted visibility, the target abeam or abaft the
    /// beam on this side.
    RestrictedAbaft(Side),
    /// Rule 19(d)(i)'s exception: restricted visibility, own ship
    /// overtaking the target.
    RestrictedOvertaking,
}

impl Encounter {
    /// The name the plan files and advisories use.
    pub fn as_str(self) -> &'static str {
        match self {
            Encounter::HeadOn => "head-on",
            Encounter::CrossingGiveWay => "crossing-give-way",
            Encounter::CrossingStandOn => "crossing-stand-on",
            Encounter::Overtaking => "overtaking",
            Encounter::Overtaken => "overtaken",
            Encounter::RestrictedForward => "restricted-forward",
            Encounter::RestrictedAbaft(Side::Port) => "restricted-abaft-port",
            Encounter::RestrictedAbaft(Side::Starboard) => "restricted-abaft-starboard",
            Encounter::RestrictedOvertaking => "restricted-overtaking",
        }
    }

    /// What this encounter asks of own ship.
    pub fn duty(self, settings: &Settings) -> Duty {
        Duty::of(self, settings.min_alteration)
    }
}

/// The angles and the CPA that decide a target's class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Relative bearing of the target from own ship's bow, radians in
    /// (-pi, pi], positive to starboard.
    pub bearing: f64,
    /// Relative bearing of own ship from the target's bow, the same way.
    pub aspect: f64,
    /// The target's course less own ship's, radians in (-pi, pi].
    pub course_difference: f64,
    /// The target's CPA and TCPA relative to own ship.
    pub cpa: Cpa,
}

impl Geometry {
    pub fn of(own: &OwnShip, target: &Target) -> Geometry {
        let rel = target.pos - own.pos;
        Geometry {
            bearing: wrap_pi(rel.bearing() - own.course),
            aspect: wrap_pi((-rel).bearing() - target.course),
            course_difference: wrap_pi(target.course - own.course),
            cpa: cpa(rel, target.vel - own.velocity()),
        }
    }

    /// How far the courses are from reciprocal, radians in [0, pi].
    pub fn off_reciprocal(&self) -> f64 {
        wrap_pi(self.course_difference - PI).abs()
    }

    /// A risk of collision: CPA below Ds and TCPA ahead, within the
    /// horizon, each limit widened by the fraction `slack`.
    pub fn is_risk(&self, settings: &Settings, slack: f64) -> bool {
        self.cpa.tcpa > 0.0
            && self.cpa.distance < settings.safe_distance * (1.0 + slack)
            && self.cpa.tcpa <= settings.horizon * (1.0 + slack)
    }
}

/// Whether `bearing` lies on `side` of the fore-and-aft line, the side
/// widened by `slack` radians past the line both ahead and astern (dead
/// ahead and dead astern count for both sides with no slack).
fn on_side(bearing: f64, side: Side, slack: f64) -> bool {
    let b = match side {
        Side::Starboard => bearing,
        Side::Port => -bearing,
    };
    b >= -slack || b <= -PI + slack
}

/// Whether `g` lies in the sector that defines `class`, every boundary of
/// that sector moved by `slack` radians (positive widens it, negative
/// narrows it). Alone it overlaps its neighbours; [`region`] orders them.
fn sector(class: Encounter, g: &Geometry, slack: f64) -> bool {
    let (b, a) = (g.bearing.abs(), g.aspect.abs());
    match class {
        Encounter::Overtaking | Encounter::RestrictedOvertaking => {
            a > ABAFT_THE_BEAM - slack && b < ABAFT_THE_BEAM + slack
        }
        Encounter::Overtaken => b > ABAFT_THE_BEAM - slack,
        Encounter::HeadOn => b <= HEAD_ON_BEARING + slack && g.off_reciprocal() <= HEAD_ON_RECIPROCAL + slack,
        Encounter::CrossingGiveWay => on_side(g.bearing, Side::Starboard, slack),
        Encounter::CrossingStandOn => on_side(g.bearing, Side::Port, slack),
        Encounter::RestrictedAbaft(side) => b >= BEAM - slack && on_side(g.bearing, side, slack),
        Encounter::RestrictedForward => b <= BEAM + slack,
    }
}

/// The classes in their order of precedence: Rule 13 "notwithstanding"
/// the rest, Rule 14's doubt resolved to head-on before crossing.
const CLEAR: [Encounter; 5] = [
    Encounter::Overtaking,
    Encounter::Overtaken,
    Encounter::HeadOn,
    Encounter::CrossingGiveWay,
    Encounter::CrossingStandOn,
];
/// Rule 19's classes, the same way.
const RESTRICTED: [Encounter; 4] = [
    Encounter::RestrictedOvertaking,
    Encounter::RestrictedAbaft(Side::Starboard),
    Encounter::RestrictedAbaft(Side::Port),
    Encounter::RestrictedForward,
];

/// Whether `g` is in `class`'s region with `slack`: in its own sector
/// widened by `slack` and not inside any class before it by more than
/// `slack`. With no slack the regions partition every geometry.
fn region(order: &[Encounter], class: Encounter, g: &Geometry, slack: f64) -> bool {
    let mut before = order.iter().take_while(|c| **c != class);
    sector(class, g, slack) && !before.any(|c| sector(*c, g, -slack))
}

/// The class of a geometry: `previous` kept while `g` stays within its
/// region widened by `hysteresis`, else the first class whose region holds
/// `g`.
pub fn encounter(g: &Geometry, restricted: bool, previous: Option<Encounter>, hysteresis: f64) -> Encounter {
    let order: &[Encounter] = if restricted { &RESTRICTED } else { &CLEAR };
    if let Some(p) = previous.filter(|p| order.contains(p))
        && region(order, p, g, hysteresis)
    {
        return p;
    }
    // Every geometry lies in the last class's region or an earlier one.
    order.iter().copied().find(|c| region(order, *c, g, 0.0)).unwrap_or(order[order.len() - 1])
}

/// The class of `target` with no memory: `None` without a risk of collision.
pub fn classify(own: &OwnShip, target: &Target, settings: &Settings) -> Option<Encounter> {
    let g = Geometry::of(own, target);
    g.is_risk(settings, 0.0).then(|| encounter(&g, settings.restricted_visibility, None, 0.0))
}

/// A target's class and its duty, as the [`Classifier`] gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classified {
    pub target_id: u32,
    pub encounter: Encounter,
    pub duty: Duty,
    pub geometry: Geometry,
}

#[derive(Debug, Clone, Copy)]
struct Remembered {
    encounter: Encounter,
    seen: f64,
}

/// The classifier with memory: keyed by target id, it keeps each target's
/// class through small swings of its geometry ([`HYSTERESIS`],
/// [`RISK_HYSTERESIS`]) and forgets a target unseen for [`MEMORY_S`] or
/// no longer a risk.
#[derive(Debug, Clone, Default)]
pub struct Classifier {
    pub settings: Settings,
    memory: HashMap<u32, Remembered>,
}

impl Classifier {
    pub fn new(settings: Settings) -> Self {
        Classifier { settings, memory: HashMap::new() }
    }

    /// The targets of the picture at `now` (seconds) with a risk of
    /// collision, each with its class and duty, in the order given.
    pub fn classify(&mut self, now: f64, own: &OwnShip, targets: &[Target]) -> Vec<Classified> {
        let s = self.settings;
        let mut out = Vec::new();
        for tg in targets {
            let g = Geometry::of(own, tg);
            let previous = self.memory.get(&tg.id).map(|m| m.encounter);
            let slack = if previous.is_some() { s.risk_hysteresis } else { 0.0 };
            if !(g.cpa.distance.is_finite() && g.bearing.is_finite() && g.is_risk(&s, slack)) {
                self.memory.remove(&tg.id);
                continue;
            }
            let encounter = encounter(&g, s.restricted_visibility, previous, s.hysteresis);
            self.memory.insert(tg.id, Remembered { encounter, seen: now });
            out.push(Classified { target_id: tg.id, encounter, duty: encounter.duty(&s), geometry: g });
        }
        self.memory.retain(|_, m| now - m.seen <= MEMORY_S);
        out
    }

    /// The remembered class of target `id`, if any.
    pub fn remembered(&self, id: u32) -> Option<Encounter> {
        self.memory.get(&id).map(|m| m.encounter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{Knots, NauticalMiles};

    /// A geometry by hand: the target at `bearing_deg` off own bow on a
    /// course `course_diff_deg` from own course (the aspect follows), on a
    /// collision course 10 min away.
    fn g(bearing_deg: f64, course_diff_deg: f64) -> Geometry {
        let (b, d) = (bearing_deg * DEG, course_diff_deg * DEG);
        Geometry {
            bearing: wrap_pi(b),
            aspect: wrap_pi(b + PI - d),
            course_difference: wrap_pi(d),
            cpa: Cpa { distance: 0.0, tcpa: 600.0 },
        }
    }

    fn raw(bearing_deg: f64, course_diff_deg: f64) -> Encounter {
        encounter(&g(bearing_deg, course_diff_deg), false, None, 0.0)
    }

    /// Own ship north at 12 kn from the origin; a target that meets her
    /// at the point 5 nm ahead in 25 min, steering `course_deg` at
    /// `speed_kn`, as the Imazu situations are built.
    fn meeting(id: u32, course_deg: f64, speed_kn: f64) -> (OwnShip, Target) {
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: Knots(12.0).mps() };
        let t = 1500.0;
        let meet = own.velocity() * t;
        let v = Vec2::velocity(Knots(speed_kn).mps(), course_deg * DEG);
        (own, Target { id, pos: meet - v * t, vel: v, course: course_deg * DEG })
    }

    #[test]
    fn the_geometry_of_a_target_is_measured_from_each_bow() {
        // Crossing from starboard at right angles: 45 deg on own starboard
        // bow, own ship 45 deg on its port bow.
        let (own, tg) = meeting(1, 270.0, 12.0);
        let geo = Geometry::of(&own, &tg);
        assert!((geo.bearing - 45.0 * DEG).abs() < 1e-9, "{}", geo.bearing / DEG);
        assert!((geo.aspect + 45.0 * DEG).abs() < 1e-9, "{}", geo.aspect / DEG);
        assert!((geo.course_difference + 90.0 * DEG).abs() < 1e-9);
        assert!(geo.cpa.distance < 1e-6 && (geo.cpa.tcpa - 1500.0).abs() < 1e-6);
        assert_eq!(classify(&own, &tg, &Settings::default()), Some(Encounter::CrossingGiveWay));
    }

    #[test]
    fn the_single_imazu_situations_fall_in_their_classes() {
        let s = Settings::default();
        let cases = [
            (180.0, 12.0, Encounter::HeadOn),
            (270.0, 12.0, Encounter::CrossingGiveWay),
            (0.0, 5.0, Encounter::Overtaking),
            (45.0, 12.0, Encounter::CrossingStandOn),
            (90.0, 12.0, Encounter::CrossingStandOn),
            // From the starboard quarter, faster: it overtakes own ship.
            (330.0, 24.0, Encounter::Overtaken),
        ];
        for (course, speed, class) in cases {
            let (own, tg) = meeting(1, course, speed);
            assert_eq!(classify(&own, &tg, &s), Some(class), "course {course}");
        }
    }

    #[test]
    fn head_on_cone_edges() {
        // Bearing edge with reciprocal courses (the aspect moves with it).
        assert_eq!(raw(5.9, 180.0), Encounter::HeadOn);
        assert_eq!(raw(6.1, 180.0), Encounter::CrossingGiveWay);
        assert_eq!(raw(-5.9, 180.0), Encounter::HeadOn);
        assert_eq!(raw(-6.1, 180.0), Encounter::CrossingStandOn);
        // Reciprocal edge with the target dead ahead.
        assert_eq!(raw(0.0, 174.1), Encounter::HeadOn);
        assert_eq!(raw(0.0, 185.9), Encounter::HeadOn);
        assert_eq!(raw(0.0, 173.9), Encounter::CrossingGiveWay);
        assert_eq!(raw(-0.5, 186.1), Encounter::CrossingStandOn);
    }

    #[test]
    fn abaft_the_beam_edges() {
        // Overtaken: the target 112.5 deg from the bow or more.
        assert_eq!(raw(112.4, 0.0), Encounter::CrossingGiveWay);
        assert_eq!(raw(112.6, 0.0), Encounter::Overtaken);
        assert_eq!(raw(-112.4, 0.0), Encounter::CrossingStandOn);
        assert_eq!(raw(-112.6, 0.0), Encounter::Overtaken);
        // Overtaking: own ship 112.5 deg or more from the target's bow
        // (target dead ahead on a course 67.5 deg off own: aspect 112.5).
        assert_eq!(raw(0.0, 67.4), Encounter::Overtaking);
        assert_eq!(raw(0.0, 67.6), Encounter::CrossingGiveWay);
        assert_eq!(raw(0.0, -67.4), Encounter::Overtaking);
        // The same aspect with the target abaft own beam: it is astern, not
        // being overtaken by own ship.
        assert_eq!(raw(150.0, 10.0), Encounter::Overtaken);
    }

    #[test]
    fn port_and_starboard_split_at_the_bow() {
        assert_eq!(raw(0.5, 90.0), Encounter::CrossingGiveWay);
        assert_eq!(raw(-0.5, 90.0), Encounter::CrossingStandOn);
        assert_eq!(raw(90.0, -90.0), Encounter::CrossingGiveWay);
        assert_eq!(raw(-90.0, 90.0), Encounter::CrossingStandOn);
    }

    #[test]
    fn risk_edges_are_cpa_below_ds_and_tcpa_in_the_horizon() {
        let s = Settings::default();
        let mut geo = g(45.0, -90.0);
        geo.cpa = Cpa { distance: s.safe_distance - 1.0, tcpa: 600.0 };
        assert!(geo.is_risk(&s, 0.0));
        geo.cpa.distance = s.safe_distance + 1.0;
        assert!(!geo.is_risk(&s, 0.0));
        assert!(geo.is_risk(&s, RISK_HYSTERESIS));
        geo.cpa = Cpa { distance: 0.0, tcpa: s.horizon - 1.0 };
        assert!(geo.is_risk(&s, 0.0));
        geo.cpa.tcpa = s.horizon + 1.0;
        assert!(!geo.is_risk(&s, 0.0));
        geo.cpa.tcpa = -1.0;
        assert!(!geo.is_risk(&s, 0.0) && !geo.is_risk(&s, RISK_HYSTERESIS));
        // A target passing clear is no encounter.
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: 6.0 };
        let clear = Target::new(1, Vec2::new(NauticalMiles(2.0).metres(), 5000.0), 6.0, PI);
        assert_eq!(classify(&own, &clear, &s), None);
    }

    #[test]
    fn a_remembered_class_holds_within_the_margin_and_yields_beyond_it() {
        let m = HYSTERESIS;
        // Head-on kept just outside the cone, lost beyond the margin.
        assert_eq!(encounter(&g(7.0, 180.0), false, Some(Encounter::HeadOn), m), Encounter::HeadOn);
        assert_eq!(encounter(&g(8.5, 180.0), false, Some(Encounter::HeadOn), m), Encounter::CrossingGiveWay);
        // A crossing target kept as it edges into the cone, until well in.
        let gw = Some(Encounter::CrossingGiveWay);
        assert_eq!(encounter(&g(4.5, 180.0), false, gw, m), Encounter::CrossingGiveWay);
        assert_eq!(encounter(&g(3.5, 180.0), false, gw, m), Encounter::HeadOn);
        // Stand-on against overtaken at the quarter.
        let so = Some(Encounter::CrossingStandOn);
        assert_eq!(encounter(&g(-113.5, 0.0), false, so, m), Encounter::CrossingStandOn);
        assert_eq!(encounter(&g(-115.0, 0.0), false, so, m), Encounter::Overtaken);
        let ov = Some(Encounter::Overtaken);
        assert_eq!(encounter(&g(-111.0, 0.0), false, ov, m), Encounter::Overtaken);
        assert_eq!(encounter(&g(-110.0, 0.0), false, ov, m), Encounter::CrossingStandOn);
        // Across the bow, the side is sticky by the margin too.
        assert_eq!(encounter(&g(-1.5, 90.0), false, gw, m), Encounter::CrossingGiveWay);
        assert_eq!(encounter(&g(-2.5, 90.0), false, gw, m), Encounter::CrossingStandOn);
        // A clear-weather class is no memory in restricted visibility.
        assert_eq!(encounter(&g(7.0, 180.0), true, Some(Encounter::HeadOn), m), Encounter::RestrictedForward);
    }

    #[test]
    fn the_classifier_does_not_flip_on_a_jittering_bearing_and_forgets() {
        let mut c = Classifier::new(Settings::default());
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: Knots(12.0).mps() };
        // A target nearly head-on whose bearing jitters by 1.5 deg about
        // the cone's edge: one class throughout.
        let at = |bearing_deg: f64| {
            let pos = Vec2::from_heading(bearing_deg * DEG) * 9000.0;
            Target { id: 7, pos, vel: Vec2::velocity(6.0, PI), course: PI }
        };
        let mut classes = Vec::new();
        for (i, jitter) in [-1.5, 1.5, -1.0, 1.2, -1.5, 0.8].into_iter().enumerate() {
            let out = c.classify(i as f64, &own, &[at(6.0 + jitter)]);
            assert_eq!(out.len(), 1);
            classes.push(out[0].encounter);
        }
        assert!(classes.iter().all(|k| *k == classes[0]), "{classes:?}");
        // Without memory the same bearings do flip.
        let flips: Vec<_> = [-1.5, 1.5].iter().map(|j| classify(&own, &at(6.0 + j), &c.settings)).collect();
        assert_ne!(flips[0], flips[1]);
        // Unseen for longer than the memory: forgotten.
        assert!(c.remembered(7).is_some());
        c.classify(10.0 + MEMORY_S, &own, &[]);
        assert!(c.remembered(7).is_none());
        // A target no longer a risk is dropped at once.
        c.classify(500.0, &own, &[at(6.0)]);
        let passed = Target { pos: Vec2::new(0.0, -9000.0), ..at(6.0) };
        assert!(c.classify(501.0, &own, &[passed]).is_empty());
        assert!(c.remembered(7).is_none());
    }

    #[test]
    fn restricted_visibility_has_no_give_way_and_no_stand_on() {
        let s = Settings { restricted_visibility: true, ..Settings::default() };
        let expect = [
            (180.0, 12.0, Encounter::RestrictedForward),
            (270.0, 12.0, Encounter::RestrictedForward),
            (45.0, 12.0, Encounter::RestrictedForward),
            (0.0, 5.0, Encounter::RestrictedOvertaking),
            (330.0, 24.0, Encounter::RestrictedAbaft(Side::Starboard)),
            (30.0, 24.0, Encounter::RestrictedAbaft(Side::Port)),
        ];
        for (course, speed, class) in expect {
            let (own, tg) = meeting(1, course, speed);
            let got = classify(&own, &tg, &s);
            assert_eq!(got, Some(class), "course {course}");
            let d = class.duty(&s);
            assert_eq!(d.rule, Rule::R19);
            assert_eq!(d.act, Act::Avoid);
        }
        // The beam is the edge (Rule 19(d)), not 22.5 deg abaft it.
        let r = |b: f64| encounter(&g(b, 0.0), true, None, 0.0);
        assert_eq!(r(89.9), Encounter::RestrictedForward);
        assert_eq!(r(90.1), Encounter::RestrictedAbaft(Side::Starboard));
        assert_eq!(r(-90.1), Encounter::RestrictedAbaft(Side::Port));
        assert_eq!(r(-89.9), Encounter::RestrictedForward);
        assert_eq!(Encounter::RestrictedForward.duty(&s).turn, Turn::NotToPort);
        assert_eq!(Encounter::RestrictedAbaft(Side::Port).duty(&s).turn, Turn::NotTowards(Side::Port));
        assert_eq!(Encounter::RestrictedOvertaking.duty(&s).turn, Turn::Either);
    }
}
