//! RSA: rudder sensor angle, feedback from the steering gear (not an order).
//! Furuno RD50: "relative measurement of rudder angle without units ...
//! proportional to rudder angle but not necessarily 1:1"; held as degrees,
//! negative to port.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError, Validity};
use crate::units::Degrees;

/// `$--RSA,x.x,A,x.x,A*hh`
///
/// ```text
/// 1 starboard (or single) rudder sensor   - = port
/// 2 status                                A valid, V invalid
/// 3 port rudder sensor
/// 4 status                                A / V
/// ```
/// Fields 3-4 may be missing (`$RIRSA,10.0,V`). Written with 4 fields and one
/// decimal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rsa {
    pub starboard: Option<Degrees>,
    pub starboard_status: Option<Validity>,
    pub port: Option<Degrees>,
    pub port_status: Option<Validity>,
}

impl Rsa {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Rsa, DecodeError> {
        let starboard = c.f64("starboard rudder")?.map(Degrees);
        let starboard_status = c.letter("starboard status", Validity::from_letter, "A or V")?;
        let port = c.f64("port rudder")?.map(Degrees);
        let port_status = c.letter("port status", Validity::from_letter, "A or V")?;
        Ok(Rsa { starboard, starboard_status, port, port_status })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.f64("starboard rudder", self.starboard.map(|d| d.0), 1)?;
        w.letter(self.starboard_status.map(Validity::letter));
        w.f64("port rudder", self.port.map(|d| d.0), 1)?;
        w.letter(self.port_status.map(Validity::letter));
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
        let r = Rsa {
            starboard: Some(Degrees(10.5)),
            starboard_status: Some(Validity::Valid),
            port: None,
            port_status: Some(Validity::Invalid),
        };
        assert_eq!(line("$IIRSA,10.5,A,,V*4D"), Sentence::Rsa(r));
        let two = Rsa {
            starboard: Some(Degrees(10.0)),
            starboard_status: Some(Validity::Invalid),
            ..Rsa::default()
        };
        assert_eq!(line("$RIRSA,10.0,V*12"), Sentence::Rsa(two));
        rejected("$IIRSA,10.5,x,,V*74");
    }
}
