//! The COLREGs yardstick: `pontus plan` over the 22 Imazu situations and
//! the paper's three, every plan re-flown by tests/common's independent
//! check, and each target that carries a rule judged by the independent
//! checker of tests/colregs_check from the plan's CSV track. The compliance
//! per rule is printed; what is asserted is what holds: without the rules
//! (the plans PROBLEM.md asks) and with them (`pontus plan --colregs`).

mod colregs_check;
mod common;

use colregs_check::{
    Class, Situation, Tally, Track, alteration, classify, closing_inside_ds, crosses_ahead, hold_breaks_dreq,
    judge, load, may_act_at,
};
use pontus::geo::Vec2;
use pontus::model::{Sample, ShipState};
use pontus::plan::{Method, Passing, Plan, Problem};
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pontus");

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenarios")
}

/// The 22 Imazu situations and the paper's three.
fn yardstick() -> Vec<PathBuf> {
    let dir = scenarios_dir();
    let mut v: Vec<PathBuf> = (1..=22).map(|k| dir.join(format!("imazu/imazu-{k:02}.toml"))).collect();
    v.extend(["j2", "j18", "j34"].iter().map(|j| dir.join(format!("lisowski2024-{j}.toml"))));
    v
}

/// A track of straight legs at `speed` m/s, each `(seconds, heading deg)`,
/// turned instantly, as plan CSV at 1 s rows (the checker reads only t,
/// position and heading).
fn legs(speed: f64, legs: &[(f64, f64)]) -> String {
    let mut s = String::from("t_s,east_m,north_m,heading_deg,rate_deg_s,rudder_deg\n");
    let (mut t, mut e, mut n) = (0.0, 0.0, 0.0);
    for (dur, hdg) in legs {
        let h = hdg.to_radians();
        for _ in 0..(*dur as usize) {
            s += &format!("{t:.1},{e:.3},{n:.3},{:.4},0,0\n", hdg.rem_euclid(360.0));
            e += speed * h.sin();
            n += speed * h.cos();
            t += 1.0;
        }
    }
    s += &format!("{t:.1},{e:.3},{n:.3},{:.4},0,0\n", legs.last().map_or(0.0, |l| l.1).rem_euclid(360.0));
    s
}

fn imazu(k: u32) -> Situation {
    load(&scenarios_dir().join(format!("imazu/imazu-{k:02}.toml")))
}

#[test]
fn the_checker_classifies_the_single_target_situations() {
    let expect = [(1, Class::HeadOn), (2, Class::GiveWay), (3, Class::Overtaking), (4, Class::StandOn)];
    for (k, class) in expect {
        assert_eq!(classify(&imazu(k)), vec![(1, class)], "Imazu {k}");
    }
    // Every target of every Imazu situation is on a collision course.
    for k in 1..=22 {
        let s = imazu(k);
        assert_eq!(classify(&s).len(), s.targets.len(), "Imazu {k}");
    }
}

