//! APB: heading/track controller (autopilot) sentence B. The sentence
//! yacht autopilots steer by: pypilot reads the heading to steer (field 13)
//! and takes field 14 `M` as its compass mode, anything else as its GPS
//! mode, and adds 300 degrees per nautical mile of cross-track error (at
//! most 0.15 nm, so at most 45 degrees) toward the track (pypilot
//! `nmea.py` `receive_apb`); Signal K's parser maps field 13 to
//! `steering.autopilot.target.heading{True,Magnetic}` and refuses the
//! sentence when field 1 or 2 is `V` (nmea0183-signalk `hooks/APB.js`);
//! NMEA 2000 gateways (Actisense NGW-1, Yacht Devices YDNG) turn APB into
//! PGN 129284 (navigation data) and 129283 (cross-track error), the PGNs a
//! Raymarine or B&G pilot in track mode follows.

use super::FaaMode;
use super::fields::{FieldCursor, FieldWriter};
use super::xte::SteerDirection;
use super::{DecodeError, DecodeOptions, EncodeError, Validity};
use crate::units::{Degrees, NauticalMiles};

/// The longest waypoint identifier written.
pub const MAX_WAYPOINT_ID: usize = 8;

/// A bearing with its reference letter (`T` true, `M` magnetic).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bearing {
    pub degrees: Degrees,
    pub magnetic: bool,
}

impl Bearing {
    pub fn true_(degrees: Degrees) -> Bearing {
        Bearing { degrees, magnetic: false }
    }

    pub(crate) fn decode(
        c: &mut FieldCursor<'_>,
        field: &'static str,
    ) -> Result<Option<Bearing>, DecodeError> {
        let value = c.angle(field)?;
        let magnetic = c.letter("reference", reference, "T or M")?;
        Ok(value.map(|degrees| Bearing { degrees, magnetic: magnetic.unwrap_or(false) }))
    }

    pub(crate) fn encode(
        b: Option<Bearing>,
        w: &mut FieldWriter,
        field: &'static str,
    ) -> Result<(), EncodeError> {
        w.angle(field, b.map(|b| b.degrees))?;
        w.letter(b.map(|b| if b.magnetic { b'M' } else { b'T' }));
        Ok(())
    }
}

fn reference(c: u8) -> Option<bool> {
    match c {
        b'T' => Some(false),
        b'M' => Some(true),
        _ => None,
    }
}

/// `$--APB,A,A,x.x,a,N,A,A,x.x,a,c--c,x.x,a,x.x,a,a*hh`
///
/// ```text
///  1 status                   A valid, V general warning (no order, no fix)
///  2 status                   A valid, V cycle lock warning (A when unused)
///  3 cross-track error        magnitude
///  4 direction to steer       L or R
///  5 units                    N nautical miles
///  6 arrival circle entered   A yes, V no
///  7 perpendicular passed     A yes, V no
///  8 bearing origin to destination   degrees
///  9 reference                T or M
/// 10 destination waypoint id  text
/// 11 bearing, present position to destination   degrees
/// 12 reference                T or M
/// 13 heading to steer to the destination        degrees
/// 14 reference                T or M
/// 15 mode indicator           FAA mode (NMEA 2.3; absent before)
/// ```
/// Written with 15 fields, one decimal for angles, two for nautical miles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Apb {
    pub status: Option<Validity>,
    pub cycle_lock: Option<Validity>,
    pub xte: Option<NauticalMiles>,
    pub steer: Option<SteerDirection>,
    pub arrived: Option<bool>,
    pub perpendicular_passed: Option<bool>,
    pub bearing_origin_to_destination: Option<Bearing>,
    pub destination: String,
    pub bearing_to_destination: Option<Bearing>,
    pub heading_to_steer: Option<Bearing>,
    pub mode: Option<FaaMode>,
}

fn flag(c: u8) -> Option<bool> {
    match c {
        b'A' => Some(true),
        b'V' => Some(false),
        _ => None,
    }
}

impl Apb {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Apb, DecodeError> {
        let status = c.letter("status", Validity::from_letter, "A or V")?;
        let cycle_lock = c.letter("cycle lock status", Validity::from_letter, "A or V")?;
        let xte = c.unsigned("cross-track error")?.map(NauticalMiles);
        let steer = c.letter("direction to steer", SteerDirection::from_letter, "L or R")?;
        c.literal("units", b'N', "N")?;
        let arrived = c.letter("arrival circle", flag, "A or V")?;
        let perpendicular_passed = c.letter("perpendicular passed", flag, "A or V")?;
        let bearing_origin_to_destination = Bearing::decode(c, "bearing origin to destination")?;
        let destination = c.text("destination waypoint")?.unwrap_or_default();
        let bearing_to_destination = Bearing::decode(c, "bearing to destination")?;
        let heading_to_steer = Bearing::decode(c, "heading to steer")?;
        let mode = c.letter("mode indicator", FaaMode::from_letter, FaaMode::EXPECTED)?;
        Ok(Apb {
            status,
            cycle_lock,
            xte,
            steer,
            arrived,
            perpendicular_passed,
            bearing_origin_to_destination,
            destination,
            bearing_to_destination,
            heading_to_steer,
            mode,
        })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        let yes_no = |b: Option<bool>| b.map(|b| if b { b'A' } else { b'V' });
        w.letter(self.status.map(Validity::letter));
        w.letter(self.cycle_lock.map(Validity::letter));
        w.unsigned("cross-track error", self.xte.map(|d| d.0), 2)?;
        w.letter(self.steer.map(SteerDirection::letter));
        w.letter(Some(b'N'));
        w.letter(yes_no(self.arrived));
        w.letter(yes_no(self.perpendicular_passed));
        Bearing::encode(self.bearing_origin_to_destination, w, "bearing origin to destination")?;
        w.text("destination waypoint", Some(&self.destination), MAX_WAYPOINT_ID)?;
        Bearing::encode(self.bearing_to_destination, w, "bearing to destination")?;
        Bearing::encode(self.heading_to_steer, w, "heading to steer")?;
        w.letter(self.mode.map(FaaMode::letter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn decodes_signal_k_sample_and_round_trips() {
        // nmea0183-signalk's APB.js sample: all bearings magnetic.
        let Sentence::Apb(a) = line("$GPAPB,A,A,0.10,R,N,V,V,011,M,DEST,011,M,011,M*3C") else {
            panic!("not APB")
        };
        assert_eq!(a.heading_to_steer, Some(Bearing { degrees: Degrees(11.0), magnetic: true }));
        assert_eq!((a.xte, a.steer), (Some(NauticalMiles(0.1)), Some(SteerDirection::Right)));
        assert_eq!(a.destination, "DEST");
        let s = encode(&Sentence::Apb(a.clone()), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIAPB,A,A,0.10,R,N,V,V,11.0,M,DEST,11.0,M,11.0,M,*"), "{s}");
        assert_eq!(line(&s), Sentence::Apb(a));
        rejected("$GPAPB,A,A,0.10,R,K,V,V,011,M,DEST,011,M,011,M*39");
    }
}
