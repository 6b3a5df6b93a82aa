//! Framing: a byte stream in, checksum-valid [`Frame`]s and counted
//! [`Reject`]s out. Knows nothing of what a sentence means (that is
//! `decode`'s job), holds no clock and does no I/O; the caller feeds it
//! whatever bytes arrived. No byte sequence can make it panic.
//!
//! Rules, and why:
//! - A sentence starts at `$` or `!`, optionally after one NMEA 4 TAG block
//!   (`\s:src,c:time*hh\`). It ends at CR, LF or NUL, so CRLF, LF, CR and
//!   gpsd's `\r\r\n` all work; empty lines are skipped silently.
//! - A new `$`, `!` or `\` inside a sentence ends it. If what came before
//!   already carries a complete `*hh`, it was a whole sentence that lacked
//!   its line end (two sentences glued on one line, as in a VDR recording);
//!   otherwise it was cut off (gpsd `triton400.log`, `isync.log`) and only
//!   that broken part is rejected, never the sentence after it.
//! - Bytes outside any sentence (comment lines, JSON headers, `#ECRMC` lines,
//!   `foobar`) are one [`RejectReason::Framing`] per line; whitespace-only
//!   noise is skipped.
//! - Length: [`FramerOptions::max_len`] counts from `$`/`!` through the
//!   checksum, without the TAG block and the line end. Real receivers exceed
//!   NMEA's 82 (an 89-byte GGA, Trimble 91, Skytraq 100), so 120 is the default
//!   on input; our own output stays within 82 (see `encode`).
//! - Checksum: `*` and two hex digits, either case, required unless
//!   [`FramerOptions::require_checksum`] is off. One hex digit is refused by
//!   default, as gpsd does: in `garmin48.log` the `*7` is a real checksum
//!   (`*70`) that lost a digit. Some devices do send an unpadded one that is
//!   numerically right (`$IIRSA,28,A,,*b` in the OpenCPN Hakefjord log), so
//!   [`FramerOptions::accept_one_digit_checksum`] accepts it per input.
//! - Only printable ASCII (0x20..=0x7E) may appear inside a sentence.

use super::tag_block::{TagBlock, TagError};
use std::fmt;
use std::ops::Range;

/// Per-input framing options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FramerOptions {
    /// Longest sentence accepted, from `$`/`!` through `*hh`, in bytes.
    pub max_len: usize,
    /// Reject a sentence without `*hh` (the default; IEC 61162-1 makes the
    /// checksum mandatory). Off only for old devices that send none.
    pub require_checksum: bool,
    /// Accept an unpadded one-digit checksum (`*b` for 0x0B) when it matches.
    pub accept_one_digit_checksum: bool,
}

impl Default for FramerOptions {
    fn default() -> Self {
        FramerOptions { max_len: 120, require_checksum: true, accept_one_digit_checksum: false }
    }
}

/// Why a line or part of a line was thrown away.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RejectReason {
    /// Not a sentence: no start character, a sentence cut off, a broken
    /// address or TAG block, a byte that is not printable ASCII.
    Framing,
    /// Longer than [`FramerOptions::max_len`].
    Length,
    /// Checksum missing, malformed or wrong (sentence or TAG block).
    Checksum,
    /// A well-framed sentence that pontus does not decode.
    UnknownSentence,
    /// A known sentence with a wrong field count or a field that does not parse.
    BadField,
}

impl RejectReason {
    /// Every reason, in the order [`RejectCounts`] stores them.
    pub const ALL: [RejectReason; 5] = [
        RejectReason::Framing,
        RejectReason::Length,
        RejectReason::Checksum,
        RejectReason::UnknownSentence,
        RejectReason::BadField,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            RejectReason::Framing => "framing",
            RejectReason::Length => "length",
            RejectReason::Checksum => "checksum",
            RejectReason::UnknownSentence => "unknown sentence",
            RejectReason::BadField => "bad field",
        }
    }

    fn index(self) -> usize {
        match self {
            RejectReason::Framing => 0,
            RejectReason::Length => 1,
            RejectReason::Checksum => 2,
            RejectReason::UnknownSentence => 3,
            RejectReason::BadField => 4,
        }
    }
}

