//! The texts the bridge reads name a target the radar and AIS both report
//! by its TTM number, MMSI and name (`TGT 1 / MMSI 219000001 "TARGET 1"`),
//! shortened to fit each sentence: ALR (the whole line within 82
//! characters), ALF's 32-character description, TXT's 61 characters, and
//! the info log line of a new manoeuvre. The simulated j = 2 sends its
//! ships as AIS and ARPA TTM at once.

mod loop_support;

use pontus::config::Config;
use pontus::daemon::gateway::manoeuvre_words;
use pontus::nmea::{self, DecodeOptions, FramerOptions, Sentence};
use pontus::plan::Planner;
use pontus::scenario::Scenario;
use pontus::sim::ais::{TARGET_MMSI_BASE, TargetWire};
use pontus::sim::record::{TICK_S, lines_due};
use pontus::sim::{SimOptions, Simulation};

#[test]
fn alerts_advisories_and_the_manoeuvre_log_name_a_fused_target() {
    let path = format!("{}/fixtures/scenarios/lisowski2024-j2.toml", env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::load(std::path::Path::new(&path)).unwrap();
    let mut gw = loop_support::stdin_gateway();
    let mut sim = Simulation::new(&s, SimOptions { targets: TargetWire::Both, ..SimOptions::default() });
    let mmsi = TARGET_MMSI_BASE + 1;
    let fused = format!("TGT 1 / MMSI {mmsi} \"TARGET 1\"");
    let (mut alr, mut alf, mut txt) = (Vec::new(), Vec::new(), Vec::new());
    let (mut log_line, mut ruled_line) = (None, None);
    let ticks_per_cycle = (Config::default_config().unwrap().cycle_s / TICK_S).round() as usize;
    for k in 0..60 * ticks_per_cycle {
        if k > 0 {
            sim.step(TICK_S);
        }
        let now = sim.time();
        let lines = lines_due(&mut sim, false).unwrap();
        gw.bytes(0, lines.concat().as_bytes(), now, sim.unix_time());
        if k % ticks_per_cycle != ticks_per_cycle - 1 {
            continue;
        }
        let w = gw.snapshot(now);
        // Once fused and named, the planner's manoeuvre for target 1, as
        // the daemon logs it.
        if log_line.is_none()
            && w.targets.iter().any(|t| t.label() == fused)
            && let Some(problem) = gw.problem(&w)
        {
            // (The paper's plan, without the COLREGs duties: the one that
            // turns for target 1.)
            let paper = pontus::plan::Problem { rules: None, ..problem.clone() };
            let plan = pontus::plan::pmp::Pmp::default().plan(&paper);
            assert!(plan.is_manoeuvre(), "j = 2 needs one");
            log_line = Some(manoeuvre_words(&plan, problem.course, &w.targets));
            // Held to the rules (the shipped default), the line names the
            // duty and its rule first.
            assert!(problem.rules.is_some(), "the shipped config holds plans to the COLREGs");
            let ruled = pontus::plan::pmp::Pmp::default().plan(&problem);
            ruled_line = Some(manoeuvre_words(&ruled, problem.course, &w.targets));
        }
        for o in gw.outputs(&w, now, sim.unix_time()) {
            assert!(o.line.len() <= nmea::MAX_SENTENCE_LEN, "{}", o.line);
            let parsed = nmea::decode_line(&o.line, &FramerOptions::default(), &DecodeOptions::default())
                .unwrap_or_else(|e| panic!("{}: {e}", o.line));
            match parsed {
                Sentence::Alr(a) => alr.push(a.text),
                Sentence::Alf(a) if a.number == 2 => alf.push(a.text),
                Sentence::Txt(t) => txt.push(t.text),
                _ => {}
            }
        }
    }
    let log_line = log_line.expect("target 1 fused with its AIS name within a minute");
    eprintln!(
        "log: {log_line}\nlog with the rules: {ruled_line:?}\nALR: {:?}\nALF: {:?}\nTXT: {:?}",
        alr.last(),
        alf.last(),
        txt.last()
    );
    // The log has no length limit: the whole identity.
    assert!(log_line.starts_with("ALTER ") && log_line.contains(&format!(" for {fused} CPA ")), "{log_line}");
    let ruled = ruled_line.unwrap_or_default();
    let rule_at = ruled.find(" (R1").unwrap_or(usize::MAX);
    assert!(rule_at < ruled.find("): ALTER ").unwrap_or(0) && ruled.contains(" / MMSI "), "{ruled}");
    // ALR: `TGT 1 / MMSI 219000001 "TARGET 1"` (33) and `CPA 0.44NM TCPA
    // 7.4MIN` do not fit 51 characters: the name stays, the MMSI goes.
    let named: Vec<&String> = alr.iter().filter(|t| t.starts_with("TGT 1 ")).collect();
    assert!(!named.is_empty(), "{alr:?}");
    let last = named.last().unwrap();
    assert!(last.starts_with("TGT 1 \"TARGET 1\" CPA ") && last.contains(" TCPA "), "{alr:?}");
    // ALF's description: the identity, the MMSI first, as whole as 32
    // characters allow (ALR beside it has the numbers).
    assert!(alf.iter().any(|t| *t == format!("TGT 1 / MMSI {mmsi} \"TARGET\"")), "{alf:?}");
    // TXT (a monitor: no plan in force): the worst target whole in 61.
    let advice = txt.last().unwrap();
    assert!(advice.starts_with(&format!("NO PLAN; {fused} CPA ")), "{txt:?}");
    for t in alr.iter().chain(&alf).chain(&txt) {
        assert!(!t.contains('^') && t.matches('"').count() % 2 == 0, "{t}");
    }
}
