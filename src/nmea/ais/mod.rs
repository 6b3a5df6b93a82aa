//! AIS messages (ITU-R M.1371-5): the bits a VDM/VDO payload carries, once
//! its fragments are joined. Decoding and encoding of the types a collision
//! picture needs: 1, 2, 3 (class A position), 5 (static and voyage), 18, 19
//! (class B position, 19 with static data), 24 (class B static, parts A and
//! B) and 27 (long-range position). Other types decode to
//! [`AisMessage::Other`] with their MMSI and are not used.
//!
//! Written here rather than taken from `nmea-parser` because that crate
//! keeps fragments inside its parser with no clock (so stale groups can be
//! neither timed out nor counted), joins at most two, and cannot encode,
//! which the simulator needs to send targets as AIS.
//!
//! Wire units stay (knots, degrees, metres); "not available" codes (SOG
//! 102.3 kn, longitude 181, latitude 91, COG 360, heading 511) become
//! `None`, never a number. No bit string can make a decoder panic: every
//! read is bounds-checked and a short message is a [`PayloadError`].

pub mod position;
pub mod statics;

pub use position::{ClassAPosition, ClassBPosition, LongRange, Motion, NavStatus};
pub use statics::{Dimensions, StaticB, StaticVoyage};

use std::fmt;

/// A message's bits, most significant first.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Bits {
    bits: Vec<bool>,
}

/// Why a payload is not a message we can read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PayloadError {
    /// A character outside the armour's alphabet.
    Armour(u8),
    /// More fill bits than the payload has.
    Fill { fill: u8, bits: usize },
    /// Fewer bits than the message type needs.
    Short { message_type: u8, bits: usize, needed: usize },
    /// Type 0, or above 27: not an AIS message.
    UnknownType(u8),
    /// Type 24 with a part number other than 0 (A) or 1 (B).
    Part(u8),
}

impl fmt::Display for PayloadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PayloadError::Armour(c) => write!(f, "byte 0x{c:02X} is not six-bit armour"),
            PayloadError::Fill { fill, bits } => write!(f, "{fill} fill bits in a payload of {bits} bits"),
            PayloadError::Short { message_type, bits, needed } => {
                write!(f, "type {message_type} has {bits} bits, needs {needed}")
            }
            PayloadError::UnknownType(t) => write!(f, "message type {t} does not exist"),
            PayloadError::Part(p) => write!(f, "type 24 part number {p} is neither A (0) nor B (1)"),
        }
    }
}

impl std::error::Error for PayloadError {}

impl Bits {
    /// The bits of an armoured payload, `fill` bits dropped from its end.
    pub fn from_armour(payload: &[u8], fill: u8) -> Result<Bits, PayloadError> {
        let mut bits = Vec::with_capacity(payload.len() * 6);
        for &c in payload {
            let v = unarmour(c).ok_or(PayloadError::Armour(c))?;
            for k in (0..6).rev() {
                bits.push(v >> k & 1 == 1);
            }
        }
        if usize::from(fill) > bits.len().min(5) {
            return Err(PayloadError::Fill { fill, bits: bits.len() });
        }
        bits.truncate(bits.len() - usize::from(fill));
        Ok(Bits { bits })
    }

    /// The armoured text and its fill bits.
    pub fn to_armour(&self) -> (String, u8) {
        let fill = (6 - self.bits.len() % 6) % 6;
        let mut s = String::with_capacity(self.bits.len().div_ceil(6));
        for chunk in self.bits.chunks(6) {
            let mut v = 0u8;
            for k in 0..6 {
                v = v << 1 | u8::from(chunk.get(k).copied().unwrap_or(false));
            }
            s.push(char::from(armour(v)));
        }
        (s, fill as u8)
    }

    pub fn len(&self) -> usize {
        self.bits.len()
    }
    pub fn is_empty(&self) -> bool {
        self.bits.is_empty()
    }

    /// Appends another fragment's bits.
    pub fn extend(&mut self, other: &Bits) {
        self.bits.extend_from_slice(&other.bits);
    }

    /// `len` bits from `start` as an unsigned number; zeros past the end
    /// (callers check the length first).
    pub fn uint(&self, start: usize, len: usize) -> u32 {
        (start..start + len).fold(0u32, |v, i| v << 1 | u32::from(self.bits.get(i).copied().unwrap_or(false)))
    }

    /// `len` bits from `start` as a two's-complement number.
    pub fn int(&self, start: usize, len: usize) -> i32 {
        let u = self.uint(start, len);
        if len > 0 && len < 32 && u >> (len - 1) & 1 == 1 {
            (u as i64 - (1i64 << len)) as i32
        } else {
            u as i32
        }
    }

    pub fn flag(&self, i: usize) -> bool {
        self.bits.get(i).copied().unwrap_or(false)
    }

