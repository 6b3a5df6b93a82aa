//! ACK: acknowledge alarm. Comes from the bridge (alarm panel, ECDIS) and
//! acknowledges one of our ALR alarms by its number.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};

/// `$--ACK,xxx*hh`
///
/// ```text
/// 1 alarm number   000-999, required
/// ```
/// Written with three digits (`xxx`, as IEC and go-nmea write it; marnav
/// writes no padding).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ack {
    pub alarm: u16,
}

impl Ack {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Ack, DecodeError> {
        let alarm = c.uint("alarm number", 999, "an alarm number 0-999")?;
        let alarm = c.required(alarm, 1, "alarm number")? as u16;
        Ok(Ack { alarm })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.uint("alarm number", Some(u32::from(self.alarm)), 3, 999)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::Sentence;
    use crate::nmea::tests_support::{line, rejected};

    #[test]
    fn decodes() {
        assert_eq!(line("$VRACK,001*50"), Sentence::Ack(Ack { alarm: 1 }));
        assert_eq!(line("$INACK,123*52"), Sentence::Ack(Ack { alarm: 123 }));
        for bad in ["$VRACK,x*19", "$VRACK,*61", "$VRACK,1000*60"] {
            rejected(bad);
        }
    }
}
