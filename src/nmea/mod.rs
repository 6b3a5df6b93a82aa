//! NMEA 0183 on the wire: framing, TAG blocks, and the sentences pontus reads
//! and writes. Wire format only: no state, no I/O, no clock. It does not know
//! the state layer, the planners or the daemon; units stay those of the wire
//! (degrees, knots, nautical miles, degrees per minute, as `units` newtypes)
//! and the state layer converts them to SI.
//!
//! The path of a line: bytes go into a [`Framer`] (resync, length, checksum,
//! TAG block), which yields [`Frame`]s or [`Reject`]s; [`decode`] turns a
//! frame into a [`Sentence`] by the [`SENTENCES`] table; [`encode`] writes a
//! sentence back (valid checksum, upper-case hex, CRLF, at most 82 characters,
//! never NaN or infinity). Every reject carries a [`RejectReason`], counted
//! by [`RejectCounts`].
//!
//! Sentences, one module each (field diagram, value type, decode, encode in
//! the same field order, tests):
//! - in: GGA, HDT, THS, ROT, VHW, TTM, ACK; also TLL, OSD, RSA, HTD;
//! - own ship from a yacht's instruments: RMC, GLL, VTG, HDG, HDM;
//! - in, encapsulated (`!`): VDM and VDO, fragments of AIS messages, whose
//!   payload [`ais`] reads once the state layer has joined the fragments;
//! - out: HTC, ROR, HSC, ALR, TXT and the proprietary `$PPNT` plan detail;
//!   APB, RMB, XTE for yacht autopilots; ALF, ALC, HBT for bridge alert
//!   management (ACN comes back in).
//!
//! Every sentence both decodes and encodes, so each one round-trips (the
//! simulator writes the inbound ones; tests read back the outbound ones).

pub mod ais;
pub mod fields;
pub mod frame;
pub mod tag_block;

pub mod ack;
pub mod acn;
pub mod alc;
pub mod alf;
pub mod alr;
pub mod apb;
mod bam;
pub mod faa;
pub mod gga;
pub mod gll;
pub mod hbt;
pub mod hdg;
pub mod hdm;
pub mod hdt;
pub mod hsc;
pub mod htc;
pub mod htd;
pub mod osd;
pub mod ppnt;
pub mod rmb;
pub mod rmc;
pub mod ror;
pub mod rot;
pub mod rsa;
pub mod ths;
pub mod tll;
pub mod ttm;
pub mod txt;
pub mod vdm;
pub mod vhw;
pub mod vtg;
pub mod xte;

pub use ack::Ack;
pub use acn::{Acn, AlertCommand};
pub use alc::{Alc, AlertEntry};
pub use alf::{AlertCategory, AlertPriority, AlertState, Alf};
pub use alr::{AlarmCondition, Alr};
pub use apb::{Apb, Bearing};
pub use faa::FaaMode;
pub use fields::{FieldCursor, FieldWriter, NumberOrDash, UtcTime};
pub use frame::{
    Frame, Framer, FramerOptions, Reject, RejectCounts, RejectReason, Talker, TalkerError, checksum,
};
pub use gga::{FixQuality, Gga};
pub use gll::Gll;
pub use hbt::Hbt;
pub use hdg::Hdg;
pub use hdm::Hdm;
pub use hdt::Hdt;
pub use hsc::Hsc;
pub use htc::{HeadingControl, HeadingReference, Htc, HtcStatus, RudderDirection, SteeringMode, TurnMode};
pub use htd::Htd;
pub use osd::{Osd, OsdReference};
pub use ppnt::Ppnt;
pub use rmb::Rmb;
pub use rmc::{NavStatus, Rmc, RmcDate};
pub use ror::{CommandSource, Ror};
pub use rot::Rot;
pub use rsa::Rsa;
pub use tag_block::{TagBlock, TagError, TagTime, TagTimeUnit};
pub use ths::{Ths, ThsMode};
pub use tll::Tll;
pub use ttm::{Acquisition, AngleReference, DistanceUnit, TargetStatus, Tcpa, Ttm};
pub use txt::Txt;
pub use vdm::Vdm;
pub use vhw::Vhw;
pub use vtg::Vtg;
pub use xte::{SteerDirection, Xte};

use std::fmt;

/// The longest sentence we emit, `$` through CRLF (NMEA 0183 §5.3).
pub const MAX_SENTENCE_LEN: usize = 82;

