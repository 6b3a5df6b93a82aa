//! Typed field reading and writing, shared by every sentence module: numbers,
//! lat/lon as `ddmm.mmmm` + hemisphere, `hhmmss.ss`, single letters, text
//! (`^hh` escapes read, never written: reserved characters are replaced),
//! `-` as a value. Written once so every sentence reads
//! and writes fields the same way. Knows nothing of any particular sentence.
//!
//! Reading: an empty field (or one of spaces only, as radar_pi pads them) is
//! `None`, never 0, because IEC 61162-1 gives a null field the meaning "value
//! not available". A field past the end of a shorter form (TTM's 13-field
//! form) reads as empty too. Errors name the sentence, the 1-based field
//! number and the field.
//!
//! Writing: numbers get fixed decimals chosen by the sentence; NaN and
//! infinity are an error, never "NaN" on the wire; `-0.0` is written `0.0`.

use super::{DecodeError, EncodeError};
use crate::units::{Degrees, KmPerHour, Knots};
use std::fmt::Write;

/// A UTC time of day as NMEA writes it (`hhmmss.ss`), to the millisecond.
/// Second 60 is allowed for a leap second.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct UtcTime {
    hour: u8,
    minute: u8,
    second: u8,
    millis: u16,
}

impl UtcTime {
    pub fn new(hour: u8, minute: u8, second: u8, millis: u16) -> Option<UtcTime> {
        (hour < 24 && minute < 60 && second <= 60 && millis < 1000).then_some(UtcTime {
            hour,
            minute,
            second,
            millis,
        })
    }
    /// From seconds since midnight (the fraction kept to the millisecond,
    /// truncated); None if not finite or outside one day.
    pub fn from_seconds_of_day(s: f64) -> Option<UtcTime> {
        if !s.is_finite() || !(0.0..86_400.0).contains(&s) {
            return None;
        }
        let ms = (s * 1000.0).floor() as u32;
        let ms = ms.min(86_399_999);
        UtcTime::new(
            (ms / 3_600_000) as u8,
            (ms / 60_000 % 60) as u8,
            (ms / 1000 % 60) as u8,
            (ms % 1000) as u16,
        )
    }
    pub fn hour(&self) -> u8 {
        self.hour
    }
    pub fn minute(&self) -> u8 {
        self.minute
    }
    pub fn second(&self) -> u8 {
        self.second
    }
    pub fn millis(&self) -> u16 {
        self.millis
    }
    pub fn seconds_of_day(&self) -> f64 {
        f64::from(self.hour) * 3600.0
            + f64::from(self.minute) * 60.0
            + f64::from(self.second)
            + f64::from(self.millis) / 1000.0
    }

    fn parse(s: &str) -> Option<UtcTime> {
        let (whole, frac) = match s.split_once('.') {
            Some((w, f)) => (w, f),
            None => (s, ""),
        };
        if whole.len() != 6
            || !whole.bytes().all(|b| b.is_ascii_digit())
            || !frac.bytes().all(|b| b.is_ascii_digit())
        {
            return None;
        }
        let num = |r: std::ops::Range<usize>| whole[r].parse::<u8>().ok();
        // The first three fraction digits are the milliseconds; more are cut.
        let mut millis = 0u16;
        for i in 0..3 {
            millis = millis * 10 + frac.as_bytes().get(i).map_or(0, |b| u16::from(b - b'0'));
        }
        UtcTime::new(num(0..2)?, num(2..4)?, num(4..6)?, millis)
    }

    /// `hhmmss`, then as few decimals as the milliseconds need (none, 2 or 3),
    /// so a time read from the wire is written back as it came in most cases.
    fn write(&self, out: &mut String) {
        let _ = write!(out, "{:02}{:02}{:02}", self.hour, self.minute, self.second);
        match self.millis {
            0 => {}
            m if m.is_multiple_of(10) => {
                let _ = write!(out, ".{:02}", m / 10);
            }
            m => {
                let _ = write!(out, ".{m:03}");
            }
        }
    }
}

