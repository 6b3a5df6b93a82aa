//! Peer test vectors of the external corpus (tests/external/mod.rs:
//! `*/vectors.tsv`, gpsd's vectors-from-chk.tsv and the sentences quoted in
//! issue threads) against
//! `nmea::decode`/`encode`. One test per file; each reports every failing
//! line. Knows only the `nmea` API.
//!
//! Rules applied to every line, whatever the peer expected:
//! - a wrong checksum (`BAD`) is always rejected: peers decode those only
//!   with checksum checking off, which pontus never does;
//! - no checksum (`absent`) is rejected by default, and the line's expectation
//!   is then checked with `require_checksum: false`;
//! - no `$`/`!` is a framing reject (pynmea2 makes `$` optional; we do not);
//! - a sentence pontus does not read must frame and then be refused as an
//!   unknown sentence (its TAG block and talker are still checked).
//!
//! Where pontus decides differently from a peer on purpose, the line is in
//! [`DEVIATIONS`] with the reason, and that behaviour is asserted instead.

use pontus::nmea::{
    DecodeOptions, Frame, Framer, FramerOptions, Reject, RejectReason, Sentence, Tcpa, UtcTime, decode,
    encode, spec,
};
use pontus::units::Degrees;

use external::Corpus;

mod external;
mod tsv;