impl fmt::Display for RejectReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Something thrown away, with what was wrong and a printable excerpt of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reject {
    pub reason: RejectReason,
    /// What was wrong, in words (`checksum *51 does not match computed 56`).
    pub detail: String,
    /// The offending bytes, non-printable ones as `\xNN`, cut to 60 characters.
    pub excerpt: String,
}

impl Reject {
    pub fn new(reason: RejectReason, detail: impl Into<String>, bytes: &[u8]) -> Reject {
        Reject { reason, detail: detail.into(), excerpt: excerpt(bytes) }
    }
}

impl fmt::Display for Reject {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {} in `{}`", self.reason, self.detail, self.excerpt)
    }
}

impl std::error::Error for Reject {}

/// The longest excerpt kept in a [`Reject`], in source bytes.
const EXCERPT_LEN: usize = 60;

fn excerpt(bytes: &[u8]) -> String {
    let mut s = String::new();
    for &b in bytes.iter().take(EXCERPT_LEN) {
        if (0x20..=0x7e).contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("\\x{b:02X}"));
        }
    }
    if bytes.len() > EXCERPT_LEN {
        s.push_str("...");
    }
    s
}

/// Rejections counted per reason: what the daemon exposes and logs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RejectCounts {
    counts: [u64; 5],
}

impl RejectCounts {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn add(&mut self, reason: RejectReason) {
        let c = &mut self.counts[reason.index()];
        *c = c.saturating_add(1);
    }
    pub fn get(&self, reason: RejectReason) -> u64 {
        self.counts[reason.index()]
    }
    pub fn total(&self) -> u64 {
        self.counts.iter().fold(0u64, |a, &c| a.saturating_add(c))
    }
    /// (reason, count) for every reason, zero counts included.
    pub fn iter(&self) -> impl Iterator<Item = (RejectReason, u64)> + '_ {
        RejectReason::ALL.iter().map(|&r| (r, self.get(r)))
    }
}

impl fmt::Display for RejectCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for (r, n) in self.iter() {
            if !first {
                f.write_str(", ")?;
            }
            first = false;
            write!(f, "{r} {n}")?;
        }
        Ok(())
    }
}

/// Who sent a sentence: a two-character talker (`GP`, `II`, `RA`, and the
/// numeric ones canboat's n2kd writes, `02`), or `P` plus a three-character
/// manufacturer code for a proprietary sentence (`$PGRME`, `$PPNT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Talker {
    Standard([u8; 2]),
    Proprietary([u8; 3]),
}

/// A talker that is not two upper-case letters or digits.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("talker `{0}` is not two upper-case letters or digits")]
pub struct TalkerError(pub String);

fn is_address_char(b: u8) -> bool {
    b.is_ascii_uppercase() || b.is_ascii_digit()
}

impl Talker {
    /// A standard talker from configuration text such as `II`.
    pub fn new(s: &str) -> Result<Talker, TalkerError> {
        match s.as_bytes() {
            &[a, b] if is_address_char(a) && is_address_char(b) && a != b'P' => Ok(Talker::Standard([a, b])),
            _ => Err(TalkerError(s.to_string())),
        }
    }
    /// The two or three characters (`GP`, or `PNT` for a proprietary one).
    pub fn as_str(&self) -> &str {
        let bytes: &[u8] = match self {
            Talker::Standard(b) => b,
            Talker::Proprietary(m) => m,
        };
        // Both arrays are validated ASCII, so this never falls back.
        std::str::from_utf8(bytes).unwrap_or("??")
    }
    pub fn is_proprietary(&self) -> bool {
        matches!(self, Talker::Proprietary(_))
    }
}

impl fmt::Display for Talker {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Talker::Standard(_) => f.write_str(self.as_str()),
            Talker::Proprietary(_) => write!(f, "P{}", self.as_str()),
        }
    }
}

/// One checksum-valid sentence with its optional TAG block. Only the framer
/// makes frames, so every frame has a well-formed address and, unless the
/// input allows a missing one, a matching checksum.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    tag: Option<TagBlock>,
    talker: Talker,
    /// The sentence from `$`/`!` through `*hh`, no TAG block, no line end.
    raw: String,
    /// Where the dispatch id sits in `raw`: the formatter (`GGA`) for a
    /// standard sentence, `P` + maker + rest (`PPNT`) for a proprietary one.
    id: Range<usize>,
    formatter: Range<usize>,
    fields: Vec<Range<usize>>,
    checksum: Option<u8>,
}