    /// Six-bit text of `chars` characters from `start`, `@` padding and
    /// trailing spaces removed; None when nothing is left.
    pub fn text(&self, start: usize, chars: usize) -> Option<String> {
        let mut s = String::with_capacity(chars);
        for k in 0..chars {
            let v = self.uint(start + 6 * k, 6) as u8;
            if v == 0 {
                break;
            }
            s.push(char::from(if v < 32 { v + 64 } else { v }));
        }
        let t = s.trim_end().to_string();
        (!t.is_empty()).then_some(t)
    }

    fn need(&self, message_type: u8, needed: usize) -> Result<(), PayloadError> {
        if self.bits.len() < needed {
            Err(PayloadError::Short { message_type, bits: self.bits.len(), needed })
        } else {
            Ok(())
        }
    }

    /// Appends `v` in `len` bits (its low bits: a negative number in two's
    /// complement); bits above the 32nd are zeros.
    pub fn push_uint(&mut self, v: u32, len: usize) {
        for k in (0..len).rev() {
            self.bits.push(k < 32 && v >> k & 1 == 1);
        }
    }
    pub fn push_int(&mut self, v: i32, len: usize) {
        self.push_uint(v as u32, len);
    }
    pub fn push_flag(&mut self, b: bool) {
        self.bits.push(b);
    }
    /// Appends `text` as `chars` six-bit characters: upper-cased, anything
    /// outside the AIS character set as `?`, padded with `@`.
    pub fn push_text(&mut self, text: Option<&str>, chars: usize) {
        let mut it = text.unwrap_or("").chars();
        for _ in 0..chars {
            let v = match it.next().map(|c| c.to_ascii_uppercase()) {
                None => 0,
                Some(c @ '@'..='_') => c as u32 - 64,
                Some(c @ ' '..='?') => c as u32,
                Some(_) => '?' as u32,
            };
            self.push_uint(v, 6);
        }
    }
}

fn unarmour(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'W' => Some(c - 48),
        b'`'..=b'w' => Some(c - 56),
        _ => None,
    }
}

fn armour(v: u8) -> u8 {
    if v < 40 { v + 48 } else { v + 56 }
}

/// One decoded AIS message.
#[derive(Debug, Clone, PartialEq)]
pub enum AisMessage {
    /// Types 1, 2, 3.
    ClassA(ClassAPosition),
    /// Type 5.
    StaticVoyage(StaticVoyage),
    /// Type 18, and type 19's position part (with its static part beside).
    ClassB(ClassBPosition),
    /// Type 19: class B extended, position and static data in one.
    ClassBExtended(ClassBPosition, StaticB),
    /// Type 24, part A (name) or B (type, call sign, dimensions).
    StaticB(StaticB),
    /// Type 27.
    LongRange(LongRange),
    /// Any other type: base stations, safety messages, aids to navigation.
    Other { message_type: u8, mmsi: u32 },
}

impl AisMessage {
    /// Decodes a whole message.
    pub fn decode(b: &Bits) -> Result<AisMessage, PayloadError> {
        // Type, repeat and MMSI: the 38 bits every message starts with.
        let t = b.uint(0, 6) as u8;
        b.need(t, 38)?;
        Ok(match t {
            1..=3 => AisMessage::ClassA(ClassAPosition::decode(b)?),
            5 => AisMessage::StaticVoyage(StaticVoyage::decode(b)?),
            18 => AisMessage::ClassB(ClassBPosition::decode_18(b)?),
            19 => {
                let (p, s) = statics::decode_19(b)?;
                AisMessage::ClassBExtended(p, s)
            }
            24 => AisMessage::StaticB(StaticB::decode_24(b)?),
            27 => AisMessage::LongRange(LongRange::decode(b)?),
            4 | 6..=17 | 20..=23 | 25 | 26 => AisMessage::Other { message_type: t, mmsi: b.uint(8, 30) },
            _ => return Err(PayloadError::UnknownType(t)),
        })
    }

    /// Encodes a message; `Other` has no body to write and gives None.
    pub fn encode(&self) -> Option<Bits> {
        let mut b = Bits::default();
        match self {
            AisMessage::ClassA(p) => p.encode(&mut b),
            AisMessage::StaticVoyage(s) => s.encode(&mut b),
            AisMessage::ClassB(p) => p.encode_18(&mut b),
            AisMessage::ClassBExtended(p, s) => statics::encode_19(p, s, &mut b),
            AisMessage::StaticB(s) => s.encode_24(&mut b),
            AisMessage::LongRange(l) => l.encode(&mut b),
            AisMessage::Other { .. } => return None,
        }
        Some(b)
    }

