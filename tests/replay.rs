//! Recorded logs through the whole pipeline (`pontus replay --fast`):
//! framing, decoding, state, planner, orders and encoding, on the log's own
//! clock. Every log goes through without a panic and against its golden
//! file (what was decoded per sentence kind, rejected per reason, the
//! cycles, alarms and sentences sent): the project's logs in fixtures/logs
//! (`X.nmea.chk` beside each) and the external corpus's (expected files in
//! tests/external/). `PONTUS_BLESS=1 cargo test --test replay` rewrites the
//! golden files (docs/testing.md). The encounters in fixtures/logs raise the
//! alarms they must; every sentence sent parses back within 82 characters;
//! a replay never orders the rudder unless allowed.

use external::Corpus;
use pontus::config::{Config, SteerBy};
use pontus::daemon::replay::{Pace, Summary, TimeSource, replay};
use pontus::model::{Domain, RudderArc, Shape};
use pontus::nmea::{self, DecodeOptions, Framer, FramerOptions, RejectCounts, RejectReason};
use pontus::plan::{HoldCourse, Method, Plan, Planner, Problem, finish};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod external;
mod golden;

const LOGS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/logs/");

/// Replays `lines` with `planner`; returns the summary and the count of
/// each sentence sent, every one checked to parse back.
fn run(
    lines: Vec<Vec<u8>>,
    planner: &mut dyn Planner,
    steering: bool,
    allow: bool,
) -> (Summary, BTreeMap<String, u64>) {
    let cfg = Config::default_config().unwrap();
    let mut sent: BTreeMap<String, u64> = BTreeMap::new();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let summary = rt.block_on(replay(&cfg, lines, planner, steering, Pace::Fast, allow, |o| {
        assert!(o.line.len() <= nmea::MAX_SENTENCE_LEN, "{:?}", o.line);
        let s = nmea::decode_line(&o.line, &FramerOptions::default(), &DecodeOptions::default())
            .unwrap_or_else(|e| panic!("sent a sentence that does not parse back: {:?}: {e}", o.line));
        *sent.entry(s.id().to_string()).or_default() += 1;
    }));
    (summary, sent)
}

fn time_source(t: TimeSource) -> &'static str {
    match t {
        TimeSource::LogStamp => "log stamp",
        TimeSource::TagBlock => "tag block",
        TimeSource::SentenceTime => "sentence time",
        TimeSource::LineRate => "line rate",
    }
}

/// What the framer and decoder make of a log read as lines, each line
/// framed on its own as the gateway frames a replayed line.
#[derive(Debug, Default)]
struct Decoded {
    by_kind: BTreeMap<&'static str, u64>,
    rejects: RejectCounts,
    /// The first reject of each reason: line number and the reject.
    first: BTreeMap<RejectReason, (usize, String)>,
}

fn decode_lines(lines: &[Vec<u8>]) -> Decoded {
    let mut d = Decoded::default();
    for (n, line) in lines.iter().enumerate() {
        let mut framer = Framer::new(FramerOptions::default());
        let mut results = framer.push(line);
        results.extend(framer.flush());
        for r in results {
            let outcome =
                r.and_then(|f| nmea::decode(&f, &DecodeOptions::default()).map_err(|e| e.to_reject(&f)));
            match outcome {
                Ok(s) => *d.by_kind.entry(s.id()).or_default() += 1,
                Err(e) => {
                    d.rejects.add(e.reason);
                    d.first.entry(e.reason).or_insert((n + 1, e.to_string()));
                }
            }
        }
    }
    d
}

