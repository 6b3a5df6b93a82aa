//! RMB: recommended minimum navigation information, the waypoint an
//! autopilot in track mode steers for. Sent beside APB for receivers that
//! want the waypoint's position and range (OpenCPN writes RMB/APB/XTE to
//! an autopilot connection; NMEA 2000 gateways map RMB to PGN 129284).

use super::FaaMode;
use super::apb::MAX_WAYPOINT_ID;
use super::fields::{FieldCursor, FieldWriter};
use super::xte::SteerDirection;
use super::{DecodeError, DecodeOptions, EncodeError, Validity};
use crate::units::{Degrees, Knots, NauticalMiles};

/// `$--RMB,A,x.x,a,c--c,c--c,llll.ll,a,yyyyy.yy,a,x.x,x.x,x.x,A,a*hh`
///
/// ```text
///  1 status                    A valid, V navigation receiver warning
///  2 cross-track error         nautical miles (9.99 at most on old gear)
///  3 direction to steer        L or R
///  4 origin waypoint id        text
///  5 destination waypoint id   text
///  6 destination latitude      ddmm.mmmm   7 N or S
///  8 destination longitude     dddmm.mmmm  9 E or W
/// 10 range to destination      nautical miles
/// 11 bearing to destination    degrees true
/// 12 destination closing velocity   knots
/// 13 arrival status            A arrival circle entered or perpendicular passed, V not
/// 14 mode indicator            FAA mode (NMEA 2.3; absent before)
/// ```
/// Written with 14 fields.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rmb {
    pub status: Option<Validity>,
    pub xte: Option<NauticalMiles>,
    pub steer: Option<SteerDirection>,
    pub origin: String,
    pub destination: String,
    pub lat: Option<Degrees>,
    pub lon: Option<Degrees>,
    pub range: Option<NauticalMiles>,
    pub bearing: Option<Degrees>,
    pub closing: Option<Knots>,
    pub arrived: Option<bool>,
    pub mode: Option<FaaMode>,
}

impl Rmb {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Rmb, DecodeError> {
        let flag = |c: u8| match c {
            b'A' => Some(true),
            b'V' => Some(false),
            _ => None,
        };
        Ok(Rmb {
            status: c.letter("status", Validity::from_letter, "A or V")?,
            xte: c.unsigned("cross-track error")?.map(NauticalMiles),
            steer: c.letter("direction to steer", SteerDirection::from_letter, "L or R")?,
            origin: c.text("origin waypoint")?.unwrap_or_default(),
            destination: c.text("destination waypoint")?.unwrap_or_default(),
            lat: c.lat("destination latitude")?,
            lon: c.lon("destination longitude")?,
            range: c.unsigned("range to destination")?.map(NauticalMiles),
            bearing: c.angle("bearing to destination")?,
            closing: c.f64("closing velocity")?.map(Knots),
            arrived: c.letter("arrival status", flag, "A or V")?,
            mode: c.letter("mode indicator", FaaMode::from_letter, FaaMode::EXPECTED)?,
        })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.letter(self.status.map(Validity::letter));
        w.unsigned("cross-track error", self.xte.map(|d| d.0), 2)?;
        w.letter(self.steer.map(SteerDirection::letter));
        w.text("origin waypoint", Some(&self.origin), MAX_WAYPOINT_ID)?;
        w.text("destination waypoint", Some(&self.destination), MAX_WAYPOINT_ID)?;
        w.lat("destination latitude", self.lat)?;
        w.lon("destination longitude", self.lon)?;
        w.unsigned("range to destination", self.range.map(|d| d.0), 2)?;
        w.angle("bearing to destination", self.bearing)?;
        w.f64("closing velocity", self.closing.map(|k| k.0), 1)?;
        w.letter(self.arrived.map(|a| if a { b'A' } else { b'V' }));
        w.letter(self.mode.map(FaaMode::letter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::line;
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn decodes_and_round_trips() {
        let Sentence::Rmb(r) = line("$GPRMB,A,0.66,L,003,004,4917.24,N,12309.57,W,001.3,052.5,000.5,V*20")
        else {
            panic!("not RMB")
        };
        assert_eq!((r.origin.as_str(), r.destination.as_str()), ("003", "004"));
        assert!((r.lat.unwrap().0 - (49.0 + 17.24 / 60.0)).abs() < 1e-9);
        assert!(r.lon.unwrap().0 < 0.0);
        assert_eq!(r.range, Some(NauticalMiles(1.3)));
        let s = encode(&Sentence::Rmb(r.clone()), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIRMB,A,0.66,L,003,004,4917.2400,N,12309.5700,W,1.30,52.5,0.5,V,*"), "{s}");
        assert_eq!(line(&s), Sentence::Rmb(r));
    }
}
