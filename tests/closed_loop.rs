//! The daemon and the simulator together (issue 5): sensors into the daemon
//! through a pseudo-terminal pair made here, orders and alarms back over UDP
//! on loopback, both on a clock faster than real time, the daemon planning
//! with the maximum principle. The realised run is measured on the
//! simulated world (true positions) against the offline plan.
//!
//! These runs are on the wall clock, so the machine's timing is part of
//! each: the checks here are those it cannot move (safety, alarms, orders,
//! the return to the course). The verdicts on how well the loop steers (its
//! path loss against the plan within 10 %, the heading settling) and the
//! longer paper situations (j = 18, j = 34 for an hour) are measured on one
//! simulated clock, exactly, in `tests/closed_loop_lockstep.rs`; the live
//! long runs are `tests/closed_loop_long.rs`, by hand.

mod loop_support;

use loop_support as closed;
use pontus::config::Config;
use pontus::plan::HoldCourse;
use pontus::sim::run::closed_loop::{self, ClosedLoop};
use pontus::sim::{Scheduled, SimEvent, SimOptions};
use pontus::units::{Degrees, Knots};

#[test]
fn the_monitor_sees_j2_through_the_pty_and_alarms_without_steering() {
    let _one = closed::one_at_a_time();
    let config = Config::default_config().unwrap();
    let mut setup = ClosedLoop::new(closed::scenario("lisowski2024-j2"), config, Box::new(HoldCourse), false);
    setup.speed = 20.0;
    setup.duration = 60.0;
    let out = closed_loop::run(setup, &mut |_, _| {}).unwrap();
    assert!(out.daemon.sentences > 1000, "{:?}", out.daemon);
    assert_eq!(out.daemon.rejects.total(), 0, "{:?}", out.daemon.rejects);
    assert!(out.bridge.orders.is_empty(), "a monitor orders no rudder");
    // Target 1 passes 0.44 nm ahead at 7.4 min: inside the 20 min horizon.
    let first = out.bridge.raised_between(0.0, 60.0).find(|c| c.text.contains("TGT 1 "));
    assert!(first.is_some_and(|c| c.t <= 2.5), "{:?}", out.bridge.alarm_log);
}

#[test]
fn the_demo_shows_the_loop_and_draws_it() {
    let _one = closed::one_at_a_time();
    let svg = std::env::temp_dir().join(format!("pontus-demo-{}.svg", std::process::id()));
    let demo = closed_loop::Demo {
        scenario: closed::scenario("lisowski2024-j2"),
        config: Config::default_config().unwrap(),
        sim: SimOptions::default(),
        planner: Box::new(HoldCourse),
        steering: false,
        offline: None,
        speed: 30.0,
        duration: 30.0,
        settle_s: None,
        svg: Some(svg.clone()),
        tty: false,
        log_every_s: 10.0,
    };
    let mut view = Vec::new();
    let out = closed_loop::demo(demo, &mut view).unwrap();
    let text = String::from_utf8(view).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // A view line at 0, 10, 20 and 30 s, then the summary.
    assert!(lines[0].starts_with("00:00:00 55°33.000'N 010°57.000'E HDG 000.0"), "{text}");
    assert!(lines[3].starts_with("00:00:30 "), "{text}");
    assert!(lines[3].contains("101 TGT 1 CPA 0.44NM"), "{text}");
    assert!(text.contains("simulated 30 s") && text.contains("drawn in"), "{text}");
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.contains("Lisowski 2024, Table 1 (j = 2)"));
    assert_eq!(out.sim.track().len(), 31);
    let _ = std::fs::remove_file(&svg);
}

