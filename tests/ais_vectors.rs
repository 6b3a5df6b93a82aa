//! AIS decoding against vectors made by others: pyais's encoder (our
//! fixtures/ais/pyais-vectors.tsv, written once by make_pyais_vectors.py
//! there) and gpsd's decoded reports of real receiver logs (its .chk files
//! in the external corpus: read through PONTUS_FIXTURES_EXTERNAL, skipped
//! when that is absent). Every sentence goes through the framer, the VDM
//! decoder and the fragment joiner, as the daemon reads them.

use pontus::nmea::ais::{AisMessage, Dimensions, Motion};
use pontus::nmea::{DecodeOptions, FramerOptions, Sentence, decode_line};
use pontus::state::SourceId;
use pontus::state::ais::{FragmentCounts, Fragments};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn external() -> Option<PathBuf> {
    let dir = std::env::var_os("PONTUS_FIXTURES_EXTERNAL").map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures-external"))
    });
    dir.is_dir().then_some(dir)
}

/// Feeds one line; the message when it completed one.
fn feed(f: &mut Fragments, line: &str, now: f64) -> Option<AisMessage> {
    let s = decode_line(line, &FramerOptions::default(), &DecodeOptions::default())
        .unwrap_or_else(|e| panic!("{line}: {e}"));
    let (v, own) = match s {
        Sentence::Vdm(v) => (v, false),
        Sentence::Vdo(v) => (v, true),
        other => panic!("{line}: {other:?}"),
    };
    let bits = f.push(&v, SourceId(0), own, now).ok()?;
    Some(AisMessage::decode(&bits).unwrap_or_else(|e| panic!("{line}: {e}")))
}

fn num(j: &Value, k: &str) -> f64 {
    j[k].as_f64().unwrap_or_else(|| panic!("{k} in {j}"))
}
fn text(j: &Value, k: &str) -> Option<String> {
    j[k].as_str().map(str::to_string).filter(|s| !s.is_empty())
}
fn close(ours: Option<f64>, theirs: Option<f64>, tol: f64) -> bool {
    match (ours, theirs) {
        (Some(a), Some(b)) => (a - b).abs() <= tol,
        (None, None) => true,
        _ => false,
    }
}
/// `v` unless it is the not-available code `na`.
fn unless(v: f64, na: f64) -> Option<f64> {
    (v != na).then_some(v)
}
fn dims(j: &Value) -> Option<Dimensions> {
    let d = Dimensions {
        to_bow: num(j, "to_bow") as u16,
        to_stern: num(j, "to_stern") as u16,
        to_port: num(j, "to_port") as u8,
        to_starboard: num(j, "to_starboard") as u8,
    };
    (d.length() + d.beam() > 0.0).then_some(d)
}

/// The position, speed, course and heading both classes report, against
/// pyais's scaled values (its not-available codes must come out as None).
fn motion_matches(p: &Motion, j: &Value) -> bool {
    close(p.lat.map(|d| d.0), unless(num(j, "lat"), 91.0), 1e-5)
        && close(p.lon.map(|d| d.0), unless(num(j, "lon"), 181.0), 1e-5)
        && close(p.sog.map(|k| k.0), unless(num(j, "speed"), 102.3), 1e-9)
        && close(p.cog.map(|d| d.0), unless(num(j, "course"), 360.0), 1e-9)
        && close(p.heading.map(|d| d.0), unless(num(j, "heading"), 511.0), 0.0)
}