impl Frame {
    /// Frames exactly one sentence from a complete line (TAG block and line
    /// end optional). Two sentences, or none, in `line` are a framing error.
    pub fn parse(line: &str, options: &FramerOptions) -> Result<Frame, Reject> {
        let mut framer = Framer::new(*options);
        let mut results = framer.push(line.as_bytes());
        results.extend(framer.flush());
        let mut frame = None;
        for r in results {
            let f = r?;
            if frame.is_some() {
                return Err(Reject::new(RejectReason::Framing, "more than one sentence", line.as_bytes()));
            }
            frame = Some(f);
        }
        frame.ok_or_else(|| Reject::new(RejectReason::Framing, "no sentence", line.as_bytes()))
    }

    pub fn tag(&self) -> Option<&TagBlock> {
        self.tag.as_ref()
    }
    pub fn talker(&self) -> &Talker {
        &self.talker
    }
    /// The three-letter formatter (`GGA`); for a proprietary sentence what
    /// follows the maker code (`E` of `$PGRME`, empty for `$PPNT`).
    pub fn formatter(&self) -> &str {
        &self.raw[self.formatter.clone()]
    }
    /// The key the sentence table is looked up by: the formatter of a
    /// standard sentence (`GGA`), the whole address of a proprietary one (`PPNT`).
    pub fn sentence_id(&self) -> &str {
        &self.raw[self.id.clone()]
    }
    /// The sentence as received, `$` through `*hh`.
    pub fn raw(&self) -> &str {
        &self.raw
    }
    /// The checksum the sentence carried (None if the input allows none).
    pub fn checksum(&self) -> Option<u8> {
        self.checksum
    }
    pub fn field_count(&self) -> usize {
        self.fields.len()
    }
    /// Field `i`, counting from 0 after the address.
    pub fn field(&self, i: usize) -> Option<&str> {
        self.fields.get(i).map(|r| &self.raw[r.clone()])
    }
    pub fn fields(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.fields.iter().map(|r| &self.raw[r.clone()])
    }
}

/// XOR of every byte: the NMEA checksum of what lies between `$`/`!` (or
/// `\`) and `*`.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |a, &b| a ^ b)
}

fn hex_value(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'a'..=b'f' => Some(b - b'a' + 10),
        b'A'..=b'F' => Some(b - b'A' + 10),
        _ => None,
    }
}

/// The checksum digits after the last `*`: the value for a complete
/// checksum (two digits, or one when allowed), else the reason and problem.
fn read_checksum(digits: &[u8], one_digit_ok: bool) -> Result<u8, (RejectReason, String)> {
    let bad = |what: String| Err((RejectReason::Checksum, what));
    match digits {
        [a, b, rest @ ..] if hex_value(*a).is_some() && hex_value(*b).is_some() => {
            if rest.is_empty() {
                Ok(hex_value(*a).unwrap_or(0) << 4 | hex_value(*b).unwrap_or(0))
            } else {
                Err((RejectReason::Framing, format!("`{}` after the checksum", excerpt(rest))))
            }
        }
        [a] => match hex_value(*a) {
            Some(v) if one_digit_ok => Ok(v),
            Some(_) => bad(format!("one-digit checksum `*{}`", *a as char)),
            None => bad(format!("checksum `*{}` is not hex", excerpt(digits))),
        },
        [] => bad("`*` without checksum digits".to_string()),
        _ => bad(format!("checksum `*{}` is not two hex digits", excerpt(digits))),
    }
}

/// Does `buf` end with a whole `*hh` (the mark of a finished sentence)?
fn ends_with_checksum(buf: &[u8]) -> bool {
    let n = buf.len();
    n >= 4 && buf[n - 3] == b'*' && hex_value(buf[n - 2]).is_some() && hex_value(buf[n - 1]).is_some()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Between sentences; bytes here are noise.
    Idle,
    /// Inside `\...\`.
    Tag,
    /// Right after the closing `\`: a `$` or `!` must follow.
    AfterTag,
    /// Inside a sentence.
    Sentence,
    /// Past max_len: skipping to the line end or the next start character.
    TooLong,
}