/// A number, or `-` standing for a value (TTM's TCPA: CPA already passed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NumberOrDash {
    Number(f64),
    Dash,
}

fn parse_number(s: &str) -> Option<f64> {
    let digits = s.strip_prefix(['+', '-']).unwrap_or(s);
    let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
    let ok = !(int.is_empty() && frac.is_empty())
        && int.bytes().all(|b| b.is_ascii_digit())
        && frac.bytes().all(|b| b.is_ascii_digit())
        && (!int.is_empty() || !frac.is_empty());
    if !ok {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Reads one sentence's fields in order. Each read names its field, which
/// goes into any error.
#[derive(Debug)]
pub struct FieldCursor<'a> {
    sentence: &'static str,
    fields: Vec<&'a str>,
    next: usize,
}

impl<'a> FieldCursor<'a> {
    pub fn new(sentence: &'static str, fields: impl Iterator<Item = &'a str>) -> FieldCursor<'a> {
        FieldCursor { sentence, fields: fields.collect(), next: 0 }
    }

    pub fn sentence(&self) -> &'static str {
        self.sentence
    }

    /// How many fields the sentence has in all.
    pub fn len(&self) -> usize {
        self.fields.len()
    }
    pub fn is_empty(&self) -> bool {
        self.fields.is_empty()
    }

    /// The next field untrimmed, with its 1-based number; "" past the end.
    pub fn raw(&mut self) -> (usize, &'a str) {
        let i = self.next;
        self.next += 1;
        (i + 1, self.fields.get(i).copied().unwrap_or(""))
    }

    /// The next field without surrounding spaces; None when empty.
    fn trimmed(&mut self) -> (usize, Option<&'a str>) {
        let (i, s) = self.raw();
        let t = s.trim_matches(' ');
        (i, (!t.is_empty()).then_some(t))
    }

    pub fn bad(&self, index: usize, field: &'static str, value: &str, expected: &'static str) -> DecodeError {
        DecodeError::BadField { sentence: self.sentence, index, field, value: value.to_string(), expected }
    }

    /// Turns an absent value into a [`DecodeError::MissingField`] for a
    /// mandatory field read just before (`index` = its number).
    pub fn required<T>(&self, v: Option<T>, index: usize, field: &'static str) -> Result<T, DecodeError> {
        v.ok_or(DecodeError::MissingField { sentence: self.sentence, index, field })
    }

    /// The number of the field read last (for [`required`](Self::required)).
    pub fn last_index(&self) -> usize {
        self.next
    }

    pub fn f64(&mut self, field: &'static str) -> Result<Option<f64>, DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(None),
            (i, Some(s)) => parse_number(s).map(Some).ok_or_else(|| self.bad(i, field, s, "a number")),
        }
    }

    /// A number in `lo..=hi`.
    pub fn f64_in(
        &mut self,
        field: &'static str,
        lo: f64,
        hi: f64,
        expected: &'static str,
    ) -> Result<Option<f64>, DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(None),
            (i, Some(s)) => match parse_number(s) {
                Some(v) if (lo..=hi).contains(&v) => Ok(Some(v)),
                _ => Err(self.bad(i, field, s, expected)),
            },
        }
    }

    /// A non-negative number (a distance, a speed, a limit).
    pub fn unsigned(&mut self, field: &'static str) -> Result<Option<f64>, DecodeError> {
        self.f64_in(field, 0.0, f64::MAX, "a number >= 0")
    }

    /// A course, heading or bearing: degrees in 0..=360.
    pub fn angle(&mut self, field: &'static str) -> Result<Option<Degrees>, DecodeError> {
        Ok(self.f64_in(field, 0.0, 360.0, "degrees 0-360")?.map(Degrees))
    }

    /// One speed given twice, `x.x,N,x.x,K` (VTG, VHW): in knots and in
    /// km/h, each followed by its unit letter.
    pub fn speed_pair(
        &mut self,
        knots: &'static str,
        kmh: &'static str,
    ) -> Result<(Option<Knots>, Option<KmPerHour>), DecodeError> {
        let kn = self.unsigned(knots)?.map(Knots);
        self.literal("knots unit", b'N', "N")?;
        let km = self.unsigned(kmh)?.map(KmPerHour);
        self.literal("km/h unit", b'K', "K")?;
        Ok((kn, km))
    }

    /// A whole number in `0..=max`.
    pub fn uint(
        &mut self,
        field: &'static str,
        max: u32,
        expected: &'static str,
    ) -> Result<Option<u32>, DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(None),
            (i, Some(s)) => match s.parse::<u32>() {
                Ok(v) if v <= max && s.bytes().all(|b| b.is_ascii_digit()) => Ok(Some(v)),
                _ => Err(self.bad(i, field, s, expected)),
            },
        }
    }

    /// A number or a lone `-`.
    pub fn number_or_dash(&mut self, field: &'static str) -> Result<Option<NumberOrDash>, DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(None),
            (_, Some("-")) => Ok(Some(NumberOrDash::Dash)),
            (i, Some(s)) => parse_number(s)
                .map(|v| Some(NumberOrDash::Number(v)))
                .ok_or_else(|| self.bad(i, field, s, "a number or `-`")),
        }
    }

    /// One letter mapped by `from` (None for a letter it does not know).
    pub fn letter<T>(
        &mut self,
        field: &'static str,
        from: impl Fn(u8) -> Option<T>,
        expected: &'static str,
    ) -> Result<Option<T>, DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(None),
            (i, Some(s)) => match s.as_bytes() {
                [c] => from(*c).map(Some).ok_or_else(|| self.bad(i, field, s, expected)),
                _ => Err(self.bad(i, field, s, expected)),
            },
        }
    }

    /// A fixed letter such as HDT's `T`: it may be empty, but nothing else.
    pub fn literal(
        &mut self,
        field: &'static str,
        letter: u8,
        expected: &'static str,
    ) -> Result<bool, DecodeError> {
        Ok(self.letter(field, |c| (c == letter).then_some(()), expected)?.is_some())
    }

    /// A field that must be empty or absent (a trailing one some devices add).
    pub fn empty(&mut self, field: &'static str) -> Result<(), DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(()),
            (i, Some(s)) => Err(self.bad(i, field, s, "an empty field")),
        }
    }

    /// A UTC time of day, `hhmmss` with optional decimals.
    pub fn time(&mut self, field: &'static str) -> Result<Option<UtcTime>, DecodeError> {
        match self.trimmed() {
            (_, None) => Ok(None),
            (i, Some(s)) => UtcTime::parse(s).map(Some).ok_or_else(|| self.bad(i, field, s, "hhmmss.ss")),
        }
    }

    /// Latitude: `ddmm.mmmm` then `N`/`S` (two fields). North positive.
    pub fn lat(&mut self, field: &'static str) -> Result<Option<Degrees>, DecodeError> {
        self.position(field, 90.0, b'N', b'S', "ddmm.mmmm with N or S")
    }

    /// Longitude: `dddmm.mmmm` then `E`/`W` (two fields). East positive.
    pub fn lon(&mut self, field: &'static str) -> Result<Option<Degrees>, DecodeError> {
        self.position(field, 180.0, b'E', b'W', "dddmm.mmmm with E or W")
    }

    fn position(
        &mut self,
        field: &'static str,
        max: f64,
        pos: u8,
        neg: u8,
        expected: &'static str,
    ) -> Result<Option<Degrees>, DecodeError> {
        let (i, value) = self.trimmed();
        let (j, hemi) = self.trimmed();
        let sign = match hemi.map(str::as_bytes) {
            None => None,
            Some([c]) if *c == pos => Some(1.0),
            Some([c]) if *c == neg => Some(-1.0),
            Some(_) => return Err(self.bad(j, field, hemi.unwrap_or(""), expected)),
        };
        let Some(v) = value else {
            return match sign {
                None => Ok(None),
                Some(_) => Err(DecodeError::MissingField { sentence: self.sentence, index: i, field }),
            };
        };
        let bad = || DecodeError::BadField {
            sentence: self.sentence,
            index: i,
            field,
            value: v.to_string(),
            expected,
        };
        let (int, frac) = v.split_once('.').unwrap_or((v, ""));
        if int.len() < 2
            || !int.bytes().all(|b| b.is_ascii_digit())
            || !frac.bytes().all(|b| b.is_ascii_digit())
        {
            return Err(bad());
        }
        let (deg, min) = int.split_at(int.len() - 2);
        let deg: f64 = if deg.is_empty() { 0.0 } else { deg.parse().map_err(|_| bad())? };
        let min: f64 = format!("{min}.{frac}").trim_end_matches('.').parse().map_err(|_| bad())?;
        let d = deg + min / 60.0;
        if min >= 60.0 || d > max {
            return Err(bad());
        }
        let Some(sign) = sign else {
            return Err(DecodeError::MissingField { sentence: self.sentence, index: j, field: "hemisphere" });
        };
        Ok(Some(Degrees(sign * d)))
    }

    /// Text with `^hh` escapes undone (`^2C` is a comma); None when empty.
    /// Leading and trailing spaces are kept: in text they may mean something.
    pub fn text(&mut self, field: &'static str) -> Result<Option<String>, DecodeError> {
        let (i, s) = self.raw();
        if s.is_empty() {
            return Ok(None);
        }
        let bytes = s.as_bytes();
        let mut out = String::with_capacity(s.len());
        let mut k = 0;
        while k < bytes.len() {
            if bytes[k] == b'^' {
                let hex = bytes.get(k + 1..k + 3).and_then(|h| std::str::from_utf8(h).ok());
                match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                    Some(v) => out.push(char::from(v)),
                    None => return Err(self.bad(i, field, s, "text with ^hh escapes")),
                }
                k += 3;
            } else {
                out.push(char::from(bytes[k]));
                k += 1;
            }
        }
        Ok(Some(out))
    }

    /// Fails if fields are left that no reader took.
    pub fn finish(self) -> Result<(), DecodeError> {
        if self.next < self.fields.len() {
            return Err(DecodeError::FieldCount {
                sentence: self.sentence,
                found: self.fields.len(),
                min: self.next,
                max: self.next,
            });
        }
        Ok(())
    }
}

