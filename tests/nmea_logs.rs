//! Real logs through the framer and the decoder: every log in
//! shared/fixtures-external with its accepted and rejected counts pinned,
//! gpsd's own decoded values (.chk) for GGA, HDT and ROT, and the real corrupt
//! lines of gpsd's triton400/isync/garmin48 logs. Knows only the `nmea` API.

use pontus::nmea::{
    DecodeOptions, Frame, Framer, FramerOptions, Reject, RejectCounts, RejectReason, Sentence, decode,
};
use std::collections::BTreeMap;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/fixtures-external/");

fn read(path: &str) -> Vec<u8> {
    std::fs::read(format!("{SHARED}{path}")).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// What one pass over a byte stream gave.
#[derive(Debug, Default)]
struct Tally {
    accepted: u64,
    by_sentence: BTreeMap<String, u64>,
    rejects: RejectCounts,
    first_rejects: Vec<Reject>,
}

fn run(bytes: &[u8], framing: FramerOptions) -> (Tally, Vec<(Frame, Sentence)>) {
    let mut framer = Framer::new(framing);
    let mut results = Vec::new();
    // Odd chunk sizes, so sentences straddle pushes as they do on a serial port.
    for chunk in bytes.chunks(37) {
        results.extend(framer.push(chunk));
    }
    results.extend(framer.flush());
    let mut tally = Tally::default();
    let mut decoded = Vec::new();
    for r in results {
        let outcome = r.and_then(|f| match decode(&f, &DecodeOptions::default()) {
            Ok(s) => Ok((f, s)),
            Err(e) => Err(e.to_reject(&f)),
        });
        match outcome {
            Ok((f, s)) => {
                tally.accepted += 1;
                *tally.by_sentence.entry(s.id().to_string()).or_default() += 1;
                decoded.push((f, s));
            }
            Err(e) => {
                tally.rejects.add(e.reason);
                if tally.first_rejects.len() < 3 {
                    tally.first_rejects.push(e);
                }
            }
        }
    }
    (tally, decoded)
}

/// (file, accepted, framing, length, checksum, unknown sentence, bad field),
/// with the default options (checksum required, 2 hex digits, 120 bytes).
/// Computed once and checked against the logs by reading them:
/// - framing: the `#` header lines of the gpsd logs (a byte stream has no
///   comments; a replay reader may strip them first), the three gpsd JSON
///   header lines of the Skytraq log, the 397 `#ECxxx` lines of the stupan capture, `foobar`,
///   and the spliced fragments: triton400 `$GPGGA,030130`, isync's cut GSV,
///   and the seven `$SDVLW,` fragments on each of the 142 garbage VLW lines of
///   the GoFree capture (7 x 142 = 994);
/// - checksum: the tail of each GoFree VLW garbage line (142), garmin48's
///   one-digit `*7` (a lost digit of `*70`), the unpadded one-digit checksums
///   of Hakefjord's RSA (11) and stupan's XDR (3), and a `$`/`!` inside a gpsd
///   comment (`# Note: Use of $AP prefix`, `fix update!`) that starts a
///   "sentence" without checksum;
/// - unknown sentence: everything pontus does not read (RMC, GSV, AIS, ...);
/// - accepted = the GGA/HDT/THS/ROT/VHW/TTM/RSA/TXT lines SOURCES.md counts,
///   per sentence in the last column.
const PINNED: &[(&str, u64, u64, u64, u64, u64, u64, &str)] = &[
    ("gpsd/saab-r4.log", 36, 4, 0, 0, 86, 0, "GGA 12, HDT 12, ROT 12"),
    ("gpsd/pypilot.log", 7, 4, 0, 1, 22, 0, "ROT 7"),
    ("gpsd/hemi.log", 430, 2, 0, 0, 323, 0, "GGA 215, HDT 215"),
    ("gpsd/rst39.log", 44, 6, 0, 0, 108, 0, "GGA 40, HDT 4"),
    ("gpsd/bundg_zeus_9.log", 288, 10, 0, 0, 4711, 0, "GGA 138, VHW 150"),
    ("gpsd/skytraq-PX1172RH_DS.log", 27, 11, 0, 0, 168, 0, "GGA 9, HDT 9, THS 9"),
    ("gpsd/nmea-fuzzy-cases.log", 14, 8, 0, 0, 14, 0, "GGA 14"),
    ("gpsd/triton400.log", 4, 8, 0, 0, 24, 0, "GGA 4"),
    ("gpsd/isync.log", 12, 16, 0, 0, 122, 0, "GGA 12"),
    ("gpsd/garmin48.log", 7, 14, 0, 2, 84, 0, "GGA 7"),
    ("signalk-server/gofree-merrimac.log", 284, 994, 0, 142, 5898, 0, "GGA 142, VHW 142"),
    ("signalk-server/n2kd-183-merrimac.log", 0, 0, 0, 0, 541, 0, ""),
    ("signalk-server/plaka-first3000lines.log", 563, 0, 0, 0, 2437, 0, "HDT 375, VHW 188"),
    (
        "opencpn/Hakefjord-first6000lines.log",
        613,
        0,
        0,
        11,
        5376,
        0,
        "GGA 150, RSA 31, TTM 2, TXT 1, VHW 429",
    ),
    ("opencpn/Hakefjord-TXT-lines.txt", 24, 0, 0, 0, 0, 0, "TXT 24"),
    ("opencpn/stupan.se-10112-tcp.log", 64, 397, 0, 3, 1774, 0, "RSA 29, VHW 35"),
    ("pynmea2/data.log", 1, 1, 0, 0, 3, 0, "GGA 1"),
    ("issue-threads/signalk-server-1811-vdr-excerpt.log", 6, 0, 0, 0, 23, 0, "GGA 1, HDT 2, ROT 1, VHW 2"),
];

#[test]
fn every_log_with_pinned_counts() {
    // Every log in the folder is pinned, so a new one cannot be missed.
    let mut on_disk = Vec::new();
    for dir in std::fs::read_dir(SHARED).expect("shared fixtures") {
        let dir = dir.expect("entry").path();
        if !dir.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&dir).expect("folder") {
            let p = f.expect("entry").path();
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            if name.ends_with(".log") || name == "Hakefjord-TXT-lines.txt" {
                let folder = dir.file_name().and_then(|n| n.to_str()).unwrap_or_default();
                on_disk.push(format!("{folder}/{name}"));
            }
        }
    }
    on_disk.sort();
    let mut pinned: Vec<String> = PINNED.iter().map(|p| p.0.to_string()).collect();
    pinned.sort();
    assert_eq!(on_disk, pinned, "logs on disk vs pinned");

    let mut failures = Vec::new();
    for &(file, accepted, framing, length, checksum, unknown, bad, by_sentence) in PINNED {
        let (t, _) = run(&read(file), FramerOptions::default());
        let got = (
            t.accepted,
            t.rejects.get(RejectReason::Framing),
            t.rejects.get(RejectReason::Length),
            t.rejects.get(RejectReason::Checksum),
            t.rejects.get(RejectReason::UnknownSentence),
            t.rejects.get(RejectReason::BadField),
        );
        let got_by: Vec<String> = t.by_sentence.iter().map(|(k, n)| format!("{k} {n}")).collect();
        let got_by = got_by.join(", ");
        if got != (accepted, framing, length, checksum, unknown, bad) || got_by != by_sentence {
            failures.push(format!(
                "    (\"{file}\", {}, {}, {}, {}, {}, {}, \"{got_by}\"), // first rejects: {}",
                got.0,
                got.1,
                got.2,
                got.3,
                got.4,
                got.5,
                t.first_rejects.iter().map(|r| r.to_string()).collect::<Vec<_>>().join(" | ")
            ));
        }
    }
    assert!(failures.is_empty(), "counts differ (actual rows):\n{}", failures.join("\n"));
}
