//! The maximum-principle planner as an anytime search: cut short by its
//! caller's deadline at any point, it still answers with a plan the
//! independent check (`common::verify`) accepts, no worse than holding the
//! course; with a deadline that never passes it plans exactly as without
//! one; and a plan cut short is searched again the next cycle. Held to the
//! COLREGs, a plan cut short anywhere still keeps the duties the uncut
//! plan keeps, as the independent checker of tests/colregs_check judges.

mod colregs_check;
mod common;

use pontus::plan::deadline::AfterPolls;
use pontus::plan::pmp::Pmp;
use pontus::plan::{Deadline, HoldCourse, Plan, Planner, Problem};

fn paper(j: u32) -> Problem {
    let dir = env!("CARGO_MANIFEST_DIR");
    let path = format!("{dir}/fixtures/scenarios/lisowski2024-j{j}.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Problem::from_scenario(&pontus::scenario::Scenario::from_toml(&text).unwrap())
}

/// Seeded random situation 2014: 19 targets, a crowd whose cold plan takes
/// the search's every phase.
fn crowd() -> Problem {
    Problem::from_scenario(&common::random_scenario(2014, 19))
}

/// The largest shortfall below Dreq of holding the course, metres.
fn held_shortfall(p: &Problem) -> f64 {
    common::verify(p, &HoldCourse.plan(p)).worst_shortfall
}

/// `p` planned with a deadline that passes after `polls` checks, and
/// whether it passed.
fn cut_short_after(p: &Problem, polls: usize) -> (Plan, bool) {
    let left = AfterPolls::new(polls);
    let check = || left.passed();
    let plan = Pmp::default().plan_within(p, Deadline::new(&check));
    (plan, left.ran_out())
}

/// Asserts that `plan`, cut short, is verified, says so, and falls no
/// shorter than holding the course.
fn assert_a_plan_cut_short(p: &Problem, plan: &Plan, name: &str) -> common::Checked {
    let c = common::verify(p, plan);
    assert_eq!(
        plan.diagnostics.json().get("cut_short_by_deadline"),
        Some(&serde_json::json!(true)),
        "{name}"
    );
    let held = held_shortfall(p);
    assert!(
        c.worst_shortfall <= held.max(0.0) + 1e-6,
        "{name}: {:.1} m short where holding the course is {held:.1} m short",
        c.worst_shortfall
    );
    c
}

/// The plans of `p` cut short after each count of `polls` (rising) rank
/// no worse the later the deadline: the largest shortfall first (to
/// PROBLEM.md's tolerance), then the path loss; and the last ranks with
/// the uncut plan. Returns the checks, in order.
fn assert_more_time_is_never_worse(p: &Problem, polls: &[usize], name: &str) -> Vec<common::Checked> {
    let tol = 0.005 * p.safe_distance;
    let uncut = common::verify(p, &Pmp::default().plan(p));
    let mut checks: Vec<common::Checked> = Vec::new();
    for &n in polls {
        let (plan, passed) = cut_short_after(p, n);
        let c = if passed { assert_a_plan_cut_short(p, &plan, name) } else { common::verify(p, &plan) };
        eprintln!("{name}, {n} polls: {:.1} m short, {:.0} m path loss", c.worst_shortfall, c.path_loss);
        if let Some(before) = checks.last() {
            let (a, b) = (before.worst_shortfall.max(0.0), c.worst_shortfall.max(0.0));
            assert!(b <= a + tol, "{name}: {n} polls {b:.1} m short, fewer {a:.1} m");
            assert!(b < a - tol || c.path_loss <= before.path_loss + 1.0, "{name}: {n} polls lose more path");
        }
        checks.push(c);
    }
    let last = checks.last().map_or(f64::INFINITY, |c| c.worst_shortfall.max(0.0));
    assert!(last <= uncut.worst_shortfall.max(0.0) + tol, "{name}: {last:.1} m short at the most polls");
    checks
}

#[test]
fn a_deadline_already_passed_still_gives_a_verified_manoeuvre_on_j34() {
    let p = paper(34);
    let always = || true;
    let plan = Pmp::default().plan_within(&p, Deadline::new(&always));
    let c = assert_a_plan_cut_short(&p, &plan, "j = 34");
    assert!(plan.is_manoeuvre(), "j = 34 cut short: no manoeuvre");
    // Holding the course leaves targets a kilometre inside Ds; the first
    // stage's one-leg plan, solved, much less.
    assert!(c.worst_shortfall < 0.75 * held_shortfall(&p), "{:.1} m short", c.worst_shortfall);
    assert_more_time_is_never_worse(&p, &[0, 10, 30, 100, 300, 1000], "j = 34");
}

#[test]
fn a_crowd_cut_short_at_any_point_gets_a_verified_plan() {
    let p = crowd();
    assert!(p.targets.len() >= 15);
    let checks = assert_more_time_is_never_worse(&p, &[0, 10, 30, 100, 300, 1000], "crowd");
    assert!(checks[0].worst_shortfall > checks[checks.len() - 1].worst_shortfall, "no progress with time");
}

#[test]
fn a_deadline_that_never_passes_plans_as_no_deadline_does() {
    let never = || false;
    for p in [paper(2), paper(34), crowd(), by_the_rules(paper(2))] {
        let a = Pmp::default().plan(&p);
        let b = Pmp::default().plan_within(&p, Deadline::new(&never));
        assert_eq!(a, b);
        assert_eq!(a.diagnostics.json().get("cut_short_by_deadline"), None);
    }
}

#[test]
fn a_plan_cut_short_is_searched_again_the_next_cycle() {
    let p = crowd();
    let mut pmp = Pmp::default();
    let always = || true;
    let first = pmp.plan_within(&p, Deadline::new(&always));
    let second = pmp.plan(&p);
    let cold = Pmp::default().plan(&p);
    let (c1, c2, cc) = (common::verify(&p, &first), common::verify(&p, &second), common::verify(&p, &cold));
    let tol = 0.005 * p.safe_distance;
    // The second cycle ran the whole search (its plan was not the cut
    // one's continued), and ranks no worse than either.
    assert_eq!(second.diagnostics.json().get("cut_short_by_deadline"), None);
    assert!(c2.worst_shortfall <= c1.worst_shortfall.max(0.0) + tol);
    assert!(c2.worst_shortfall <= cc.worst_shortfall.max(0.0) + tol);
    if cc.worst_shortfall <= tol && c2.worst_shortfall <= tol {
        assert!(
            c2.path_loss <= cc.path_loss * 1.001 + 1.0,
            "{:.0} m, cold {:.0} m",
            c2.path_loss,
            cc.path_loss
        );
    }
}

/// Polls the planner may make after its deadline has passed: the phases
/// and solves under way each stop at their next poll, and none starts
/// after it (a handful of phases, each one poll; a solve under way one
/// more). A step that did not poll inside would run on to its end and
/// leave the poll count here unbounded only if it started more steps; the
/// work inside one is bounded by the tests below on dp and the smoothing.
const POLLS_AFTER_THE_DEADLINE: usize = 40;

/// The uncut plan's polls of `p`: how far a sweep of counting deadlines
/// must go to cut every phase.
fn polls_of_uncut(p: &Problem) -> usize {
    let count = AfterPolls::new(usize::MAX);
    let check = || count.passed();
    Pmp::default().plan_within(p, Deadline::new(&check));
    count.polls()
}

#[test]
fn a_deadline_passing_anywhere_is_answered_within_a_few_polls() {
    // A 40-target crowd: the whole search runs (stages, boundary arcs,
    // dp's lattice, the best effort), each phase cut somewhere in the sweep.
    let p = Problem::from_scenario(&common::random_scenario(2014, 40));
    let total = polls_of_uncut(&p);
    assert!(total > 100, "only {total} polls in the uncut plan");
    let held = held_shortfall(&p);
    let mut most_after = 0;
    // About 25 deadlines spread over the whole search, and the very first.
    for n in (0..total).step_by(total.div_ceil(25)).chain([1]) {
        let left = AfterPolls::new(n);
        let check = || left.passed();
        let plan = Pmp::default().plan_within(&p, Deadline::new(&check));
        let after = left.polls().saturating_sub(n + 1);
        most_after = most_after.max(after);
        assert!(
            after <= POLLS_AFTER_THE_DEADLINE,
            "cut after {n} of {total} polls: {after} more polls before the answer"
        );
        if left.ran_out() {
            let c = assert_a_plan_cut_short(&p, &plan, &format!("crowd of 40 cut after {n} polls"));
            assert!(c.worst_shortfall <= held.max(0.0) + 1e-6);
        }
    }
    eprintln!("{total} polls uncut; at most {most_after} after a deadline passed");
}

#[test]
fn dp_polls_its_deadline_inside_a_stage_of_the_lattice() {
    use pontus::plan::dp::Dp;
    // dp's lattice among 40 targets expands thousands of states a stage:
    // cut after a few polls, it has expanded no more than a poll's share
    // (64 states) for each poll made, and says it was cut short.
    let p = Problem::from_scenario(&common::random_scenario(2014, 40));
    let full = Dp::default().plan(&p);
    let states_of = |plan: &Plan| {
        plan.diagnostics.json().get("search").and_then(|s| s.get("states")).and_then(|s| s.as_u64())
    };
    let all = states_of(&full).expect("dp's plan reports the states it expanded");
    assert!(all > 1000, "only {all} states in the whole lattice");
    for polls in [0, 3, 10] {
        let left = AfterPolls::new(polls);
        let check = || left.passed();
        let cut = Dp::default().plan_by(&p, Deadline::new(&check));
        assert!(left.ran_out(), "{polls} polls: the deadline never passed");
        assert_eq!(cut.diagnostics.json().get("cut_short_by_deadline"), Some(&serde_json::json!(true)));
        let states = states_of(&cut).unwrap_or(0);
        assert!(states <= 64 * (polls as u64 + 1), "{polls} polls: {states} states expanded of {all}");
    }
    // A deadline that never passes plans as none does.
    let never = || false;
    assert_eq!(Dp::default().plan_by(&p, Deadline::new(&never)), full);
}

/// `p` with the COLREGs duties of its targets (the shipped settings).
fn by_the_rules(mut p: Problem) -> Problem {
    let rules = pontus::plan::colregs::rules::Rules::of_problem(&p, Default::default());
    p.rules = Some(rules);
    p
}

/// j = 2 held to the rules (target 1 crosses from port: own ship stands on,
/// and when she acts, not to port, Rule 17(c)) with a deadline cut at every
/// count of polls up to the uncut plan's: each plan keeps every target at
/// Dreq, alters to starboard by more than Rule 8's 30 deg and never heads
/// more than a degree to port of the course, and complies as the
/// independent checker judges it from the plan's CSV. The cheaper side is
/// port (the plan without the rules): a search cut short must still not
/// answer with it.
#[test]
fn j2_held_to_the_rules_and_cut_short_anywhere_alters_to_starboard() {
    use colregs_check::{Track, alteration, judge, load};
    let p = by_the_rules(paper(2));
    let path = format!("{}/fixtures/scenarios/lisowski2024-j2.toml", env!("CARGO_MANIFEST_DIR"));
    let situation = load(std::path::Path::new(&path));
    let without = Pmp::default().plan(&paper(2));
    let free = alteration(&situation, &Track::parse(&pontus::plan::output::csv(&without)));
    assert!(free.first_side < 0.0, "the plan without the rules turns to starboard: no test");
    let total = polls_of_uncut(&p);
    assert!(total > 20, "only {total} polls in the uncut plan");
    let mut cut = 0;
    for n in 0..=total {
        let (plan, passed) = cut_short_after(&p, n);
        cut += passed as usize;
        let name = format!("j = 2 by the rules, cut after {n} of {total} polls");
        let c = common::verify(&p, &plan);
        assert!(c.worst_shortfall <= 0.005 * p.safe_distance, "{name}: {:.1} m short", c.worst_shortfall);
        let track = Track::parse(&pontus::plan::output::csv(&plan));
        let a = alteration(&situation, &track);
        assert!(a.first_side > 0.0 && a.largest_deg > 30.0, "{name}: {a:?}");
        let course = situation.own.course_deg;
        let port = track.rows.iter().map(|r| (r[3] - course + 180.0).rem_euclid(360.0) - 180.0);
        let most_port = port.fold(0.0, f64::min);
        assert!(most_port >= -1.0, "{name}: {most_port:.1} deg to port");
        let verdicts = judge(&situation, &track);
        assert!(!verdicts.is_empty() && verdicts.iter().all(|v| v.complies()), "{name}: {verdicts:?}");
        assert!(plan.colregs.iter().all(|c| c.complies()), "{name}: {:?}", plan.colregs);
    }
    assert!(cut >= total, "{cut} of {} plans cut short", total + 1);
}