/// A status letter used by several sentences: `A` valid / in use, `V` not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Validity {
    /// `A`
    Valid,
    /// `V`
    Invalid,
}

impl Validity {
    pub fn from_letter(c: u8) -> Option<Validity> {
        match c {
            b'A' => Some(Validity::Valid),
            b'V' => Some(Validity::Invalid),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            Validity::Valid => b'A',
            Validity::Invalid => b'V',
        }
    }
    pub fn is_valid(self) -> bool {
        self == Validity::Valid
    }
}

/// One decoded sentence.
#[derive(Debug, Clone, PartialEq)]
pub enum Sentence {
    Gga(Gga),
    Hdt(Hdt),
    Ths(Ths),
    Rot(Rot),
    Vhw(Vhw),
    Ttm(Ttm),
    Ack(Ack),
    Tll(Tll),
    Osd(Osd),
    Rsa(Rsa),
    Htd(Htd),
    Htc(Htc),
    Ror(Ror),
    Hsc(Hsc),
    Alr(Alr),
    Txt(Txt),
    Ppnt(Ppnt),
    Rmc(Rmc),
    Gll(Gll),
    Vtg(Vtg),
    Hdg(Hdg),
    Hdm(Hdm),
    /// An AIS fragment from another station.
    Vdm(Vdm),
    /// An AIS fragment from own ship's transponder.
    Vdo(Vdm),
    Apb(Apb),
    Rmb(Rmb),
    Xte(Xte),
    Alf(Alf),
    Alc(Alc),
    Acn(Acn),
    Hbt(Hbt),
}

impl Sentence {
    /// The table key: `GGA`, ..., `PPNT`.
    pub fn id(&self) -> &'static str {
        match self {
            Sentence::Gga(_) => "GGA",
            Sentence::Hdt(_) => "HDT",
            Sentence::Ths(_) => "THS",
            Sentence::Rot(_) => "ROT",
            Sentence::Vhw(_) => "VHW",
            Sentence::Ttm(_) => "TTM",
            Sentence::Ack(_) => "ACK",
            Sentence::Tll(_) => "TLL",
            Sentence::Osd(_) => "OSD",
            Sentence::Rsa(_) => "RSA",
            Sentence::Htd(_) => "HTD",
            Sentence::Htc(_) => "HTC",
            Sentence::Ror(_) => "ROR",
            Sentence::Hsc(_) => "HSC",
            Sentence::Alr(_) => "ALR",
            Sentence::Txt(_) => "TXT",
            Sentence::Ppnt(_) => "PPNT",
            Sentence::Rmc(_) => "RMC",
            Sentence::Gll(_) => "GLL",
            Sentence::Vtg(_) => "VTG",
            Sentence::Hdg(_) => "HDG",
            Sentence::Hdm(_) => "HDM",
            Sentence::Vdm(_) => "VDM",
            Sentence::Vdo(_) => "VDO",
            Sentence::Apb(_) => "APB",
            Sentence::Rmb(_) => "RMB",
            Sentence::Xte(_) => "XTE",
            Sentence::Alf(_) => "ALF",
            Sentence::Alc(_) => "ALC",
            Sentence::Acn(_) => "ACN",
            Sentence::Hbt(_) => "HBT",
        }
    }
}

/// Which way a sentence normally travels for pontus (both directions decode
/// and encode; this is for documentation, the README table and filters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// From sensors and radars to pontus (ACK: from the bridge).
    Input,
    /// From pontus to autopilots, steering gear, plotters and VDRs.
    Output,
}

/// How the rate in ROT is read. NMEA says degrees per minute, but pypilot
/// writes degrees per second (see nmea-ecosystem.md 1.2), so an input may
/// declare that; the decoded value is always [`DegPerMin`](crate::units::DegPerMin).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RotUnit {
    #[default]
    DegPerMin,
    DegPerSec,
}

/// Per-input decoding options.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DecodeOptions {
    pub rot_unit: RotUnit,
}

/// Why a well-framed sentence could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DecodeError {
    /// Not in [`SENTENCES`].
    UnknownSentence { id: String },
    /// More or fewer fields than the sentence has in any of its forms.
    FieldCount { sentence: &'static str, found: usize, min: usize, max: usize },
    /// A field that does not parse, or has a value the sentence does not allow.
    BadField {
        sentence: &'static str,
        index: usize,
        field: &'static str,
        value: String,
        expected: &'static str,
    },
    /// A field that must not be empty.
    MissingField { sentence: &'static str, index: usize, field: &'static str },
}

