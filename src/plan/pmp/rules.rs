//! The COLREGs duties inside the search: as bounds on the manoeuvre's
//! unknowns, so that every solve of the search honours them ([`Limits`]):
//! the first alteration to the side the duties ask and at least Rule 8's
//! size, and the stand-on vessel's initial hold on her course until she may
//! act. The pass astern of a crossing give-way target is judged on the
//! flown plan (`plan::colregs::judge`), with every other duty.
//!
//! Ds comes first: where the duties as bounds leave no plan that keeps
//! every distance, the search runs again with fewer of them
//! ([`Limits::tried`]): the stand-on vessel acting at once, the side
//! alone, then no bound at all. The plan is
//! the one that keeps every distance (or, where none does, falls least
//! short), then holds the side own ship has taken, then breaks the fewest
//! and least severe duties, then loses the least path
//! (`rank::ranks_first_by_the_rules`).
//!
//! Under a deadline the duties' bounds are still searched first: the plan
//! without them is searched after the time has run out only where no plan
//! so far keeps every distance. The side own ship has taken (the plan in
//! force's, where the duties allow it) is held cycle to cycle while a plan
//! on it keeps every distance ([`side_held`]).
//!
//! A give-way vessel may keep out of the way by slowing (Rule 8(e)): where
//! the best plan at full speed keeps every distance but turns the wrong
//! way for a crossing target, crosses ahead of it or alters too little,
//! and the plan's speed is carried out (`colregs::Settings::slowing`), the
//! speed-change branch is searched with the duties' side
//! ([`Limits::slower`], `speed.rs`), ranked as the rest.

use super::manoeuvre::{HOLD_UNIT, Layout};
use super::rank::{self, SideHeld};
use super::shooting::MAX_ALTERATION;
use super::{Pmp, Search};
use crate::plan::colregs::Rule;
use crate::plan::colregs::Side;
use crate::plan::colregs::judge::{Breach, SPEED_CHANGE, SPEED_CHANGE_SLACK};
use crate::plan::colregs::rules::Rules;
use crate::plan::{Deadline, Plan, Problem};

/// The least first alteration of a plan held to a side without Rule 8's
/// size, radians: enough that the turn shows its side (a few times the
/// judge's onset), where a larger one leaves a distance short.
const SIDE_SHOWN: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Wider least first alterations tried where the plan must pass astern
/// of a crossing target, radians: 60 and 90 deg, the wide turns that run
/// own ship along or behind a crosser's track.
const WIDE_ALTERATIONS: [f64; 2] = [60.0 * std::f64::consts::PI / 180.0, 90.0 * std::f64::consts::PI / 180.0];

/// The duties as bounds on a layout's unknowns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Limits {
    /// The first alteration's sign: +1 starboard, -1 port, None either.
    side: Option<f64>,
    /// Its least size, radians (with a side).
    min_alteration: f64,
    /// The least initial hold, in hold units.
    hold: f64,
    /// Whether only the speeds slower by Rule 8's [`SPEED_CHANGE`] are
    /// searched (the give-way vessel slowing: `Search::slower_for_the_rules`).
    pub(super) slower: bool,
}

