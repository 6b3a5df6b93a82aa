//! OSD: own ship data as the radar uses it. Tells which own-ship velocity
//! the radar used for its true target vectors. Speeds are held as knots,
//! converted from the unit of field 9 as in TTM.

use super::fields::{FieldCursor, FieldWriter};
use super::ttm::{DistanceUnit, from_nm, to_nm};
use super::{DecodeError, DecodeOptions, EncodeError, Validity};
use crate::units::{Degrees, Knots};

/// OSD course and speed reference (fields 4 and 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OsdReference {
    /// `B` bottom-tracking log.
    BottomTrack,
    /// `M` manual.
    Manual,
    /// `W` water-referenced.
    Water,
    /// `R` radar tracking (of a fixed target).
    Radar,
    /// `P` positioning-system ground reference.
    Positioning,
}

impl OsdReference {
    pub fn from_letter(c: u8) -> Option<OsdReference> {
        Some(match c {
            b'B' => OsdReference::BottomTrack,
            b'M' => OsdReference::Manual,
            b'W' => OsdReference::Water,
            b'R' => OsdReference::Radar,
            b'P' => OsdReference::Positioning,
            _ => return None,
        })
    }
    pub fn letter(self) -> u8 {
        match self {
            OsdReference::BottomTrack => b'B',
            OsdReference::Manual => b'M',
            OsdReference::Water => b'W',
            OsdReference::Radar => b'R',
            OsdReference::Positioning => b'P',
        }
    }
}

/// `$--OSD,x.x,A,x.x,a,x.x,a,x.x,x.x,a*hh`
///
/// ```text
/// 1 heading true      degrees    2 status A valid / V invalid
/// 3 course true       degrees    4 course reference B, M, W, R, P
/// 5 speed             field 9's unit per hour   6 speed reference B, M, W, R, P
/// 7 set               degrees true
/// 8 drift             field 9's unit per hour
/// 9 speed units       K, N, S
/// ```
/// Written with one decimal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Osd {
    pub heading: Option<Degrees>,
    pub heading_status: Option<Validity>,
    pub course: Option<Degrees>,
    pub course_reference: Option<OsdReference>,
    pub speed: Option<Knots>,
    pub speed_reference: Option<OsdReference>,
    pub set: Option<Degrees>,
    pub drift: Option<Knots>,
    pub units: Option<DistanceUnit>,
}

impl Osd {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Osd, DecodeError> {
        let heading = c.angle("heading")?;
        let heading_status = c.letter("heading status", Validity::from_letter, "A or V")?;
        let course = c.angle("course")?;
        let course_reference = c.letter("course reference", OsdReference::from_letter, "B, M, W, R or P")?;
        let speed = c.unsigned("speed")?;
        let speed_reference = c.letter("speed reference", OsdReference::from_letter, "B, M, W, R or P")?;
        let set = c.angle("set")?;
        let drift = c.unsigned("drift")?;
        let units = c.letter("speed units", DistanceUnit::from_letter, "K, N or S")?;
        let kn = |v: Option<f64>| v.map(|v| Knots(to_nm(units, v)));
        Ok(Osd {
            heading,
            heading_status,
            course,
            course_reference,
            speed: kn(speed),
            speed_reference,
            set,
            drift: kn(drift),
            units,
        })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.angle("heading", self.heading)?;
        w.letter(self.heading_status.map(Validity::letter));
        w.angle("course", self.course)?;
        w.letter(self.course_reference.map(OsdReference::letter));
        w.unsigned("speed", self.speed.map(|s| from_nm(self.units, s.0)), 1)?;
        w.letter(self.speed_reference.map(OsdReference::letter));
        w.angle("set", self.set)?;
        w.unsigned("drift", self.drift.map(|s| from_nm(self.units, s.0)), 1)?;
        w.letter(self.units.map(DistanceUnit::letter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::Sentence;
    use crate::nmea::tests_support::{line, rejected};

    #[test]
    fn decodes() {
        let Sentence::Osd(o) = line("$RAOSD,35.1,A,36.0,P,10.2,P,15.3,0.1,N*41") else { panic!("not OSD") };
        assert_eq!(
            (o.heading, o.course_reference, o.speed),
            (Some(Degrees(35.1)), Some(OsdReference::Positioning), Some(Knots(10.2)))
        );
        assert_eq!(
            (o.set, o.drift, o.units),
            (Some(Degrees(15.3)), Some(Knots(0.1)), Some(DistanceUnit::NauticalMiles))
        );
        rejected("$RAOSD,179.0,xA,179.0,M,00.0,M,,,N*0e");
    }
}