impl DecodeError {
    /// The reason a daemon counts this under.
    pub fn reason(&self) -> RejectReason {
        match self {
            DecodeError::UnknownSentence { .. } => RejectReason::UnknownSentence,
            _ => RejectReason::BadField,
        }
    }
    /// The reject for this error on `frame`.
    pub fn to_reject(&self, frame: &Frame) -> Reject {
        Reject::new(self.reason(), self.to_string(), frame.raw().as_bytes())
    }
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DecodeError::UnknownSentence { id } => write!(f, "sentence `{id}` is not decoded by pontus"),
            DecodeError::FieldCount { sentence, found, min, max } if min == max => {
                write!(f, "{sentence} has {found} fields, expected {min}")
            }
            DecodeError::FieldCount { sentence, found, min, max } => {
                write!(f, "{sentence} has {found} fields, expected {min} to {max}")
            }
            DecodeError::BadField { sentence, index, field, value, expected } => {
                write!(f, "{sentence} field {index} ({field}): `{value}` is not {expected}")
            }
            DecodeError::MissingField { sentence, index, field } => {
                write!(f, "{sentence} field {index} ({field}) is empty but required")
            }
        }
    }
}

impl std::error::Error for DecodeError {}

/// Why a sentence could not be written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("{sentence} {field}: NaN or infinity cannot be sent")]
    NotFinite { sentence: &'static str, field: &'static str },
    #[error("{sentence} {field}: {value} is out of range ({range})")]
    OutOfRange { sentence: &'static str, field: &'static str, value: String, range: &'static str },
    #[error("{sentence} {field}: {problem}")]
    Text { sentence: &'static str, field: &'static str, problem: String },
    #[error("{sentence} would be {len} characters, more than {MAX_SENTENCE_LEN}")]
    TooLong { sentence: &'static str, len: usize },
    #[error("{sentence} cannot be sent with talker `{talker}`")]
    Talker { sentence: &'static str, talker: String },
    #[error("{sentence}: {problem}")]
    Internal { sentence: &'static str, problem: &'static str },
}

type DecodeFn = fn(&mut FieldCursor<'_>, &DecodeOptions) -> Result<Sentence, DecodeError>;
type EncodeFn = fn(&Sentence, &mut FieldWriter) -> Result<(), EncodeError>;

/// One row of [`SENTENCES`].
pub struct SentenceSpec {
    /// The formatter (`GGA`), or `P` + maker + rest for a proprietary sentence.
    pub id: &'static str,
    /// Field counts accepted on input, every form (TTM: 13, 15, 16).
    pub min_fields: usize,
    pub max_fields: usize,
    pub role: Role,
    /// One line for documentation: what the sentence is.
    pub title: &'static str,
    decode: DecodeFn,
    encode: EncodeFn,
}

impl fmt::Debug for SentenceSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SentenceSpec")
            .field("id", &self.id)
            .field("fields", &(self.min_fields..=self.max_fields))
            .field("role", &self.role)
            .finish()
    }
}

impl SentenceSpec {
    pub fn is_proprietary(&self) -> bool {
        self.id.len() > 3 && self.id.starts_with('P')
    }
    /// Encapsulated sentences start with `!` (IEC 61162-1 §5.2.2).
    pub fn is_encapsulated(&self) -> bool {
        matches!(self.id, "VDM" | "VDO")
    }
}

/// A table row: the variant, its type and the module's decode/encode.
macro_rules! spec {
    ($id:literal, $min:literal ..= $max:literal, $role:ident, $variant:ident, $ty:ty, $title:literal) => {
        SentenceSpec {
            id: $id,
            min_fields: $min,
            max_fields: $max,
            role: Role::$role,
            title: $title,
            decode: |c, o| <$ty>::decode(c, o).map(Sentence::$variant),
            encode: |s, w| match s {
                Sentence::$variant(v) => v.encode(w),
                _ => Err(EncodeError::Internal {
                    sentence: $id,
                    problem: "table row used for another sentence",
                }),
            },
        }
    };
}

/// Every sentence pontus decodes and encodes. Dispatch, the supported list
/// and the tests all read this table.
pub static SENTENCES: &[SentenceSpec] = &[
    spec!("GGA", 13..=14, Input, Gga, Gga, "GPS fix: time, position, quality"),
    spec!("HDT", 2..=2, Input, Hdt, Hdt, "heading, true"),
    spec!("THS", 2..=2, Input, Ths, Ths, "true heading and status"),
    spec!("ROT", 2..=2, Input, Rot, Rot, "rate of turn"),
    spec!("VHW", 8..=8, Input, Vhw, Vhw, "water speed and heading"),
    spec!("TTM", 13..=16, Input, Ttm, Ttm, "tracked target (radar/ARPA)"),
    spec!("ACK", 1..=1, Input, Ack, Ack, "acknowledge alarm"),
    spec!("TLL", 9..=9, Input, Tll, Tll, "target latitude and longitude"),
    spec!("OSD", 9..=9, Input, Osd, Osd, "own ship data (as the radar uses it)"),
    spec!("RSA", 2..=4, Input, Rsa, Rsa, "rudder sensor angle"),
    spec!("HTD", 17..=18, Input, Htd, Htd, "heading/track control data"),
    spec!("HTC", 13..=14, Output, Htc, Htc, "heading/track control command (rudder order)"),
    spec!("ROR", 5..=5, Output, Ror, Ror, "rudder order status"),
    spec!("HSC", 4..=4, Output, Hsc, Hsc, "heading steering command"),
    spec!("ALR", 5..=5, Output, Alr, Alr, "set alarm state"),
    spec!("TXT", 4..=4, Output, Txt, Txt, "text (advisory)"),
    spec!("PPNT", 8..=8, Output, Ppnt, Ppnt, "pontus plan detail (proprietary)"),
    spec!("RMC", 11..=13, Input, Rmc, Rmc, "recommended minimum GNSS data: position, COG, SOG, variation"),
    spec!("GLL", 6..=7, Input, Gll, Gll, "geographic position"),
    spec!("VTG", 8..=9, Input, Vtg, Vtg, "course and speed over ground"),
    spec!("HDG", 5..=5, Input, Hdg, Hdg, "heading, magnetic, with deviation and variation"),
    spec!("HDM", 2..=2, Input, Hdm, Hdm, "heading, magnetic"),
    spec!("VDM", 6..=7, Input, Vdm, Vdm, "AIS message fragment, other ships"),
    spec!("VDO", 6..=7, Input, Vdo, Vdm, "AIS message fragment, own ship"),
    spec!("APB", 14..=15, Output, Apb, Apb, "autopilot sentence B (heading to steer, cross-track)"),
    spec!("RMB", 13..=14, Output, Rmb, Rmb, "recommended minimum navigation information (waypoint)"),
    spec!("XTE", 5..=6, Output, Xte, Xte, "cross-track error, measured"),
    spec!("ALF", 13..=13, Output, Alf, Alf, "alert (bridge alert management)"),
    spec!("ALC", 4..=20, Output, Alc, Alc, "cyclic alert list"),
    spec!("ACN", 6..=6, Input, Acn, Acn, "alert command (acknowledge, silence, transfer)"),
    spec!("HBT", 3..=3, Output, Hbt, Hbt, "heartbeat supervision"),
];

/// The row for a table key (`GGA`, `PPNT`).
pub fn spec(id: &str) -> Option<&'static SentenceSpec> {
    SENTENCES.iter().find(|s| s.id == id)
}

