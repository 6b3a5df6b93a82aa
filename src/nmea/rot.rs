//! ROT: rate of turn, degrees per minute, negative when the bow turns to
//! port. Some sources (pypilot) send degrees per second instead; an input
//! says so with [`RotUnit::DegPerSec`] and the value is scaled here, so the
//! decoded rate is always degrees per minute. Encoding always writes
//! degrees per minute, as the standard says.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError, RotUnit, Validity};
use crate::units::DegPerMin;

/// `$--ROT,x.x,A*hh`
///
/// ```text
/// 1 rate of turn   degrees per minute, - = bow to port
/// 2 status         A valid, V invalid
/// ```
/// Written with one decimal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rot {
    pub rate: Option<DegPerMin>,
    pub status: Option<Validity>,
}

impl Rot {
    pub fn decode(c: &mut FieldCursor<'_>, o: &DecodeOptions) -> Result<Rot, DecodeError> {
        let scale = match o.rot_unit {
            RotUnit::DegPerMin => 1.0,
            RotUnit::DegPerSec => 60.0,
        };
        let rate = c.f64("rate of turn")?.map(|r| DegPerMin(r * scale));
        let status = c.letter("status", Validity::from_letter, "A or V")?;
        Ok(Rot { rate, status })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.f64("rate of turn", self.rate.map(|r| r.0), 1)?;
        w.letter(self.status.map(Validity::letter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{DecodeOptions, Sentence, decode_line};

    #[test]
    fn decodes_both_units() {
        assert_eq!(
            line("$HEROT,-11.23,A*07"),
            Sentence::Rot(Rot { rate: Some(DegPerMin(-11.23)), status: Some(Validity::Valid) })
        );
        let per_s = DecodeOptions { rot_unit: RotUnit::DegPerSec };
        let s = decode_line("$APROT,0.013,A*35", &Default::default(), &per_s).unwrap();
        let Sentence::Rot(r) = s else { panic!("not ROT") };
        assert!((r.rate.unwrap().0 - 0.78).abs() < 1e-12);
        rejected("$HEROT,-11.23,X*1E");
    }
}