/// The incremental framer. Feed it bytes as they arrive with [`push`]; at the
/// end of a stream call [`flush`] for what is left.
///
/// [`push`]: Framer::push
/// [`flush`]: Framer::flush
#[derive(Debug, Clone)]
pub struct Framer {
    options: FramerOptions,
    state: State,
    /// The current sentence, TAG block or overlong start (excerpt).
    buf: Vec<u8>,
    /// Noise since the last sentence (the first EXCERPT_LEN+1 bytes of it).
    noise: Vec<u8>,
    noise_printable: bool,
    tag: Option<TagBlock>,
    /// The first byte in the current sentence that is not printable ASCII.
    bad_byte: Option<u8>,
}

impl Framer {
    pub fn new(options: FramerOptions) -> Framer {
        Framer {
            options,
            state: State::Idle,
            buf: Vec::with_capacity(options.max_len + 1),
            noise: Vec::new(),
            noise_printable: false,
            tag: None,
            bad_byte: None,
        }
    }

    pub fn options(&self) -> &FramerOptions {
        &self.options
    }

    /// Frames what `bytes` completes; a partial sentence waits for more.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Result<Frame, Reject>> {
        let mut out = Vec::new();
        for &b in bytes {
            self.step(b, &mut out);
        }
        out
    }

    /// The end of the stream: whatever is pending is finished as if a line
    /// end had arrived (a last sentence without CRLF is still accepted).
    pub fn flush(&mut self) -> Vec<Result<Frame, Reject>> {
        let mut out = Vec::new();
        self.end_line(&mut out);
        out
    }

    fn step(&mut self, b: u8, out: &mut Vec<Result<Frame, Reject>>) {
        match b {
            b'\r' | b'\n' | 0 => self.end_line(out),
            b'$' | b'!' => {
                self.interrupt(out);
                self.state = State::Sentence;
                self.buf.clear();
                self.buf.push(b);
                self.bad_byte = None;
            }
            b'\\' => {
                match self.state {
                    // A `\` inside a TAG block closes it.
                    State::Tag => {
                        self.close_tag(out);
                        return;
                    }
                    State::AfterTag => out.push(Err(Reject::new(
                        RejectReason::Framing,
                        "TAG block not followed by a sentence",
                        b"\\",
                    ))),
                    _ => self.interrupt(out),
                }
                self.state = State::Tag;
                self.buf.clear();
            }
            _ => match self.state {
                State::Idle => self.add_noise(b),
                State::Tag => {
                    self.buf.push(b);
                    if self.buf.len() > self.options.max_len {
                        self.state = State::TooLong;
                    }
                }
                State::AfterTag => {
                    self.tag = None;
                    out.push(Err(Reject::new(
                        RejectReason::Framing,
                        "TAG block not followed by `$` or `!`",
                        &[b],
                    )));
                    self.state = State::Idle;
                    self.add_noise(b);
                }
                State::Sentence => {
                    if !(0x20..=0x7e).contains(&b) && self.bad_byte.is_none() {
                        self.bad_byte = Some(b);
                    }
                    self.buf.push(b);
                    if self.buf.len() > self.options.max_len {
                        self.state = State::TooLong;
                    }
                }
                State::TooLong => {}
            },
        }
    }

    fn add_noise(&mut self, b: u8) {
        if self.noise.len() <= EXCERPT_LEN {
            self.noise.push(b);
        }
        if b != b' ' && b != b'\t' {
            self.noise_printable = true;
        }
    }

    fn flush_noise(&mut self, out: &mut Vec<Result<Frame, Reject>>) {
        if self.noise_printable {
            out.push(Err(Reject::new(RejectReason::Framing, "not a sentence (no `$` or `!`)", &self.noise)));
        }
        self.noise.clear();
        self.noise_printable = false;
    }

    /// A start character or `\` arrived: end whatever was in progress.
    fn interrupt(&mut self, out: &mut Vec<Result<Frame, Reject>>) {
        match self.state {
            State::Idle => self.flush_noise(out),
            State::Tag => {
                out.push(Err(Reject::new(RejectReason::Framing, "TAG block not closed by `\\`", &self.buf)));
            }
            State::AfterTag => {
                // `$`/`!` is what we waited for; keep the TAG block.
                return;
            }
            State::Sentence => {
                if ends_with_checksum(&self.buf) {
                    let r = self.finish_sentence();
                    out.push(r);
                } else {
                    self.tag = None;
                    out.push(Err(Reject::new(
                        RejectReason::Framing,
                        "sentence cut off by a new start character",
                        &self.buf,
                    )));
                }
            }
            State::TooLong => out.push(Err(self.too_long())),
        }
        self.tag = None;
        self.state = State::Idle;
    }

    fn end_line(&mut self, out: &mut Vec<Result<Frame, Reject>>) {
        match self.state {
            State::Idle => self.flush_noise(out),
            State::Tag => {
                out.push(Err(Reject::new(RejectReason::Framing, "TAG block not closed by `\\`", &self.buf)))
            }
            State::AfterTag => {
                out.push(Err(Reject::new(RejectReason::Framing, "TAG block not followed by a sentence", b"")))
            }
            State::Sentence => {
                let r = self.finish_sentence();
                out.push(r);
            }
            State::TooLong => out.push(Err(self.too_long())),
        }
        self.tag = None;
        self.buf.clear();
        self.state = State::Idle;
    }

    fn too_long(&self) -> Reject {
        Reject::new(RejectReason::Length, format!("longer than {} bytes", self.options.max_len), &self.buf)
    }

    fn close_tag(&mut self, out: &mut Vec<Result<Frame, Reject>>) {
        match TagBlock::parse_wire(&self.buf, self.options.require_checksum) {
            Ok(tag) => {
                self.tag = Some(tag);
                self.state = State::AfterTag;
            }
            Err(e) => {
                let reason = match e {
                    TagError::Checksum { .. } | TagError::MissingChecksum => RejectReason::Checksum,
                    _ => RejectReason::Framing,
                };
                out.push(Err(Reject::new(reason, format!("TAG block: {e}"), &self.buf)));
                // The sentence after a broken TAG block is still framed, without it.
                self.tag = None;
                self.state = State::Idle;
            }
        }
        self.buf.clear();
    }

    fn finish_sentence(&mut self) -> Result<Frame, Reject> {
        let tag = self.tag.take();
        let mut end = self.buf.len();
        while end > 0 && (self.buf[end - 1] == b' ' || self.buf[end - 1] == b'\t') {
            end -= 1;
        }
        let bytes = &self.buf[..end];
        if let Some(b) = self.bad_byte {
            return Err(Reject::new(
                RejectReason::Framing,
                format!("byte 0x{b:02X} is not printable ASCII"),
                bytes,
            ));
        }
        let star = bytes.iter().rposition(|&b| b == b'*');
        let (body_end, checksum) = match star {
            Some(s) => {
                let found = read_checksum(&bytes[s + 1..], self.options.accept_one_digit_checksum)
                    .map_err(|(reason, d)| Reject::new(reason, d, bytes))?;
                let computed = checksum(&bytes[1..s]);
                if found != computed {
                    return Err(Reject::new(
                        RejectReason::Checksum,
                        format!("checksum {found:02X} does not match computed {computed:02X}"),
                        bytes,
                    ));
                }
                (s, Some(found))
            }
            None if self.options.require_checksum => {
                return Err(Reject::new(RejectReason::Checksum, "no checksum", bytes));
            }
            None => (bytes.len(), None),
        };
        // Printable ASCII was checked above, so this is valid UTF-8.
        let raw = String::from_utf8_lossy(bytes).into_owned();
        let address_end = bytes[..body_end].iter().position(|&b| b == b',').unwrap_or(body_end);
        let address = &bytes[1..address_end];
        let (talker, id, formatter) = parse_address(bytes[0], address, address_end)
            .ok_or_else(|| Reject::new(RejectReason::Framing, "malformed address", bytes))?;
        let mut fields = Vec::new();
        if address_end < body_end {
            let mut start = address_end + 1;
            for (i, &b) in bytes[..body_end].iter().enumerate().skip(start) {
                if b == b',' {
                    fields.push(start..i);
                    start = i + 1;
                }
            }
            fields.push(start..body_end);
        }
        Ok(Frame { tag, talker, raw, id, formatter, fields, checksum })
    }
}