/// The golden text of one log: `name` as the header gives it. Replayed
/// with the course held and no orders allowed, so that it depends on the
/// gateway, not on a planner's tuning.
fn golden_text(name: &str, lines: Vec<Vec<u8>>) -> String {
    let d = decode_lines(&lines);
    let (s, sent) = run(lines, &mut HoldCourse, false, false);
    // A replay never orders the rudder, and always says it is one.
    assert!(!sent.contains_key("HTC") && !sent.contains_key("ROR"), "{name}: {sent:?}");
    assert!(s.alarms.contains(&1), "{name}: {:?}", s.alarms);
    assert_eq!(s.stats.encode_errors, 0, "{name}");
    // The gateway counted what the framer and decoder give line by line.
    assert_eq!(s.stats.sentences, d.by_kind.values().sum::<u64>(), "{name}: sentences decoded");
    assert_eq!(s.stats.rejects, d.rejects, "{name}: rejects");

    let mut t = format!(
        "# What `pontus replay --fast` makes of {name} (course held, no orders).\n\
         # Regenerate with `{}`; docs/testing.md.\n",
        golden::BLESS_COMMAND
    );
    t.push_str(&format!("lines {}\n", s.lines));
    t.push_str(&format!("time source {}\n", time_source(s.time_source)));
    t.push_str(&format!("seconds {:.1}\n", s.duration_s));
    for (kind, n) in &d.by_kind {
        t.push_str(&format!("decoded {kind} {n}\n"));
    }
    for (reason, n) in d.rejects.iter() {
        match d.first.get(&reason) {
            Some((line, reject)) => {
                t.push_str(&format!("rejected {reason} {n} (first, line {line}: {reject})\n"))
            }
            None => t.push_str(&format!("rejected {reason} {n}\n")),
        }
    }
    let ignored: BTreeMap<_, _> = s.stats.ignored.iter().collect();
    for (why, n) in ignored {
        t.push_str(&format!("ignored {why} {n}\n"));
    }
    t.push_str(&format!("cycles {}\n", s.stats.cycles));
    let alarms: Vec<String> = s.alarms.iter().map(|a| format!("{a:03}")).collect();
    t.push_str(&format!("alarms {}\n", alarms.join(" ")));
    for (kind, n) in &sent {
        t.push_str(&format!("sent {kind} {n}\n"));
    }
    t
}

/// Files in `dir` whose name ends with `suffix`, sorted.
fn files_ending(dir: &Path, suffix: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(suffix))
        .collect();
    v.sort();
    v
}

