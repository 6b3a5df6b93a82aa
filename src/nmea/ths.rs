//! THS: true heading and status, IEC's successor to HDT. The mode letter is
//! the validity flag that HDT lacks.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::Degrees;

/// THS mode indicator (field 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ThsMode {
    /// `A` autonomous.
    Autonomous,
    /// `E` estimated (dead reckoning).
    Estimated,
    /// `M` manual input.
    Manual,
    /// `S` simulator.
    Simulator,
    /// `V` data not valid.
    NotValid,
}

impl ThsMode {
    pub fn from_letter(c: u8) -> Option<ThsMode> {
        Some(match c {
            b'A' => ThsMode::Autonomous,
            b'E' => ThsMode::Estimated,
            b'M' => ThsMode::Manual,
            b'S' => ThsMode::Simulator,
            b'V' => ThsMode::NotValid,
            _ => return None,
        })
    }
    pub fn letter(self) -> u8 {
        match self {
            ThsMode::Autonomous => b'A',
            ThsMode::Estimated => b'E',
            ThsMode::Manual => b'M',
            ThsMode::Simulator => b'S',
            ThsMode::NotValid => b'V',
        }
    }
}

/// `$--THS,x.x,a*hh`
///
/// ```text
/// 1 heading   degrees true, 0-360
/// 2 mode      A autonomous, E estimated, M manual, S simulator, V not valid
/// ```
/// Written with one decimal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ths {
    pub heading: Option<Degrees>,
    pub mode: Option<ThsMode>,
}

impl Ths {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Ths, DecodeError> {
        let heading = c.angle("heading")?;
        let mode = c.letter("mode", ThsMode::from_letter, "A, E, M, S or V")?;
        Ok(Ths { heading, mode })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.angle("heading", self.heading)?;
        w.letter(self.mode.map(ThsMode::letter));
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
            line("$GNTHS,244.28,A*11"),
            Sentence::Ths(Ths { heading: Some(Degrees(244.28)), mode: Some(ThsMode::Autonomous) })
        );
        rejected("$GNTHS,244.28,X*08");
    }
}