/// pyais's values are scaled (degrees, knots); its not-available codes
/// must come out as None.
fn check_pyais(m: &AisMessage, j: &Value) -> Result<(), String> {
    let mmsi = num(j, "mmsi") as u32;
    let ok = m.mmsi() == mmsi
        && match m {
            AisMessage::ClassA(p) => {
                motion_matches(&p.motion, j)
                    && p.turn.is_none() == (num(j, "turn") == -128.0)
                    && p.status.0 == num(j, "status") as u8
                    && f64::from(p.motion.second) == num(j, "second")
            }
            AisMessage::ClassB(p) => {
                motion_matches(&p.motion, j) && p.carrier_sense == j["cs"].as_bool().unwrap_or(false)
            }
            AisMessage::ClassBExtended(p, s) => {
                close(p.motion.lat.map(|d| d.0), Some(num(j, "lat")), 1e-5)
                    && close(p.motion.sog.map(|k| k.0), Some(num(j, "speed")), 1e-9)
                    && close(p.motion.heading.map(|d| d.0), Some(num(j, "heading")), 0.0)
                    && s.name == text(j, "shipname")
                    && s.ship_type.map(f64::from) == Some(num(j, "ship_type"))
                    && s.dimensions == dims(j)
            }
            AisMessage::StaticVoyage(s) => {
                s.name == text(j, "shipname")
                    && s.call_sign == text(j, "callsign")
                    && s.destination == text(j, "destination")
                    && s.imo.map(f64::from) == Some(num(j, "imo"))
                    && s.ship_type.map(f64::from) == Some(num(j, "ship_type"))
                    && close(s.draught, Some(num(j, "draught")), 1e-9)
                    && s.dimensions == dims(j)
            }
            AisMessage::StaticB(s) if num(j, "partno") == 0.0 => {
                s.part == Some(0) && s.name == text(j, "shipname")
            }
            AisMessage::StaticB(s) => {
                s.part == Some(1)
                    && s.call_sign == text(j, "callsign")
                    && s.ship_type.map(f64::from) == Some(num(j, "ship_type"))
                    && s.dimensions == dims(j)
            }
            AisMessage::LongRange(l) => {
                close(l.lat.map(|d| d.0), unless(num(j, "lat"), 91.0), 1e-3)
                    && close(l.lon.map(|d| d.0), unless(num(j, "lon"), 181.0), 1e-3)
                    && close(l.sog.map(|k| k.0), unless(num(j, "speed"), 63.0), 0.0)
                    && close(l.cog.map(|d| d.0), unless(num(j, "course"), 511.0), 0.0)
                    && l.status.0 == num(j, "status") as u8
            }
            AisMessage::Other { .. } => false,
        };
    if ok { Ok(()) } else { Err(format!("ours {m:?}\ntheirs {j}")) }
}

#[test]
fn pyais_vectors() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/ais/pyais-vectors.tsv"))
            .expect("fixtures/ais/pyais-vectors.tsv");
    let mut f = Fragments::default();
    let mut types = Vec::new();
    for (n, row) in text.lines().filter(|l| !l.starts_with('#')).enumerate() {
        let (lines, json) = row.split_once('\t').expect("two columns");
        let j: Value = serde_json::from_str(json).expect("JSON");
        let mut got = None;
        for l in lines.split(' ') {
            got = feed(&mut f, l, n as f64);
        }
        let m = got.unwrap_or_else(|| panic!("row {n}: no message from {lines}"));
        check_pyais(&m, &j).unwrap_or_else(|e| panic!("row {n}: {e}"));
        types.push(m.message_type());
    }
    assert_eq!(types, [1, 1, 2, 3, 5, 18, 19, 24, 24, 27, 27]);
    assert_eq!(f.counts(), FragmentCounts { joined: 1, lost: 0, timed_out: 0, overflow: 0 });
}