#[test]
fn the_checker_tells_starboard_from_port_and_astern_from_ahead() {
    let s = imazu(1);
    let v = s.own.speed;
    // Head-on: 35 deg to starboard at 5 min, back later: complies.
    let good = Track::parse(&legs(v, &[(300.0, 0.0), (600.0, 35.0), (600.0, 0.0)]));
    let verdict = judge(&s, &good);
    assert!(verdict[0].complies(), "{verdict:?}");
    // To port: Rule 14 broken. Only 20 deg: Rule 8 broken.
    let port = judge(&s, &Track::parse(&legs(v, &[(300.0, 0.0), (600.0, 325.0), (600.0, 0.0)])));
    assert!(port[0].checks.iter().any(|c| c.rule == "R14" && !c.ok) && !port[0].complies());
    let small = judge(&s, &Track::parse(&legs(v, &[(300.0, 0.0), (600.0, 20.0), (600.0, 0.0)])));
    assert!(small[0].checks.iter().any(|c| c.rule == "R8" && !c.ok));
    assert!(small[0].checks.iter().all(|c| c.rule == "R8" || c.ok));

    // Crossing from starboard (Imazu 2): turning hard to starboard passes
    // astern of it; turning to port and running ahead crosses its bow.
    let s = imazu(2);
    let tg = s.targets[0].1;
    let astern = Track::parse(&legs(v, &[(60.0, 0.0), (900.0, 80.0), (900.0, 0.0)]));
    assert_eq!(crosses_ahead(&s, &astern, &tg), Some(false));
    assert!(judge(&s, &astern)[0].complies(), "{:?}", judge(&s, &astern));
    let ahead = Track::parse(&legs(v, &[(60.0, 0.0), (600.0, 300.0), (600.0, 0.0)]));
    assert_eq!(crosses_ahead(&s, &ahead, &tg), Some(true));
    assert!(!judge(&s, &ahead)[0].complies());
    // Holding course crosses the track as the target arrives there:
    // not astern by more than a hair, and no alteration at all.
    let held = alteration(&s, &Track::parse(&legs(v, &[(1200.0, 0.0)])));
    assert!(held.onset.is_none() && held.largest_deg == 0.0);

    // Stand-on (Imazu 4, crossing from port, CPA in 25 min): acting at
    // once breaks Rule 17(a); acting 10 min before the CPA, to starboard,
    // complies; to port then breaks Rule 17(c).
    let s = imazu(4);
    let early = judge(&s, &Track::parse(&legs(v, &[(60.0, 0.0), (900.0, 60.0), (600.0, 0.0)])));
    assert!(!early[0].complies());
    let late = judge(&s, &Track::parse(&legs(v, &[(900.0, 0.0), (600.0, 60.0), (600.0, 0.0)])));
    assert!(late[0].complies(), "{late:?}");
    let late_port = judge(&s, &Track::parse(&legs(v, &[(900.0, 0.0), (600.0, 300.0), (600.0, 0.0)])));
    assert!(!late_port[0].complies());
}

/// Rules 8(b), 8(e) and 16: a crossing give-way vessel may keep out of the
/// way by slowing by a quarter with no alteration; short of the quarter,
/// or with a first alteration to port, she does not. A head-on vessel
/// alters to starboard (Rule 14(a)): slowing alone breaks it.
#[test]
fn the_checker_reads_a_substantial_slowing_as_keeping_out_of_the_way() {
    let s = imazu(2);
    let v = s.own.speed;
    let slowed = judge(&s, &Track::parse(&legs(0.75 * v, &[(3000.0, 0.0)])));
    assert!(slowed[0].complies(), "{slowed:?}");
    let little = judge(&s, &Track::parse(&legs(0.76 * v, &[(3000.0, 0.0)])));
    let broken: Vec<_> = little[0].checks.iter().filter(|c| !c.ok).map(|c| c.rule).collect();
    assert_eq!(broken, vec!["R15", "R8"], "{little:?}");
    let port = judge(&s, &Track::parse(&legs(0.5 * v, &[(60.0, 0.0), (600.0, 320.0), (1800.0, 0.0)])));
    assert!(port[0].checks.iter().any(|c| c.rule == "R15" && !c.ok), "{port:?}");
    // A blip to starboard before a large turn to port: the port turn is
    // the alteration another vessel sees (Rule 8(b)).
    let blip = legs(v, &[(60.0, 0.0), (20.0, 5.0), (600.0, 300.0), (900.0, 0.0)]);
    assert!(alteration(&s, &Track::parse(&blip)).first_side < 0.0);
    assert!(!judge(&s, &Track::parse(&blip))[0].complies());
    let head_on = judge(&imazu(1), &Track::parse(&legs(0.5 * v, &[(3000.0, 0.0)])));
    assert!(head_on[0].checks.iter().any(|c| c.rule == "R14" && !c.ok), "{head_on:?}");
}

/// Rule 17 is of a pair of vessels: in Imazu 10 own ship keeps out of the
/// way of target 1 (crossing from starboard) and stands on for target 2
/// (from port); acting at once to starboard keeps both duties, to port
/// breaks Rule 17(c) for target 2.
#[test]
fn the_checker_lets_a_stand_on_vessel_keep_out_of_the_way_of_another() {
    let s = imazu(10);
    assert_eq!(classify(&s), vec![(1, Class::GiveWay), (2, Class::StandOn)]);
    let v = s.own.speed;
    let at_once = judge(&s, &Track::parse(&legs(v, &[(60.0, 0.0), (900.0, 60.0), (900.0, 0.0)])));
    assert!(at_once[1].complies(), "{at_once:?}");
    let port = judge(&s, &Track::parse(&legs(v, &[(60.0, 0.0), (900.0, 300.0), (900.0, 0.0)])));
    let broken: Vec<_> = port[1].checks.iter().filter(|c| !c.ok).map(|c| c.what).collect();
    assert_eq!(broken, vec!["not to port for a vessel on the port side"], "{port:?}");
}

