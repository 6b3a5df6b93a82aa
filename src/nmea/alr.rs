//! ALR: set alarm state. pontus raises one alarm number per condition (a
//! target inside the safe distance, own-ship data stale, an input lost,
//! planner infeasible, replay); which numbers mean what is `orders`'
//! business, not the wire's.

use super::fields::{FieldCursor, FieldWriter, UtcTime};
use super::{DecodeError, DecodeOptions, EncodeError, MAX_SENTENCE_LEN};

/// ALR field 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AlarmCondition {
    /// `A`: threshold exceeded, the alarm is active.
    Exceeded,
    /// `V`: not exceeded.
    NotExceeded,
}

impl AlarmCondition {
    pub fn from_letter(c: u8) -> Option<AlarmCondition> {
        match c {
            b'A' => Some(AlarmCondition::Exceeded),
            b'V' => Some(AlarmCondition::NotExceeded),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            AlarmCondition::Exceeded => b'A',
            AlarmCondition::NotExceeded => b'V',
        }
    }
}

/// The longest description that fits on one line whatever the time field
/// holds (`hhmmss.sss` at most as written).
pub const MAX_TEXT_LEN: usize = MAX_SENTENCE_LEN - "$IIALR,hhmmss.sss,xxx,A,A,".len() - "*hh\r\n".len();

/// `$--ALR,hhmmss.ss,xxx,A,A,c--c*hh`
///
/// ```text
/// 1 time of the last change   hhmmss.ss UTC (often empty in practice)
/// 2 alarm number              000-999, unique per condition at the source
/// 3 condition                 A exceeded, V not exceeded
/// 4 acknowledge state         A acknowledged, V unacknowledged
/// 5 description               text, no reserved characters (read: ^hh escapes)
/// ```
/// Fields 2-4 are required. The number is written with three digits; the
/// text may be as long as the 82-character limit allows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Alr {
    pub time: Option<UtcTime>,
    pub alarm: u16,
    pub condition: AlarmCondition,
    pub acknowledged: bool,
    pub text: String,
}

fn ack_letter(c: u8) -> Option<bool> {
    match c {
        b'A' => Some(true),
        b'V' => Some(false),
        _ => None,
    }
}

impl Alr {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Alr, DecodeError> {
        let time = c.time("time")?;
        let alarm = c.uint("alarm number", 999, "an alarm number 0-999")?;
        let alarm = c.required(alarm, 2, "alarm number")? as u16;
        let condition = c.letter("condition", AlarmCondition::from_letter, "A or V")?;
        let condition = c.required(condition, 3, "condition")?;
        let acknowledged = c.letter("acknowledge state", ack_letter, "A or V")?;
        let acknowledged = c.required(acknowledged, 4, "acknowledge state")?;
        let text = c.text("description")?.unwrap_or_default();
        Ok(Alr { time, alarm, condition, acknowledged, text })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.time(self.time);
        w.uint("alarm number", Some(u32::from(self.alarm)), 3, 999)?;
        w.letter(Some(self.condition.letter()));
        w.letter(Some(if self.acknowledged { b'A' } else { b'V' }));
        w.text("description", Some(&self.text), MAX_SENTENCE_LEN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn the_longest_text_fits_beside_the_longest_time() {
        let a = Alr {
            time: UtcTime::from_seconds_of_day(86_399.123),
            alarm: 999,
            condition: AlarmCondition::Exceeded,
            acknowledged: true,
            text: "X".repeat(MAX_TEXT_LEN),
        };
        let s = encode(&Sentence::Alr(a.clone()), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIALR,235959.123,999,A,A,X") && s.len() == MAX_SENTENCE_LEN, "{s}");
        assert_eq!(line(&s), Sentence::Alr(a.clone()));
        let longer = Alr { text: "X".repeat(MAX_TEXT_LEN + 1), ..a };
        assert!(encode(&Sentence::Alr(longer), &Talker::new("II").unwrap()).is_err());
    }

    #[test]
    fn decodes_and_encodes() {
        let a = Alr {
            time: None,
            alarm: 6,
            condition: AlarmCondition::NotExceeded,
            acknowledged: false,
            text: "AIS:general failure".to_string(),
        };
        assert_eq!(line("$AIALR,,006,V,V,AIS:general failure*1A"), Sentence::Alr(a.clone()));
        let ai = Talker::new("AI").unwrap();
        assert_eq!(encode(&Sentence::Alr(a), &ai).unwrap(), "$AIALR,,006,V,V,AIS:general failure*1A\r\n");
        for bad in ["$RAALR,220516,001,x,A,Bilge pump alarm1*75", "$RAALR,220516,,A,A,x*1A"] {
            rejected(bad);
        }
    }
}
