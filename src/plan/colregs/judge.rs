//! Whether a flown plan honours each target's duty: read from the plan's
//! rows (the heading against the course, the track against the target's),
//! so that what the plan says of its compliance is true of what it flies.

use super::rules::Rules;
use super::{Act, Encounter, Rule, Side};
use crate::geo::Vec2;
use crate::model::{Sample, Target};
use crate::plan::Problem;
use crate::units::wrap_pi;
use std::f64::consts::PI;

/// A heading this far off the course is an alteration, radians: above the
/// settling wander of a held course, below any deliberate turn.
pub const ONSET: f64 = PI / 180.0;
/// An alteration short of Rule 8's figure by no more than this still
/// counts, radians: the closed-form turn ends on its heading to rounding.
pub const ALTERATION_SLACK: f64 = 0.5 * PI / 180.0;
/// A speed this much changed, as a fraction of V0, is a speed change: for
/// Rule 8 as apparent as an alteration of course, and for Rule 17 not
/// keeping her speed (a quarter is readily seen by radar in minutes).
pub const SPEED_CHANGE: f64 = 0.25;
/// A speed change short of [`SPEED_CHANGE`] by no more than this fraction
/// of V0 still counts: the pmp search's slower speeds are exact fractions
/// (3/4 of V0 is a change of exactly a quarter), and a speed read back
/// from a plan file's rows carries their rounding.
pub const SPEED_CHANGE_SLACK: f64 = 1e-3;
/// Onset this much before a stand-on hold ends still holds, seconds: one
/// plan-file row.
const HOLD_SLACK_S: f64 = 1.0;
/// How long the straight course after the plan's end is followed for the
/// crossing of a target's track, seconds: 4 h, past any encounter.
const CONTINUATION_S: f64 = 4.0 * 3600.0;
/// The step of that continuation, seconds.
const CONTINUATION_STEP_S: f64 = 5.0;

/// One way a plan breaks a target's duty.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Breach {
    /// Rule 15: crosses ahead of the give-way target.
    CrossesAhead,
    /// The first alteration to the side the rule forbids.
    WrongSide,
    /// A give-way vessel that does not act at all.
    NoAction,
    /// Rule 17(a): the stand-on vessel alters before her hold ends.
    ActsEarly,
    /// Rule 17(a): the stand-on vessel changes her speed.
    SpeedChanged,
    /// Rule 8: an alteration too small to be readily apparent.
    TooSmall,
}

impl Breach {
    /// The name plan files use.
    pub fn as_str(self) -> &'static str {
        match self {
            Breach::CrossesAhead => "crosses-ahead",
            Breach::WrongSide => "wrong-side",
            Breach::NoAction => "no-action",
            Breach::ActsEarly => "acts-early",
            Breach::SpeedChanged => "speed-changed",
            Breach::TooSmall => "alteration-too-small",
        }
    }

    /// The rule it breaks, for a duty of `rule`.
    pub fn rule(self, rule: Rule) -> &'static str {
        if self == Breach::TooSmall { "R8" } else { rule.as_str() }
    }

    /// How much the breach weighs against another in the ranking: crossing
    /// ahead of a vessel and a turn to the forbidden side put the two
    /// ships' expectations against each other (the collisions the rules
    /// are written against); acting early or slowing as stand-on vessel
    /// confuses the give-way vessel; a small alteration is only less
    /// apparent.
    pub fn severity(self) -> u32 {
        match self {
            Breach::CrossesAhead | Breach::WrongSide | Breach::NoAction => 4,
            Breach::ActsEarly | Breach::SpeedChanged => 2,
            Breach::TooSmall => 1,
        }
    }
}

/// One target's duty and how the plan stands to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Compliance {
    pub target_id: u32,
    pub encounter: Encounter,
    pub rule: Rule,
    /// Empty where the plan complies.
    pub breaches: Vec<Breach>,
}

impl Compliance {
    pub fn complies(&self) -> bool {
        self.breaches.is_empty()
    }
}

/// The breaches of a plan in all: how many, and their summed severity.
pub fn weight(compliance: &[Compliance]) -> (usize, u32) {
    let all = compliance.iter().flat_map(|c| &c.breaches);
    all.clone().fold((0, 0), |(n, s), b| (n + 1, s + b.severity()))
}

