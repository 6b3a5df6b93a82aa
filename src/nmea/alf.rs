//! ALF: alert sentence of bridge alert management (IEC 62923-1, IEC
//! 61924-2 Annex J; IEC 61162-1 Ed. 5). One alert's state as a central
//! alert management (CAM) display shows it: category, priority, state,
//! identifier and instance, revision. Which alerts pontus raises is
//! `orders::alerts`' table (docs/alerts.md).

use super::bam::AlertName;
use super::fields::{FieldCursor, FieldWriter, UtcTime};
use super::{DecodeError, DecodeOptions, EncodeError};

/// The longest ALF text: the alert title of the first sentence (IEC 62923
/// allows 16 characters there; the description goes in a second sentence).
pub const MAX_TITLE_LEN: usize = 16;
/// The longest description in the second ALF sentence.
pub const MAX_DESCRIPTION_LEN: usize = 32;

/// ALF field 5: how the alert is to be handled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AlertCategory {
    /// `A`: needs information from the task station to decide (collision
    /// avoidance, navigation alerts).
    A,
    /// `B`: no extra information needed to decide.
    B,
    /// `C`: cannot be acknowledged on the bridge (equipment status).
    C,
}

/// ALF field 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AlertPriority {
    /// `C` caution: awareness, no action.
    Caution,
    /// `W` warning: action may be needed.
    Warning,
    /// `A` alarm: immediate action.
    Alarm,
    /// `E` emergency alarm.
    Emergency,
}

/// ALF field 7.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AlertState {
    /// `V` active, unacknowledged.
    ActiveUnacknowledged,
    /// `S` active, silenced.
    ActiveSilenced,
    /// `A` active, acknowledged.
    ActiveAcknowledged,
    /// `O` active, responsibility transferred.
    ActiveTransferred,
    /// `U` rectified, unacknowledged.
    RectifiedUnacknowledged,
    /// `N` normal: no longer active.
    Normal,
}

macro_rules! letters {
    ($ty:ident { $($v:ident = $c:literal),* }) => {
        impl $ty {
            pub fn from_letter(c: u8) -> Option<$ty> {
                match c { $($c => Some($ty::$v),)* _ => None }
            }
            pub fn letter(self) -> u8 {
                match self { $($ty::$v => $c,)* }
            }
        }
    };
}

letters!(AlertCategory { A = b'A', B = b'B', C = b'C' });
letters!(AlertPriority { Caution = b'C', Warning = b'W', Alarm = b'A', Emergency = b'E' });
letters!(AlertState {
    ActiveUnacknowledged = b'V',
    ActiveSilenced = b'S',
    ActiveAcknowledged = b'A',
    ActiveTransferred = b'O',
    RectifiedUnacknowledged = b'U',
    Normal = b'N'
});

/// `$--ALF,x,x,x,hhmmss.ss,a,a,a,aaa,x.x,x.x,x.x,x,c--c*hh`
///
/// ```text
///  1 total sentences of the message   1-2
///  2 sentence number                  1-2
///  3 sequential message identifier    0-9
///  4 time of last change              hhmmss.ss
///  5 alert category                   A, B, C
///  6 alert priority                   E, A, W, C
///  7 alert state                      V, S, A, O, U, N
///  8 manufacturer mnemonic            3 letters, empty for standard alerts
///  9 alert identifier                 integer (10000 up: proprietary)
/// 10 alert instance                   1-999999
/// 11 revision counter                 1-99
/// 12 escalation counter               0-9
/// 13 text                             the title (16) in sentence 1, the description in 2
/// ```
/// In the second sentence fields 4-8 are empty.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Alf {
    pub total: u8,
    pub number: u8,
    pub sequence: u8,
    pub time: Option<UtcTime>,
    pub category: Option<AlertCategory>,
    pub priority: Option<AlertPriority>,
    pub state: Option<AlertState>,
    pub manufacturer: String,
    pub identifier: u32,
    pub instance: Option<u32>,
    pub revision: u8,
    pub escalation: u8,
    pub text: String,
}

impl Alf {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Alf, DecodeError> {
        let total = c.uint("total sentences", 2, "1 or 2")?;
        let total = c.required(total, 1, "total sentences")? as u8;
        let number = c.uint("sentence number", 2, "1 or 2")?;
        let number = c.required(number, 2, "sentence number")? as u8;
        let sequence = c.uint("sequential message identifier", 9, "0-9")?.unwrap_or(0) as u8;
        let time = c.time("time of last change")?;
        let category = c.letter("alert category", AlertCategory::from_letter, "A, B or C")?;
        let priority = c.letter("alert priority", AlertPriority::from_letter, "E, A, W or C")?;
        let state = c.letter("alert state", AlertState::from_letter, "V, S, A, O, U or N")?;
        let alert = AlertName::decode(c)?;
        let revision = c.uint("revision counter", 99, "1-99")?.unwrap_or(1) as u8;
        let escalation = c.uint("escalation counter", 9, "0-9")?.unwrap_or(0) as u8;
        let text = c.text("alert text")?.unwrap_or_default();
        Ok(Alf {
            total,
            number,
            sequence,
            time,
            category,
            priority,
            state,
            manufacturer: alert.manufacturer,
            identifier: alert.identifier,
            instance: alert.instance,
            revision,
            escalation,
            text,
        })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.uint("total sentences", Some(u32::from(self.total)), 1, 2)?;
        w.uint("sentence number", Some(u32::from(self.number)), 1, 2)?;
        w.uint("sequential message identifier", Some(u32::from(self.sequence)), 1, 9)?;
        w.time(self.time);
        w.letter(self.category.map(AlertCategory::letter));
        w.letter(self.priority.map(AlertPriority::letter));
        w.letter(self.state.map(AlertState::letter));
        AlertName::encode(&self.manufacturer, self.identifier, self.instance, w)?;
        w.uint("revision counter", Some(u32::from(self.revision)), 1, 99)?;
        w.uint("escalation counter", Some(u32::from(self.escalation)), 1, 9)?;
        let max = if self.number == 1 { MAX_TITLE_LEN } else { MAX_DESCRIPTION_LEN };
        w.text("alert text", Some(&self.text), max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn decodes_and_round_trips() {
        let Sentence::Alf(a) = line("$VRALF,1,1,0,124304.50,A,W,V,,192,1,1,0,LOST TARGET*07") else {
            panic!("not ALF")
        };
        assert_eq!((a.category, a.priority), (Some(AlertCategory::A), Some(AlertPriority::Warning)));
        assert_eq!(
            (a.state, a.identifier, a.instance),
            (Some(AlertState::ActiveUnacknowledged), 192, Some(1))
        );
        assert_eq!(a.text, "LOST TARGET");
        let s = encode(&Sentence::Alf(a.clone()), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIALF,1,1,0,124304.50,A,W,V,,192,1,1,0,LOST TARGET*"), "{s}");
        assert_eq!(line(&s), Sentence::Alf(a.clone()));
        let long = Alf { text: "X".repeat(17), ..a };
        assert!(encode(&Sentence::Alf(long), &Talker::new("II").unwrap()).is_err());
        rejected("$VRALF,1,1,0,124304.50,A,X,V,,192,1,1,0,LOST TARGET*08");
    }
}
