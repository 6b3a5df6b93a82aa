//! ROR: rudder order status, the rudder order as steering gear and VDRs
//! record it. Sign: negative to port, the RSA convention; the Furuno FMD-3100
//! excerpt states none, so confirm it against the receiving gear.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError, Validity};
use crate::units::Degrees;

/// ROR field 5: where the order comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CommandSource {
    /// `B` bridge.
    Bridge,
    /// `P` port wing.
    PortWing,
    /// `S` starboard wing.
    StarboardWing,
    /// `C` engine control room.
    EngineControlRoom,
    /// `E` engine side / local.
    EngineSide,
    /// `W` wing (port or starboard not specified).
    Wing,
}

impl CommandSource {
    pub fn from_letter(c: u8) -> Option<CommandSource> {
        Some(match c {
            b'B' => CommandSource::Bridge,
            b'P' => CommandSource::PortWing,
            b'S' => CommandSource::StarboardWing,
            b'C' => CommandSource::EngineControlRoom,
            b'E' => CommandSource::EngineSide,
            b'W' => CommandSource::Wing,
            _ => return None,
        })
    }
    pub fn letter(self) -> u8 {
        match self {
            CommandSource::Bridge => b'B',
            CommandSource::PortWing => b'P',
            CommandSource::StarboardWing => b'S',
            CommandSource::EngineControlRoom => b'C',
            CommandSource::EngineSide => b'E',
            CommandSource::Wing => b'W',
        }
    }
}

/// `$--ROR,x.x,A,x.x,A,a*hh`
///
/// ```text
/// 1 starboard (or single) rudder order   degrees -90..90, - = port
/// 2 status                               A valid, V invalid
/// 3 port rudder order                    degrees -90..90
/// 4 status                               A / V
/// 5 command source                       B, P, S, C, E, W
/// ```
/// Written with one decimal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ror {
    pub starboard: Option<Degrees>,
    pub starboard_status: Option<Validity>,
    pub port: Option<Degrees>,
    pub port_status: Option<Validity>,
    pub source: Option<CommandSource>,
}

impl Ror {
    /// No rudder order: both statuses `V`, no angles.
    pub fn withdrawn() -> Ror {
        Ror {
            starboard: None,
            starboard_status: Some(Validity::Invalid),
            port: None,
            port_status: Some(Validity::Invalid),
            source: Some(CommandSource::Bridge),
        }
    }

    /// A single-rudder order from the bridge: the port pair empty and `V`.
    pub fn single(rudder: Degrees) -> Ror {
        Ror {
            starboard: Some(rudder),
            starboard_status: Some(Validity::Valid),
            port: None,
            port_status: Some(Validity::Invalid),
            source: Some(CommandSource::Bridge),
        }
    }

    /// Whether this orders a rudder: an angle not marked invalid (a
    /// [`Ror::withdrawn`] order is none).
    pub fn is_order(&self) -> bool {
        let valid = |angle: Option<Degrees>, status: Option<Validity>| {
            angle.is_some() && status != Some(Validity::Invalid)
        };
        valid(self.starboard, self.starboard_status) || valid(self.port, self.port_status)
    }

    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Ror, DecodeError> {
        let starboard = c.f64_in("starboard rudder order", -90.0, 90.0, "degrees -90..90")?.map(Degrees);
        let starboard_status = c.letter("starboard status", Validity::from_letter, "A or V")?;
        let port = c.f64_in("port rudder order", -90.0, 90.0, "degrees -90..90")?.map(Degrees);
        let port_status = c.letter("port status", Validity::from_letter, "A or V")?;
        let source = c.letter("command source", CommandSource::from_letter, "B, P, S, C, E or W")?;
        Ok(Ror { starboard, starboard_status, port, port_status, source })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.f64_in("starboard rudder order", self.starboard.map(|d| d.0), 1, -90.0, 90.0, "-90..90 degrees")?;
        w.letter(self.starboard_status.map(Validity::letter));
        w.f64_in("port rudder order", self.port.map(|d| d.0), 1, -90.0, 90.0, "-90..90 degrees")?;
        w.letter(self.port_status.map(Validity::letter));
        w.letter(self.source.map(CommandSource::letter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::{Sentence, Talker, encode, tests_support::line};

    #[test]
    fn withdrawn_is_no_order() {
        assert!(Ror::single(Degrees(-5.0)).is_order());
        assert!(!Ror::withdrawn().is_order());
        let invalid = Ror { starboard_status: Some(Validity::Invalid), ..Ror::single(Degrees(3.0)) };
        assert!(!invalid.is_order());
        assert!(Ror { port: Some(Degrees(2.0)), port_status: None, ..Ror::withdrawn() }.is_order());
    }

    #[test]
    fn single_rudder() {
        let s = encode(&Sentence::Ror(Ror::single(Degrees(-5.0))), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIROR,-5.0,A,,V,B*"), "{s}");
        assert_eq!(line(&s), Sentence::Ror(Ror::single(Degrees(-5.0))));
        assert!(encode(&Sentence::Ror(Ror::single(Degrees(91.0))), &Talker::new("II").unwrap()).is_err());
    }
}