/// How a plan alters course, read from its rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alteration {
    /// When the heading first leaves the course by [`ONSET`], s.
    pub onset: Option<f64>,
    /// The side of the alteration: of the first departure readily apparent
    /// (Rule 8's least alteration, less [`ALTERATION_SLACK`]), or of the
    /// onset where none is. A small turn one way before a large one the
    /// other is not what another vessel sees as the alteration (Rule 8(b):
    /// no succession of small alterations).
    pub side: Option<Side>,
    /// The largest departure from the course, radians.
    pub largest: f64,
    /// Whether the plan's speed is changed ([`SPEED_CHANGE`]).
    pub speed_changed: bool,
    /// Whether it is reduced so ([`SPEED_CHANGE`]): Rule 8(e)'s slackening
    /// of speed, readily apparent (8(b)).
    pub slowed: bool,
}

impl Alteration {
    /// Read from `rows` flown at `speed`, an alteration of `apparent`
    /// (radians) readily apparent.
    pub fn of(problem: &Problem, rows: &[Sample], speed: f64, apparent: f64) -> Alteration {
        let mut a = Alteration { onset: None, side: None, largest: 0.0, speed_changed: false, slowed: false };
        let side = |d: f64| if d > 0.0 { Side::Starboard } else { Side::Port };
        let mut apparent_side = None;
        for s in rows {
            let d = wrap_pi(s.state.psi - problem.course);
            if a.onset.is_none() && d.abs() > ONSET {
                a.onset = Some(s.t);
                a.side = Some(side(d));
            }
            if apparent_side.is_none() && d.abs() >= apparent - ALTERATION_SLACK {
                apparent_side = Some(side(d));
            }
            a.largest = a.largest.max(d.abs());
        }
        a.side = apparent_side.or(a.side);
        let change = if problem.speed > 0.0 { speed / problem.speed - 1.0 } else { 0.0 };
        a.speed_changed = change.abs() >= SPEED_CHANGE - SPEED_CHANGE_SLACK;
        a.slowed = change <= -(SPEED_CHANGE - SPEED_CHANGE_SLACK);
        a
    }
}

/// Own ship's position at `t`: along the rows, then straight on at the
/// course and V0.
fn own_at(problem: &Problem, rows: &[Sample], t: f64) -> Vec2 {
    let Some(last) = rows.last() else { return problem.start.pos + problem.course_dir() * problem.speed * t };
    if t >= last.t {
        return last.state.pos + problem.course_dir() * problem.speed * (t - last.t);
    }
    let i = rows.partition_point(|r| r.t <= t).saturating_sub(1);
    let (a, b) = (rows[i], rows[(i + 1).min(rows.len() - 1)]);
    let f = if b.t > a.t { (t - a.t) / (b.t - a.t) } else { 0.0 };
    a.state.pos + (b.state.pos - a.state.pos) * f
}

/// Whether own ship first crosses the track of `target` ahead of it
/// (the target not yet at the crossing point); None where she does not
/// cross it, or the target has no way on (no track to cross).
pub fn crosses_ahead(problem: &Problem, rows: &[Sample], target: &Target) -> Option<bool> {
    let speed = target.vel.norm();
    if speed <= f64::EPSILON {
        return None;
    }
    let u = target.vel * (1.0 / speed);
    let side = |p: Vec2| u.cross(p - target.pos);
    let end = rows.last().map_or(0.0, |r| r.t) + CONTINUATION_S;
    let mut times: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let mut t = times.last().copied().unwrap_or(0.0);
    while t < end {
        t += CONTINUATION_STEP_S;
        times.push(t);
    }
    let mut prev = (times.first().copied()?, own_at(problem, rows, times[0]));
    for &t in &times[1..] {
        let p = own_at(problem, rows, t);
        let (a, b) = (side(prev.1), side(p));
        if a == 0.0 || a.signum() != b.signum() {
            let f = if a == b { 0.0 } else { a / (a - b) };
            let at = prev.0 + f * (t - prev.0);
            let crossing = prev.1 + (p - prev.1) * f;
            return Some((crossing - target.pos).dot(u) > speed * at);
        }
        prev = (t, p);
    }
    None
}

