//! XTE: cross-track error, measured. Sent beside APB for receivers that
//! take the cross-track error on its own (NMEA 2000 gateways map it to PGN
//! 129283, Raymarine's SeaTalk bridges to their track mode). What the
//! cross-track error is measured from is `orders`' business (the course
//! line a manoeuvre started on).

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError, FaaMode, Validity};
use crate::units::NauticalMiles;

/// The direction to steer to get back to the track (XTE field 4, APB field
/// 4, RMB field 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SteerDirection {
    /// `L`: the ship is to starboard of the track.
    Left,
    /// `R`: the ship is to port of the track.
    Right,
}

impl SteerDirection {
    pub fn from_letter(c: u8) -> Option<SteerDirection> {
        match c {
            b'L' => Some(SteerDirection::Left),
            b'R' => Some(SteerDirection::Right),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            SteerDirection::Left => b'L',
            SteerDirection::Right => b'R',
        }
    }
}

/// A signed cross-track error as the wire has it: magnitude, direction to
/// steer. Positive: own ship to starboard of the track (steer left), the
/// sign Signal K gives `navigation.courseRhumbline.crossTrackError`.
pub fn split_xte(xte: NauticalMiles) -> (NauticalMiles, SteerDirection) {
    let d = if xte.0 > 0.0 { SteerDirection::Left } else { SteerDirection::Right };
    (NauticalMiles(xte.0.abs()), d)
}

/// The signed cross-track error of a magnitude and direction (see
/// [`split_xte`]).
pub fn join_xte(magnitude: NauticalMiles, d: Option<SteerDirection>) -> NauticalMiles {
    match d {
        Some(SteerDirection::Left) => magnitude,
        _ => NauticalMiles(-magnitude.0),
    }
}

/// `$--XTE,A,A,x.x,a,N,a*hh`
///
/// ```text
/// 1 status            A valid, V general warning (no reliable fix)
/// 2 status            A valid, V cycle lock warning (Loran-C; A when unused)
/// 3 cross-track error magnitude
/// 4 direction to steer L or R
/// 5 units             N nautical miles
/// 6 mode indicator    FAA mode A D E F M N P R S (NMEA 2.3; absent before)
/// ```
/// Written with 6 fields and two decimals of a nautical mile.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Xte {
    pub status: Option<Validity>,
    pub cycle_lock: Option<Validity>,
    pub magnitude: Option<NauticalMiles>,
    pub steer: Option<SteerDirection>,
    pub mode: Option<FaaMode>,
}

impl Xte {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Xte, DecodeError> {
        let status = c.letter("status", Validity::from_letter, "A or V")?;
        let cycle_lock = c.letter("cycle lock status", Validity::from_letter, "A or V")?;
        let magnitude = c.unsigned("cross-track error")?.map(NauticalMiles);
        let steer = c.letter("direction to steer", SteerDirection::from_letter, "L or R")?;
        c.literal("units", b'N', "N")?;
        let mode = c.letter("mode indicator", FaaMode::from_letter, FaaMode::EXPECTED)?;
        Ok(Xte { status, cycle_lock, magnitude, steer, mode })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.letter(self.status.map(Validity::letter));
        w.letter(self.cycle_lock.map(Validity::letter));
        w.unsigned("cross-track error", self.magnitude.map(|d| d.0), 2)?;
        w.letter(self.steer.map(SteerDirection::letter));
        w.letter(Some(b'N'));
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
    fn decodes_and_encodes() {
        let Sentence::Xte(x) = line("$GPXTE,A,A,0.67,L,N*6F") else { panic!("not XTE") };
        assert_eq!(x.magnitude, Some(NauticalMiles(0.67)));
        assert_eq!(join_xte(NauticalMiles(0.67), x.steer), NauticalMiles(0.67));
        let (m, d) = split_xte(NauticalMiles(-0.25));
        assert_eq!((m, d), (NauticalMiles(0.25), SteerDirection::Right));
        let out = Xte {
            status: Some(Validity::Valid),
            cycle_lock: Some(Validity::Valid),
            magnitude: Some(m),
            steer: Some(d),
            mode: Some(FaaMode::Autonomous),
        };
        let s = encode(&Sentence::Xte(out.clone()), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIXTE,A,A,0.25,R,N,A*"), "{s}");
        assert_eq!(line(&s), Sentence::Xte(out));
        rejected("$GPXTE,A,A,0.67,X,N*7B");
    }
}