/// The project's own logs, fixtures/logs/*.nmea, each against its golden
/// file `X.nmea.chk` beside it; a golden file without its log fails too.
#[test]
fn every_project_log_against_its_golden_file() {
    let dir = Path::new(LOGS);
    let logs = files_ending(dir, ".nmea");
    assert!(!logs.is_empty(), "no log in fixtures/logs");
    let chk: Vec<String> = files_ending(dir, ".nmea.chk");
    let mut failures = Vec::new();
    for stale in chk.iter().filter(|c| !logs.contains(&c.trim_end_matches(".chk").to_string())) {
        failures.push(format!("fixtures/logs/{stale}: a golden file without its log"));
    }
    for log in &logs {
        let lines = pontus::io::read_log(&dir.join(log)).unwrap();
        let text = golden_text(&format!("fixtures/logs/{log}"), lines);
        if let Err(e) = golden::check(&dir.join(format!("{log}.chk")), &text) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The external corpus's logs, each against its expected file in
/// tests/external/<folder>/<log>.chk. Every log on disk has one, and every
/// expected file has its log, so a log added to or lost from the corpus
/// fails until the expected files follow.
///
/// What the rejects are: the `#` header lines of the gpsd logs and the gpsd
/// JSON header of the Skytraq log (framing: a byte stream has no comments),
/// the `#ECxxx` lines of the stupan capture, the spliced fragments of
/// triton400, isync and the GoFree VLW garbage lines (framing), garmin48's
/// one-digit `*7` and the unpadded one-digit checksums of Hakefjord's RSA
/// and stupan's XDR (checksum), a `$`/`!` inside a gpsd comment that starts
/// a "sentence" without checksum, and everything pontus does not read (RMC,
/// GSV, AIS, ...) as unknown sentences.
#[test]
fn every_external_log_against_its_expected_file() {
    let Some(corpus) = Corpus::find("replay::every_external_log_against_its_expected_file") else { return };
    let logs = corpus.logs();
    assert!(!logs.is_empty(), "no log in the external corpus at {}", corpus.root().display());
    let expected_dir = PathBuf::from(external::EXPECTED);
    let mut failures = Vec::new();
    for folder in std::fs::read_dir(&expected_dir).unwrap().filter_map(|e| e.ok()) {
        if !folder.path().is_dir() {
            continue;
        }
        let name = folder.file_name().to_string_lossy().into_owned();
        for chk in files_ending(&folder.path(), ".chk") {
            let log = format!("{name}/{}", chk.trim_end_matches(".chk"));
            if !logs.contains(&log) {
                failures.push(format!(
                    "tests/external/{log}.chk: its log is not in the corpus at {}",
                    corpus.root().display()
                ));
            }
        }
    }
    for log in &logs {
        let lines = pontus::io::read_log(&corpus.path(log)).unwrap_or_else(|e| panic!("{log}: {e}"));
        let text = golden_text(&format!("{log} of the external corpus"), lines);
        let path = expected_dir.join(format!("{log}.chk"));
        if golden::blessing() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        }
        if let Err(e) = golden::check(&path, &text) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_golden_mismatch_shows_a_readable_diff() {
    let old = "lines 10\ndecoded GGA 4\ndecoded HDT 2\nrejected checksum 1\ncycles 3\n";
    let new = "lines 10\ndecoded GGA 5\ndecoded HDT 2\nrejected checksum 1\ncycles 3\nsent TXT 3\n";
    assert_eq!(
        golden::diff(old, new),
        "  lines 10\n- decoded GGA 4\n+ decoded GGA 5\n  decoded HDT 2\n  rejected checksum 1\n  cycles 3\n+ sent TXT 3\n"
    );
    if golden::blessing() {
        return;
    }
    let path = std::env::temp_dir().join(format!("pontus-golden-{}.chk", std::process::id()));
    std::fs::write(&path, old).unwrap();
    let err = golden::check(&path, new).unwrap_err();
    assert!(
        err.contains("- decoded GGA 4\n+ decoded GGA 5\n") && err.contains(golden::BLESS_COMMAND),
        "{err}"
    );
    assert!(golden::check(&path, old).is_ok());
    std::fs::remove_file(&path).unwrap();
    let err = golden::check(&path, new).unwrap_err();
    assert!(err.contains("no golden file"), "{err}");
}

/// A planner that turns whenever a target is planned against.
struct TurnOnThreat;

impl Planner for TurnOnThreat {
    fn method(&self) -> Method {
        Method::Pmp
    }
    fn plan(&mut self, p: &Problem) -> Plan {
        let arcs = [RudderArc { duration: 20.0, rudder: 0.2 }, RudderArc { duration: 20.0, rudder: -0.2 }];
        finish(p, Method::Pmp, p.speed, if p.targets.is_empty() { &[] } else { &arcs }, Default::default())
    }
}

fn encounter(name: &str) -> Vec<Vec<u8>> {
    pontus::io::read_log(std::path::Path::new(&format!("{LOGS}{name}"))).unwrap()
}

/// The target alarms a scenario must raise on the course held: every
/// target whose straight-line CPA lies below Ds ahead in time, or that
/// starts inside Ds (alarm 100 + its number), computed from the scenario
/// file with `geo::cpa`, not from the log.
fn expected_target_alarms(scenario: &str) -> Vec<u16> {
    let p = format!("{}/fixtures/scenarios/{scenario}", env!("CARGO_MANIFEST_DIR"));
    let s = pontus::scenario::Scenario::load(std::path::Path::new(&p)).unwrap();
    let own = pontus::geo::Vec2::velocity(s.own_speed, s.own_course);
    let mut v: Vec<u16> = s
        .targets
        .iter()
        .filter(|t| {
            let c = pontus::geo::cpa(t.pos, t.vel - own);
            (c.distance < s.safe_distance && c.tcpa >= 0.0) || t.pos.norm() < s.safe_distance
        })
        .map(|t| 100 + t.id as u16)
        .collect();
    v.sort();
    v
}

#[test]
fn the_paper_encounters_raise_their_target_alarms() {
    for name in ["lisowski2024-j2", "lisowski2024-j18", "lisowski2024-j34"] {
        let (s, sent) = run(encounter(&format!("{name}.nmea")), &mut HoldCourse, false, false);
        assert_eq!(s.time_source, TimeSource::TagBlock, "{name}");
        assert_eq!(s.stats.rejects.total(), 0, "{name}");
        let targets: Vec<u16> = s.alarms.iter().copied().filter(|a| *a >= 100).collect();
        assert_eq!(targets, expected_target_alarms(&format!("{name}.toml")), "{name}: {:?}", s.alarms);
        // Replay mode, and nothing wrong with own ship's data.
        assert_eq!(s.alarms.iter().filter(|a| **a < 100).collect::<Vec<_>>(), [&1], "{name}");
        assert!(!sent.contains_key("HTC"), "{name}");
        // One advisory a cycle.
        assert_eq!(sent.get("TXT").copied(), Some(s.stats.cycles), "{name}: {sent:?}");
    }
}

#[test]
fn replay_orders_the_rudder_only_when_allowed() {
    // Not allowed: a steering planner's HTCs are withdrawals (stand-alone
    // mode S, no rudder or heading to steer), never an order.
    let cfg = Config::default_config().unwrap();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let mut htc = 0;
    let lines = encounter("lisowski2024-j2.nmea");
    rt.block_on(replay(
        &cfg,
        lines,
        &mut TurnOnThreat,
        true,
        Pace::Fast,
        false,
        |o| match nmea::decode_line(&o.line, &FramerOptions::default(), &DecodeOptions::default()) {
            Ok(nmea::Sentence::Htc(h)) => {
                assert_eq!(h.control.steering_mode, Some(nmea::SteeringMode::StandAlone), "{}", o.line);
                assert!(
                    h.control.rudder_angle.is_none() && h.control.heading_to_steer.is_none(),
                    "{}",
                    o.line
                );
                htc += 1;
            }
            Ok(nmea::Sentence::Ror(r)) => panic!("a rudder order status while not allowed: {r:?}"),
            _ => {}
        },
    ));
    assert!(htc > 100, "{htc} withdrawals");
    let (s, sent) = run(encounter("lisowski2024-j2.nmea"), &mut TurnOnThreat, true, true);
    assert!(s.rudder_orders > 100, "{}", s.rudder_orders);
    // Steered by heading (the default `steer`): HTC in mode H, no ROR.
    assert_eq!(sent.get("ROR"), None, "{sent:?}");
    assert!(s.alarms.contains(&1));
}

/// The j = 2 encounter's first two minutes replayed with orders allowed
/// under `cfg` and the planner it names: the summary, the advisories, the
/// plan details and the orders (HTC) sent. Steered by heading (the
/// default), each HTC orders a heading well off 000 in mode H, the first to
/// port; with `steer = "rudder"`, the plan's rudder in mode R.
fn steer_j2(cfg: &Config) -> (Summary, Vec<String>, Vec<nmea::Ppnt>, u64) {
    // Target 1 closes to 0.44 nm on the course held, so a steering planner
    // alters course at once.
    let lines: Vec<Vec<u8>> = encounter("lisowski2024-j2.nmea").into_iter().take(800).collect();
    let (mut planner, steering) = pontus::daemon::planner_for(cfg).unwrap();
    assert!(steering, "{:?} steers", cfg.planner);
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let (mut txt, mut ppnt, mut htc) = (Vec::new(), Vec::new(), 0);
    let s = rt.block_on(replay(cfg, lines, planner.as_mut(), steering, Pace::Fast, true, |o| {
        let s = nmea::decode_line(&o.line, &FramerOptions::default(), &DecodeOptions::default()).unwrap();
        match s {
            nmea::Sentence::Txt(t) => txt.push(t.text),
            nmea::Sentence::Ppnt(p) => ppnt.push(p),
            nmea::Sentence::Htc(h) => {
                match cfg.steer {
                    SteerBy::Rudder => {
                        assert_eq!(h.control.steering_mode, Some(nmea::SteeringMode::RudderControl))
                    }
                    SteerBy::Heading => {
                        assert_eq!(h.control.steering_mode, Some(nmea::SteeringMode::HeadingControl));
                        let to = h.control.heading_to_steer.map_or(f64::NAN, |d| d.0);
                        // The recorded ship never turns: as target 1 closes,
                        // the port alteration it needs grows, and a plan may
                        // go to starboard once that is the shorter way.
                        let port = to > 270.0 && to < 350.0;
                        assert!(port || (to > 10.0 && to < 90.0), "heading to steer {to}");
                        assert!(port || htc > 0, "the first order is to port, not {to}");
                    }
                }
                htc += 1;
            }
            _ => {}
        }
    }));
    (s, txt, ppnt, htc)
}

/// The default configuration with `planner` and `extra` keys, on the
/// paper's problem (no COLREGs duties: the recording is the paper's j = 2,
/// its plans the ones PROBLEM.md asks).
fn config(planner: &str, extra: &str) -> Config {
    let text = format!("planner = \"{planner}\"\n{extra}\n[colregs]\nenabled = false\n");
    Config::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn the_maximum_principle_planner_steers_a_replay_when_allowed() {
    for steer in ["heading", "rudder"] {
        let (s, txt, ppnt, htc) = steer_j2(&config("pmp", &format!("steer = \"{steer}\"\n")));
        assert!(s.stats.plans > 100, "{:?}", s.stats);
        // The recorded ship never turns: after a minute the bridge is told.
        assert!(s.alarms.contains(&pontus::orders::ALARM_HELM), "{:?}", s.alarms);
        assert_eq!(htc, s.stats.cycles, "an order every cycle");
        assert!(txt.iter().all(|t| t.starts_with("ALTER ") && t.contains("; BACK ON 000 AT 10:")), "{txt:?}");
        assert!(
            ppnt.iter()
                .all(|p| p.method == pontus::plan::Method::Pmp && p.feasible && p.alteration.0.abs() > 10.0)
        );
    }
}

#[test]
fn the_dp_planner_steers_a_replay_when_allowed() {
    for steer in ["heading", "rudder"] {
        let cfg = config("dp", &format!("steer = \"{steer}\"\n"));
        assert_eq!(cfg.planner, pontus::plan::Method::Dp);
        let (s, txt, ppnt, htc) = steer_j2(&cfg);
        // Target 1's alarm and the replay's; a plan and an order every cycle.
        assert!(s.alarms.contains(&101) && s.alarms.contains(&1), "{steer}: {:?}", s.alarms);
        assert!(s.stats.cycles > 100 && s.stats.plans == s.stats.cycles, "{steer}: {:?}", s.stats);
        assert_eq!(htc, s.stats.cycles, "{steer}: an order every cycle");
        assert!(
            txt.iter().all(|t| t.starts_with("ALTER ") && t.contains("; BACK ON 000 AT 10:")),
            "{steer}: {txt:?}"
        );
        assert!(
            ppnt.iter()
                .all(|p| p.method == pontus::plan::Method::Dp && p.feasible && p.alteration.0.abs() > 10.0),
            "{steer}: {ppnt:?}"
        );
    }
}

/// A planner that hands every problem on to another and keeps its domains.
struct Recording {
    inner: Box<dyn Planner + Send>,
    domains: Vec<(Domain, Shape)>,
}

impl Planner for Recording {
    fn method(&self) -> Method {
        self.inner.method()
    }
    fn plan(&mut self, p: &Problem) -> Plan {
        self.domains.push((p.domain, p.shape));
        self.inner.plan(p)
    }
}

#[test]
fn the_configured_domain_reaches_every_cycles_problem() {
    let nm = 1852.0;
    let lines: Vec<Vec<u8>> = encounter("lisowski2024-j2.nmea").into_iter().take(800).collect();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let mut first_plans = Vec::new();
    for (table, shape) in [
        (
            "[domain]\nkind = \"ellipse\"\nalong_nm = 1.5\nacross_nm = 0.8\nahead_nm = 0.5\n",
            Shape::Ellipse { along: 1.5 * nm, across: 0.8 * nm, ahead: 0.5 * nm },
        ),
        ("", Shape::Circle { radius: nm }),
    ] {
        let cfg = config("dp", table);
        assert_eq!(cfg.domain, shape);
        let (inner, steering) = pontus::daemon::planner_for(&cfg).unwrap();
        let mut planner = Recording { inner, domains: Vec::new() };
        let mut ppnt = Vec::new();
        let s = rt.block_on(replay(&cfg, lines.clone(), &mut planner, steering, Pace::Fast, true, |o| {
            if let Ok(nmea::Sentence::Ppnt(p)) =
                nmea::decode_line(&o.line, &FramerOptions::default(), &DecodeOptions::default())
            {
                ppnt.push(p);
            }
        }));
        // Every cycle's problem carries the shape, and its smooth envelope
        // (the ellipse itself) for the maximum principle.
        assert_eq!(planner.domains.len() as u64, s.stats.cycles, "{table}");
        assert!(planner.domains.iter().all(|d| *d == (shape.envelope(), shape)), "{table}");
        // Plans around it, measured against it.
        assert!(ppnt.iter().all(|p| p.method == pontus::plan::Method::Dp && p.feasible), "{table}: {ppnt:?}");
        first_plans.push(ppnt.first().map(|p| (p.alteration.0, p.path_loss_m)));
    }
    // The ellipse (longer along the target's course, centred ahead of it)
    // is planned around: another manoeuvre than the circle's.
    assert_ne!(first_plans[0], first_plans[1], "{first_plans:?}");
}