/// Each target with a duty, and whether the plan flown as `rows` at
/// `speed` honours it. Where duties meet a danger or each other
/// (docs/colregs.md, "Where duties meet"):
/// - a give-way vessel (Rules 13, 15) may keep out of the way by a
///   substantial reduction of speed (Rule 8(b), (e)) instead of an
///   alteration, provided she makes none to port (a first alteration to
///   port is still the wrong side) and passes astern of a crossing target;
///   a head-on vessel alters her course to starboard (Rule 14(a) names
///   the action): slowing alone is no action there;
/// - a stand-on vessel that keeps out of the way of another target
///   ([`Rules::keeps_out_of_the_way`]), or whose hold would bring a target
///   within its Dreq ([`super::rules::hold_breaks_dreq`]), acts when she
///   must: towards her stand-on targets only Rule 17(c) is left.
pub fn judge(problem: &Problem, rules: &Rules, rows: &[Sample], speed: f64) -> Vec<Compliance> {
    let alt = Alteration::of(problem, rows, speed, rules.settings.min_alteration);
    let keeps_out = rules.keeps_out_of_the_way();
    let hold_end = |c: &super::Classified| c.geometry.cpa.tcpa - super::rules::STAND_ON_HOLD_S;
    // When holding the course first comes within a Dreq, up to the last
    // hold's end: found once for every stand-on target.
    let last_hold =
        rules.duties.iter().flatten().filter(|c| c.duty.stands_on()).map(hold_end).reduce(f64::max);
    let unsafe_from = match last_hold {
        Some(until) if !keeps_out => super::rules::first_within_dreq(problem, until),
        _ => None,
    };
    let mut out = Vec::new();
    for (tg, c) in problem.targets.iter().zip(&rules.duties) {
        let Some(c) = c else { continue };
        let d = c.duty;
        let mut breaches = Vec::new();
        let wrong_side = alt.side.is_some_and(|s| !d.turn.allows(s));
        match d.act {
            Act::GiveWay | Act::Avoid => {
                let acted = match (d.act, d.rule) {
                    (Act::Avoid, _) => alt.onset.is_some() || alt.speed_changed,
                    (_, Rule::R14) => alt.onset.is_some(),
                    _ => alt.onset.is_some() || alt.slowed,
                };
                if !acted {
                    breaches.push(Breach::NoAction);
                }
                if wrong_side {
                    breaches.push(Breach::WrongSide);
                }
                if d.pass_astern && crosses_ahead(problem, rows, tg) == Some(true) {
                    breaches.push(Breach::CrossesAhead);
                }
                if alt.onset.is_some()
                    && alt.largest < d.min_alteration - ALTERATION_SLACK
                    && !alt.speed_changed
                {
                    breaches.push(Breach::TooSmall);
                }
            }
            Act::StandOn => {
                let until = hold_end(c);
                let must_act = keeps_out || unsafe_from.is_some_and(|t| t <= until);
                if !must_act && alt.onset.is_some_and(|t| t < until - HOLD_SLACK_S) {
                    breaches.push(Breach::ActsEarly);
                }
                if !must_act && alt.speed_changed {
                    breaches.push(Breach::SpeedChanged);
                }
                if wrong_side {
                    breaches.push(Breach::WrongSide);
                }
            }
        }
        out.push(Compliance { target_id: c.target_id, encounter: c.encounter, rule: d.rule, breaches });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ShipState;

    /// Rows at 1 s of straight legs at `speed`, each `(seconds, heading
    /// off the course in degrees)`, turned at once.
    fn legs(speed: f64, legs: &[(usize, f64)]) -> Vec<Sample> {
        let (mut t, mut pos, mut rows) = (0.0, Vec2::ZERO, Vec::new());
        for &(dur, deg) in legs {
            let psi = deg.to_radians().rem_euclid(2.0 * PI);
            for _ in 0..dur {
                rows.push(Sample { t, state: ShipState { pos, psi, r: 0.0 }, rudder: 0.0 });
                pos += Vec2::velocity(speed, psi);
                t += 1.0;
            }
        }
        rows.push(Sample { t, state: ShipState { pos, psi: 0.0, r: 0.0 }, rudder: 0.0 });
        rows
    }

    fn problem(course_deg: f64) -> Problem {
        super::super::rules::meeting_ahead(course_deg)
    }

    fn breaches(p: &Problem, rows: &[Sample], speed: f64) -> Vec<Breach> {
        judge(p, p.rules.as_ref().unwrap(), rows, speed)[0].breaches.clone()
    }

    #[test]
    fn give_way_starboard_astern_and_large_enough() {
        let p = problem(270.0);
        assert_eq!(p.rules.as_ref().unwrap().duties[0].unwrap().duty.rule, Rule::R15);
        // Hard to starboard early and back: astern of it, complies.
        assert_eq!(breaches(&p, &legs(6.0, &[(60, 0.0), (900, 80.0), (900, 0.0)]), 6.0), vec![]);
        // To port and on ahead of it: wrong side, crosses its bow.
        let b = breaches(&p, &legs(6.0, &[(60, 0.0), (600, -60.0), (600, 0.0)]), 6.0);
        assert_eq!(b, vec![Breach::WrongSide, Breach::CrossesAhead]);
        // 20 deg only: Rule 8; at 3/4 speed the same turn is apparent.
        let small = legs(6.0, &[(60, 0.0), (300, 20.0), (300, 0.0)]);
        assert!(breaches(&p, &small, 6.0).contains(&Breach::TooSmall));
        assert!(!breaches(&p, &small, 4.5).contains(&Breach::TooSmall));
        // Holding on: no action.
        assert!(breaches(&p, &legs(6.0, &[(1200, 0.0)]), 6.0).contains(&Breach::NoAction));
        assert_eq!(Breach::TooSmall.rule(Rule::R15), "R8");
        let w = weight(&judge(&p, p.rules.as_ref().unwrap(), &legs(6.0, &[(60, 0.0), (600, -60.0)]), 6.0));
        assert_eq!(w.0, 2);
    }

    #[test]
    fn stand_on_holds_then_not_to_port() {
        let p = problem(90.0);
        assert!(p.rules.as_ref().unwrap().duties[0].unwrap().duty.stands_on());
        // Acting at once: early.
        let b = breaches(&p, &legs(6.0, &[(60, 0.0), (600, 60.0), (600, 0.0)]), 6.0);
        assert_eq!(b, vec![Breach::ActsEarly]);
        // Holding 13 min (the CPA at 25), then to starboard: complies.
        assert_eq!(breaches(&p, &legs(6.0, &[(780, 0.0), (600, 60.0), (600, 0.0)]), 6.0), vec![]);
        // Then to port: Rule 17(c).
        let b = breaches(&p, &legs(6.0, &[(780, 0.0), (600, -60.0), (600, 0.0)]), 6.0);
        assert_eq!(b, vec![Breach::WrongSide]);
        // Slowing by half: not keeping her speed.
        assert_eq!(breaches(&p, &legs(3.0, &[(1200, 0.0)]), 3.0), vec![Breach::SpeedChanged]);
    }

    /// `problem(course)` with more targets, the duties classified again.
    fn with_targets(course_deg: f64, more: &[Target]) -> Problem {
        let mut p = problem(course_deg);
        p.targets.extend_from_slice(more);
        let own = super::super::OwnShip { pos: Vec2::ZERO, course: 0.0, speed: p.speed };
        p.rules = Some(Rules::classified(&own, &p.targets, super::super::Settings::default()));
        p
    }

    #[test]
    fn a_give_way_vessel_may_slow_instead_but_not_turn_to_port() {
        let p = problem(270.0);
        // Three quarters of her speed, no alteration: the crosser passes
        // ahead, she astern of it: complies (Rule 8(e)).
        assert_eq!(breaches(&p, &legs(4.5, &[(2400, 0.0)]), 4.5), vec![]);
        // Short of the quarter by more than the slack: no action.
        assert_eq!(breaches(&p, &legs(4.6, &[(2400, 0.0)]), 4.6), vec![Breach::NoAction]);
        // Slowed, and the first alteration to port: still the wrong side.
        let port = legs(4.5, &[(60, 0.0), (300, -40.0), (1200, 0.0)]);
        assert!(breaches(&p, &port, 4.5).contains(&Breach::WrongSide));
        // A blip to starboard before a large turn to port: the port turn
        // is the alteration another vessel sees (Rule 8(b)).
        let blip = legs(6.0, &[(60, 0.0), (20, 5.0), (600, -60.0), (600, 0.0)]);
        assert!(breaches(&p, &blip, 6.0).contains(&Breach::WrongSide));
        // Slowed, and on to starboard: complies as the turn alone does.
        assert_eq!(breaches(&p, &legs(4.5, &[(60, 0.0), (600, 60.0), (1200, 0.0)]), 4.5), vec![]);
        // Head-on, Rule 14(a) names an alteration to starboard: slowing
        // alone is no action.
        let h = problem(180.0);
        assert_eq!(breaches(&h, &legs(3.0, &[(2400, 0.0)]), 3.0), vec![Breach::NoAction]);
    }

    #[test]
    fn a_stand_on_vessel_that_gives_way_to_another_may_act_at_once() {
        // Stand-on to the crosser from port (course 090), give-way to one
        // from starboard meeting her 1 km further on.
        let vel = Vec2::velocity(6.0, 270f64.to_radians());
        let give_way = Target { id: 2, pos: Vec2::new(0.0, 10000.0) - vel * 1650.0, vel, course: 1.5 * PI };
        let p = with_targets(90.0, &[give_way]);
        let d = p.rules.as_ref().unwrap();
        assert!(d.duties[0].unwrap().duty.stands_on() && d.duties[1].unwrap().duty.rule == Rule::R15);
        assert!(d.keeps_out_of_the_way());
        let at_once = legs(6.0, &[(60, 0.0), (900, 60.0), (900, 0.0)]);
        let j = judge(&p, d, &at_once, 6.0);
        assert_eq!(j[0].breaches, vec![], "{j:?}");
        // Toward the stand-on target Rule 17(c) is left: not to port.
        let port = legs(6.0, &[(60, 0.0), (900, -60.0), (900, 0.0)]);
        assert!(judge(&p, d, &port, 6.0)[0].breaches.contains(&Breach::WrongSide));
        // Alone with the stand-on target, the same turn acts early.
        assert_eq!(breaches(&problem(90.0), &at_once, 6.0), vec![Breach::ActsEarly]);
    }

    #[test]
    fn a_stand_on_vessel_may_act_early_where_holding_comes_within_dreq() {
        // A second stand-on vessel, lying stopped on the port bow, which the
        // held course passes `off` m abeam at 400 s: before the first
        // target's hold ends at 780 s.
        let stopped = |off: f64| Target { id: 2, pos: Vec2::new(-off, 2400.0), vel: Vec2::ZERO, course: PI };
        let early = legs(6.0, &[(60, 0.0), (900, 60.0), (900, 0.0)]);
        // 1852 m less the 0.5 % tolerance is 1842.7 m.
        for (off, excused) in [(1842.0, true), (1843.5, false)] {
            let p = with_targets(90.0, &[stopped(off)]);
            let d = p.rules.as_ref().unwrap();
            assert!(d.duties[1].is_some_and(|c| c.duty.stands_on()), "{off}: {:?}", d.duties[1]);
            assert!(!d.keeps_out_of_the_way());
            assert_eq!(super::super::rules::hold_breaks_dreq(&p, 780.0), excused, "{off}");
            let want = if excused { vec![] } else { vec![Breach::ActsEarly] };
            assert_eq!(judge(&p, d, &early, 6.0)[0].breaches, want, "{off}");
        }
        // Where the target is passed is the hold's edge in time: 1000 m
        // abeam, within Dreq from 143 s.
        let p = with_targets(90.0, &[stopped(1000.0)]);
        assert!(!super::super::rules::hold_breaks_dreq(&p, 141.0));
        assert!(super::super::rules::hold_breaks_dreq(&p, 144.0));
    }
}
