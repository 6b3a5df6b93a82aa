//! ALC: cyclic alert list of bridge alert management (IEC 62923-1). Every
//! active alert of the source, sent cyclically so a central alert
//! management that missed an ALF learns of it.

use super::bam::AlertName;
use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};

/// Entries in one ALC sentence: four fit in 82 characters with 7-digit
/// identifiers; more go in further sentences of the message.
pub const ENTRIES_PER_SENTENCE: usize = 4;

/// One alert in the list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AlertEntry {
    /// Empty for a standard alert.
    pub manufacturer: String,
    pub identifier: u32,
    pub instance: Option<u32>,
    pub revision: u8,
}

/// `$--ALC,xx,xx,xx,x.x,aaa,x.x,x.x,x.x,...*hh`
///
/// ```text
/// 1 total sentences                  01-99
/// 2 sentence number                  01-99
/// 3 sequential message identifier    00-99
/// 4 alert entries in this sentence   0-4
/// then per entry:
///   manufacturer mnemonic (empty for standard), alert identifier,
///   alert instance, revision counter
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Alc {
    pub total: u8,
    pub number: u8,
    pub sequence: u8,
    pub entries: Vec<AlertEntry>,
}

impl Alc {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Alc, DecodeError> {
        let total = c.uint("total sentences", 99, "1-99")?;
        let total = c.required(total, 1, "total sentences")? as u8;
        let number = c.uint("sentence number", 99, "1-99")?;
        let number = c.required(number, 2, "sentence number")? as u8;
        let sequence = c.uint("sequential message identifier", 99, "0-99")?.unwrap_or(0) as u8;
        let n = c.uint("alert entries", ENTRIES_PER_SENTENCE as u32, "0-4")?.unwrap_or(0) as usize;
        if c.len() != 4 + 4 * n {
            return Err(DecodeError::FieldCount {
                sentence: c.sentence(),
                found: c.len(),
                min: 4 + 4 * n,
                max: 4 + 4 * n,
            });
        }
        let mut entries = Vec::with_capacity(n);
        for _ in 0..n {
            let AlertName { manufacturer, identifier, instance } = AlertName::decode(c)?;
            let revision = c.uint("revision counter", 99, "1-99")?.unwrap_or(1) as u8;
            entries.push(AlertEntry { manufacturer, identifier, instance, revision });
        }
        Ok(Alc { total, number, sequence, entries })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.uint("total sentences", Some(u32::from(self.total)), 2, 99)?;
        w.uint("sentence number", Some(u32::from(self.number)), 2, 99)?;
        w.uint("sequential message identifier", Some(u32::from(self.sequence)), 2, 99)?;
        w.uint("alert entries", Some(self.entries.len() as u32), 1, ENTRIES_PER_SENTENCE as u32)?;
        for e in &self.entries {
            AlertName::encode(&e.manufacturer, e.identifier, e.instance, w)?;
            w.uint("revision counter", Some(u32::from(e.revision)), 1, 99)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn decodes_and_round_trips() {
        let Sentence::Alc(a) = line("$IIALC,01,01,03,2,,192,1,2,,010,1,1*77") else { panic!("not ALC") };
        assert_eq!(a.entries.len(), 2);
        assert_eq!((a.entries[0].identifier, a.entries[0].revision), (192, 2));
        let s = encode(&Sentence::Alc(a.clone()), &Talker::new("II").unwrap()).unwrap();
        assert_eq!(line(&s), Sentence::Alc(a));
        let empty = Alc { total: 1, number: 1, sequence: 0, entries: Vec::new() };
        let s = encode(&Sentence::Alc(empty), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIALC,01,01,00,0*"), "{s}");
        rejected("$IIALC,01,01,03,2,,192,1,2*46");
    }
}