/// Builds one sentence: `$`, address, fields, checksum, CRLF.
#[derive(Debug)]
pub struct FieldWriter {
    sentence: &'static str,
    out: String,
    count: usize,
}

/// Formats `v` with `decimals` fixed decimals; `-0.0` becomes `0.0`.
fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// Characters NMEA reserves in a field.
fn reserved(c: char) -> bool {
    matches!(c, '$' | '*' | ',' | '!' | '\\' | '^' | '~' | '\r' | '\n') || !(' '..='~').contains(&c)
}

/// `s` with every reserved character replaced: a comma by `;` (it reads
/// the same), the rest by a space.
pub fn plain_text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            ',' => ';',
            c if reserved(c) => ' ',
            c => c,
        })
        .collect()
}

impl FieldWriter {
    /// Starts `$` + address (`IIHTC`, `PPNT`).
    pub fn new(sentence: &'static str, address: &str) -> FieldWriter {
        let mut out = String::with_capacity(84);
        out.push('$');
        out.push_str(address);
        FieldWriter { sentence, out, count: 0 }
    }

    /// Starts `!` + address, for an encapsulated sentence (`!AIVDM`).
    pub fn encapsulated(sentence: &'static str, address: &str) -> FieldWriter {
        let mut w = FieldWriter::new(sentence, address);
        w.out.replace_range(0..1, "!");
        w
    }