/// Rules 17(a)(ii), 17(b), 2(b): the stand-on vessel of Imazu 4 may act
/// before her hold ends where holding that long brings a target within
/// its Dreq (less 0.5 % of Ds): here a vessel lying stopped on her port
/// bow, passed `off` m abeam at 6.5 min. Where holding is safe, acting
/// early is a breach.
#[test]
fn the_checker_lets_the_stand_on_vessel_act_where_holding_is_not_safe() {
    let v = imazu(4).own.speed;
    let with_stopped = |off: f64| {
        let mut s = imazu(4);
        let stopped = colregs_check::Ship { east: -off, north: 2400.0, course_deg: 180.0, speed: 0.0 };
        s.targets.push((2, stopped));
        s
    };
    let early = Track::parse(&legs(v, &[(60.0, 0.0), (900.0, 60.0), (900.0, 0.0)]));
    let target_1 = |s: &Situation| may_act_at(s, &s.targets[0].1);
    // 1852 m less the tolerance is 1842.7 m.
    for (off, excused) in [(1842.0, true), (1843.5, false)] {
        let s = with_stopped(off);
        assert_eq!(classify(&s), vec![(1, Class::StandOn), (2, Class::StandOn)], "{off}");
        assert_eq!(hold_breaks_dreq(&s, target_1(&s)), excused, "{off}");
        assert_eq!(judge(&s, &early)[0].complies(), excused, "{off}");
    }
    // In time: 1000 m abeam, within Dreq from 139 s on.
    let s = with_stopped(1000.0);
    assert!(!hold_breaks_dreq(&s, 137.0) && hold_breaks_dreq(&s, 140.0));
}

/// The plan `pontus plan` wrote, read back from its CSV and JSON, as
/// tests/common's `verify` takes it.
fn plan_from_files(csv: &str, json: &serde_json::Value) -> Plan {
    let rows: Vec<Sample> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number in the CSV")).collect();
            let state =
                ShipState { pos: Vec2::new(v[1], v[2]), psi: v[3].to_radians(), r: v[4].to_radians() };
            Sample { t: v[0], state, rudder: v[5].to_radians() }
        })
        .collect();
    let f = |k: &str| json[k].as_f64().unwrap_or_else(|| panic!("{k} in the plan JSON"));
    let passings = json["min_distance_m"]
        .as_object()
        .expect("min_distance_m")
        .iter()
        .map(|(id, d)| {
            let min_distance = d.as_f64().expect("a distance");
            let required = json["required_distance_m"][id].as_f64().expect("required_distance_m");
            Passing {
                target_id: id.parse().expect("a target id"),
                min_distance,
                at: json["closest_approach_at_s"][id].as_f64().unwrap_or(0.0),
                required,
                margin: min_distance - required,
            }
        })
        .collect();
    Plan {
        method: Method::Pmp,
        feasible: json["feasible"].as_bool().expect("feasible"),
        speed: f("speed_kn") * 1852.0 / 3600.0,
        rows,
        return_time: f("return_time_s"),
        path_loss: f("path_loss_m"),
        final_deviation: f("final_deviation_m"),
        passings,
        diagnostics: Default::default(),
        solve_ms: f("solve_ms"),
        colregs: Vec::new(),
    }
}