/// Talker, dispatch id and formatter ranges (in the raw sentence) from the
/// address between the start character and the first comma.
fn parse_address(start: u8, address: &[u8], end: usize) -> Option<(Talker, Range<usize>, Range<usize>)> {
    if !address.iter().all(|&b| is_address_char(b)) {
        return None;
    }
    match address {
        [b'P', m1, m2, m3, ..] if start == b'$' => {
            Some((Talker::Proprietary([*m1, *m2, *m3]), 1..end, 5.min(end)..end))
        }
        [t1, t2, f1, f2, f3] if *t1 != b'P' && !f1.is_ascii_digit() => {
            let _ = (f2, f3);
            Some((Talker::Standard([*t1, *t2]), 3..6, 3..6))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_all(input: &str, options: FramerOptions) -> Vec<Result<Frame, Reject>> {
        let mut f = Framer::new(options);
        let mut v = f.push(input.as_bytes());
        v.extend(f.flush());
        v
    }

    /// (input, expected outcome per result: "ok:<raw>" or the reject reason).
    fn check(input: &str, expected: &[&str]) {
        let got: Vec<String> = frame_all(input, FramerOptions::default())
            .into_iter()
            .map(|r| match r {
                Ok(f) => format!("ok:{}", f.raw()),
                Err(e) => e.reason.as_str().to_string(),
            })
            .collect();
        assert_eq!(got, expected, "input {input:?}");
    }

    #[test]
    fn line_endings_and_resync() {
        check("$HEHDT,274.07,T*19\r\n", &["ok:$HEHDT,274.07,T*19"]);
        check("$HEHDT,274.07,T*19\n", &["ok:$HEHDT,274.07,T*19"]);
        check("$HEHDT,274.07,T*19\r\r\n", &["ok:$HEHDT,274.07,T*19"]);
        check("$HEHDT,274.07,T*19", &["ok:$HEHDT,274.07,T*19"]);
        check("$HEHDT,274.07,T*19\0", &["ok:$HEHDT,274.07,T*19"]);
        check("\r\n\r\n  \t\n", &[]);
        check("  $HEHDT,274.07,T*19   \r\n", &["ok:$HEHDT,274.07,T*19"]);
        // Glued with no line end, both whole: both kept.
        check(
            "$IIMWV,271.0,R,000.2,N,A*3B$IIDBK,76.8,f,23.42,M,12.8,F*0B\n",
            &["ok:$IIMWV,271.0,R,000.2,N,A*3B", "ok:$IIDBK,76.8,f,23.42,M,12.8,F*0B"],
        );
        // Truncated then good (gpsd triton400.log).
        check(
            "$GPGGA,030130$GPGLL,2638.1728,N,08011.3893,W,030131.000,A,A*41\n",
            &["framing", "ok:$GPGLL,2638.1728,N,08011.3893,W,030131.000,A,A*41"],
        );
        check("foobar\r\n", &["framing"]);
        check("abc$HEHDT,274.07,T*19\n", &["framing", "ok:$HEHDT,274.07,T*19"]);
    }

    #[test]
    fn checksums() {
        check("$HEHDT,274.07,T*00\n", &["checksum"]);
        check("$HEHDT,274.07,T\n", &["checksum"]);
        check("$HEHDT,274.07,T*1\n", &["checksum"]);
        check("$HEHDT,274.07,T*1G\n", &["checksum"]);
        check("$HEHDT,274.07,T*190\n", &["framing"]);
        check("$IIRSA,-16,A,,*2b<0x0D>\n", &["framing"]);
        check("$RAOSD,179.0,xA,179.0,M,00.0,M,,,N*0e\n", &["ok:$RAOSD,179.0,xA,179.0,M,00.0,M,,,N*0e"]);
        check(
            "$GPRMC,173138.000,V,3145.5214,N,09704.5057,W,000.0,000.0,170318,000.0,E,N*00\n",
            &["ok:$GPRMC,173138.000,V,3145.5214,N,09704.5057,W,000.0,000.0,170318,000.0,E,N*00"],
        );
        let lenient = FramerOptions { require_checksum: false, ..FramerOptions::default() };
        let r = frame_all("$HCHDT,90.1,T\n", lenient);
        assert!(matches!(&r[..], [Ok(f)] if f.checksum().is_none() && f.field(0) == Some("90.1")));
        // One digit: numerically right is accepted only when allowed.
        let one = FramerOptions { accept_one_digit_checksum: true, ..FramerOptions::default() };
        assert!(matches!(&frame_all("$IIRSA,28,A,,*b\n", one)[..], [Ok(_)]));
        assert!(matches!(&frame_all("$IIRSA,28,A,,*b\n", FramerOptions::default())[..], [Err(_)]));
    }

    #[test]
    fn addresses() {
        let f = Frame::parse("$02MWV,327.6,R,1.89,N*62", &FramerOptions::default()).unwrap();
        assert_eq!((f.talker().as_str(), f.formatter(), f.sentence_id()), ("02", "MWV", "MWV"));
        assert_eq!(f.fields().collect::<Vec<_>>(), ["327.6", "R", "1.89", "N"]);
        let f = Frame::parse("$PTNTA,20160203131536,2,T4,000000066,+108,3,0,3*18", &FramerOptions::default())
            .unwrap();
        assert_eq!(f.talker(), &Talker::Proprietary(*b"TNT"));
        assert_eq!((f.formatter(), f.sentence_id()), ("A", "PTNTA"));
        let f = Frame::parse("$IIYYY*59", &FramerOptions::default()).unwrap();
        assert_eq!(f.field_count(), 0);
        check("$,1,2,3,x,y,z*4B\n", &["framing"]);
        check("$XX???,1,2,3*23\n", &["framing"]);
        assert_eq!(Talker::new("II").map(|t| t.to_string()), Ok("II".to_string()));
        assert!(Talker::new("ii").is_err() && Talker::new("PX").is_err() && Talker::new("III").is_err());
    }

    #[test]
    fn length_and_bytes() {
        let long = format!("$GPTXT,01,01,01,{}", "A".repeat(120));
        let sum = checksum(&long.as_bytes()[1..]);
        check(&format!("{long}*{sum:02X}\n$HEHDT,274.07,T*19\n"), &["length", "ok:$HEHDT,274.07,T*19"]);
        check("$GPGGA,172814.0,1547\x0E70800,N*4F\n", &["framing"]);
        let mut f = Framer::new(FramerOptions::default());
        assert!(f.push(&[0xff, 0xfe, b'$', 0x80, b'\n']).iter().all(|r| r.is_err()));
    }

    #[test]
    fn split_across_pushes() {
        let mut f = Framer::new(FramerOptions::default());
        let line = b"\\s:gyro,c:1438489697*3C\\$HEHDT,274.07,T*19\r\n";
        let mut got = Vec::new();
        for chunk in line.chunks(3) {
            got.extend(f.push(chunk));
        }
        assert_eq!(got.len(), 1);
        let frame = got.remove(0).unwrap();
        assert_eq!(frame.tag().and_then(|t| t.source()), Some("gyro"));
    }

    #[test]
    fn tag_blocks_framed() {
        check(
            "\\s:compass,c:1438489697*4F\\$IIDBT,035.53,f,010.83,M,005.85,F*23\n",
            &["ok:$IIDBT,035.53,f,010.83,M,005.85,F*23"],
        );
        // A broken TAG block is rejected; the sentence after it survives. (Signal K's
        // test block carries this wrong checksum; Signal K does not check it.)
        check(
            "\\s:compass,c:1438489697*13\\$IIDBT,035.53,f,010.83,M,005.85,F*23\n",
            &["checksum", "ok:$IIDBT,035.53,f,010.83,M,005.85,F*23"],
        );
        check("\\s:compass\n", &["framing"]);
        check("\\s:compass*00\\x\n", &["checksum", "framing"]);
    }

    #[test]
    fn counts() {
        let mut c = RejectCounts::new();
        c.add(RejectReason::Checksum);
        c.add(RejectReason::Checksum);
        c.add(RejectReason::Framing);
        assert_eq!((c.get(RejectReason::Checksum), c.total()), (2, 3));
        assert_eq!(c.to_string(), "framing 1, length 0, checksum 2, unknown sentence 0, bad field 0");
    }
}