/// The keys of every supported sentence, in table order.
pub fn supported() -> impl Iterator<Item = &'static str> {
    SENTENCES.iter().map(|s| s.id)
}

/// Decodes a frame. All or nothing: a sentence with one bad field is an
/// error, never a partial value.
pub fn decode(frame: &Frame, options: &DecodeOptions) -> Result<Sentence, DecodeError> {
    let id = frame.sentence_id();
    let spec = spec(id).ok_or_else(|| DecodeError::UnknownSentence { id: id.to_string() })?;
    let n = frame.field_count();
    if n < spec.min_fields || n > spec.max_fields {
        return Err(DecodeError::FieldCount {
            sentence: spec.id,
            found: n,
            min: spec.min_fields,
            max: spec.max_fields,
        });
    }
    let mut cursor = FieldCursor::new(spec.id, frame.fields());
    let sentence = (spec.decode)(&mut cursor, options)?;
    cursor.finish()?;
    Ok(sentence)
}

/// Frames and decodes one complete line: for tests, the simulator, and
/// reading back what [`encode`] wrote.
pub fn decode_line(line: &str, framing: &FramerOptions, options: &DecodeOptions) -> Result<Sentence, Reject> {
    let frame = Frame::parse(line, framing)?;
    decode(&frame, options).map_err(|e| e.to_reject(&frame))
}