/// `pontus demo` as the binary runs it (`demo_command`, no arguments but a
/// faster pace and the SVG's path): the closed loop on j = 2 steered by the
/// maximum principle through the default gear, the live view every 10 s,
/// the run ending once own ship is steady on its course with every target
/// clear; every target passed at Ds, and the SVG well formed with the
/// realised track and the plan in it.
#[test]
fn pontus_demo_steers_j2_past_both_targets_and_draws_track_and_plan() {
    let _one = closed::one_at_a_time();
    let svg = std::env::temp_dir().join(format!("pontus-demo-cmd-{}.svg", std::process::id()));
    let args = closed_loop::DemoArgs { speed: 40.0, svg: Some(svg.clone()), ..Default::default() };
    let mut view = Vec::new();
    let out = closed_loop::demo_command(&args, &mut view, false).unwrap();
    let text = String::from_utf8(view).unwrap();
    eprint!("{text}");
    let s = closed::scenario("lisowski2024-j2");
    // The plan beside the track is held to the rules, as the daemon's is.
    let mut problem = pontus::plan::Problem::from_scenario(&s);
    let rules = pontus::plan::colregs::rules::Rules::of_problem(&problem, Default::default());
    problem.rules = Some(rules);
    let plan = pontus::plan::Planner::plan(&mut pontus::plan::pmp::Pmp::default(), &problem);
    assert!(!plan.colregs.is_empty(), "the offline plan carries its duties");
    let o = closed::verdict(&s, &out, &plan, 0.02);
    assert!(o.back_on_course(), "{o:?}");
    // It ends a minute after settling, well before its 30 min: the turn
    // the rules ask (to starboard, 56 deg) is back on course by about 560 s.
    assert!(o.duration < 720.0 && out.stats.stopped, "{o:?}");
    // To starboard, as the rules ask (Rule 17(c): target 1 crosses from
    // port), whatever the live loop's timing cuts each cycle's search at
    // (`tests/closed_loop_colregs.rs` cuts it at fixed points in lock
    // step): by more than Rule 8's 30 deg, and never to port of the course
    // by more than the heading's settling wander.
    let largest = text.lines().find_map(|l| {
        let rest = l.split("largest alteration ").nth(1)?;
        rest.split(" deg").next()?.parse::<f64>().ok()
    });
    assert!(largest.is_some_and(|a| a > 30.0), "largest alteration {largest:?} in {text}");
    let off = |psi: f64| pontus::units::wrap_pi(psi - s.own_course).to_degrees();
    let most_port = out.sim.track().iter().map(|p| off(p.state.psi)).fold(0.0, f64::min);
    assert!(most_port >= -2.0, "{most_port:.1} deg to port of the course");
    assert!(
        text.lines().next().is_some_and(|l| l.starts_with("00:00:00 55°33.000'N 010°57.000'E HDG 000.0"))
    );
    assert!(text.contains("| TGT  1 ") && text.contains("101 TGT 1 CPA"), "{text}");
    let offline = format!("offline plan (pmp): path loss {:.0} m", plan.path_loss);
    assert!(text.contains(&offline), "{text}");
    // The summary's closest approach is the world's, and at Ds (the
    // verdict's 2 %): on a busy machine the live loop's timing moves it by
    // a few metres either side of 1.00 nm.
    // A target not yet passed when the run ends is summarised with its
    // closest so far and the closest still ahead; the verdict's is the least.
    let closest = text.lines().find_map(|l| {
        let rest = l.strip_prefix("target   1: closest ")?;
        let so_far = rest.split(" nm").next()?.parse::<f64>().ok()?;
        let ahead = rest.split(", ").nth(1).and_then(|a| a.split(" nm").next()?.parse::<f64>().ok());
        Some(ahead.map_or(so_far, |a| a.min(so_far)))
    });
    let Some(closest) = closest else { panic!("no closest approach of target 1 in {text}") };
    assert!((closest - o.passings[0].closest() / 1852.0).abs() < 6e-4, "{closest} nm against {o:?}");
    assert!(closest >= 0.98, "{closest} nm");
    assert!(text.contains(&format!("track and plan drawn in {}", svg.display())), "{text}");
    let drawn = std::fs::read_to_string(&svg).unwrap();
    let _ = std::fs::remove_file(&svg);
    well_formed_xml(&drawn);
    let points = |stroke: &str| {
        let at = drawn.find(&format!("\" stroke=\"{stroke}\" stroke-width=\"2\"")).unwrap_or(0);
        let start = drawn[..at].rfind("points=\"").map_or(at, |i| i + 8);
        drawn[start..at].split_whitespace().count()
    };
    // The realised track, a point a second, and the plan, a row every 0.5 s.
    assert!(points("#1f5fbf") as f64 >= o.duration, "{}", points("#1f5fbf"));
    assert!(points("#777") > 500, "{}", points("#777"));
}

/// A small check that `text` is well-formed XML as the SVG writer writes it:
/// one root, every element closed in order, attributes quoted, no stray `<`
/// or `&` in text.
fn well_formed_xml(text: &str) {
    let mut open: Vec<&str> = Vec::new();
    let mut rest = text.trim();
    let mut roots = 0;
    while !rest.is_empty() {
        let Some(lt) = rest.find('<') else {
            assert!(open.is_empty(), "unclosed: {open:?}");
            break;
        };
        let between = &rest[..lt];
        assert!(!between.contains('&') || between.contains("&amp;") || between.contains("&lt;"), "{between}");
        let gt = rest[lt..].find('>').map(|i| lt + i).expect("a tag without its end");
        let tag = &rest[lt + 1..gt];
        assert!(!tag.contains('<'), "{tag}");
        assert_eq!(tag.matches('"').count() % 2, 0, "unquoted attribute in <{tag}>");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(open.pop(), Some(name.trim()), "</{name}> closes the wrong element");
        } else if !tag.ends_with('/') {
            let name = tag.split_whitespace().next().unwrap_or("");
            if open.is_empty() {
                roots += 1;
            }
            open.push(name);
        } else if open.is_empty() {
            roots += 1;
        }
        rest = &rest[gt + 1..];
    }
    assert!(open.is_empty(), "unclosed: {open:?}");
    assert_eq!(roots, 1, "one root element");
}

