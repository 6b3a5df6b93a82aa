//! NMEA 4 TAG blocks: `\s:source,c:unixtime*hh\` in front of a sentence,
//! read and written. Recordings use them for the receive time and the input
//! name (kplex `srctag`/`timestamp`, Signal K); replay reads them back.
//! Knows no clock: the time is whatever the block says.
//!
//! `c:` is Unix time in seconds as the standard says, but kplex writes
//! milliseconds with `timestamp=ms`. A value of 12 digits or more
//! (1e11 s would be the year 5138) is read as milliseconds; the unit read is
//! kept so the block is written back the same way. The checksum is the XOR of
//! the bytes between the `\` and the `*`, as for a sentence.

use super::frame::checksum;
use std::fmt;

/// A TAG block's time: milliseconds since the Unix epoch, and the unit the
/// wire used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TagTime {
    unix_ms: i64,
    unit: TagTimeUnit,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TagTimeUnit {
    Seconds,
    Milliseconds,
}

impl TagTime {
    /// Whole seconds since the epoch (written as `c:1438489697`).
    pub fn from_seconds(s: i64) -> TagTime {
        TagTime { unix_ms: s.saturating_mul(1000), unit: TagTimeUnit::Seconds }
    }
    /// Milliseconds since the epoch (written as `c:1438489697123`).
    pub fn from_millis(ms: i64) -> TagTime {
        TagTime { unix_ms: ms, unit: TagTimeUnit::Milliseconds }
    }
    pub fn unix_ms(&self) -> i64 {
        self.unix_ms
    }
    /// Seconds since the epoch, with the milliseconds as a fraction.
    pub fn unix_seconds(&self) -> f64 {
        self.unix_ms as f64 / 1000.0
    }
    pub fn unit(&self) -> TagTimeUnit {
        self.unit
    }
}

/// A parsed TAG block. Parameters other than `s:` and `c:` (`g:`, `n:`, `d:`,
/// ...) are kept as they came, in order, so a block is written back whole.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct TagBlock {
    source: Option<String>,
    time: Option<TagTime>,
    others: Vec<(char, String)>,
}

/// What is wrong with a TAG block.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TagError {
    #[error("no checksum")]
    MissingChecksum,
    #[error("checksum {found:02X} does not match computed {computed:02X}")]
    Checksum { found: u8, computed: u8 },
    #[error("malformed checksum `{0}`")]
    BadChecksum(String),
    #[error("parameter `{0}` is not `x:value`")]
    Parameter(String),
    #[error("parameter `{0}:` given twice")]
    Duplicate(char),
    #[error("time `c:{0}` is not a Unix time")]
    Time(String),
    #[error("value `{0}` contains a reserved character or is empty")]
    Value(String),
    #[error("empty TAG block")]
    Empty,
}

/// A character that may not appear in a TAG block value.
fn reserved(c: char) -> bool {
    matches!(c, ',' | '*' | '\\' | '$' | '!' | '^' | '~') || !(' '..='~').contains(&c)
}

fn check_value(v: &str) -> Result<(), TagError> {
    if v.is_empty() || v.chars().any(reserved) { Err(TagError::Value(v.to_string())) } else { Ok(()) }
}

impl TagBlock {
    /// A block with a source name (the input) and a receive time.
    pub fn new(source: Option<&str>, time: Option<TagTime>) -> Result<TagBlock, TagError> {
        if let Some(s) = source {
            check_value(s)?;
        }
        Ok(TagBlock { source: source.map(str::to_string), time, others: Vec::new() })
    }

    pub fn source(&self) -> Option<&str> {
        self.source.as_deref()
    }
    pub fn time(&self) -> Option<TagTime> {
        self.time
    }
    /// The other parameters, as (letter, value).
    pub fn others(&self) -> &[(char, String)] {
        &self.others
    }

    /// Parses the text between the two backslashes (`s:src,c:123*hh`).
    pub fn parse(inner: &str, require_checksum: bool) -> Result<TagBlock, TagError> {
        Self::parse_wire(inner.as_bytes(), require_checksum)
    }