/// gpsd's unscaled values: 1/10000 minute, tenths of knots and degrees,
/// with its own not-available codes passed through.
fn check_gpsd(m: &AisMessage, j: &Value) -> Result<(), String> {
    let raw = |v: Option<f64>, scale: f64, na: f64| v.map_or(na, |x| (x * scale).round());
    let pos = |lat: Option<f64>, lon: Option<f64>| {
        raw(lat, 600_000.0, 91.0 * 600_000.0) == num(j, "lat")
            && raw(lon, 600_000.0, 181.0 * 600_000.0) == num(j, "lon")
    };
    let course = |m: &Motion| {
        pos(m.lat.map(|d| d.0), m.lon.map(|d| d.0))
            && raw(m.cog.map(|d| d.0), 10.0, 3600.0) == num(j, "course")
            && raw(m.heading.map(|d| d.0), 1.0, 511.0) == num(j, "heading")
    };
    let speed = |m: &Motion| raw(m.sog.map(|k| k.0), 10.0, 1023.0) == num(j, "speed");
    let ok = m.mmsi() as f64 == num(j, "mmsi")
        && match m {
            AisMessage::ClassA(p) => {
                course(&p.motion)
                    && speed(&p.motion)
                    && p.turn.map_or(-128.0, f64::from) == num(j, "turn")
                    && f64::from(p.status.0) == num(j, "status")
            }
            AisMessage::ClassB(p) => {
                course(&p.motion) && speed(&p.motion) && p.carrier_sense == j["cs"].as_bool().unwrap_or(false)
            }
            AisMessage::ClassBExtended(p, s) => {
                course(&p.motion)
                    && s.name == text(j, "shipname")
                    && s.ship_type.map_or(0.0, f64::from) == num(j, "shiptype")
                    && s.dimensions == dims(j)
            }
            AisMessage::StaticVoyage(s) => {
                s.name == text(j, "shipname")
                    && s.call_sign == text(j, "callsign")
                    && s.destination == text(j, "destination")
                    && s.imo.map_or(0.0, f64::from) == num(j, "imo")
                    && s.ship_type.map_or(0.0, f64::from) == num(j, "shiptype")
                    && raw(s.draught, 10.0, 0.0) == num(j, "draught")
                    && s.dimensions == dims(j)
            }
            // gpsd merges parts A and B of one MMSI into one report: each
            // part must agree with what it carries.
            AisMessage::StaticB(s) if s.part == Some(0) => s.name == text(j, "shipname"),
            AisMessage::StaticB(s) => {
                s.call_sign == text(j, "callsign")
                    && s.ship_type.map_or(0.0, f64::from) == num(j, "shiptype")
                    && s.dimensions == dims(j)
            }
            AisMessage::LongRange(l) => {
                raw(l.lat.map(|d| d.0), 600.0, 91.0 * 600.0) == num(j, "lat")
                    && raw(l.lon.map(|d| d.0), 600.0, 181.0 * 600.0) == num(j, "lon")
            }
            AisMessage::Other { message_type, .. } => f64::from(*message_type) == num(j, "type"),
        };
    if ok { Ok(()) } else { Err(format!("ours {m:?}\ngpsd {j}")) }
}

#[test]
fn gpsd_reports_of_real_receivers() {
    let Some(dir) = external() else {
        eprintln!("skipped: no external fixtures (set PONTUS_FIXTURES_EXTERNAL)");
        return;
    };
    let mut by_type = BTreeMap::<u8, usize>::new();
    for (file, joined) in [("gpsd/ais-nmea.log.chk", 12), ("gpsd/ais_unpack_sixbit.log.chk", 7)] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let mut f = Fragments::default();
        let mut last: Option<AisMessage> = None;
        for (n, line) in text.lines().enumerate() {
            if line.starts_with('!') {
                if let Some(m) = feed(&mut f, line, n as f64 * 0.1) {
                    last = Some(m);
                }
            } else if line.starts_with("{\"class\":\"AIS\"") {
                let j: Value = serde_json::from_str(line).expect("JSON");
                let m =
                    last.as_ref().unwrap_or_else(|| panic!("{file}:{}: a report before any message", n + 1));
                check_gpsd(m, &j).unwrap_or_else(|e| panic!("{file}:{}: {e}", n + 1));
                *by_type.entry(m.message_type()).or_default() += 1;
            }
        }
        assert_eq!(f.counts(), FragmentCounts { joined, lost: 0, timed_out: 0, overflow: 0 }, "{file}");
    }
    // Every report gpsd made of these logs (its repeats included).
    let want: BTreeMap<u8, usize> =
        [(1, 197), (3, 33), (5, 24), (8, 9), (18, 10), (19, 2), (21, 3), (24, 8)].into_iter().collect();
    assert_eq!(by_type, want);
}
