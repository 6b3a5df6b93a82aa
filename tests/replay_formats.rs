//! Replay reads Signal K's and OpenCPN's VDR CSV logs as it reads raw NMEA
//! with TAG blocks, on the same clock: one minute of j = 2 from a yacht's
//! instruments (RMC, HDG, TTM; `pontus sim --own-ship rmc-hdg`) in all
//! three wrappings gives the same sentences, seconds and cycles.

mod external;

use pontus::config::Config;
use pontus::daemon::log_formats::LogFormat;
use pontus::daemon::replay::{Pace, Summary, TimeSource, replay};
use pontus::plan::HoldCourse;

fn replayed(path: &str) -> Summary {
    let lines = pontus::io::read_log(std::path::Path::new(path)).unwrap();
    let cfg = Config::default_config().unwrap();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(replay(&cfg, lines, &mut HoldCourse, false, Pace::Fast, false, |_| {}))
}

const LOGS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/logs/");

#[test]
fn signalk_and_vdr_csv_logs_replay_as_the_raw_log_on_its_clock() {
    let raw = replayed(&format!("{LOGS}yacht-j2.nmea"));
    let sk = replayed(&format!("{LOGS}yacht-j2.signalk.log"));
    let vdr = replayed(&format!("{LOGS}yacht-j2.vdr.csv"));
    assert_eq!((raw.format, raw.time_source), (LogFormat::Raw, TimeSource::TagBlock));
    assert_eq!((sk.format, sk.time_source), (LogFormat::SignalK, TimeSource::LogStamp));
    assert_eq!((vdr.format, vdr.time_source), (LogFormat::VdrCsv, TimeSource::LogStamp));
    // Signal K's NMEA 2000 and JSON lines, VDR's NMEA 2000 row: left out.
    assert_eq!((raw.skipped, sk.skipped, vdr.skipped), (0, 2, 1));
    for s in [&sk, &vdr] {
        assert_eq!(s.stats.sentences, raw.stats.sentences);
        assert_eq!(s.stats.rejects, raw.stats.rejects);
        assert_eq!(s.duration_s, raw.duration_s);
        assert_eq!(s.stats.cycles, raw.stats.cycles);
    }
    assert!((raw.duration_s - 60.0).abs() < 1e-9, "{}", raw.duration_s);
    assert_eq!(raw.stats.sentences, 224);
    assert_eq!(raw.stats.rejects.total(), 0);
    // The sources are the formats' own: Signal K's stream; VDR's rows name
    // none (the plugin leaves the id empty), so all are one.
    assert_eq!(sk.sources, ["N"]);
    assert_eq!(vdr.sources, ["vdr"]);
    // Own ship whole from RMC and HDG (no ROT, no log): no own-ship alarm
    // (010-013) after the first cycle, and the CPA alarm on target 1.
    for s in [&raw, &sk] {
        assert!(s.alarms.contains(&101), "{:?}", s.alarms);
        assert!(!s.alarms.contains(&10) && !s.alarms.contains(&13), "{:?}", s.alarms);
    }
}

/// OpenCPN's VDR recording from signalk-server#1811 (raw NMEA, as the
/// plugin writes by default) takes its clock from its RMC and GGA.
#[test]
fn an_opencpn_vdr_recording_replays_on_its_sentence_times() {
    let Some(corpus) = external::Corpus::find("replay_formats::opencpn_vdr") else { return };
    let s = replayed(&corpus.path("issue-threads/signalk-server-1811-vdr-excerpt.log").to_string_lossy());
    assert_eq!((s.format, s.time_source), (LogFormat::Raw, TimeSource::SentenceTime));
    assert!(s.stats.sentences >= 8, "{:?}", s.stats);
}