impl Limits {
    /// The bounds the search tries for `rules`, most duties first: the
    /// side, Rule 8's size and the stand-on hold; then without the hold
    /// (the stand-on vessel acting at once); then the side alone; then
    /// none (None: the plan PROBLEM.md asks, judged against the duties).
    /// Where the duties leave the side free, each side in turn, the side
    /// `held` (+1 starboard, -1 port) first.
    pub(super) fn tried(problem: &Problem, rules: &Rules, held: Option<f64>) -> Vec<Option<Limits>> {
        let sides: &[f64] = match rules.first_turn() {
            Some(Side::Starboard) => &[1.0],
            Some(Side::Port) => &[-1.0],
            None if rules.sides_conflict() => &[],
            None if held.is_some_and(|s| s < 0.0) => &[-1.0, 1.0],
            None => &[1.0, -1.0],
        };
        let hold = rules.hold_asked(problem) / HOLD_UNIT;
        let m = rules.settings.min_alteration.clamp(SIDE_SHOWN, MAX_ALTERATION);
        let mut out = Vec::new();
        let mut push = |min_alteration: f64, hold: f64| {
            for &s in sides {
                let l = Some(Limits { side: Some(s), min_alteration, hold, slower: false });
                if !out.contains(&l) {
                    out.push(l);
                }
            }
        };
        push(m, hold);
        // Passing astern of a crossing target may take a wider turn than
        // the least the path asks (the search's own basin crosses ahead).
        if rules.duties.iter().flatten().any(|c| c.duty.pass_astern) {
            for wide in WIDE_ALTERATIONS {
                push(wide.max(m), hold);
            }
        }
        push(m, 0.0);
        push(SIDE_SHOWN, 0.0);
        out.push(None);
        out
    }

    /// The bounds of the speed-change branch for `rules`: slower by Rule 8's
    /// quarter at least, so the slowing is itself the readily apparent
    /// action (a first alteration then only shows its side); the duties'
    /// side and hold as in [`Self::tried`]'s first. None where the duties
    /// ask no side, or both.
    pub(super) fn slower(problem: &Problem, rules: &Rules) -> Option<Limits> {
        let side = match rules.first_turn()? {
            Side::Starboard => 1.0,
            Side::Port => -1.0,
        };
        let hold = rules.hold_asked(problem) / HOLD_UNIT;
        Some(Limits { side: Some(side), min_alteration: SIDE_SHOWN, hold, slower: true })
    }

    /// Whether `factor` of V0 is slow enough for the speed-change branch.
    pub(super) fn slow_enough(factor: f64) -> bool {
        factor <= 1.0 - SPEED_CHANGE + SPEED_CHANGE_SLACK
    }

    /// The bounds on `layout`'s unknowns: (index, lower, upper).
    pub(super) fn of_layout(&self, layout: &Layout) -> Vec<(usize, f64, f64)> {
        let mut out = Vec::new();
        if layout.legs > 0
            && let Some(s) = self.side
        {
            let i = layout.alteration_index(0);
            out.push(if s > 0.0 {
                (i, self.min_alteration, MAX_ALTERATION)
            } else {
                (i, -MAX_ALTERATION, -self.min_alteration)
            });
        }
        if self.hold > 0.0
            && let Some(i) = layout.initial_hold_index()
        {
            out.push((i, self.hold, f64::INFINITY));
        }
        out
    }

    /// The sides a first alteration is seeded on.
    fn sides(&self) -> &'static [f64] {
        match self.side {
            Some(s) if s > 0.0 => &[1.0],
            Some(_) => &[-1.0],
            None => &[1.0, -1.0],
        }
    }
}

impl Search<'_> {
    /// The sides the stages seed a first alteration on: both, or the one
    /// the duties ask.
    pub(super) fn sides(&self) -> &'static [f64] {
        self.limits.as_ref().map_or(&[1.0, -1.0], Limits::sides)
    }
}

/// The side own ship holds for her duties: the plan in force's (`warm`,
/// its largest departure from the course, where beyond
/// [`rank::SIDE_REVERSED`]), where the duties allow that side; None
/// without a plan in force or a departure. The one place the side's
/// hysteresis is decided: the ranking reads it
/// (`rank::ranks_first_by_the_rules`), and [`Limits::tried`] searches it
/// first where the duties leave the side free.
pub(super) fn side_held(warm: Option<&super::Warm>, problem: &Problem, rules: &Rules) -> Option<SideHeld> {
    let w = warm?;
    let alterations = (0..w.layout.legs).map(|k| w.z[w.layout.alteration_index(k)]);
    let largest =
        alterations.chain([w.hold_heading]).fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a });
    if largest.abs() <= rank::SIDE_REVERSED {
        return None;
    }
    let side = if largest > 0.0 { Side::Starboard } else { Side::Port };
    let allowed = rules.first_turn().is_none_or(|s| s == side) && !rules.sides_conflict();
    allowed.then_some(SideHeld { course: problem.course, sign: largest.signum() })
}

