//! HSC: heading steering command, the planned heading for autopilots that
//! take only a heading to steer.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::Degrees;

/// `$--HSC,x.x,T,x.x,M*hh`
///
/// ```text
/// 1 heading to steer   degrees   2 T
/// 3 heading to steer   degrees   4 M
/// ```
/// The letters decide which pair is which, so a sender that puts the
/// magnetic pair first is read right (Signal K's reversed-order test); an
/// empty letter takes the standard place (first true, second magnetic); two
/// pairs claiming the same reference are an error. Written in the standard
/// order with one decimal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hsc {
    pub heading_true: Option<Degrees>,
    pub heading_magnetic: Option<Degrees>,
}

fn reference(c: u8) -> Option<bool> {
    match c {
        b'T' => Some(true),
        b'M' => Some(false),
        _ => None,
    }
}

impl Hsc {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Hsc, DecodeError> {
        let first = c.angle("heading to steer")?;
        let first_true = c.letter("first reference", reference, "T or M")?.unwrap_or(true);
        let (i, second) = (c.last_index() + 1, c.angle("heading to steer")?);
        let second_true = c.letter("second reference", reference, "T or M")?.unwrap_or(false);
        if first.is_some() && second.is_some() && first_true == second_true {
            let letter = if first_true { "T" } else { "M" };
            return Err(c.bad(i + 1, "second reference", letter, "the other reference than the first pair"));
        }
        let mut hsc = Hsc::default();
        for (value, is_true) in [(first, first_true), (second, second_true)] {
            if value.is_some() {
                if is_true {
                    hsc.heading_true = value;
                } else {
                    hsc.heading_magnetic = value;
                }
            }
        }
        Ok(hsc)
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.angle("heading true", self.heading_true)?;
        w.letter(self.heading_true.map(|_| b'T'));
        w.angle("heading magnetic", self.heading_magnetic)?;
        w.letter(self.heading_magnetic.map(|_| b'M'));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::Sentence;
    use crate::nmea::tests_support::{line, rejected};

    #[test]
    fn letters_decide() {
        let both = Hsc { heading_true: Some(Degrees(40.12)), heading_magnetic: Some(Degrees(39.11)) };
        assert_eq!(line("$FTHSC,40.12,T,39.11,M*5E"), Sentence::Hsc(both));
        let reversed = Hsc { heading_true: Some(Degrees(39.11)), heading_magnetic: Some(Degrees(40.12)) };
        assert_eq!(line("$FTHSC,40.12,M,39.11,T*5E"), Sentence::Hsc(reversed));
        assert_eq!(
            line("$FTHSC,,T,39.11,M*77"),
            Sentence::Hsc(Hsc { heading_true: None, heading_magnetic: Some(Degrees(39.11)) })
        );
        let e = rejected("$FTHSC,40.12,T,39.11,T*47");
        assert!(e.detail.contains("HSC field 4"), "{e}");
    }
}