/// The acceptance run on the live loop, with the default
/// steering gear (2.5 deg/s): j = 2 steered by the daemon keeps every
/// target at Ds (2 % for sensor timing), comes back to its course, and
/// loses about the path the offline plan loses. The daemon steers by
/// heading (the default `steer`): the simulated autopilot turns through the
/// gear.
#[test]
fn j2_closed_loop_keeps_ds_returns_to_course_and_loses_what_the_plan_loses() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    assert!(plan.feasible);
    let out = closed::pmp_loop(&s, SimOptions::default(), 20.0, 600.0);
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    // The 10 % verdict is the lock-step loop's (`tests/closed_loop_lockstep.rs`,
    // fifty latencies and phases within it), which the machine's timing does
    // not touch; live, a busy machine's stalls come on top.
    closed::assert_path_loss_near(&o, &plan, 0.25);
    assert!(out.stats.orders_applied > 500, "{:?}", out.stats);
    eprintln!("j2, 2.5 deg/s gear: {o:?}\noffline plan: path loss {:.0} m", plan.path_loss);
}

/// The serial input falls silent for 10 s on the first leg of the
/// manoeuvre: the daemon raises an alarm, sends no rudder order while its
/// own-ship data is stale, steers again when the data is back, and every
/// target is still passed safely.
#[test]
fn j2_serial_input_gone_for_ten_seconds_mid_manoeuvre() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let (from, to) = (150.0, 160.0);
    let events = vec![Scheduled { at: from, event: SimEvent::SensorOutage { duration: to - from } }];
    let sim = SimOptions { events, ..SimOptions::default() };
    // 10 times real time and a 5 s silence: half a second of wall clock.
    let out = closed::pmp_loop_silent_after(&s, sim, 10.0, 600.0, 5.0);
    let b = &out.bridge;
    // Heading and rate go stale 2 s after the last line (the default
    // freshness), then one cycle and the way back over UDP.
    let stale = from + Config::default_config().unwrap().freshness.heading_s + 1.5;
    assert!(b.raised_between(from, stale + 1.0).count() > 0, "no alarm: {:?}", b.alarm_log);
    let sent: Vec<_> = b.orders_between(stale, to).collect();
    assert!(sent.is_empty(), "rudder orders from stale data: {sent:?}");
    // The input counts as lost after its silence (5 s) and is reopened
    // after the first reconnect backoff, 0.5 s of wall clock: 5 s at 10x.
    let reopened = to.max(from + 5.0 + 0.5 * 10.0);
    assert!(b.raised_between(from, reopened).any(|c| c.text.contains("LOST")), "{:?}", b.alarm_log);
    assert!(b.orders_between(to, reopened + 3.0).count() > 0, "no orders after the data came back");
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
}

/// The radar loses target 1 while own ship is turning away from it, and
/// acquires it again 15 s later under a new number (Q first, then T): the
/// daemon plans against target 41 and own ship still passes it safely.
#[test]
fn j2_target_lost_and_reacquired_under_a_new_number() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let events = vec![
        Scheduled { at: 60.0, event: SimEvent::TargetLost { id: 1 } },
        Scheduled { at: 75.0, event: SimEvent::TargetReacquired { id: 1, number: 41 } },
    ];
    let sim = SimOptions { events, ..SimOptions::default() };
    // Avoiding target 1 twice takes longer: 15 min.
    let out = closed::pmp_loop(&s, sim, 20.0, 900.0);
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    // The daemon knew the new number: its CPA alarm names it.
    let named = out.bridge.alarm_log.iter().any(|c| c.text.contains("TGT 41"));
    assert!(named, "{:?}", out.bridge.alarm_log);
}

/// Target 1 slows to 8 kn and turns to 030 two minutes in, across the leg
/// own ship is on: the plan in force would pass it at 40 m. The daemon
/// replans from the new reports and own ship passes it safely.
#[test]
fn j2_target_manoeuvres_mid_encounter_and_the_daemon_replans() {
    let _one = closed::one_at_a_time();
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let (at, course, speed) = (120.0, Degrees(30.0).radians(), Knots(8.0).mps());
    let old = closed::plan_against_manoeuvre(&s, &plan, 1, at, course, speed);
    assert!(old < 0.5 * s.safe_distance, "the plan in force stays safe ({old:.0} m): no test");
    let events = vec![Scheduled { at, event: SimEvent::TargetManoeuvre { id: 1, course, speed } }];
    let sim = SimOptions { events, ..SimOptions::default() };
    let out = closed::pmp_loop(&s, sim, 20.0, 600.0);
    closed::verdict(&s, &out, &plan, 0.02);
}
