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
    /// The side it leaves to.
    pub side: Option<Side>,
    /// The largest departure from the course, radians.
    pub largest: f64,
    /// Whether the plan's speed is changed ([`SPEED_CHANGE`]).
    pub speed_changed: bool,
}

impl Alteration {
    pub fn of(problem: &Problem, rows: &[Sample], speed: f64) -> Alteration {
        let mut a = Alteration { onset: None, side: None, largest: 0.0, speed_changed: false };
        for s in rows {
            let d = wrap_pi(s.state.psi - problem.course);
            if a.onset.is_none() && d.abs() > ONSET {
                a.onset = Some(s.t);
                a.side = Some(if d > 0.0 { Side::Starboard } else { Side::Port });
            }
            a.largest = a.largest.max(d.abs());
        }
        a.speed_changed = problem.speed > 0.0 && (speed / problem.speed - 1.0).abs() >= SPEED_CHANGE;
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
/// `speed` honours it.
pub fn judge(problem: &Problem, rules: &Rules, rows: &[Sample], speed: f64) -> Vec<Compliance> {
    let alt = Alteration::of(problem, rows, speed);
    let mut out = Vec::new();
    for (tg, c) in problem.targets.iter().zip(&rules.duties) {
        let Some(c) = c else { continue };
        let d = c.duty;
        let mut breaches = Vec::new();
        let wrong_side = alt.side.is_some_and(|s| !d.turn.allows(s));
        match d.act {
            Act::GiveWay | Act::Avoid => {
                if alt.onset.is_none() && !alt.speed_changed {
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
                let until = c.geometry.cpa.tcpa - super::rules::STAND_ON_HOLD_S - HOLD_SLACK_S;
                if alt.onset.is_some_and(|t| t < until) {
                    breaches.push(Breach::ActsEarly);
                }
                if alt.speed_changed {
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
}