/// What pontus does instead of what the peer expects, and why.
#[derive(Debug, Clone, Copy)]
enum Deviation {
    /// We refuse the line, for this reason.
    Rejected(RejectReason),
    /// We decode a line the peer refuses or ignores.
    Accepted,
    /// Junk before the sentence is refused as framing, and the sentence
    /// after it is read: the framer resynchronises on `$` or `!`, as gpsd does.
    Resyncs,
    /// We decode it; its fields are checked by our own vectors
    /// (`fixtures/vectors/sentences.tsv`), not against this peer's key names.
    DecodedOwnVectors,
    /// We encode the decoded value as this exact string.
    EncodesAs(&'static str),
    /// The peer's value for this key is our "no value".
    NullInstead(&'static str),
}

/// (file, the vector's sentence, what we do, why).
const DEVIATIONS: &[(&str, &str, Deviation, &str)] = &[
    (
        "go-nmea",
        "s:Satelite_1,c:1553390539*62\\!AIVDM,1,1,,A,13M@ah0025QdPDTCOl`K6`nV00Sv,0*52",
        Deviation::Resyncs,
        "a TAG block without its opening `\\`: refused as framing, the VDM after it read",
    ),
    (
        "go-nmea",
        "$RAACN,220516,TCK,002,1,A,C*00",
        Deviation::DecodedOwnVectors,
        "ACN (bridge alert management)",
    ),
    (
        "go-nmea",
        "$VDALF,1,0,1,220516,B,A,S,SAL,001,1,2,0,My alarm*2c",
        Deviation::DecodedOwnVectors,
        "ALF (bridge alert management)",
    ),
    (
        "go-nmea",
        "$FBALC,02,01,03,01,FEB,01,02,03*0A",
        Deviation::DecodedOwnVectors,
        "ALC (bridge alert management)",
    ),
    (
        "go-nmea",
        "$FBALC,02,01,03,02,FEB,01,02,03,TEB,02,03,04*5f",
        Deviation::DecodedOwnVectors,
        "ALC with two entries",
    ),
    ("go-nmea", "$FBALC,02,01,03,00*4a", Deviation::DecodedOwnVectors, "ALC with no entry"),
    (
        "go-nmea",
        "abc$GPRMC,235236,A,3925.9479,N,11945.9211,W,44.7,153.6,250905,15.2,E,A*0C",
        Deviation::Resyncs,
        "junk before the `$`",
    ),
    (
        "nmea0183-signalk",
        "\\s:compass,c:1438489697*13\\$IIDBT,035.53,f,010.83,M,005.85,F*23",
        Deviation::Rejected(RejectReason::Checksum),
        "the test's TAG block checksum is wrong (computed 4F); Signal K does not check TAG checksums",
    ),
    (
        "nmea0183-signalk",
        "\\c:1438489697*5F\\$IIDBT,035.53,f,010.83,M,005.85,F*23",
        Deviation::Rejected(RejectReason::Checksum),
        "the test's TAG block checksum is wrong (computed 5A)",
    ),
    (
        "nmea0183-signalk",
        "$FTHSC,40.12,,39.11,M*0A",
        Deviation::Accepted,
        "an empty reference letter takes its standard place (first pair true); Signal K drops the sentence",
    ),
    (
        "nmea0183-signalk",
        "$FTHSC,40.12,T,39.11,*13",
        Deviation::Accepted,
        "an empty reference letter takes its standard place (second pair magnetic)",
    ),
    (
        "nmea0183-signalk",
        "$FTHSC,40.12,T,39.11,T*47",
        Deviation::Rejected(RejectReason::BadField),
        "two pairs both say T: which one is the heading is a guess, so the sentence is refused",
    ),
    (
        "nmea0183-signalk",
        "$FTHSC,40.12,M,39.11,M*47",
        Deviation::Rejected(RejectReason::BadField),
        "two pairs both say M",
    ),
    (
        "pynmea2",
        "$GPGGA,184353.07,1929.045,S,02410.506,E,1,04,2.6,200.0,M,-33.9,M,,0000*5E",
        Deviation::EncodesAs("$GPGGA,184353.07,1929.0450,S,02410.5060,E,1,04,2.6,200.0,M,-33.9,M,,0000*5E"),
        "we write 4 decimals of minutes; pynmea2 writes the text it read",
    ),
    (
        "pynmea2",
        "$GPGGA,201716.684,,,,,0,00,,,M,0.0,M,,0000*5F",
        Deviation::NullInstead("lat_deg"),
        "an empty latitude is no latitude, not 0.0",
    ),
    (
        "pynmea2",
        "$CCGPQ,GGA*2B",
        Deviation::Rejected(RejectReason::UnknownSentence),
        "queries are not supported",
    ),
    (
        "marnav",
        "$IIALR,000000,0,A,A,*43",
        Deviation::EncodesAs("$IIALR,000000,000,A,A,*43"),
        "the alarm number is written with three digits (IEC `xxx`, go-nmea, pynmea2); marnav does not pad",
    ),
    ("marnav", "$IIALR,123456,0,A,A,*44", Deviation::EncodesAs("$IIALR,123456,000,A,A,*44"), "three digits"),
    ("marnav", "$IIALR,000000,0,V,A,*54", Deviation::EncodesAs("$IIALR,000000,000,V,A,*54"), "three digits"),
    ("marnav", "$IIALR,000000,0,A,V,*54", Deviation::EncodesAs("$IIALR,000000,000,A,V,*54"), "three digits"),
    (
        "marnav",
        "$IIALR,000000,0,A,A,alarm text*0D",
        Deviation::EncodesAs("$IIALR,000000,000,A,A,alarm text*0D"),
        "three digits",
    ),
    ("marnav", "$INACK,0*52", Deviation::EncodesAs("$INACK,000*52"), "three digits"),
    (
        "marnav",
        "$IIOSD,,,123.4,T,,,,,*0A",
        Deviation::Rejected(RejectReason::BadField),
        "T is not an OSD course reference (B, M, W, R, P); marnav writes it",
    ),
    (
        "issue-threads",
        "$GPGGA,172814.0,3723.46587704,N,12202.26957864,W,2,6,1.2,18.893,M,-25.669,M,2.0,0031*4F",
        Deviation::Accepted,
        "pontus reads up to 120 bytes (issue #2, real receivers exceed 82); 82 limits what it sends",
    ),
];

#[derive(Clone)]
struct Vector {
    line: usize,
    sentence: Vec<u8>,
    checksum: String,
    expectation: String,
    fields: String,
}

fn load(corpus: &Corpus, path: &str) -> Vec<Vector> {
    let text = String::from_utf8(corpus.read(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    tsv::rows(&text)
        .map(|(line, cols)| {
            let col = |n: usize| cols.get(n).copied().unwrap_or("").to_string();
            Vector {
                line,
                sentence: tsv::unescape(&col(0)),
                checksum: col(1),
                expectation: col(2),
                fields: col(3),
            }
        })
        .collect()
}

type Outcome = Result<(Frame, Sentence), Reject>;

fn run(bytes: &[u8], framing: FramerOptions) -> Vec<Outcome> {
    let mut f = Framer::new(framing);
    let mut v = f.push(bytes);
    v.extend(f.flush());
    v.into_iter()
        .map(|r| {
            let frame = r?;
            match decode(&frame, &DecodeOptions::default()) {
                Ok(s) => Ok((frame, s)),
                Err(e) => Err(e.to_reject(&frame)),
            }
        })
        .collect()
}

/// A decoded value as the comparison sees it.
#[derive(Debug)]
enum Actual {
    Num(f64),
    Text(String),
    Bool(bool),
    Time(f64),
    /// Signed decimal degrees, compared with `ddmm.mmmm [H]`.
    Position(f64),
    Null,
    /// A key we do not model (the match arm says why).
    Skip,
}

fn num(v: Option<f64>) -> Actual {
    v.map_or(Actual::Null, Actual::Num)
}
fn deg(v: Option<Degrees>) -> Actual {
    num(v.map(|d| d.0))
}
fn rad(v: Option<Degrees>) -> Actual {
    num(v.map(|d| d.radians()))
}
fn letter(c: Option<u8>) -> Actual {
    c.map_or(Actual::Null, |c| Actual::Text(char::from(c).to_string()))
}
fn time(t: Option<UtcTime>) -> Actual {
    t.map_or(Actual::Null, |t| Actual::Time(t.seconds_of_day()))
}
fn text(t: Option<&str>) -> Actual {
    t.map_or(Actual::Null, |t| Actual::Text(t.to_string()))
}

/// The value of a peer's key in our decoded sentence; None for a key this
/// test does not know (a failure: every key is either checked or skipped
/// with a reason).
fn actual(frame: &Frame, s: &Sentence, key: &str) -> Option<Actual> {
    use Actual::*;
    match key {
        "talker" => return Some(Text(frame.talker().to_string())),
        // Prose about the line or the peer.
        "note" | "producer" | "peer_test" => return Some(Skip),
        _ => {}
    }
    Some(match s {
        Sentence::Gga(g) => {
            let q = g.quality.map(|q| q.digit() - b'0');
            match key {
                "time_utc" => time(g.time),
                "lat_deg" => deg(g.latitude),
                "lon_deg" => deg(g.longitude),
                "lat" => g.latitude.map_or(Null, |d| Position(d.0)),
                "lon" => g.longitude.map_or(Null, |d| Position(d.0)),
                "lat_dir" => letter(g.latitude.map(|d| if d.0 < 0.0 { b'S' } else { b'N' })),
                "lon_dir" => letter(g.longitude.map(|d| if d.0 < 0.0 { b'W' } else { b'E' })),
                "position" => {
                    if g.latitude.is_none() && g.longitude.is_none() {
                        Null
                    } else {
                        Text("present".into())
                    }
                }
                "fix_quality" => num(q.map(f64::from)),
                "fix_type" => {
                    let names =
                        ["Invalid", "GPS", "DGPS", "PPS", "RTK", "FloatRTK", "DR", "Manual", "Simulator"];
                    q.map_or(Null, |q| Text(names[usize::from(q)].into()))
                }
                "fix_quality_text" => {
                    let names =
                        ["no GPS", "GNSS Fix", "DGNSS fix", "Precise GNSS", "RTK fixed integer", "RTK float"];
                    q.and_then(|q| names.get(usize::from(q))).map_or(Null, |n| Text(n.to_string()))
                }
                "is_valid" => Bool(q.is_some_and(|q| q > 0)),
                "satellites" => num(g.satellites.map(f64::from)),
                "hdop" => num(g.hdop),
                "alt_m" | "antenna_alt_m" | "altMSL" => num(g.altitude_m),
                "alt_units" => letter(g.altitude_m.map(|_| b'M')),
                "geoid_sep_m" => num(g.geoid_separation_m),
                "geoid_units" => letter(g.geoid_separation_m.map(|_| b'M')),
                "dgps_age" | "dgps_age_s" => num(g.dgps_age_s),
                "dgps_id" | "dgps_station" => num(g.dgps_station.map(f64::from)),
                // gpsd's mode: 1 no fix, 2 a 2D fix, 3 with altitude.
                "mode" => Num(match (q, g.latitude, g.altitude_m) {
                    (Some(1..), Some(_), Some(_)) => 3.0,
                    (Some(1..), Some(_), None) => 2.0,
                    _ => 1.0,
                }),
                _ => return None,
            }
        }
        Sentence::Hdt(h) => match key {
            "heading_true_deg" | "heading" => deg(h.heading),
            "heading_true_rad" => rad(h.heading),
            // The T letter is checked by decode, not kept.
            "true" => Skip,
            _ => return None,
        },
        Sentence::Hdm(h) => match key {
            "mheading" | "heading" => deg(h.heading),
            _ => return None,
        },
        Sentence::Rot(r) => match key {
            "rot_deg_min" | "rot" => num(r.rate.map(|r| r.0)),
            "rate_of_turn_rad_s" => num(r.rate.map(|r| r.rad_per_s())),
            "valid" => r.status.map_or(Null, |s| Bool(s.is_valid())),
            "status" => letter(r.status.map(|s| s.letter())),
            _ => return None,
        },
        Sentence::Vhw(v) => match key {
            "heading_true_deg" | "heading_true" => deg(v.heading_true),
            "heading_magnetic_deg" | "heading_magnetic" => deg(v.heading_magnetic),
            "heading_true_rad" => rad(v.heading_true),
            "heading_magnetic_rad" => rad(v.heading_magnetic),
            "stw_kn" => num(v.speed.map(|s| s.0)),
            "stw_kmh" => num(v.speed_kmh.map(|s| s.0)),
            "stw_m_s" => num(v.speed.map(|s| s.mps())),
            _ => return None,
        },
        Sentence::Ttm(t) => match key {
            "target" => num(t.target.map(f64::from)),
            "distance" => num(t.distance.map(|d| d.0)),
            "bearing_deg" => deg(t.bearing),
            "bearing_ref" => letter(t.bearing_reference.map(|r| r.letter())),
            "bearing_true" => Bool(t.bearing_reference.is_some_and(|r| r.letter() == b'T')),
            "speed" => num(t.speed.map(|s| s.0)),
            "course_deg" => deg(t.course),
            "course_ref" => letter(t.course_reference.map(|r| r.letter())),
            "course_true" => Bool(t.course_reference.is_some_and(|r| r.letter() == b'T')),
            "cpa_distance" | "cpa" => num(t.cpa.map(|d| d.0)),
            "tcpa_min" | "tcpa" => match t.tcpa {
                Some(Tcpa::Minutes(m)) => Num(m),
                Some(Tcpa::Passed) => Text("-".into()),
                None => Null,
            },
            "units" => letter(t.units.map(|u| u.letter())),
            "name" => text(t.name.as_deref()),
            "status" => letter(t.status.map(|s| s.letter())),
            "is_reference" => Bool(t.reference),
            "reference" => letter(t.reference.then_some(b'R')),
            "time_utc" => time(t.time),
            "acquisition" => letter(t.acquisition.map(|a| a.letter())),
            _ => return None,
        },
        Sentence::Tll(t) => match key {
            "target" => num(t.target.map(f64::from)),
            "lat_deg" => deg(t.latitude),
            "lon_deg" => deg(t.longitude),
            "name" => text(t.name.as_deref()),
            "time_utc" => time(t.time),
            "status" => letter(t.status.map(|s| s.letter())),
            "reference" => letter(t.reference.then_some(b'R')),
            _ => return None,
        },
        Sentence::Osd(o) => match key {
            "heading_true_deg" => deg(o.heading),
            "heading_status" => letter(o.heading_status.map(|s| s.letter())),
            "course_deg" => deg(o.course),
            "course_ref" => letter(o.course_reference.map(|r| r.letter())),
            "speed" => num(o.speed.map(|s| s.0)),
            "speed_ref" => letter(o.speed_reference.map(|r| r.letter())),
            "set_deg" => deg(o.set),
            "drift" => num(o.drift.map(|s| s.0)),
            "speed_units" => letter(o.units.map(|u| u.letter())),
            _ => return None,
        },
        Sentence::Rsa(r) => match key {
            "stbd_rudder" | "stbd" => deg(r.starboard),
            "stbd_status" => letter(r.starboard_status.map(|s| s.letter())),
            "port_rudder" | "port" => deg(r.port),
            "port_status" => letter(r.port_status.map(|s| s.letter())),
            "rudder_angle_rad" => rad(r.starboard),
            // Prose about the peer's single-rudder model.
            "port_sensor" => Skip,
            _ => return None,
        },
        Sentence::Hsc(h) => match key {
            "heading_true_deg" => deg(h.heading_true),
            "heading_magnetic_deg" => deg(h.heading_magnetic),
            "true_ref" => letter(h.heading_true.map(|_| b'T')),
            "magnetic_ref" => letter(h.heading_magnetic.map(|_| b'M')),
            "target_heading_true_rad" => rad(h.heading_true),
            "target_heading_magnetic_rad" => rad(h.heading_magnetic),
            _ => return None,
        },
        Sentence::Alr(a) => match key {
            "time_utc" => time(a.time),
            "alarm_id" => Num(f64::from(a.alarm)),
            "condition" => letter(Some(a.condition.letter())),
            "ack_state" => letter(Some(if a.acknowledged { b'A' } else { b'V' })),
            "text" => Text(a.text.clone()),
            _ => return None,
        },
        Sentence::Ack(a) => match key {
            "alert_id" | "alarm_id" => Num(f64::from(a.alarm)),
            _ => return None,
        },
        Sentence::Txt(t) => match key {
            "total" => Num(f64::from(t.total)),
            "number" => Num(f64::from(t.number)),
            "text_id" | "identifier" => Text(t.id.clone()),
            "text" => Text(t.text.clone()),
            _ => return None,
        },
        Sentence::Htd(h) => {
            let c = &h.control;
            match key {
                "override" => letter(c.override_active.map(|a| if a { b'A' } else { b'V' })),
                "cmd_rudder_deg" => deg(c.rudder_angle),
                "cmd_rudder_dir" => letter(c.rudder_direction.map(|d| d.letter())),
                "steering_mode" => letter(c.steering_mode.map(|m| m.letter())),
                "turn_mode" => letter(c.turn_mode.map(|m| m.letter())),
                "rudder_limit_deg" => deg(c.rudder_limit),
                "off_heading_limit_deg" => deg(c.off_heading_limit),
                "radius_of_turn_nm" => num(c.radius_of_turn.map(|r| r.0)),
                "rate_of_turn_deg_min" => num(c.rate_of_turn.map(|r| r.0)),
                "heading_to_steer_deg" => deg(c.heading_to_steer),
                "off_track_limit_nm" => num(c.off_track_limit.map(|r| r.0)),
                "track_deg" => deg(c.track),
                "heading_ref" => letter(c.heading_reference.map(|r| r.letter())),
                "rudder_status" => letter(h.rudder_status.map(|s| s.letter())),
                "off_heading_status" => letter(h.off_heading_status.map(|s| s.letter())),
                "off_track_status" => letter(h.off_track_status.map(|s| s.letter())),
                "vessel_heading_deg" => deg(h.heading),
                _ => return None,
            }
        }
        _ => return None,
    })
}

/// Keys about the frame, checked also for sentences we do not read.
fn frame_actual(frame: &Frame, key: &str) -> Option<Actual> {
    Some(match key {
        "tag_block_source" => text(frame.tag().and_then(|t| t.source())),
        "tag_block_unix_time" => num(frame.tag().and_then(|t| t.time()).map(|t| t.unix_seconds())),
        "sentence" => Actual::Text(format!("{}{}", frame.talker(), frame.formatter())),
        _ => return None,
    })
}

/// A peer's value: parenthesised remarks dropped, `(empty)`, `null`, `NaN`,
/// blanks and the like meaning no value.
#[derive(Debug)]
enum Expected {
    Null,
    Num(f64, f64),
    Bool(bool),
    Time(f64),
    Text(String),
}

fn decimals_tolerance(s: &str, v: f64) -> f64 {
    let d = s.split_once('.').map_or(0, |(_, f)| f.chars().take_while(char::is_ascii_digit).count());
    (0.5 * 10f64.powi(-(d as i32))).max(1e-9 * v.abs().max(1.0))
}

/// The value without its `(remark)`. Free text may hold parentheses
/// (`ROM BASE 2.01 (75331) Oct 29 ...`), so there only a trailing remark goes.
fn strip_remark<'a>(key: &str, raw: &'a str) -> &'a str {
    let v = raw.trim();
    let free_text = matches!(key, "text" | "name");
    match v.find(" (") {
        Some(i) if !free_text => v[..i].trim(),
        _ => match v.rfind(" (") {
            Some(i) if v.ends_with(')') => v[..i].trim(),
            _ => v,
        },
    }
}

fn expected(key: &str, raw: &str) -> Expected {
    if raw.contains("(empty)") {
        return Expected::Null;
    }
    let v = strip_remark(key, raw);
    let v = v.trim_matches('"').trim();
    if ["", "null", "None", "NaN", "EMPTY", "empty", "not available"].contains(&v) {
        return Expected::Null;
    }
    if let Some(b) = match v {
        "true" => Some(true),
        "false" => Some(false),
        _ => None,
    } {
        return Expected::Bool(b);
    }
    if let Some(rest) = v.strip_prefix('~') {
        let (n, tol) = match rest.split_once('[') {
            Some((n, t)) => (n, t.trim_end_matches(']').parse().unwrap_or(1e-6)),
            None => (rest, 1e-6),
        };
        if let Ok(n) = n.parse::<f64>() {
            return Expected::Num(n, tol);
        }
    }
    // hh:mm:ss(.fff)
    let hms: Vec<&str> = v.split(':').collect();
    if hms.len() == 3 {
        let p: Vec<Option<f64>> = hms.iter().map(|x| x.parse().ok()).collect();
        if let [Some(h), Some(m), Some(s)] = p[..] {
            return Expected::Time(h * 3600.0 + m * 60.0 + s);
        }
    }
    // d+m/60
    if let Some((d, rest)) = v.split_once('+')
        && let (Ok(d), Some(Ok(m))) = (d.parse::<f64>(), rest.strip_suffix("/60").map(str::parse::<f64>))
    {
        return Expected::Num(d + m / 60.0, 1e-9);
    }
    match v.parse::<f64>() {
        Ok(n) => Expected::Num(n, decimals_tolerance(v, n)),
        Err(_) => Expected::Text(v.to_string()),
    }
}

/// `ddmm.mmmm` with an optional hemisphere letter, as signed degrees (or
/// unsigned without a letter).
fn ddmm(s: &str) -> Option<(f64, Option<char>)> {
    let mut parts = s.split_whitespace();
    let v: f64 = parts.next()?.parse().ok()?;
    let hemi = parts.next().and_then(|h| h.chars().next());
    let d = (v / 100.0).floor() + (v % 100.0) / 60.0;
    Some(match hemi {
        Some('S' | 'W') => (-d, hemi),
        _ => (d, hemi),
    })
}

fn matches(key: &str, actual: &Actual, raw: &str) -> bool {
    let exp = expected(key, raw);
    match (actual, &exp) {
        (Actual::Skip, _) => true,
        (Actual::Null, Expected::Null) | (Actual::Bool(false), Expected::Null) => true,
        (Actual::Text(t), Expected::Null) => t.is_empty(),
        (Actual::Num(a), Expected::Num(e, tol)) => (a - e).abs() <= *tol,
        (Actual::Text(t), Expected::Num(e, tol)) => t.parse::<f64>().is_ok_and(|a| (a - e).abs() <= *tol),
        (Actual::Bool(a), Expected::Bool(e)) => a == e,
        (Actual::Time(a), Expected::Time(e)) => (a - e).abs() < 1e-3,
        (Actual::Text(a), Expected::Text(e)) => a == e,
        (Actual::Position(a), _) => match ddmm(strip_remark(key, raw)) {
            Some((e, Some(_))) => (a - e).abs() < 1e-9,
            Some((e, None)) => (a.abs() - e).abs() < 1e-9,
            None => false,
        },
        _ => false,
    }
}

/// The `key=value` items of the fields column (and prose items, which have
/// no `=`). gpsd's derived file prefixes the first key with the report name.
fn items(fields: &str) -> Vec<(String, Option<String>)> {
    fields
        .split(';')
        .map(|item| match item.split_once('=') {
            Some((k, v)) => {
                let k = k.rsplit(": ").next().unwrap_or(k).trim().to_string();
                (k, Some(v.to_string()))
            }
            None => (item.trim().to_string(), None),
        })
        .collect()
}

/// Present optional values in a decoded sentence (`Some(` and a set
/// reference flag in its Debug form): for "every other value is None".
fn present_count(s: &Sentence) -> usize {
    let d = format!("{s:?}");
    d.matches("Some(").count() + d.matches("reference: true").count()
}

/// Does a decoded sentence carry a value a consumer would use? (Signal K's
/// "ignore" lines must not.)
fn usable(s: &Sentence) -> bool {
    match s {
        Sentence::Gga(g) => {
            g.quality.is_some_and(|q| q.digit() != b'0') && g.latitude.is_some() && g.longitude.is_some()
        }
        Sentence::Hdt(h) => h.heading.is_some(),
        Sentence::Rot(r) => r.rate.is_some() && r.status.is_none_or(|s| s.is_valid()),
        Sentence::Vhw(v) => v.speed.is_some() || v.heading_true.is_some() || v.heading_magnetic.is_some(),
        Sentence::Rsa(r) => {
            (r.starboard.is_some() && r.starboard_status.is_some_and(|s| s.is_valid()))
                || (r.port.is_some() && r.port_status.is_some_and(|s| s.is_valid()))
        }
        Sentence::Hsc(h) => h.heading_true.is_some() || h.heading_magnetic.is_some(),
        _ => true,
    }
}

fn describe(outcomes: &[Outcome]) -> String {
    let v: Vec<String> = outcomes
        .iter()
        .map(|o| match o {
            Ok((f, s)) => format!("ok {} {s:?}", f.raw()),
            Err(e) => e.to_string(),
        })
        .collect();
    format!("[{}]", v.join(" | "))
}

/// Checks one vector line: the number of assertions made, or what went wrong.
fn check(file: &str, v: &Vector) -> Result<usize, String> {
    // gpsd's lat/lon are decimal degrees, the other peers' raw ddmm.mmmm.
    let v = &if file == "gpsd" {
        Vector { fields: v.fields.replace(";lat=", ";lat_deg=").replace(";lon=", ";lon_deg="), ..v.clone() }
    } else {
        v.clone()
    };
    let sentence_text = String::from_utf8_lossy(&v.sentence).into_owned();
    let default = run(&v.sentence, FramerOptions::default());
    let lenient = FramerOptions { require_checksum: false, ..FramerOptions::default() };
    let no_ok = |o: &[Outcome]| o.iter().all(|r| r.is_err()) && !o.is_empty();
    let has_reason = |o: &[Outcome], reasons: &[RejectReason]| {
        o.iter().any(|r| matches!(r, Err(e) if reasons.contains(&e.reason)))
    };

    if let Some(&(_, _, dev, why)) = DEVIATIONS.iter().find(|d| d.0 == file && d.1.as_bytes() == v.sentence) {
        return match dev {
            Deviation::Rejected(reason) if no_ok(&default) && has_reason(&default, &[reason]) => Ok(1),
            Deviation::Accepted | Deviation::DecodedOwnVectors if matches!(&default[..], [Ok(_)]) => Ok(1),
            Deviation::Resyncs
                if matches!(default.last(), Some(Ok(_)))
                    && has_reason(&default[..default.len() - 1], &[RejectReason::Framing]) =>
            {
                Ok(1)
            }
            Deviation::EncodesAs(ours) => match &default[..] {
                [Ok((f, s))] => match encode(s, f.talker()) {
                    Ok(out) if out == format!("{ours}\r\n") => Ok(1),
                    other => Err(format!("deviation ({why}): encode gave {other:?}, expected {ours}")),
                },
                other => Err(format!("deviation ({why}): {}", describe(other))),
            },
            Deviation::NullInstead(key) => check_expectation(v, &default, Some(key)),
            _ => Err(format!("deviation {dev:?} ({why}) not what happened: {}", describe(&default))),
        };
    }

    if v.checksum.starts_with("BAD") {
        return if no_ok(&default) && has_reason(&default, &[RejectReason::Checksum, RejectReason::Framing]) {
            Ok(1)
        } else {
            Err(format!("a bad checksum must be rejected: {}", describe(&default)))
        };
    }
    if v.checksum == "no-start-char" {
        return if no_ok(&default) && has_reason(&default, &[RejectReason::Framing]) {
            Ok(1)
        } else {
            Err(format!("no start character must be a framing reject: {}", describe(&default)))
        };
    }
    if v.checksum == "absent" {
        if !matches!(&default[..], [Err(e)] if e.reason == RejectReason::Checksum) {
            return Err(format!("a missing checksum must be rejected by default: {}", describe(&default)));
        }
        return check_expectation(v, &run(&v.sentence, lenient), None);
    }
    check_expectation(v, &default, None).map_err(|e| format!("{e} (sentence {sentence_text})"))
}

fn check_expectation(v: &Vector, outcomes: &[Outcome], null_key: Option<&str>) -> Result<usize, String> {
    let ours = |o: &Outcome| match o {
        Ok((f, _)) => spec(f.sentence_id()).is_some(),
        Err(_) => false,
    };
    let unknown_only = matches!(outcomes, [Err(e)] if e.reason == RejectReason::UnknownSentence);
    match v.expectation.as_str() {
        "reject" => {
            if outcomes.iter().all(|o| o.is_err()) && !outcomes.is_empty() {
                Ok(1)
            } else {
                Err(format!("must be rejected: {}", describe(outcomes)))
            }
        }
        "ignore" => match outcomes {
            [Ok((_, s))] if !usable(s) => Ok(1),
            [Err(_)] => Ok(1),
            other => Err(format!("must carry no usable value: {}", describe(other))),
        },
        "encode" => match outcomes {
            [Ok((f, s))] => match encode(s, f.talker()) {
                Ok(out) if out.as_bytes() == [&v.sentence[..], b"\r\n"].concat() => Ok(1),
                other => Err(format!("encode gave {other:?}")),
            },
            other => Err(format!("must decode before it is encoded: {}", describe(other))),
        },
        "decode" => {
            // A sentence we do not read: it frames, then is an unknown sentence.
            if unknown_only {
                let mut f =
                    Framer::new(FramerOptions { require_checksum: false, ..FramerOptions::default() });
                let mut frames = f.push(&v.sentence);
                frames.extend(f.flush());
                let Some(Ok(frame)) = frames.pop() else { return Err("does not frame".into()) };
                let mut compared = 0;
                for (key, value) in items(&v.fields) {
                    if let (Some(value), Some(a)) = (value, frame_actual(&frame, &key)) {
                        if !matches(&key, &a, &value) {
                            return Err(format!("{key}: ours {a:?}, peer {value}"));
                        }
                        compared += 1;
                    }
                }
                return Ok(compared.max(1));
            }
            let [o @ Ok((frame, s))] = outcomes else {
                return Err(format!("must decode: {}", describe(outcomes)));
            };
            if !ours(o) {
                return Err("decoded a sentence not in the table".into());
            }
            let mut asserted = 0;
            let mut compared = 0;
            let mut all_others_none = false;
            for (key, value) in items(&v.fields) {
                let Some(value) = value else {
                    all_others_none |= key.contains("every value None")
                        || key.contains("all other fields None")
                        || key.contains("all fields empty");
                    continue;
                };
                let a = frame_actual(frame, &key)
                    .or_else(|| actual(frame, s, &key))
                    .ok_or_else(|| format!("key `{key}` is not known to this test"))?;
                let value = if null_key == Some(key.as_str()) { "null".to_string() } else { value };
                if !matches(&key, &a, &value) {
                    return Err(format!("{key}: ours {a:?}, peer {value}"));
                }
                compared += 1;
                if !matches!(expected(&key, &value), Expected::Null | Expected::Bool(false)) {
                    asserted += 1;
                }
            }
            if all_others_none && present_count(s) != asserted {
                return Err(format!("expected only {asserted} values present: {s:?}"));
            }
            Ok((compared + usize::from(all_others_none)).max(1))
        }
        other => Err(format!("unknown expectation `{other}`")),
    }
}

/// Checks every line of one file; fails listing every failing line. `lines`
/// and `checks` pin how many lines the file has and how many assertions
/// passed (a value compared with the peer's, an exact encode, a reject), so
/// the test cannot pass by checking nothing.
fn check_file(path: &str, lines: usize, checks: usize) {
    let Some(corpus) = Corpus::find(&format!("nmea_vectors: {path}")) else { return };
    let file = path.split('/').next().unwrap_or(path);
    let vectors = load(&corpus, path);
    let mut failures = Vec::new();
    let mut compared = 0;
    for v in &vectors {
        match check(file, v) {
            Ok(n) => compared += n,
            Err(e) => {
                failures.push(format!("{path}:{}: {}: {e}", v.line, String::from_utf8_lossy(&v.sentence)))
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} lines fail:\n{}",
        failures.len(),
        vectors.len(),
        failures.join("\n")
    );
    assert_eq!((vectors.len(), compared), (lines, checks), "{path}: (lines, checks)");
}

#[test]
fn aerorust_nmea() {
    check_file("aerorust-nmea/vectors.tsv", 10, 33);
}

#[test]
fn go_nmea() {
    check_file("go-nmea/vectors.tsv", 52, 131);
}

#[test]
fn marine_api() {
    check_file("marine-api/vectors.tsv", 11, 78);
}

#[test]
fn marnav() {
    check_file("marnav/vectors.tsv", 74, 86);
}

#[test]
fn nmea0183_signalk() {
    check_file("nmea0183-signalk/vectors.tsv", 28, 54);
}

#[test]
fn pynmea2() {
    check_file("pynmea2/vectors.tsv", 13, 33);
}

#[test]
fn issue_threads() {
    check_file("issue-threads/observed-sentences.tsv", 10, 24);
}

#[test]
fn gpsd_vectors_from_chk() {
    check_file("gpsd/vectors-from-chk.tsv", 39, 81);
}

#[test]
fn every_deviation_names_a_real_line() {
    let Some(corpus) = Corpus::find("nmea_vectors::every_deviation_names_a_real_line") else { return };
    for (file, sentence, _, why) in DEVIATIONS {
        let path = if *file == "issue-threads" {
            format!("{file}/observed-sentences.tsv")
        } else {
            format!("{file}/vectors.tsv")
        };
        assert!(
            load(&corpus, &path).iter().any(|v| v.sentence == sentence.as_bytes()),
            "{file}: {sentence} ({why})"
        );
    }
}

/// `$PPNT` (pontus's plan detail) is proprietary under the maker code
/// `PNT`, which no manufacturer holds: marnav's list of NMEA manufacturer
/// codes does not have it.
#[test]
fn pnt_is_no_makers_code() {
    let Some(corpus) = Corpus::find("nmea_vectors::pnt_is_no_makers_code") else { return };
    let codes = String::from_utf8_lossy(&corpus.read("marnav/manufacturer-codes.txt")).into_owned();
    let listed: Vec<&str> =
        codes.lines().filter(|l| !l.starts_with('#')).filter_map(|l| l.split('\t').next()).collect();
    assert!(listed.len() > 500, "{} codes read", listed.len());
    assert!(!listed.contains(&"PNT"));
    assert!(listed.contains(&"GRM"), "Garmin's code, to show the list is read right");
}
