//! VTG: course over ground and ground speed. Own ship's COG and SOG from a
//! GNSS receiver; the FAA mode (NMEA 2.3 on) says whether they are valid.

use super::faa::FaaMode;
use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::{Degrees, KmPerHour, Knots};

/// `$--VTG,x.x,T,x.x,M,x.x,N,x.x,K,m*hh`
///
/// ```text
/// 1 course over ground   degrees true       2 T
/// 3 course over ground   degrees magnetic   4 M
/// 5 speed over ground    knots              6 N
/// 7 speed over ground    km/h               8 K
/// 9 FAA mode             A D E F M N P R S (NMEA 2.3 on)
/// ```
/// 8 or 9 fields. The letters may be empty beside an empty value. Written
/// with one decimal, each letter only beside its value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Vtg {
    pub cog_true: Option<Degrees>,
    pub cog_magnetic: Option<Degrees>,
    pub sog: Option<Knots>,
    pub sog_kmh: Option<KmPerHour>,
    pub mode: Option<FaaMode>,
}

/// The names of fields 5 and 7 in errors.
const SPEED_FIELDS: (&str, &str) = ("speed over ground knots", "speed over ground km/h");

impl Vtg {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Vtg, DecodeError> {
        let cog_true = c.angle("course over ground true")?;
        c.literal("true reference", b'T', "T")?;
        let cog_magnetic = c.angle("course over ground magnetic")?;
        c.literal("magnetic reference", b'M', "M")?;
        let (sog, sog_kmh) = c.speed_pair(SPEED_FIELDS.0, SPEED_FIELDS.1)?;
        let mode = c.letter("FAA mode", FaaMode::from_letter, FaaMode::EXPECTED)?;
        Ok(Vtg { cog_true, cog_magnetic, sog, sog_kmh, mode })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.angle("course over ground true", self.cog_true)?;
        w.letter(self.cog_true.map(|_| b'T'));
        w.angle("course over ground magnetic", self.cog_magnetic)?;
        w.letter(self.cog_magnetic.map(|_| b'M'));
        w.speed_pair(SPEED_FIELDS, self.sog, self.sog_kmh)?;
        if let Some(m) = self.mode {
            w.letter(Some(m.letter()));
        }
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
            line("$GPVTG,222.3,T,220.9,M,6.6,N,12.2,K,A*1A"),
            Sentence::Vtg(Vtg {
                cog_true: Some(Degrees(222.3)),
                cog_magnetic: Some(Degrees(220.9)),
                sog: Some(Knots(6.6)),
                sog_kmh: Some(KmPerHour(12.2)),
                mode: Some(FaaMode::Autonomous),
            })
        );
        let Sentence::Vtg(v) = line("$GNVTG,171.0,T,,M,000.0,N,000.0,K,D*11") else { panic!("not VTG") };
        assert_eq!((v.cog_magnetic, v.mode), (None, Some(FaaMode::Differential)));
        let Sentence::Vtg(v) = line("$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48") else { panic!("not VTG") };
        assert_eq!(v.mode, None);
    }

    #[test]
    fn bad_forms_name_their_field() {
        for (bad, field) in [
            ("$GPVTG,222.3,M,220.9,M,6.6,N,12.2,K,A*03", "VTG field 2 (true reference)"),
            ("$GPVTG,222.3,T,220.9,M,-6.6,N,12.2,K,A*37", "VTG field 5"),
            ("$GPVTG,222.3,T,220.9,M,6.6,N,12.2,K,V*0D", "VTG field 9 (FAA mode)"),
        ] {
            let e = rejected(bad);
            assert!(e.detail.starts_with(field), "{bad}: {e}");
        }
    }
}