/// Writes a sentence with the given talker: `$`, address, fields, `*hh`
/// (upper case), CRLF; at most [`MAX_SENTENCE_LEN`] characters. A
/// proprietary sentence (`$PPNT`) carries its maker code instead of a talker,
/// so `talker` is not used for it.
pub fn encode(sentence: &Sentence, talker: &Talker) -> Result<String, EncodeError> {
    let spec = spec(sentence.id())
        .ok_or(EncodeError::Internal { sentence: sentence.id(), problem: "not in the sentence table" })?;
    let address = if spec.is_proprietary() {
        spec.id.to_string()
    } else {
        match talker {
            Talker::Standard(_) => format!("{}{}", talker.as_str(), spec.id),
            Talker::Proprietary(_) => {
                return Err(EncodeError::Talker { sentence: spec.id, talker: talker.to_string() });
            }
        }
    };
    let mut w = if spec.is_encapsulated() {
        FieldWriter::encapsulated(spec.id, &address)
    } else {
        FieldWriter::new(spec.id, &address)
    };
    (spec.encode)(sentence, &mut w)?;
    if w.count() < spec.min_fields || w.count() > spec.max_fields {
        return Err(EncodeError::Internal {
            sentence: spec.id,
            problem: "wrote a field count its decoder refuses",
        });
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One sample per table row; each must decode to the row it is filed
    /// under and encode back to the same value.
    const SAMPLES: &[(&str, &str)] = &[
        ("GGA", "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47"),
        ("HDT", "$HEHDT,274.07,T*19"),
        ("THS", "$GNTHS,244.28,A*11"),
        ("ROT", "$HEROT,-11.23,A*07"),
        ("VHW", "$VWVHW,45.0,T,43.0,M,3.5,N,6.4,K*56"),
        ("TTM", "$RATTM,11,11.4,13.6,T,7.0,20.0,T,0.0,0.0,N,,Q,,154125.82,A,*17"),
        ("ACK", "$VRACK,001*50"),
        ("TLL", "$RATLL,1,3646.54266,N,00235.37778,W,test,020915,L,R*78"),
        ("OSD", "$RAOSD,35.1,A,36.0,P,10.2,P,15.3,0.1,N*41"),
        ("RSA", "$IIRSA,10.5,A,0.4,A*70"),
        ("HTD", "$AGHTD,V,0.1,R,M,,15.0,15.0,,,,,,T,A,A,A,90.3,*39"),
        ("HTC", "$IIHTC,V,5.0,L,R,,35.0,,,,,,,T,C*33"),
        ("ROR", "$IIROR,-5.0,A,,V,B*30"),
        ("HSC", "$FTHSC,40.12,T,39.11,M*5E"),
        ("ALR", "$RAALR,220516,001,A,A,Bilge pump alarm1*4c"),
        ("TXT", "$GNTXT,01,01,02,u-blox AG - www.u-blox.com*4E"),
        ("PPNT", "$PPNT,35.0,12.0,300.0,1481.6,120.5,pmp,42.0,A*3A"),
        ("RMC", "$GPRMC,092211.00,A,5759.09700,N,01144.34344,E,5.257,28.27,200715,,,A*58"),
        ("GLL", "$GNGLL,4404.1271062,N,12118.8438377,W,003832.000,A,D*50"),
        ("VTG", "$GPVTG,222.3,T,220.9,M,6.6,N,12.2,K,A*1A"),
        ("HDG", "$24HDG,182.1,00.0,E,00.0,E*45"),
        ("HDM", "$04HDM,186.5,M*2C"),
        ("VDM", "!AIVDM,1,1,,B,13aDp<PP000IwSlN?Wm@0?wN2<1T,0*29"),
        ("VDO", "!AIVDO,1,1,,B,13`kvwO005wJnb0Lfo:@7P8F05`L,0*5B"),
        ("APB", "$GPAPB,A,A,0.10,R,N,V,V,011,M,DEST,011,M,011,M*3C"),
        ("RMB", "$GPRMB,A,0.66,L,003,004,4917.24,N,12309.57,W,001.3,052.5,000.5,V*20"),
        ("XTE", "$GPXTE,A,A,0.67,L,N*6F"),
        ("ALF", "$VRALF,1,1,0,124304.50,A,W,V,,192,1,1,0,LOST TARGET*07"),
        ("ALC", "$IIALC,01,01,03,2,,192,1,2,,010,1,1*77"),
        ("ACN", "$CAACN,124305,,107,1,A,C*4A"),
        ("HBT", "$IIHBT,30.0,A,3*1D"),
    ];

    #[test]
    fn every_row_has_a_sample_that_decodes_to_it() {
        let ids: Vec<&str> = supported().collect();
        let sampled: Vec<&str> = SAMPLES.iter().map(|s| s.0).collect();
        assert_eq!(ids, sampled);
        for (id, line) in SAMPLES {
            let s = decode_line(line, &FramerOptions::default(), &DecodeOptions::default())
                .unwrap_or_else(|e| panic!("{id}: {e}"));
            assert_eq!(s.id(), *id, "{line}");
            let talker = Talker::new("II").unwrap();
            let out = encode(&s, &talker).unwrap_or_else(|e| panic!("{id}: {e}"));
            assert!(out.len() <= MAX_SENTENCE_LEN && out.ends_with("\r\n"), "{out}");
            let back = decode_line(&out, &FramerOptions::default(), &DecodeOptions::default())
                .unwrap_or_else(|e| panic!("{id}: {out}: {e}"));
            assert_eq!(back.id(), *id);
        }
    }

    #[test]
    fn dispatch_errors() {
        let f = FramerOptions::default();
        let o = DecodeOptions::default();
        let e = decode_line("$GPZDA,173138.000,17,03,2018,00,00*57", &f, &o);
        assert_eq!(e.map_err(|r| r.reason), Err(RejectReason::UnknownSentence));
        let e = decode_line("$GPGGA,171537,3350.975,N,11823.991,W,2,07,1.1,-25.8,M,,M,1.8,,D*17", &f, &o)
            .unwrap_err();
        assert_eq!(e.reason, RejectReason::BadField);
        assert!(e.detail.contains("GGA has 15 fields, expected 13 to 14"), "{e}");
        let e = decode_line("$HEROT,x,A*7D", &f, &o).unwrap_err();
        assert_eq!(e.detail, "ROT field 1 (rate of turn): `x` is not a number");
        let e = decode_line("$PXXX*08", &f, &o).unwrap_err();
        assert_eq!(e.reason, RejectReason::UnknownSentence);
    }

    #[test]
    fn encode_refuses_bad_values() {
        let ii = Talker::new("II").unwrap();
        let nan = Sentence::Hdt(Hdt { heading: Some(crate::units::Degrees(f64::NAN)) });
        assert!(matches!(encode(&nan, &ii), Err(EncodeError::NotFinite { .. })));
        let long = Sentence::Alr(Alr {
            time: None,
            alarm: 1,
            condition: AlarmCondition::Exceeded,
            acknowledged: false,
            text: "X".repeat(70),
        });
        assert!(matches!(encode(&long, &ii), Err(EncodeError::TooLong { .. })));
        let hdt = Sentence::Hdt(Hdt { heading: Some(crate::units::Degrees(1.0)) });
        assert!(matches!(encode(&hdt, &Talker::Proprietary(*b"PNT")), Err(EncodeError::Talker { .. })));
    }
}

#[cfg(test)]
pub(crate) mod tests_support {
    use super::*;

    /// Decodes a line that must decode, with default options.
    pub(crate) fn line(s: &str) -> Sentence {
        decode_line(s, &FramerOptions::default(), &DecodeOptions::default())
            .unwrap_or_else(|e| panic!("{s}: {e}"))
    }

    /// Decodes a line that must be rejected, with default options: the reject.
    pub(crate) fn rejected(s: &str) -> Reject {
        match decode_line(s, &FramerOptions::default(), &DecodeOptions::default()) {
            Ok(sentence) => panic!("{s}: decoded as {sentence:?}, expected a reject"),
            Err(e) => e,
        }
    }
}
