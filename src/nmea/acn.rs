//! ACN: alert command, received from a central alert management or a
//! bridge display (IEC 62923-1): acknowledge, silence, or take
//! responsibility for one of pontus's alerts.

use super::bam::AlertName;
use super::fields::{FieldCursor, FieldWriter, UtcTime};
use super::{DecodeError, DecodeOptions, EncodeError};

/// ACN field 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AlertCommand {
    /// `A` acknowledge.
    Acknowledge,
    /// `Q` request or repeat information.
    Request,
    /// `O` responsibility transfer.
    Transfer,
    /// `S` silence.
    Silence,
}

impl AlertCommand {
    pub fn from_letter(c: u8) -> Option<AlertCommand> {
        Some(match c {
            b'A' => AlertCommand::Acknowledge,
            b'Q' => AlertCommand::Request,
            b'O' => AlertCommand::Transfer,
            b'S' => AlertCommand::Silence,
            _ => return None,
        })
    }
    pub fn letter(self) -> u8 {
        match self {
            AlertCommand::Acknowledge => b'A',
            AlertCommand::Request => b'Q',
            AlertCommand::Transfer => b'O',
            AlertCommand::Silence => b'S',
        }
    }
}

/// `$--ACN,hhmmss.ss,aaa,x.x,x.x,c,a*hh`
///
/// ```text
/// 1 time                    hhmmss.ss
/// 2 manufacturer mnemonic   empty for standard alerts
/// 3 alert identifier        integer
/// 4 alert instance          1-999999 (empty: every instance)
/// 5 alert command           A, Q, O, S
/// 6 sentence status         C command (only commands are acted on)
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Acn {
    pub time: Option<UtcTime>,
    pub manufacturer: String,
    pub identifier: u32,
    pub instance: Option<u32>,
    pub command: AlertCommand,
}

impl Acn {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Acn, DecodeError> {
        let time = c.time("time")?;
        let AlertName { manufacturer, identifier, instance } = AlertName::decode(c)?;
        let command = c.letter("alert command", AlertCommand::from_letter, "A, Q, O or S")?;
        let command = c.required(command, 5, "alert command")?;
        c.literal("sentence status", b'C', "C")?;
        Ok(Acn { time, manufacturer, identifier, instance, command })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.time(self.time);
        AlertName::encode(&self.manufacturer, self.identifier, self.instance, w)?;
        w.letter(Some(self.command.letter()));
        w.letter(Some(b'C'));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};

    #[test]
    fn decodes() {
        let Sentence::Acn(a) = line("$CAACN,124305,,107,1,A,C*4A") else { panic!("not ACN") };
        assert_eq!((a.identifier, a.instance, a.command), (107, Some(1), AlertCommand::Acknowledge));
        rejected("$CAACN,124305,,107,1,X,C*53");
        rejected("$CAACN,124305,,,1,A,C*7C");
    }
    use crate::nmea::Sentence;
}