    pub fn sentence(&self) -> &'static str {
        self.sentence
    }

    /// AIS six-bit armour, which the caller has checked holds no reserved
    /// character (its alphabet has none of `$ * , ! \ ^ ~`).
    pub fn armour(&mut self, payload: &str) {
        self.raw(payload);
    }

    /// How many fields are written so far.
    pub fn count(&self) -> usize {
        self.count
    }

    /// A field exactly as given (callers pass only safe text).
    fn raw(&mut self, s: &str) {
        self.out.push(',');
        self.out.push_str(s);
        self.count += 1;
    }

    pub fn empty(&mut self) {
        self.raw("");
    }

    fn finite(&self, field: &'static str, v: f64) -> Result<f64, EncodeError> {
        if v.is_finite() { Ok(v) } else { Err(EncodeError::NotFinite { sentence: self.sentence, field }) }
    }

    fn range(
        &self,
        field: &'static str,
        v: f64,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<f64, EncodeError> {
        let v = self.finite(field, v)?;
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(EncodeError::OutOfRange { sentence: self.sentence, field, value: v.to_string(), range })
        }
    }

    pub fn f64(&mut self, field: &'static str, v: Option<f64>, decimals: usize) -> Result<(), EncodeError> {
        match v {
            None => self.empty(),
            Some(v) => {
                let v = self.finite(field, v)?;
                self.raw(&fixed(v, decimals));
            }
        }
        Ok(())
    }

    /// A number in `lo..=hi`, else [`EncodeError::OutOfRange`].
    pub fn f64_in(
        &mut self,
        field: &'static str,
        v: Option<f64>,
        decimals: usize,
        lo: f64,
        hi: f64,
        range: &'static str,
    ) -> Result<(), EncodeError> {
        match v {
            None => self.empty(),
            Some(v) => {
                let v = self.range(field, v, lo, hi, range)?;
                self.raw(&fixed(v, decimals));
            }
        }
        Ok(())
    }

    pub fn unsigned(
        &mut self,
        field: &'static str,
        v: Option<f64>,
        decimals: usize,
    ) -> Result<(), EncodeError> {
        self.f64_in(field, v, decimals, 0.0, f64::MAX, ">= 0")
    }

    /// One speed given twice, `x.x,N,x.x,K`, one decimal, each unit letter
    /// only beside its value.
    pub fn speed_pair(
        &mut self,
        (knots, kmh): (&'static str, &'static str),
        kn: Option<Knots>,
        km: Option<KmPerHour>,
    ) -> Result<(), EncodeError> {
        self.unsigned(knots, kn.map(|v| v.0), 1)?;
        self.letter(kn.map(|_| b'N'));
        self.unsigned(kmh, km.map(|v| v.0), 1)?;
        self.letter(km.map(|_| b'K'));
        Ok(())
    }

    /// A course, heading or bearing in 0..=360 degrees, one decimal.
    pub fn angle(&mut self, field: &'static str, v: Option<Degrees>) -> Result<(), EncodeError> {
        self.f64_in(field, v.map(|d| d.0), 1, 0.0, 360.0, "0-360 degrees")
    }

    /// A whole number, zero-padded to `width` digits.
    pub fn uint(
        &mut self,
        field: &'static str,
        v: Option<u32>,
        width: usize,
        max: u32,
    ) -> Result<(), EncodeError> {
        match v {
            None => self.empty(),
            Some(v) if v <= max => self.raw(&format!("{v:0width$}")),
            Some(v) => {
                return Err(EncodeError::OutOfRange {
                    sentence: self.sentence,
                    field,
                    value: v.to_string(),
                    range: "too large for the field",
                });
            }
        }
        Ok(())
    }

    pub fn letter(&mut self, c: Option<u8>) {
        match c {
            None => self.empty(),
            Some(c) => {
                self.out.push(',');
                self.out.push(char::from(c));
                self.count += 1;
            }
        }
    }

    pub fn number_or_dash(
        &mut self,
        field: &'static str,
        v: Option<NumberOrDash>,
        decimals: usize,
    ) -> Result<(), EncodeError> {
        match v {
            Some(NumberOrDash::Dash) => self.raw("-"),
            Some(NumberOrDash::Number(x)) => self.f64(field, Some(x), decimals)?,
            None => self.empty(),
        }
        Ok(())
    }

    pub fn time(&mut self, t: Option<UtcTime>) {
        self.out.push(',');
        self.count += 1;
        if let Some(t) = t {
            t.write(&mut self.out);
        }
    }

    /// Latitude as `ddmm.mmmm,N` (two fields; both empty for None).
    pub fn lat(&mut self, field: &'static str, v: Option<Degrees>) -> Result<(), EncodeError> {
        self.position(field, v, 90.0, 2, b'N', b'S')
    }

    /// Longitude as `dddmm.mmmm,E` (two fields).
    pub fn lon(&mut self, field: &'static str, v: Option<Degrees>) -> Result<(), EncodeError> {
        self.position(field, v, 180.0, 3, b'E', b'W')
    }

    fn position(
        &mut self,
        field: &'static str,
        v: Option<Degrees>,
        max: f64,
        width: usize,
        pos: u8,
        neg: u8,
    ) -> Result<(), EncodeError> {
        let Some(Degrees(d)) = v else {
            self.empty();
            self.empty();
            return Ok(());
        };
        let d = self.range(field, d, -max, max, "a latitude or longitude in range")?;
        // Whole units of 1e-4 minute, so rounding never writes 60.0000 minutes.
        let units = (d.abs() * 600_000.0).round() as u64;
        let (deg, rem) = (units / 600_000, units % 600_000);
        self.raw(&format!("{deg:0width$}{:02}.{:04}", rem / 10_000, rem % 10_000));
        self.letter(Some(if d < 0.0 && units > 0 { neg } else { pos }));
        Ok(())
    }

    /// Text without reserved characters: a comma becomes `;`, every other
    /// reserved character (`$ * ! \\ ^ ~`, controls) a space, so no receiver
    /// shows a `^2C` escape (many display them raw); only ASCII is accepted.
    /// `max` limits the length (TXT's 61).
    pub fn text(&mut self, field: &'static str, v: Option<&str>, max: usize) -> Result<(), EncodeError> {
        let v = v.unwrap_or("");
        if let Some(c) = v.chars().find(|c| !c.is_ascii()) {
            return Err(EncodeError::Text {
                sentence: self.sentence,
                field,
                problem: format!("`{c}` is not ASCII"),
            });
        }
        let s = plain_text(v);
        if s.len() > max {
            return Err(EncodeError::Text {
                sentence: self.sentence,
                field,
                problem: format!("{} characters, at most {max}", s.len()),
            });
        }
        self.raw(&s);
        Ok(())
    }

    /// A short code field (TXT's identifier): letters and digits only.
    pub fn code(&mut self, field: &'static str, v: &str) -> Result<(), EncodeError> {
        if v.is_empty() || v.len() > 8 || !v.bytes().all(|b| b.is_ascii_alphanumeric()) {
            return Err(EncodeError::Text {
                sentence: self.sentence,
                field,
                problem: format!("`{v}` is not 1-8 letters or digits"),
            });
        }
        self.raw(v);
        Ok(())
    }

    /// Closes the sentence: `*hh` (upper case), CRLF, and the 82-character limit.
    pub fn finish(mut self) -> Result<String, EncodeError> {
        let sum = super::frame::checksum(&self.out.as_bytes()[1..]);
        let _ = write!(self.out, "*{sum:02X}\r\n");
        if self.out.len() > super::MAX_SENTENCE_LEN {
            return Err(EncodeError::TooLong { sentence: self.sentence, len: self.out.len() });
        }
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cursor(fields: &[&'static str]) -> FieldCursor<'static> {
        FieldCursor::new("TST", fields.iter().copied())
    }

    #[test]
    fn numbers() {
        let mut c = cursor(&["1.5", "", " ", "+2", "-.5", "x", "1e3", "nan", "."]);
        assert_eq!(c.f64("a").unwrap(), Some(1.5));
        assert_eq!(c.f64("b").unwrap(), None);
        assert_eq!(c.f64("c").unwrap(), None);
        assert_eq!(c.f64("d").unwrap(), Some(2.0));
        assert_eq!(c.f64("e").unwrap(), Some(-0.5));
        for _ in 0..4 {
            let e = c.f64("bad").unwrap_err().to_string();
            assert!(e.contains("TST field") && e.contains("(bad)"), "{e}");
        }
        assert_eq!(c.f64("past the end").unwrap(), None);
    }

    #[test]
    fn positions() {
        let mut c =
            cursor(&["4807.038", "N", "01131.000", "W", "", "", "1220.7", "", "9100.0", "N", "4860.0", "S"]);
        let lat = c.lat("lat").unwrap().unwrap().0;
        assert!((lat - (48.0 + 7.038 / 60.0)).abs() < 1e-12);
        assert!((c.lon("lon").unwrap().unwrap().0 + (11.0 + 31.0 / 60.0)).abs() < 1e-12);
        assert_eq!(c.lat("lat").unwrap(), None);
        assert!(c.lat("lat").is_err());
        assert!(c.lat("lat").is_err());
        assert!(c.lat("lat").is_err());
    }

    #[test]
    fn times() {
        let mut c = cursor(&["123519", "184353.07", "034225.077", "240000", "12345", "235960.5"]);
        assert_eq!(c.time("t").unwrap(), UtcTime::new(12, 35, 19, 0));
        assert_eq!(c.time("t").unwrap(), UtcTime::new(18, 43, 53, 70));
        assert_eq!(c.time("t").unwrap(), UtcTime::new(3, 42, 25, 77));
        assert!(c.time("t").is_err());
        assert!(c.time("t").is_err());
        assert_eq!(c.time("t").unwrap().map(|t| t.second()), Some(60));
        let mut w = FieldWriter::new("TST", "IITST");
        for t in ["123519", "184353.07", "034225.077", "000000.5"] {
            w.time(UtcTime::parse(t));
        }
        assert_eq!(w.out, "$IITST,123519,184353.07,034225.077,000000.50");
        assert_eq!(UtcTime::from_seconds_of_day(45296.25), UtcTime::new(12, 34, 56, 250));
        assert_eq!(UtcTime::from_seconds_of_day(f64::NAN), None);
    }

    #[test]
    fn text_escapes() {
        let mut c = cursor(&["a^2Cb", "^ZZ", "ARPA 1"]);
        assert_eq!(c.text("t").unwrap().as_deref(), Some("a,b"));
        assert!(c.text("t").is_err());
        assert_eq!(c.text("t").unwrap().as_deref(), Some("ARPA 1"));
        let mut w = FieldWriter::new("TST", "IITST");
        w.text("t", Some("a,b*c^"), 61).unwrap();
        assert_eq!(w.out, "$IITST,a;b c ");
        assert!(w.text("t", Some("é"), 61).is_err());
        assert!(w.text("t", Some(&"x".repeat(62)), 61).is_err());
    }

    #[test]
    fn writing_numbers() {
        let mut w = FieldWriter::new("TST", "IITST");
        w.f64("a", Some(-0.01), 1).unwrap();
        w.f64("b", Some(12.25), 1).unwrap();
        assert!(w.f64("c", Some(f64::NAN), 1).is_err());
        assert!(w.f64("c", Some(f64::INFINITY), 1).is_err());
        assert!(w.angle("d", Some(Degrees(361.0))).is_err());
        w.lat("lat", Some(Degrees(-12.345))).unwrap();
        w.lon("lon", Some(Degrees(-123.45))).unwrap();
        w.lat("lat", Some(Degrees(59.99999999))).unwrap();
        assert_eq!(w.out, "$IITST,0.0,12.2,1220.7000,S,12327.0000,W,6000.0000,N");
        assert!(w.finish().unwrap().ends_with("\r\n"));
    }
}
