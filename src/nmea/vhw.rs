//! VHW: water speed and heading. Own ship's speed through water from the
//! log; speed logs usually leave the headings empty.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::{Degrees, KmPerHour, Knots};

/// `$--VHW,x.x,T,x.x,M,x.x,N,x.x,K*hh`
///
/// ```text
/// 1 heading true       degrees   2 T
/// 3 heading magnetic   degrees   4 M
/// 5 speed              knots     6 N
/// 7 speed              km/h      8 K
/// ```
/// The reference letters may be empty (marnav's `$IIVHW,,,211.0,M,...`);
/// a wrong letter is an error. Written with one decimal, each letter only
/// beside its value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Vhw {
    pub heading_true: Option<Degrees>,
    pub heading_magnetic: Option<Degrees>,
    pub speed: Option<Knots>,
    pub speed_kmh: Option<KmPerHour>,
}

/// The names of fields 5 and 7 in errors.
const SPEED_FIELDS: (&str, &str) = ("speed knots", "speed km/h");

impl Vhw {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Vhw, DecodeError> {
        let heading_true = c.angle("heading true")?;
        c.literal("heading true reference", b'T', "T")?;
        let heading_magnetic = c.angle("heading magnetic")?;
        c.literal("heading magnetic reference", b'M', "M")?;
        let (speed, speed_kmh) = c.speed_pair(SPEED_FIELDS.0, SPEED_FIELDS.1)?;
        Ok(Vhw { heading_true, heading_magnetic, speed, speed_kmh })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.angle("heading true", self.heading_true)?;
        w.letter(self.heading_true.map(|_| b'T'));
        w.angle("heading magnetic", self.heading_magnetic)?;
        w.letter(self.heading_magnetic.map(|_| b'M'));
        w.speed_pair(SPEED_FIELDS, self.speed, self.speed_kmh)?;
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
        assert_eq!(
            line("$IIVHW,,T,,M,06.12,N,11.33,K*50"),
            Sentence::Vhw(Vhw {
                speed: Some(Knots(6.12)),
                speed_kmh: Some(KmPerHour(11.33)),
                ..Vhw::default()
            })
        );
        assert_eq!(
            line("$IIVHW,,,211.0,M,0.00,N,0.00,K*2D"),
            Sentence::Vhw(Vhw {
                heading_magnetic: Some(Degrees(211.0)),
                speed: Some(Knots(0.0)),
                speed_kmh: Some(KmPerHour(0.0)),
                ..Vhw::default()
            })
        );
        let e = rejected("$VWVHW,T,45.0,43.0,M,3.5,N,6.4,K*56");
        assert!(e.detail.contains("VHW field 1 (heading true)"), "{e}");
    }
}
