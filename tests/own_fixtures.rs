//! The project's own fixtures, which need nothing outside the repository:
//! the hand-made vectors of fixtures/vectors/*.tsv (one sentence a line
//! and what pontus must make of it), the bad-input log made from them, and
//! that together with the logs of fixtures/logs they cover every sentence
//! kind of `nmea::SENTENCES` and every `RejectReason`. The format of the
//! vectors is in docs/testing.md.

use pontus::nmea::{
    self, DecodeOptions, Framer, FramerOptions, RejectReason, RotUnit, SENTENCES, Sentence, decode,
};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

mod golden;
mod tsv;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn vectors_dir() -> PathBuf {
    Path::new(ROOT).join("fixtures/vectors")
}

/// The bad-input log, every default-option vector's input in order.
fn bad_input_log() -> PathBuf {
    Path::new(ROOT).join("fixtures/logs/bad-input.nmea")
}

/// One line of a vectors file.
#[derive(Debug, Clone)]
struct Vector {
    /// `file:line`, for messages.
    at: String,
    input: Vec<u8>,
    options: String,
    expected: Vec<Expected>,
}

#[derive(Debug, Clone, PartialEq)]
enum Expected {
    /// A decoded sentence of this kind whose description has every fragment.
    Decoded { kind: String, fragments: Vec<String> },
    /// A reject for this reason whose detail has these words.
    Rejected { reason: RejectReason, detail: String },
}

fn parse_expected(at: &str, column: &str) -> Vec<Expected> {
    column
        .split(" | ")
        .map(|outcome| {
            if let Some(rest) = outcome.strip_prefix("reject ") {
                let (reason, detail) = rest.split_once(": ").unwrap_or((rest, ""));
                let reason = RejectReason::ALL
                    .into_iter()
                    .find(|r| r.as_str() == reason)
                    .unwrap_or_else(|| panic!("{at}: no reject reason `{reason}`"));
                Expected::Rejected { reason, detail: detail.to_string() }
            } else {
                let (kind, rest) = outcome.split_once(' ').unwrap_or((outcome, ""));
                assert!(nmea::spec(kind).is_some(), "{at}: `{kind}` is no sentence kind of nmea::SENTENCES");
                let fragments = rest.split("; ").filter(|f| !f.is_empty()).map(str::to_string).collect();
                Expected::Decoded { kind: kind.to_string(), fragments }
            }
        })
        .collect()
}

/// Every vector of every file in fixtures/vectors, files in name order.
fn load_all() -> Vec<Vector> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(vectors_dir())
        .unwrap()
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "tsv"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no vectors in fixtures/vectors");
    let mut all = Vec::new();
    for file in files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{name}: {e}"));
        for (line, cols) in tsv::rows(&text) {
            let at = format!("fixtures/vectors/{name}:{line}");
            assert!(cols.len() >= 3, "{at}: fewer than 3 tab-separated columns");
            all.push(Vector {
                input: tsv::unescape(cols[0]),
                options: cols[1].to_string(),
                expected: parse_expected(&at, cols[2]),
                at,
            });
        }
    }
    all
}

fn options(v: &Vector) -> (FramerOptions, DecodeOptions) {
    let mut framing = FramerOptions::default();
    let mut decoding = DecodeOptions::default();
    if v.options != "-" {
        for o in v.options.split(',') {
            match o.trim() {
                "one-digit" => framing.accept_one_digit_checksum = true,
                "no-checksum" => framing.require_checksum = false,
                "rot-deg-per-sec" => decoding.rot_unit = RotUnit::DegPerSec,
                other => match other.strip_prefix("max-len=").and_then(|n| n.parse().ok()) {
                    Some(n) => framing.max_len = n,
                    None => panic!("{}: unknown option `{other}`", v.at),
                },
            }
        }
    }
    (framing, decoding)
}