    pub(crate) fn parse_wire(inner: &[u8], require_checksum: bool) -> Result<TagBlock, TagError> {
        let text =
            std::str::from_utf8(inner).map_err(|_| TagError::Value(String::from_utf8_lossy(inner).into()))?;
        let body = match text.rfind('*') {
            Some(star) => {
                let digits = &text[star + 1..];
                let found = (digits.len() == 2)
                    .then(|| u8::from_str_radix(digits, 16).ok())
                    .flatten()
                    .ok_or_else(|| TagError::BadChecksum(digits.to_string()))?;
                let computed = checksum(&inner[..star]);
                if found != computed {
                    return Err(TagError::Checksum { found, computed });
                }
                &text[..star]
            }
            None if require_checksum => return Err(TagError::MissingChecksum),
            None => text,
        };
        if body.is_empty() {
            return Err(TagError::Empty);
        }
        let mut block = TagBlock::default();
        for param in body.split(',') {
            let mut chars = param.chars();
            let (key, value) = match (chars.next(), chars.next()) {
                (Some(k), Some(':')) if k.is_ascii_lowercase() => (k, chars.as_str()),
                _ => return Err(TagError::Parameter(param.to_string())),
            };
            check_value(value)?;
            let seen = match key {
                's' => block.source.is_some(),
                'c' => block.time.is_some(),
                k => block.others.iter().any(|(o, _)| *o == k),
            };
            if seen {
                return Err(TagError::Duplicate(key));
            }
            match key {
                's' => block.source = Some(value.to_string()),
                'c' => block.time = Some(parse_time(value)?),
                k => block.others.push((k, value.to_string())),
            }
        }
        Ok(block)
    }

    /// The block as written on the wire, backslashes and checksum included.
    pub fn to_wire(&self) -> String {
        let mut body = String::new();
        let mut push = |k: char, v: &str| {
            if !body.is_empty() {
                body.push(',');
            }
            body.push(k);
            body.push(':');
            body.push_str(v);
        };
        if let Some(s) = &self.source {
            push('s', s);
        }
        if let Some(t) = &self.time {
            let v = match t.unit {
                TagTimeUnit::Seconds => t.unix_ms.div_euclid(1000),
                TagTimeUnit::Milliseconds => t.unix_ms,
            };
            push('c', &v.to_string());
        }
        for (k, v) in &self.others {
            push(*k, v);
        }
        format!("\\{body}*{:02X}\\", checksum(body.as_bytes()))
    }
}

impl fmt::Display for TagBlock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_wire())
    }
}

fn parse_time(v: &str) -> Result<TagTime, TagError> {
    let bad = || TagError::Time(v.to_string());
    if v.is_empty() || v.len() > 16 || !v.bytes().all(|b| b.is_ascii_digit()) {
        return Err(bad());
    }
    let n: i64 = v.parse().map_err(|_| bad())?;
    Ok(if v.len() >= 12 { TagTime::from_millis(n) } else { TagTime::from_seconds(n) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_peer_blocks() {
        let b = TagBlock::parse("s:compass,c:1438489697*4F", true).unwrap();
        assert_eq!(b.source(), Some("compass"));
        assert_eq!(b.time().map(|t| t.unix_ms()), Some(1_438_489_697_000));
        assert_eq!(b.to_wire(), "\\s:compass,c:1438489697*4F\\");
        let b = TagBlock::parse("c:1438489697*5A", true).unwrap();
        assert_eq!((b.source(), b.to_wire().as_str()), (None, "\\c:1438489697*5A\\"));
        let b = TagBlock::parse("s:Satelite_1,c:1553390539*62", true).unwrap();
        assert_eq!(b.time().map(|t| t.unit()), Some(TagTimeUnit::Seconds));
    }

    #[test]
    fn milliseconds_and_others() {
        let b = TagBlock::new(Some("gyro"), Some(TagTime::from_millis(1_700_000_000_123))).unwrap();
        let wire = b.to_wire();
        let inner = &wire[1..wire.len() - 1];
        let back = TagBlock::parse(inner, true).unwrap();
        assert_eq!(back, b);
        assert_eq!(back.time().map(|t| t.unix_seconds()), Some(1_700_000_000.123));
        let g = TagBlock::parse("g:1-2-73874,n:157036,s:r003669945,c:1241544035", false).unwrap();
        assert_eq!(g.others(), &[('g', "1-2-73874".to_string()), ('n', "157036".to_string())]);
    }

    #[test]
    fn rejects() {
        for (inner, want) in [
            ("s:compass,c:1438489697*13", "checksum"),
            ("s:compass,c:1438489697", "no checksum"),
            ("s:compass,c:14384x9697*0F", "time"),
            ("s:a,s:b*2F", "twice"),
            ("compass*70", "x:value"),
            ("", "no checksum"),
            ("s:a*1", "malformed"),
        ] {
            let e = TagBlock::parse(inner, true).map(|_| ()).unwrap_err().to_string();
            assert!(e.contains(want), "{inner}: {e}");
        }
        assert!(TagBlock::new(Some("a,b"), None).is_err());
        assert_eq!(TagBlock::parse("", false), Err(TagError::Empty));
    }
}