#[test]
fn todays_plans_verify_and_their_compliance_is_measured() {
    let dir = std::env::temp_dir().join(format!("pontus-colregs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let mut tally = Tally::default();
    let mut imazu_tally = Tally::default();
    let mut verdicts = std::collections::BTreeMap::new();
    for path in yardstick() {
        let stem = path.file_stem().and_then(|s| s.to_str()).expect("a file name").to_string();
        let (csv_path, json_path) = (dir.join(format!("{stem}.csv")), dir.join(format!("{stem}.json")));
        let out = Command::new(BIN)
            .arg("plan")
            .arg(&path)
            .arg("--csv")
            .arg(&csv_path)
            .arg("--json")
            .arg(&json_path)
            .output()
            .expect("runs pontus plan");
        assert!(out.status.success(), "{stem}: {}", String::from_utf8_lossy(&out.stderr));
        let csv = std::fs::read_to_string(&csv_path).expect("the plan CSV");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json_path).expect("the plan JSON")).expect("JSON");
        // Every plan verifies: re-flown, its figures true, its Dreq kept
        // or its shortfall owned up to.
        let scenario = pontus::scenario::Scenario::load(&path).expect("the scenario loads");
        let problem = Problem::from_scenario(&scenario);
        let checked = common::verify(&problem, &plan_from_files(&csv, &json));
        let s = load(&path);
        let v = judge(&s, &Track::parse(&csv));
        let alt = alteration(&s, &Track::parse(&csv));
        println!(
            "{stem}: worst shortfall {:.1} m; first alteration {} at {:?} s, largest {:.1} deg",
            checked.worst_shortfall,
            if alt.first_side > 0.0 { "to starboard" } else { "to port" },
            alt.onset,
            alt.largest_deg
        );
        for x in &v {
            let broken: Vec<String> =
                x.checks.iter().filter(|c| !c.ok).map(|c| format!("{} {}", c.rule, c.what)).collect();
            println!(
                "  target {}: {:?} -> {}",
                x.id,
                x.class,
                if broken.is_empty() { "ok".into() } else { broken.join("; ") }
            );
        }
        tally.add(&v);
        if stem.starts_with("imazu") {
            imazu_tally.add(&v);
        }
        verdicts.insert(stem, v);
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!("Imazu 22:\n{}", imazu_tally.report());
    println!("Imazu 22 and the paper's 3:\n{}", tally.report());

    // Hand-judged today: Imazu 1, a pure head-on, turns to starboard by
    // less than Rule 8's 30 deg (the cheapest side, by a hair).
    let v = &verdicts["imazu-01"];
    assert_eq!(v[0].class, Class::HeadOn);
    assert!(v[0].checks.iter().any(|c| c.rule == "R14" && c.ok), "{v:?}");
    assert!(v[0].checks.iter().any(|c| c.rule == "R8" && !c.ok), "{v:?}");
    // Imazu 4: stand-on for a vessel crossing from port, the plan acts at
    // once instead of keeping her course.
    let v = &verdicts["imazu-04"];
    assert_eq!(v[0].class, Class::StandOn);
    assert!(v[0].checks.iter().any(|c| c.what.starts_with("keeps course") && !c.ok), "{v:?}");
    // The paper's j = 2: target 1 crosses from port, the plan turns to port.
    let v = &verdicts["lisowski2024-j2"];
    let t1 = v.iter().find(|x| x.id == 1).expect("target 1 carries a rule");
    assert_eq!(t1.class, Class::StandOn);
    assert!(t1.checks.iter().any(|c| c.what.starts_with("not to port") && !c.ok), "{t1:?}");
    // Every Imazu target carries a rule; the count is what it judged.
    assert_eq!(imazu_tally.targets.1, (1..=22).map(|k| imazu(k).targets.len()).sum::<usize>());
}

/// `pontus plan SCENARIO` (with `--colregs` where asked) into `dir`: the
/// plan's CSV text and JSON.
fn planned(path: &Path, dir: &Path, colregs: bool) -> (String, serde_json::Value) {
    let stem = path.file_stem().and_then(|s| s.to_str()).expect("a file name");
    let tag = if colregs { "rules" } else { "plain" };
    let (csv_path, json_path) =
        (dir.join(format!("{stem}-{tag}.csv")), dir.join(format!("{stem}-{tag}.json")));
    let mut cmd = Command::new(BIN);
    cmd.arg("plan").arg(path).arg("--csv").arg(&csv_path).arg("--json").arg(&json_path);
    if colregs {
        cmd.arg("--colregs");
    }
    let out = cmd.output().expect("runs pontus plan");
    assert!(out.status.success(), "{stem}: {}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(&csv_path).expect("the plan CSV");
    let json =
        serde_json::from_str(&std::fs::read_to_string(&json_path).expect("the plan JSON")).expect("JSON");
    (csv, json)
}

/// The plan JSON's name of the checker's class.
fn class_name(c: Class) -> &'static str {
    match c {
        Class::HeadOn => "head-on",
        Class::GiveWay => "crossing-give-way",
        Class::StandOn => "crossing-stand-on",
        Class::Overtaking => "overtaking",
        Class::Overtaken => "overtaken",
    }
}

/// With `--colregs` every plan verifies (re-flown by tests/common) and
/// keeps every target at its Dreq (or, where no plan can, falls no
/// shorter than the plan without the rules: Ds is not traded for a rule);
/// the plan JSON names each target's class as the independent checker
/// classifies it and owns up to every breach the checker finds of a
/// planner-side duty; and the checker's compliance is at least what it is.
#[test]
fn plans_held_to_the_rules_verify_and_comply() {
    let dir = std::env::temp_dir().join(format!("pontus-colregs-rules-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let mut tally = Tally::default();
    // Path loss without and with the rules, m: the Imazu 22, the paper's 3.
    let mut cost = [(0.0, 0.0); 2];
    println!("| situation | path loss without the rules, m | with, m |");
    for path in yardstick() {
        let stem = path.file_stem().and_then(|s| s.to_str()).expect("a file name").to_string();
        let (csv, json) = planned(&path, &dir, true);
        let scenario = pontus::scenario::Scenario::load(&path).expect("the scenario loads");
        let problem = Problem::from_scenario(&scenario);
        let checked = common::verify(&problem, &plan_from_files(&csv, &json));
        let tolerance = 0.005 * problem.safe_distance;
        let (plain_csv, plain_json) = planned(&path, &dir, false);
        let plain = common::verify(&problem, &plan_from_files(&plain_csv, &plain_json));
        // Short of a distance: the plan without the rules is no less so.
        if checked.worst_shortfall > tolerance {
            assert!(
                checked.worst_shortfall <= plain.worst_shortfall + 1.0,
                "{stem}: {:.1} m short with the rules, {:.1} m without",
                checked.worst_shortfall,
                plain.worst_shortfall
            );
        }
        let loss = |j: &serde_json::Value| j["path_loss_m"].as_f64().expect("path_loss_m");
        let (without, with) = (loss(&plain_json), loss(&json));
        println!("| {stem} | {without:.0} | {with:.0} |");
        let family = &mut cost[!stem.starts_with("imazu") as usize];
        *family = (family.0 + without, family.1 + with);
        let s = load(&path);
        let v = judge(&s, &Track::parse(&csv));
        // Every duty left broken is one Ds overrides, by the checker's own
        // measure: a turn forced by a target closing inside Ds from the
        // start, or a situation no plan keeps at Dreq. (A stand-on hold that
        // is not safe, or a give-way duty to another target, is no breach:
        // the checker's readings of Rules 17(a)(ii), 17(b) and 2(b).)
        let inside = closing_inside_ds(&s);
        for x in v.iter().filter(|x| !x.complies()) {
            let forced = !inside.is_empty() || checked.worst_shortfall > tolerance;
            assert!(forced, "{stem} target {}: {:?} broken where Ds does not force it", x.id, x.checks);
        }
        let rules = json["colregs"].as_object().unwrap_or_else(|| panic!("{stem}: colregs in the plan JSON"));
        assert_eq!(rules.len(), v.len(), "{stem}: {rules:?}");
        for x in &v {
            let mine = &rules[&x.id.to_string()];
            assert_eq!(mine["class"], class_name(x.class), "{stem} target {}", x.id);
            let broken: Vec<String> =
                x.checks.iter().filter(|c| !c.ok).map(|c| format!("{} {}", c.rule, c.what)).collect();
            // What the checker finds broken the plan says too.
            if !x.complies() {
                assert_eq!(mine["complies"], false, "{stem} target {}: {broken:?} against {mine}", x.id);
            }
            println!(
                "{stem} target {}: {:?} -> {} (plan says {})",
                x.id,
                x.class,
                if broken.is_empty() { "ok".into() } else { broken.join("; ") },
                mine["breaches"]
            );
        }
        tally.add(&v);
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!("With --colregs, Imazu 22 and the paper's 3:\n{}", tally.report());
    for (family, (without, with)) in ["Imazu 22", "the paper's 3"].iter().zip(cost) {
        println!(
            "path loss over {family}: {without:.0} m without the rules, {with:.0} m with (+{:.0} %)",
            100.0 * (with - without) / without
        );
    }
    let rule = |r: &str| tally.per_rule.get(r).copied().unwrap_or_default();
    // Head-on, overtaking, the stand-on vessel's duty and Rule 8 are kept
    // throughout; what else is broken Ds overrides (asserted above): the
    // give-way targets of Imazu 6, 12 and 14, where one starts 0.87 nm off
    // on the starboard beam converging at 10 deg and every plan that does
    // not turn to port first comes nearer than its Dreq (the search's best
    // turning 30 deg to starboard first falls 17.1 m short, with a 5 deg
    // first alteration 9.3 m, at a quarter of the speed too: beyond the
    // 9.26 m tolerance), and those of j = 34, where no plan keeps every target at
    // Dreq and the duties' side costs 21 m more of the largest shortfall.
    assert_eq!(rule("R14").0, rule("R14").1);
    assert_eq!(rule("R13").0, rule("R13").1);
    assert_eq!(rule("R17").0, rule("R17").1);
    assert_eq!(rule("R8").0, rule("R8").1);
    assert!(tally.targets.0 >= MIN_COMPLYING, "{}", tally.report());
}

/// Targets that comply with every check under `--colregs`, of the 58 that
/// carry a rule: what the planner reaches (printed by the test above; 19
/// without the rules). The 11 others are forced (asserted there).
const MIN_COMPLYING: usize = 47;

/// The path loss the rules cost on the seeded random family of
/// tests/pmp.rs (situations of up to 8 targets: the larger ones take
/// minutes each in a debug build), printed as a table: without and with
/// the rules, each plan re-flown. Run by hand:
/// `cargo test --test colregs the_cost -- --ignored --nocapture`.
#[test]
#[ignore]
fn the_cost_of_the_rules_on_the_seeded_family() {
    use pontus::plan::Planner;
    use pontus::plan::colregs::{Settings, rules::Rules};
    println!("| seed | targets | with a rule | path loss without, m | with, m | complying without | with |");
    println!("|---|---|---|---|---|---|---|");
    let (mut sum_plain, mut sum_rules) = (0.0, 0.0);
    for (i, &n) in common::SEEDED_TARGETS.iter().enumerate().filter(|(_, n)| **n <= 8) {
        let seed = 1000 + i as u64;
        let s = common::random_scenario(seed, n);
        let plain_problem = Problem::from_scenario(&s);
        let rules = Rules::of_problem(&plain_problem, Settings::default());
        let carried = rules.duties.iter().flatten().count();
        let ruled = Problem { rules: Some(rules), ..plain_problem.clone() };
        let plain = pontus::plan::pmp::Pmp::default().plan(&plain_problem);
        let held = pontus::plan::pmp::Pmp::default().plan(&ruled);
        let (a, b) = (common::verify(&plain_problem, &plain), common::verify(&plain_problem, &held));
        assert!(b.worst_shortfall <= a.worst_shortfall.max(0.005 * s.safe_distance) + 1.0, "seed {seed}");
        let complying = |p: &Plan| p.colregs.iter().filter(|c| c.complies()).count();
        let judged = pontus::plan::colregs::judge::judge(
            &ruled,
            ruled.rules.as_ref().expect("rules"),
            &plain.rows,
            plain.speed,
        );
        let plain_ok = judged.iter().filter(|c| c.complies()).count();
        sum_plain += plain.path_loss;
        sum_rules += held.path_loss;
        let breaches = |c: &[pontus::plan::colregs::judge::Compliance]| {
            let b: Vec<String> = c
                .iter()
                .flat_map(|c| c.breaches.iter().map(move |b| format!("{} {}", b.rule(c.rule), b.as_str())))
                .collect();
            b.join(", ")
        };
        println!(
            "| {seed} | {n} | {carried} | {:.0} | {:.0} | {plain_ok} ({}) | {} ({}) |",
            plain.path_loss,
            held.path_loss,
            breaches(&judged),
            complying(&held),
            breaches(&held.colregs)
        );
    }
    println!("total path loss without {sum_plain:.0} m, with {sum_rules:.0} m");
}

/// `--colregs` on `compare` holds every plan to the rules as on `plan`,
/// and without the flag the plan JSON has no `colregs` key (PROBLEM.md's
/// file as it was).
#[test]
fn compare_takes_the_flag_and_a_plan_without_it_has_no_rules() {
    let dir = std::env::temp_dir().join(format!("pontus-colregs-flag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    let path = scenarios_dir().join("imazu/imazu-01.toml");
    let (_, plain) = planned(&path, &dir, false);
    assert!(plain.get("colregs").is_none(), "{plain}");
    let (_, ruled) = planned(&path, &dir, true);
    assert_eq!(ruled["colregs"]["1"]["class"], "head-on");
    assert_eq!(ruled["colregs"]["1"]["complies"], true);
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(BIN)
        .args(["compare", "--colregs", "--methods", "pmp,hold"])
        .arg(&path)
        .output()
        .expect("runs pontus compare");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("pmp"));
}