    pub fn mmsi(&self) -> u32 {
        match self {
            AisMessage::ClassA(p) => p.mmsi,
            AisMessage::StaticVoyage(s) => s.mmsi,
            AisMessage::ClassB(p) | AisMessage::ClassBExtended(p, _) => p.mmsi,
            AisMessage::StaticB(s) => s.mmsi,
            AisMessage::LongRange(l) => l.mmsi,
            AisMessage::Other { mmsi, .. } => *mmsi,
        }
    }

    pub fn message_type(&self) -> u8 {
        match self {
            AisMessage::ClassA(p) => p.message_type,
            AisMessage::StaticVoyage(_) => 5,
            AisMessage::ClassB(_) => 18,
            AisMessage::ClassBExtended(..) => 19,
            AisMessage::StaticB(_) => 24,
            AisMessage::LongRange(_) => 27,
            AisMessage::Other { message_type, .. } => *message_type,
        }
    }
}

/// Splits an armoured payload into VDM fragments of at most `max_chars`
/// characters each (60 keeps a `!AIVDM` within 82 characters): (payload,
/// fill bits) per fragment, fill bits only on the last.
pub fn fragment(payload: &str, fill: u8, max_chars: usize) -> Vec<(String, u8)> {
    let max = max_chars.max(1);
    let chunks: Vec<&[u8]> = payload.as_bytes().chunks(max).collect();
    let n = chunks.len();
    chunks
        .into_iter()
        .enumerate()
        .map(|(i, c)| (String::from_utf8_lossy(c).into_owned(), if i + 1 == n { fill } else { 0 }))
        .collect()
}

/// The most armoured characters in one VDM fragment we send: with the
/// longest header (`!AIVDM,9,9,9,A,`, 15) and tail (`,5*hh` and CRLF, 7)
/// the sentence stays within NMEA's 82 characters.
pub const FRAGMENT_CHARS: usize = 60;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn armour_round_trips_every_value() {
        for v in 0..64u8 {
            assert_eq!(unarmour(armour(v)), Some(v));
        }
        assert_eq!((armour(0), armour(39), armour(40), armour(63)), (b'0', b'W', b'`', b'w'));
        assert_eq!(unarmour(b'X'), None);
        let b = Bits::from_armour(b"13aDp<PP000IwSlN?Wm@0?wN2<1T", 0).unwrap();
        assert_eq!(b.len(), 168);
        assert_eq!(b.to_armour(), ("13aDp<PP000IwSlN?Wm@0?wN2<1T".to_string(), 0));
        assert_eq!(Bits::from_armour(b"1", 6), Err(PayloadError::Fill { fill: 6, bits: 6 }));
        assert_eq!(Bits::from_armour(b"1x", 0), Err(PayloadError::Armour(b'x')));
    }

    #[test]
    fn signed_fields_and_text() {
        let mut b = Bits::default();
        b.push_int(-5, 8);
        b.push_int(-108_600, 18);
        b.push_text(Some("Nordic star!~"), 20);
        assert_eq!((b.int(0, 8), b.int(8, 18)), (-5, -108_600));
        assert_eq!(b.text(26, 20).as_deref(), Some("NORDIC STAR!?"));
        let mut blank = Bits::default();
        blank.push_text(Some("   "), 7);
        assert_eq!(blank.text(0, 7), None);
    }

    #[test]
    fn short_unknown_and_other() {
        let short = Bits::from_armour(b"13aDp<PP000", 0).unwrap();
        assert!(matches!(AisMessage::decode(&short), Err(PayloadError::Short { message_type: 1, .. })));
        assert!(matches!(AisMessage::decode(&Bits::default()), Err(PayloadError::Short { .. })));
        let mut zero = Bits::default();
        zero.push_uint(0, 40);
        assert_eq!(AisMessage::decode(&zero), Err(PayloadError::UnknownType(0)));
        let mut t63 = Bits::default();
        t63.push_uint(63, 6);
        t63.push_uint(0, 40);
        assert_eq!(AisMessage::decode(&t63), Err(PayloadError::UnknownType(63)));
        // Type 8 (gpsd ais-nmea.log has nine): read for its MMSI only.
        let mut t8 = Bits::default();
        t8.push_uint(8, 6);
        t8.push_uint(0, 2);
        t8.push_uint(244_660_274, 30);
        assert_eq!(AisMessage::decode(&t8), Ok(AisMessage::Other { message_type: 8, mmsi: 244_660_274 }));
    }

    #[test]
    fn fragments_fit_a_sentence() {
        let p = "5".repeat(71);
        let f = fragment(&p, 2, FRAGMENT_CHARS);
        assert_eq!(f.iter().map(|(s, fill)| (s.len(), *fill)).collect::<Vec<_>>(), [(60, 0), (11, 2)]);
        assert_eq!(fragment("", 0, FRAGMENT_CHARS), []);
    }
}
