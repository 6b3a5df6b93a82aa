//! The fields the bridge alert management sentences (ALF, ALC, ACN) share,
//! read and written once: which alert a sentence is about, as
//! `manufacturer mnemonic, alert identifier, alert instance` (IEC 62923-1;
//! the three fields stand in this order in each of the three sentences).

use super::DecodeError;
use super::EncodeError;
use super::fields::{FieldCursor, FieldWriter};

/// The largest alert identifier (7 digits; 10000 up are proprietary).
pub const MAX_IDENTIFIER: u32 = 9_999_999;
/// The largest alert instance.
pub const MAX_INSTANCE: u32 = 999_999;

/// One alert as the three sentences name it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct AlertName {
    /// Empty for a standard alert.
    pub manufacturer: String,
    pub identifier: u32,
    /// None: every instance (ACN), or not given.
    pub instance: Option<u32>,
}

impl AlertName {
    /// Reads the three fields; the identifier is required, the mnemonic
    /// is empty or three upper-case letters.
    pub fn decode(c: &mut FieldCursor<'_>) -> Result<AlertName, DecodeError> {
        let (i, m) = c.raw();
        let m = m.trim();
        if !(m.is_empty() || (m.len() == 3 && m.bytes().all(|b| b.is_ascii_uppercase()))) {
            return Err(c.bad(i, "manufacturer mnemonic", m, "3 upper-case letters or empty"));
        }
        let identifier = c.uint("alert identifier", MAX_IDENTIFIER, "an alert identifier")?;
        let identifier = c.required(identifier, c.last_index(), "alert identifier")?;
        let instance = c.uint("alert instance", MAX_INSTANCE, "1-999999")?;
        Ok(AlertName { manufacturer: m.to_string(), identifier, instance })
    }

    /// Writes the three fields: identifier with at least three digits.
    pub fn encode(
        manufacturer: &str,
        identifier: u32,
        instance: Option<u32>,
        w: &mut FieldWriter,
    ) -> Result<(), EncodeError> {
        if manufacturer.is_empty() {
            w.empty();
        } else {
            w.code("manufacturer mnemonic", manufacturer)?;
        }
        w.uint("alert identifier", Some(identifier), 3, MAX_IDENTIFIER)?;
        w.uint("alert instance", instance, 1, MAX_INSTANCE)
    }
}

#[cfg(test)]
mod tests {
    use crate::nmea::Sentence;
    use crate::nmea::tests_support::{line, rejected};

    /// The mnemonic is judged alike in all three sentences.
    #[test]
    fn the_three_sentences_read_the_alert_alike() {
        let Sentence::Alc(a) = line("$IIALC,01,01,03,1,SAM,192,1,2*1A") else { panic!("not ALC") };
        assert_eq!((a.entries[0].manufacturer.as_str(), a.entries[0].identifier), ("SAM", 192));
        let Sentence::Acn(c) = line("$IIACN,120000.00,SAM,192,1,A,C*37") else { panic!("not ACN") };
        assert_eq!((c.manufacturer.as_str(), c.identifier, c.instance), ("SAM", 192, Some(1)));
        for bad in [
            "$IIALC,01,01,03,1,sam,192,1,2*3A",
            "$IIACN,120000.00,Sam,192,1,A,C*37",
            "$IIALF,1,1,0,124304.50,A,W,V,SA,192,1,1,0,LOST TARGET*11",
        ] {
            let e = rejected(bad).to_string();
            assert!(e.contains("manufacturer mnemonic"), "{bad}: {e}");
        }
    }
}