/// What one outcome is, as the expected column is matched against.
#[derive(Debug)]
enum Actual {
    Decoded { kind: &'static str, description: String, sentence: Sentence },
    Rejected { reason: RejectReason, detail: String },
}

fn outcomes(v: &Vector) -> Vec<Actual> {
    let (framing, decoding) = options(v);
    let mut framer = Framer::new(framing);
    let mut results = framer.push(&v.input);
    results.extend(framer.flush());
    results
        .into_iter()
        .map(|r| match r {
            Ok(frame) => match decode(&frame, &decoding) {
                Ok(s) => Actual::Decoded {
                    kind: s.id(),
                    description: format!("talker={} tag={:?} {s:?}", frame.talker().as_str(), frame.tag()),
                    sentence: s,
                },
                Err(e) => Actual::Rejected { reason: e.reason(), detail: e.to_string() },
            },
            Err(e) => Actual::Rejected { reason: e.reason, detail: e.detail },
        })
        .collect()
}

/// Why `actual` is not what `v` expects, if it is not.
fn mismatch(v: &Vector, actual: &[Actual]) -> Option<String> {
    if actual.len() != v.expected.len() {
        return Some(format!("{} outcomes expected, got {}: {actual:?}", v.expected.len(), actual.len()));
    }
    for (k, (want, got)) in v.expected.iter().zip(actual).enumerate() {
        let wrong = match (want, got) {
            (Expected::Decoded { kind, fragments }, Actual::Decoded { kind: got_kind, description, .. }) => {
                if kind != got_kind {
                    Some(format!("decoded {got_kind}, not {kind}"))
                } else {
                    let missing: Vec<&String> =
                        fragments.iter().filter(|f| !description.contains(*f)).collect();
                    (!missing.is_empty()).then(|| format!("{missing:?} not in `{description}`"))
                }
            }
            (
                Expected::Rejected { reason, detail },
                Actual::Rejected { reason: got_reason, detail: got_detail },
            ) => (reason != got_reason || !got_detail.contains(detail.as_str()))
                .then(|| format!("rejected as {got_reason}: {got_detail}")),
            (_, got) => Some(format!("{got:?}")),
        };
        if let Some(w) = wrong {
            return Some(format!("outcome {}: expected {want:?}, {w}", k + 1));
        }
    }
    None
}

#[test]
fn every_vector_decodes_or_is_rejected_as_written() {
    let vectors = load_all();
    let mut failures = Vec::new();
    for v in &vectors {
        let actual = outcomes(v);
        if let Some(why) = mismatch(v, &actual) {
            failures.push(format!("{}: {}: {why}", v.at, String::from_utf8_lossy(&v.input)));
        }
        // What decodes also encodes, and what is encoded reads back to
        // the same line (the encoder writes fixed decimals, so the first
        // encoding may round; it must be a fixed point after that).
        for a in &actual {
            if let Actual::Decoded { sentence, .. } = a {
                let talker = nmea::Talker::new("II").unwrap();
                let again = |line: &str| {
                    nmea::decode_line(line, &FramerOptions::default(), &DecodeOptions::default())
                        .map_err(|e| e.to_string())
                        .and_then(|s| nmea::encode(&s, &talker).map_err(|e| e.to_string()))
                };
                match nmea::encode(sentence, &talker) {
                    Ok(line) => match again(&line) {
                        Ok(twice) if twice == line => {}
                        other => failures.push(format!("{}: encodes as {line:?}, then as {other:?}", v.at)),
                    },
                    Err(e) => failures.push(format!("{}: does not encode: {e}", v.at)),
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} vectors fail:\n{}",
        failures.len(),
        vectors.len(),
        failures.join("\n")
    );
}

/// The test above can fail: a vector that expects the wrong thing is caught.
#[test]
fn a_wrong_expectation_is_caught() {
    let v = |input: &str, expected: &str| Vector {
        at: "made up".into(),
        input: tsv::unescape(input),
        options: "-".into(),
        expected: parse_expected("made up", expected),
    };
    let right = v("$HEHDT,274.07,T*19", "HDT heading: Some(Degrees(274.07))");
    assert_eq!(mismatch(&right, &outcomes(&right)), None);
    for (input, expected) in [
        ("$HEHDT,274.07,T*19", "HDT heading: Some(Degrees(274.7))"),
        ("$HEHDT,274.07,T*19", "ROT"),
        ("$HEHDT,274.07,T*19", "reject checksum"),
        ("$HEHDT,274.07,T*00", "reject framing"),
        ("$HEHDT,274.07,T*00", "reject checksum: no checksum"),
        ("$HEHDT,274.07,T*19$HEROT,-11.23,A*07", "HDT"),
    ] {
        let w = v(input, expected);
        assert!(mismatch(&w, &outcomes(&w)).is_some(), "{input} passed as {expected}");
    }
    assert_eq!(tsv::unescape(r"\c:1\$A\x00\xC3\xB4\xZZ"), b"\\c:1\\$A\x00\xC3\xB4\\xZZ");
}

/// The bad-input log is every vector with the default options, its input
/// as one line, in the order of the files: bad checksums, overlong lines,
/// non-ASCII, unknown sentences, broken fields and a good sentence of every
/// kind, for the replay (tests/replay.rs compares what it makes of it with
/// `bad-input.nmea.chk`). `PONTUS_BLESS=1 cargo test --test own_fixtures`
/// writes it again after the vectors change.
#[test]
fn the_bad_input_log_is_made_from_the_vectors() {
    let mut log = Vec::new();
    for v in load_all().iter().filter(|v| v.options == "-") {
        assert!(!v.input.contains(&b'\n') && !v.input.contains(&b'\r'), "{}: a line end in the input", v.at);
        log.extend_from_slice(&v.input);
        log.extend_from_slice(b"\r\n");
    }
    let path = bad_input_log();
    if golden::blessing() {
        std::fs::write(&path, &log).unwrap();
        return;
    }
    let kept = std::fs::read(&path).unwrap_or_default();
    assert!(
        kept == log,
        "fixtures/logs/bad-input.nmea is not what the vectors make ({} vs {} bytes); \
         `PONTUS_BLESS=1 cargo test --test own_fixtures`, then `{}`",
        kept.len(),
        log.len(),
        golden::BLESS_COMMAND
    );
}

/// Every sentence kind pontus reads or writes (`nmea::SENTENCES`) and every
/// reject reason (`RejectReason::ALL`) is in the project's own fixtures: a
/// vector decodes or rejects it, and a log of fixtures/logs has it in its
/// golden file. A kind or reason added to the code without a fixture fails.
#[test]
fn every_sentence_kind_and_reject_reason_is_in_the_own_fixtures() {
    let mut decoded = BTreeSet::new();
    let mut rejected = BTreeSet::new();
    for v in load_all() {
        for a in outcomes(&v) {
            match a {
                Actual::Decoded { kind, .. } => decoded.insert(kind.to_string()),
                Actual::Rejected { reason, .. } => rejected.insert(reason.as_str().to_string()),
            };
        }
    }
    // The golden files of the project's logs: `decoded KIND n`, `rejected REASON n`.
    let mut logged_kinds = BTreeSet::new();
    let mut logged_reasons = BTreeSet::new();
    for entry in std::fs::read_dir(Path::new(ROOT).join("fixtures/logs")).unwrap() {
        let p = entry.unwrap().path();
        if !p.to_string_lossy().ends_with(".nmea.chk") {
            continue;
        }
        for line in std::fs::read_to_string(&p).unwrap().lines() {
            if let Some(rest) = line.strip_prefix("decoded ") {
                let (kind, n) = rest.rsplit_once(' ').unwrap();
                if n != "0" {
                    logged_kinds.insert(kind.to_string());
                }
            }
            if let Some(rest) = line.strip_prefix("rejected ") {
                let rest = rest.split(" (first").next().unwrap();
                let (reason, n) = rest.rsplit_once(' ').unwrap();
                if n != "0" {
                    logged_reasons.insert(reason.to_string());
                }
            }
        }
    }
    let mut missing = Vec::new();
    for spec in SENTENCES {
        if !decoded.contains(spec.id) {
            missing.push(format!("sentence {} is decoded by no vector of fixtures/vectors", spec.id));
        }
        if !logged_kinds.contains(spec.id) {
            missing.push(format!("sentence {} is decoded in no log of fixtures/logs", spec.id));
        }
    }
    for reason in RejectReason::ALL {
        if !rejected.contains(reason.as_str()) {
            missing.push(format!("reject reason `{reason}` is in no vector of fixtures/vectors"));
        }
        if !logged_reasons.contains(reason.as_str()) {
            missing.push(format!("reject reason `{reason}` is in no log of fixtures/logs"));
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}
