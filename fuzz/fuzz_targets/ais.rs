//! The AIS path: the input is a run of VDM sentence bodies, one a line
//! (`AIVDM,2,1,3,A,55P5TL01...,0`), each given a valid checksum here so it
//! reaches fragment reassembly, the six-bit decoder and the AIS targets
//! with their radar fusion. Lines go in as a `!` sentence half a second
//! apart from two sources, with a GGA and an HDT first so AIS positions
//! land in the local plane. None of it may panic, every target must be
//! finite, and a decoded message that encodes must decode to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pontus::nmea::ais::{AisMessage, Bits};
use pontus::nmea::{self, DecodeOptions, FramerOptions, Sentence};
use pontus::state::{SourceId, Tracker};

const OWN_SHIP: [&str; 2] = ["GPGGA,120000.00,5430.000,N,01830.000,E,1,08,0.9,10.0,M,,,,", "HEHDT,045.0,T"];

fn line(prefix: char, body: &str) -> String {
    format!("{prefix}{body}*{:02X}", nmea::checksum(body.as_bytes()))
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let config = pontus::config::Config::from_toml("").expect("the defaults parse");
    let mut tracker = Tracker::with_limits(config.freshness, config.gga, config.limits)
        .with_ais(config.ais, config.fusion);
    let options = (FramerOptions::default(), DecodeOptions::default());
    for (k, body) in OWN_SHIP.iter().enumerate() {
        if let Ok(s) = nmea::decode_line(&line('$', body), &options.0, &options.1) {
            tracker.apply(&s, SourceId(0), k as f64 * 0.1);
        }
    }
    let mut now = 0.5;
    for (k, body) in text.lines().take(64).enumerate() {
        if body.len() > 90 {
            continue;
        }
        let Ok(sentence) = nmea::decode_line(&line('!', body), &options.0, &options.1) else { continue };
        if let Sentence::Vdm(v) = &sentence {
            round_trip(&v.payload, v.fill_bits);
        }
        tracker.apply(&sentence, SourceId(k as u16 % 2), now);
        now += 0.5;
    }
    for at in [now, now + 60.0, now + 3600.0] {
        let world = tracker.snapshot(at);
        for t in &world.targets {
            assert!(t.rel.north.is_finite() && t.rel.east.is_finite(), "{t:?}");
            if let Some(v) = t.vel {
                assert!(v.north.is_finite() && v.east.is_finite(), "{t:?}");
            }
        }
    }
});

/// One fragment's payload alone, as if it were whole.
fn round_trip(payload: &str, fill: u8) {
    let Ok(bits) = Bits::from_armour(payload.as_bytes(), fill) else { return };
    let Ok(message) = AisMessage::decode(&bits) else { return };
    if let Some(encoded) = message.encode() {
        let again = AisMessage::decode(&encoded)
            .unwrap_or_else(|e| panic!("{message:?} encodes to bits that do not decode: {e:?}"));
        assert_eq!(again, message, "payload {payload:?}");
    }
}