/// Whether some target is beyond escape at every speed the search tries:
/// the best manoeuvre against it alone falls short of its Dreq by more than
/// PROBLEM.md's tolerance, so no plan keeps every distance.
fn beyond_escape(problem: &Problem, settings: &super::Settings) -> bool {
    let mut search = Search::of(problem, settings);
    let v0 = problem.speed;
    let tolerance = search.feasibility;
    let mut speeds = std::iter::once(1.0).chain(settings.speed_factors.iter().copied().filter(|&f| f < 1.0));
    // (Asked every cycle: the first speed that escapes every target ends it.)
    speeds.all(|f| rank::lead(&search.escape_bounds(v0 * f)) > tolerance)
}

impl Pmp {
    /// The plan of `problem` held to `rules`: the search with the duties as
    /// bounds, again with fewer of them while its plan leaves a distance
    /// short, breaks a duty or reverses the side held, and the best by
    /// `rank::ranks_first_by_the_rules`. Once `deadline` has passed no
    /// further search starts, but for the one without bounds where no plan
    /// so far keeps every distance (Ds before the rules). The warm start
    /// kept is the chosen plan's.
    pub(super) fn plan_by_the_rules(
        &mut self,
        problem: &Problem,
        rules: &Rules,
        deadline: Deadline<'_>,
    ) -> Plan {
        // Ds is never traded for a rule: where a target is beyond escape no
        // plan keeps every distance, and the duties' bounds only narrow the
        // search for the least shortfall (Rule 2(b)). The plan is the one
        // without them, its duties judged.
        if beyond_escape(problem, &self.settings) {
            return self.plan_searched(problem, deadline, None);
        }
        let before = self.warm.clone();
        let held = side_held(before.as_ref(), problem, rules);
        let ranks_before = |a: &Plan, b: &Plan| rank::ranks_first_by_the_rules(a, b, held);
        let mut chosen: Option<(Plan, Option<super::Warm>)> = None;
        for limits in Limits::tried(problem, rules, held.map(|h| h.sign)) {
            if let Some((c, _)) = &chosen
                && deadline.passed()
                && (c.feasible || limits.is_some())
            {
                continue;
            }
            // A wider turn only where the plan so far crosses ahead.
            let wide = limits.is_some_and(|l| l.min_alteration > rules.settings.min_alteration);
            let crosses = |p: &Plan| p.colregs.iter().any(|c| c.breaches.contains(&Breach::CrossesAhead));
            if wide && !chosen.as_ref().is_some_and(|(p, _)| crosses(p)) {
                continue;
            }
            self.warm = before.clone();
            let plan = self.plan_searched(problem, deadline, limits);
            let warm = self.warm.take();
            let done = plan.feasible
                && plan.colregs.iter().all(|c| c.complies())
                && !held.is_some_and(|h| h.reversed_by(&plan));
            if chosen.as_ref().is_none_or(|(c, _)| ranks_before(&plan, c)) {
                chosen = Some((plan, warm));
            }
            if done {
                break;
            }
        }
        // The give-way vessel slowing instead (Rule 8(e)), where the plan
        // chosen keeps every distance but turns the wrong way for a
        // crossing target or crosses ahead of it, or alters too little
        // (a speed change is apparent too): ranked as the rest.
        let slowing_may_help = |p: &Plan| {
            p.feasible
                && p.colregs.iter().any(|c| {
                    c.breaches.iter().any(|b| match b {
                        Breach::WrongSide | Breach::CrossesAhead => c.rule == Rule::R15,
                        Breach::TooSmall => true,
                        _ => false,
                    })
                })
        };
        if let Some((plan, _)) = &chosen
            && rules.settings.slowing
            && slowing_may_help(plan)
            && !deadline.passed()
            && let Some(limits) = Limits::slower(problem, rules)
        {
            self.warm = before.clone();
            let slower = self.plan_searched(problem, deadline, Some(limits));
            let warm = self.warm.take();
            if chosen.as_ref().is_none_or(|(c, _)| ranks_before(&slower, c)) {
                chosen = Some((slower, warm));
            }
        }
        match chosen {
            Some((plan, warm)) => {
                self.warm = warm;
                plan
            }
            None => self.plan_searched(problem, deadline, None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::model::Target;
    use crate::plan::colregs::{OwnShip, Settings};
    use crate::plan::{Planner, ROW_STEP_S};

    fn problem(course_deg: f64) -> Problem {
        crate::plan::colregs::rules::meeting_ahead(course_deg)
    }

    #[test]
    fn the_bounds_are_of_the_first_alteration_and_the_initial_hold() {
        let layout = Layout::legs(true, 2);
        let min = Settings::default().min_alteration;
        let p = problem(270.0);
        let give_way = Limits::tried(&p, p.rules.as_ref().unwrap(), None);
        assert_eq!(give_way.len(), 5, "{give_way:?}");
        assert_eq!(give_way[0].unwrap().of_layout(&layout), vec![(1, min, MAX_ALTERATION)]);
        assert_eq!(give_way[0].unwrap().sides(), &[1.0]);
        // Wider turns to pass astern, then the side alone, then none.
        assert_eq!(give_way[2].unwrap().of_layout(&layout), vec![(1, WIDE_ALTERATIONS[1], MAX_ALTERATION)]);
        assert_eq!(give_way[3].unwrap().of_layout(&layout), vec![(1, SIDE_SHOWN, MAX_ALTERATION)]);
        assert_eq!(give_way[4], None);
        // Stand-on: the hold first, then acting at once.
        let p = problem(90.0);
        let stand_on = Limits::tried(&p, p.rules.as_ref().unwrap(), None);
        let hold = (1500.0 - crate::plan::colregs::rules::STAND_ON_HOLD_S) / HOLD_UNIT;
        assert_eq!(stand_on.len(), 4, "{stand_on:?}");
        assert!(stand_on[0].unwrap().of_layout(&layout).contains(&(0, hold, f64::INFINITY)));
        assert!(stand_on[1].unwrap().of_layout(&layout).iter().all(|b| b.0 != 0));
        // No unknowns, no bounds.
        assert!(stand_on[0].unwrap().of_layout(&Layout::legs(false, 0)).is_empty());
        // Overtaking: either side, each tried.
        let mut p = problem(0.0);
        p.targets[0] = Target::new(1, Vec2::new(0.0, 3000.0), 2.5, 0.0);
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: p.speed };
        let r = Rules::classified(&own, &p.targets, Settings::default());
        let overtaking = Limits::tried(&p, &r, None);
        assert_eq!(overtaking[0].unwrap().of_layout(&layout), vec![(1, min, MAX_ALTERATION)]);
        assert_eq!(overtaking[1].unwrap().of_layout(&layout), vec![(1, -MAX_ALTERATION, -min)]);
        // The side held to port: port first; the same bounds in all.
        let held = Limits::tried(&p, &r, Some(-1.0));
        assert_eq!(held[0].unwrap().of_layout(&layout), vec![(1, -MAX_ALTERATION, -min)]);
        assert_eq!(held[1].unwrap().of_layout(&layout), vec![(1, min, MAX_ALTERATION)]);
        assert_eq!(held.len(), overtaking.len());
        assert!(overtaking.iter().all(|l| held.contains(l)));
    }

    /// The search held to the duties: the give-way plan turns to starboard
    /// by Rule 8's 30 deg at least and passes astern; the stand-on plan
    /// holds her course to 12 min before the CPA, then turns to starboard.
    /// Every distance kept, each complies.
    #[test]
    fn the_plans_honour_the_duties_and_keep_every_distance() {
        for course in [270.0, 90.0, 180.0] {
            let p = problem(course);
            let plan = Pmp::default().plan(&p);
            assert!(plan.feasible, "course {course}: {:?}", plan.passings);
            assert_eq!(plan.colregs.len(), 1);
            assert!(plan.colregs[0].complies(), "course {course}: {:?}", plan.colregs);
            let first = plan.rows.iter().find(|s| s.rudder != 0.0).expect("a manoeuvre");
            assert!(first.rudder > 0.0, "course {course}: first rudder {}", first.rudder);
            if course == 90.0 {
                assert!(first.t >= 1500.0 - 720.0 - ROW_STEP_S, "acts at {} s", first.t);
            }
        }
    }

    #[test]
    fn a_safe_plan_ranks_before_any_that_complies() {
        let ranks_before = |a: &Plan, b: &Plan| rank::ranks_first_by_the_rules(a, b, None);
        let p = problem(270.0);
        let mut safe = Pmp::default().plan(&p);
        let mut short = safe.clone();
        short.feasible = false;
        assert!(ranks_before(&safe, &short) && !ranks_before(&short, &safe));
        // Both safe: the breach decides, before path loss.
        short.feasible = true;
        short.path_loss = safe.path_loss - 100.0;
        short.colregs[0].breaches.push(crate::plan::colregs::judge::Breach::TooSmall);
        assert!(ranks_before(&safe, &short));
        safe.colregs[0].breaches.push(crate::plan::colregs::judge::Breach::CrossesAhead);
        assert!(ranks_before(&short, &safe));
    }

    /// The side held: of two plans that keep every distance, the one that
    /// heads to port of the course while starboard is held ranks after,
    /// however little path it loses and whatever its duties; a plan short
    /// of a distance still ranks after both (Ds is not traded for the side).
    #[test]
    fn a_plan_that_reverses_the_side_held_ranks_after_one_that_keeps_it() {
        let p = problem(270.0);
        let starboard = Pmp::default().plan(&p);
        assert!(starboard.feasible && starboard.colregs[0].complies(), "{:?}", starboard.colregs);
        let held = SideHeld { course: p.course, sign: 1.0 };
        assert!(!held.reversed_by(&starboard));
        let mut port = starboard.clone();
        for s in &mut port.rows {
            s.state.psi = 2.0 * p.course - s.state.psi;
        }
        port.path_loss = starboard.path_loss - 500.0;
        assert!(held.reversed_by(&port));
        let mut keeps = starboard.clone();
        keeps.colregs[0].breaches.push(Breach::TooSmall);
        let by = |a: &Plan, b: &Plan, h| rank::ranks_first_by_the_rules(a, b, h);
        assert!(by(&keeps, &port, Some(held)) && !by(&port, &keeps, Some(held)));
        // Without a side held, the duties and then the path loss decide.
        assert!(by(&port, &keeps, None));
        let mut short = starboard.clone();
        short.feasible = false;
        assert!(by(&port, &short, Some(held)));
        // Held to port, the starboard plan is the reversal.
        let to_port = SideHeld { sign: -1.0, ..held };
        assert!(to_port.reversed_by(&starboard) && !to_port.reversed_by(&port));
    }

    /// Overtaking a slow target dead ahead (Rule 13: either side): a cold
    /// plan takes starboard, the side searched first. With a plan in
    /// force on the port side (the warm start: here the plan without the
    /// rules of the same target a little to starboard of the track), the
    /// side is held: port, every distance kept, complying. A stale side
    /// the duties forbid is not held: a give-way vessel alters to
    /// starboard whatever the plan in force.
    #[test]
    fn the_side_taken_is_held_while_it_keeps_every_distance() {
        let mut p = problem(0.0);
        p.targets[0] = Target::new(1, Vec2::new(0.0, 3000.0), 2.5, 0.0);
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: p.speed };
        p.rules = Some(Rules::classified(&own, &p.targets, Settings::default()));
        let side = |plan: &Plan| {
            let off = plan.rows.iter().map(|s| crate::units::wrap_pi(s.state.psi - p.course));
            off.fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a }).signum()
        };
        let cold = Pmp::default().plan(&p);
        assert!(cold.feasible && cold.colregs[0].complies() && side(&cold) > 0.0, "{:?}", cold.colregs);
        let mut in_force = Pmp::default();
        let mut to_starboard = Problem { rules: None, ..p.clone() };
        to_starboard.targets[0].pos.east = 300.0;
        let first = in_force.plan(&to_starboard);
        assert!(first.feasible && side(&first) < 0.0, "the plan in force is not to port: no test");
        let mut held = in_force.clone();
        let plan = held.plan(&p);
        assert!(plan.feasible && plan.colregs[0].complies(), "{:?}", plan.colregs);
        assert!(side(&plan) < 0.0, "the side in force reversed");
        // Give way to a crosser from starboard: starboard, port in force.
        let crossing = problem(270.0);
        let plan = in_force.plan(&crossing);
        assert!(plan.feasible && plan.colregs[0].complies(), "{:?}", plan.colregs);
        assert!(side(&plan) > 0.0);
    }

    /// Boxed in to starboard (a vessel on her course and speed 1.15 nm on
    /// her starboard beam: no risk, but any turn to starboard closes it
    /// inside Ds), the give-way vessel keeps out of the way of a crosser
    /// from starboard by slowing (Rule 8(e)) and passes astern of it, where
    /// her settings let her.
    #[test]
    fn a_give_way_vessel_boxed_in_to_starboard_slows_instead() {
        let mut p = problem(270.0);
        p.targets.push(Target {
            id: 2,
            pos: Vec2::new(2130.0, 0.0),
            vel: Vec2::velocity(p.speed, 0.0),
            course: 0.0,
        });
        let own = OwnShip { pos: Vec2::ZERO, course: 0.0, speed: p.speed };
        let settings = Settings { slowing: true, ..Settings::default() };
        let r = Rules::classified(&own, &p.targets, settings);
        assert!(r.duties[0].is_some() && r.duties[1].is_none(), "{r:?}");
        p.rules = Some(r.clone());
        // Not asked to (the daemon's settings): she keeps her speed.
        let kept = Pmp::default()
            .plan(&Problem { rules: Some(Rules { settings: Settings::default(), ..r }), ..p.clone() });
        assert_eq!(kept.speed, p.speed);
        let plan = Pmp::default().plan(&p);
        assert!(plan.feasible, "{:?}", plan.passings);
        assert!(plan.speed <= (1.0 - SPEED_CHANGE) * p.speed + 1e-9, "speed {}", plan.speed);
        assert!(plan.colregs.iter().all(|c| c.complies()), "{:?}", plan.colregs);
    }

    /// j = 34, where target 13 is beyond escape: no bound of the duties is
    /// searched, and the plan held to the rules is the plan without them,
    /// its duties judged. j = 2, where every distance can be kept, is not.
    #[test]
    fn beyond_escape_the_plan_is_searched_without_the_duties_bounds() {
        let load = |name: &str| Problem::from_scenario(&crate::scenario::Scenario::shipped(name));
        let settings = super::super::Settings::default();
        assert!(!beyond_escape(&load("lisowski2024-j2"), &settings));
        let mut p = load("lisowski2024-j34");
        assert!(beyond_escape(&p, &settings));
        let without = Pmp::default().plan(&p);
        let own = OwnShip { pos: p.start.pos, course: p.course, speed: p.speed };
        p.rules = Some(Rules::classified(&own, &p.targets, Settings::default()));
        let held = Pmp::default().plan(&p);
        assert!(!held.colregs.is_empty());
        assert_eq!(held.rows.len(), without.rows.len());
        assert!(held.rows.iter().zip(&without.rows).all(|(a, b)| a.state.pos == b.state.pos));
        assert_eq!(held.smallest_margin(), without.smallest_margin());
    }
}
