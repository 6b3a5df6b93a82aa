//! Position reports: class A (types 1, 2, 3), class B (18, and the
//! position part of 19) and long range (27).
//!
//! ```text
//! types 1-3 (168 bits)            type 18 (168 bits)              type 27 (96 bits)
//!   0  6 type                       0  6 type                       0  6 type
//!   6  2 repeat                     6  2 repeat                     6  2 repeat
//!   8 30 MMSI                       8 30 MMSI                       8 30 MMSI
//!  38  4 navigational status       38  8 regional reserved         38  1 accuracy
//!  42  8 rate of turn (signed)     46 10 SOG, 0.1 kn (1023 n/a)    39  1 RAIM
//!  50 10 SOG, 0.1 kn (1023 n/a)    56  1 accuracy                  40  4 navigational status
//!  60  1 accuracy                  57 28 lon, 1/10000 min (181 n/a) 44 18 lon, 1/10 min (181 n/a)
//!  61 28 lon, 1/10000 min          85 27 lat, 1/10000 min (91 n/a)  62 17 lat, 1/10 min (91 n/a)
//!  89 27 lat, 1/10000 min         112 12 COG, 0.1 deg (3600 n/a)   79  6 SOG, kn (63 n/a)
//! 116 12 COG, 0.1 deg (3600 n/a)  124  9 heading, deg (511 n/a)    85  9 COG, deg (511 n/a)
//! 128  9 heading, deg (511 n/a)   133  6 UTC second                94  1 not the current position
//! 137  6 UTC second               139 .. flags, radio              95  1 spare
//! 143  2 manoeuvre, 145 3 spare, 148 1 RAIM, 149 19 radio
//! ```

use super::{Bits, PayloadError};
use crate::units::{Degrees, Knots};

/// Navigational status (types 1-3, 27): 0 under way using engine, 1 at
/// anchor, 5 moored, 8 under way sailing, 15 not defined; kept as sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NavStatus(pub u8);

impl NavStatus {
    pub const UNDER_WAY_USING_ENGINE: NavStatus = NavStatus(0);
    pub const AT_ANCHOR: NavStatus = NavStatus(1);
    pub const MOORED: NavStatus = NavStatus(5);
    pub const NOT_DEFINED: NavStatus = NavStatus(15);

    /// At anchor or moored: the 3-minute reporting interval applies.
    pub fn is_stationary(self) -> bool {
        self == NavStatus::AT_ANCHOR || self == NavStatus::MOORED
    }
}

/// Longitude and latitude in 1/10000 minute and their not-available codes.
const HIGH_RES_PER_DEG: f64 = 600_000.0;
const LON_NA_HIGH: i32 = 181 * 600_000;
const LAT_NA_HIGH: i32 = 91 * 600_000;
/// In 1/10 minute (type 27).
const LOW_RES_PER_DEG: f64 = 600.0;
const LON_NA_LOW: i32 = 181 * 600;
const LAT_NA_LOW: i32 = 91 * 600;
const SOG_NA: u32 = 1023;
const COG_NA: u32 = 3600;
const HEADING_NA: u32 = 511;
/// Rate of turn: -128 means no turn information.
const ROT_NA: i32 = -128;

fn lon_of(raw: i32, na: i32, per_deg: f64) -> Option<Degrees> {
    let d = f64::from(raw) / per_deg;
    (raw != na && (-180.0..=180.0).contains(&d)).then_some(Degrees(d))
}
fn lat_of(raw: i32, na: i32, per_deg: f64) -> Option<Degrees> {
    let d = f64::from(raw) / per_deg;
    (raw != na && (-90.0..=90.0).contains(&d)).then_some(Degrees(d))
}
fn raw_angle(v: Option<Degrees>, na: i32, per_deg: f64) -> i32 {
    v.filter(|d| d.0.is_finite()).map_or(na, |d| (d.0 * per_deg).round() as i32)
}
fn sog_of(raw: u32) -> Option<Knots> {
    (raw != SOG_NA).then(|| Knots(f64::from(raw) / 10.0))
}
fn raw_sog(v: Option<Knots>) -> u32 {
    v.filter(|k| k.0.is_finite() && k.0 >= 0.0).map_or(SOG_NA, |k| ((k.0 * 10.0).round() as u32).min(1022))
}
fn cog_of(raw: u32) -> Option<Degrees> {
    (raw < COG_NA).then(|| Degrees(f64::from(raw) / 10.0))
}
fn raw_cog(v: Option<Degrees>) -> u32 {
    v.filter(|d| d.0.is_finite()).map_or(COG_NA, |d| ((d.0.rem_euclid(360.0) * 10.0).round() as u32) % 3600)
}
fn heading_of(raw: u32) -> Option<Degrees> {
    (raw < 360).then(|| Degrees(f64::from(raw)))
}
fn raw_heading(v: Option<Degrees>) -> u32 {
    v.filter(|d| d.0.is_finite()).map_or(HEADING_NA, |d| (d.0.rem_euclid(360.0).round() as u32) % 360)
}

/// The run both classes send with the same widths, in the same order: SOG,
/// accuracy, lon, lat, COG, heading and UTC second (93 bits, from bit 50 in
/// class A and 46 in class B). Both position types carry one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub sog: Option<Knots>,
    pub accuracy: bool,
    pub lon: Option<Degrees>,
    pub lat: Option<Degrees>,
    pub cog: Option<Degrees>,
    pub heading: Option<Degrees>,
    /// UTC second of the report (60 not available, 61-63 special modes).
    pub second: u8,
}

impl Motion {
    /// An accurate fix with course and speed, no heading and no time stamp
    /// (second 60): what the simulator sends and the tests start from.
    pub fn fix(lat: Degrees, lon: Degrees, sog: Knots, cog: Degrees) -> Motion {
        Motion {
            sog: Some(sog),
            accuracy: true,
            lon: Some(lon),
            lat: Some(lat),
            cog: Some(cog),
            heading: None,
            second: 60,
        }
    }

    fn decode(b: &Bits, at: usize) -> Motion {
        Motion {
            sog: sog_of(b.uint(at, 10)),
            accuracy: b.flag(at + 10),
            lon: lon_of(b.int(at + 11, 28), LON_NA_HIGH, HIGH_RES_PER_DEG),
            lat: lat_of(b.int(at + 39, 27), LAT_NA_HIGH, HIGH_RES_PER_DEG),
            cog: cog_of(b.uint(at + 66, 12)),
            heading: heading_of(b.uint(at + 78, 9)),
            second: b.uint(at + 87, 6) as u8,
        }
    }

    fn encode(&self, b: &mut Bits) {
        b.push_uint(raw_sog(self.sog), 10);
        b.push_flag(self.accuracy);
        b.push_int(raw_angle(self.lon, LON_NA_HIGH, HIGH_RES_PER_DEG), 28);
        b.push_int(raw_angle(self.lat, LAT_NA_HIGH, HIGH_RES_PER_DEG), 27);
        b.push_uint(raw_cog(self.cog), 12);
        b.push_uint(raw_heading(self.heading), 9);
        b.push_uint(u32::from(self.second.min(63)), 6);
    }
}

/// Types 1, 2 and 3.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassAPosition {
    /// 1 or 2 (scheduled), 3 (interrogated).
    pub message_type: u8,
    pub repeat: u8,
    pub mmsi: u32,
    pub status: NavStatus,
    /// The ROT indicator as sent: -127..=127 (±127 turning faster than
    /// 5 deg per 30 s, no value), None for -128 (not available).
    pub turn: Option<i8>,
    pub motion: Motion,
}

impl ClassAPosition {
    pub const BITS: usize = 168;

    /// A scheduled report (type 1) of a ship under way using her engine,
    /// accurate fix, not turning, no heading and no time stamp (second 60):
    /// what the simulator sends and the tests start from.
    pub fn under_way(mmsi: u32, lat: Degrees, lon: Degrees, sog: Knots, cog: Degrees) -> ClassAPosition {
        ClassAPosition {
            message_type: 1,
            repeat: 0,
            mmsi,
            status: NavStatus::UNDER_WAY_USING_ENGINE,
            turn: Some(0),
            motion: Motion::fix(lat, lon, sog, cog),
        }
    }

    pub fn decode(b: &Bits) -> Result<ClassAPosition, PayloadError> {
        let message_type = b.uint(0, 6) as u8;
        b.need(message_type, Self::BITS)?;
        let turn = b.int(42, 8);
        Ok(ClassAPosition {
            message_type,
            repeat: b.uint(6, 2) as u8,
            mmsi: b.uint(8, 30),
            status: NavStatus(b.uint(38, 4) as u8),
            turn: (turn != ROT_NA).then_some(turn as i8),
            motion: Motion::decode(b, 50),
        })
    }

    /// Whether the ship reports itself turning (the ROT indicator not 0).
    pub fn is_turning(&self) -> bool {
        self.turn.is_some_and(|t| t != 0)
    }

    pub fn encode(&self, b: &mut Bits) {
        b.push_uint(u32::from(self.message_type.clamp(1, 3)), 6);
        b.push_uint(u32::from(self.repeat), 2);
        b.push_uint(self.mmsi, 30);
        b.push_uint(u32::from(self.status.0), 4);
        b.push_int(self.turn.map_or(ROT_NA, i32::from), 8);
        self.motion.encode(b);
        // Manoeuvre, spare, RAIM, radio status: nothing to say.
        b.push_uint(0, 2 + 3 + 1 + 19);
    }
}

/// Type 18, and the position part of type 19.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassBPosition {
    pub repeat: u8,
    pub mmsi: u32,
    pub motion: Motion,
    /// Type 18's class B unit flag: true for a carrier-sense (CS) unit,
    /// false for a SOTDMA one (which reports more often at speed).
    pub carrier_sense: bool,
}

impl ClassBPosition {
    pub const BITS: usize = 168;

    /// A carrier-sense unit's report of an accurate fix ([`Motion::fix`]).
    pub fn under_way(mmsi: u32, lat: Degrees, lon: Degrees, sog: Knots, cog: Degrees) -> ClassBPosition {
        ClassBPosition { repeat: 0, mmsi, motion: Motion::fix(lat, lon, sog, cog), carrier_sense: true }
    }

    /// The fields types 18 and 19 share, bits 0-138.
    pub(super) fn decode_common(b: &Bits) -> ClassBPosition {
        ClassBPosition {
            repeat: b.uint(6, 2) as u8,
            mmsi: b.uint(8, 30),
            motion: Motion::decode(b, 46),
            carrier_sense: false,
        }
    }

    pub(super) fn encode_common(&self, message_type: u32, b: &mut Bits) {
        b.push_uint(message_type, 6);
        b.push_uint(u32::from(self.repeat), 2);
        b.push_uint(self.mmsi, 30);
        b.push_uint(0, 8);
        self.motion.encode(b);
    }

    pub fn decode_18(b: &Bits) -> Result<ClassBPosition, PayloadError> {
        b.need(18, Self::BITS)?;
        Ok(ClassBPosition { carrier_sense: b.flag(141), ..Self::decode_common(b) })
    }

    pub fn encode_18(&self, b: &mut Bits) {
        self.encode_common(18, b);
        // Regional, then the CS flag; display, DSC, band, msg22, assigned, RAIM, radio.
        b.push_uint(0, 2);
        b.push_flag(self.carrier_sense);
        b.push_uint(0, 6 + 20);
    }
}

/// Type 27: a class A position for long-range (satellite) reception, every
/// 3 minutes, at 1/10 minute and whole knots and degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct LongRange {
    pub repeat: u8,
    pub mmsi: u32,
    pub accuracy: bool,
    pub status: NavStatus,
    pub lon: Option<Degrees>,
    pub lat: Option<Degrees>,
    pub sog: Option<Knots>,
    pub cog: Option<Degrees>,
    /// The GNSS position status bit: set when the position is not current.
    pub not_current: bool,
}

impl LongRange {
    pub const BITS: usize = 96;
    const SOG_NA: u32 = 63;
    const COG_NA: u32 = 511;

    pub fn decode(b: &Bits) -> Result<LongRange, PayloadError> {
        b.need(27, Self::BITS)?;
        let sog = b.uint(79, 6);
        let cog = b.uint(85, 9);
        Ok(LongRange {
            repeat: b.uint(6, 2) as u8,
            mmsi: b.uint(8, 30),
            accuracy: b.flag(38),
            status: NavStatus(b.uint(40, 4) as u8),
            lon: lon_of(b.int(44, 18), LON_NA_LOW, LOW_RES_PER_DEG),
            lat: lat_of(b.int(62, 17), LAT_NA_LOW, LOW_RES_PER_DEG),
            sog: (sog != Self::SOG_NA).then(|| Knots(f64::from(sog))),
            cog: (cog < 360).then(|| Degrees(f64::from(cog))),
            not_current: b.flag(94),
        })
    }

    pub fn encode(&self, b: &mut Bits) {
        b.push_uint(27, 6);
        b.push_uint(u32::from(self.repeat), 2);
        b.push_uint(self.mmsi, 30);
        b.push_flag(self.accuracy);
        b.push_flag(false);
        b.push_uint(u32::from(self.status.0), 4);
        b.push_int(raw_angle(self.lon, LON_NA_LOW, LOW_RES_PER_DEG), 18);
        b.push_int(raw_angle(self.lat, LAT_NA_LOW, LOW_RES_PER_DEG), 17);
        let sog = self.sog.filter(|k| k.0.is_finite() && k.0 >= 0.0);
        b.push_uint(sog.map_or(Self::SOG_NA, |k| (k.0.round() as u32).min(62)), 6);
        let cog = self.cog.filter(|d| d.0.is_finite());
        b.push_uint(cog.map_or(Self::COG_NA, |d| d.0.rem_euclid(360.0).round() as u32 % 360), 9);
        b.push_flag(self.not_current);
        b.push_flag(false);
    }
}

#[cfg(test)]
mod tests {
    use super::super::AisMessage;
    use super::*;

    fn decode(payload: &str, fill: u8) -> AisMessage {
        AisMessage::decode(&Bits::from_armour(payload.as_bytes(), fill).unwrap()).unwrap()
    }

    /// gpsd ais-nmea.log and its .chk: mmsi 244660274, lon 3406970 and lat
    /// 31713237 in 1/10000 min, speed 0, course 0, heading 511.
    #[test]
    fn class_a_from_gpsd() {
        match decode("13aDp<PP000IwSlN?Wm@0?wN2<1T", 0) {
            AisMessage::ClassA(p) => {
                assert_eq!((p.message_type, p.mmsi, p.status, p.turn), (1, 244_660_274, NavStatus(0), None));
                let m = p.motion;
                assert_eq!((m.sog, m.cog, m.heading), (Some(Knots(0.0)), Some(Degrees(0.0)), None));
                assert!((m.lon.unwrap().0 - 3_406_970.0 / 600_000.0).abs() < 1e-12);
                assert!((m.lat.unwrap().0 - 31_713_237.0 / 600_000.0).abs() < 1e-12);
                assert_eq!(m.second, 47);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn not_available_is_none_and_round_trips() {
        let p = ClassAPosition {
            message_type: 1,
            repeat: 0,
            mmsi: 230_123_456,
            status: NavStatus::UNDER_WAY_USING_ENGINE,
            turn: None,
            motion: Motion {
                sog: None,
                accuracy: false,
                lon: None,
                lat: None,
                cog: None,
                heading: None,
                second: 60,
            },
        };
        let mut b = Bits::default();
        p.encode(&mut b);
        assert_eq!(b.len(), ClassAPosition::BITS);
        // The codes on the wire are the standard's.
        assert_eq!((b.uint(50, 10), b.int(61, 28), b.int(89, 27)), (1023, 181 * 600_000, 91 * 600_000));
        assert_eq!((b.uint(116, 12), b.uint(128, 9), b.int(42, 8)), (3600, 511, -128));
        assert_eq!(AisMessage::decode(&b), Ok(AisMessage::ClassA(p.clone())));
        let q = ClassAPosition {
            message_type: 3,
            turn: Some(-12),
            motion: Motion {
                sog: Some(Knots(12.3)),
                lon: Some(Degrees(-70.5)),
                lat: Some(Degrees(-33.25)),
                cog: Some(Degrees(359.9)),
                heading: Some(Degrees(7.0)),
                second: 12,
                ..p.motion
            },
            ..p
        };
        let mut b = Bits::default();
        q.encode(&mut b);
        assert_eq!(AisMessage::decode(&b), Ok(AisMessage::ClassA(q)));
    }

    /// gpsd ais-nmea.log: type 18, course 3600 (not available), heading 511.
    #[test]
    fn class_b_from_gpsd() {
        match decode("B3`eLE00006R0J7Si`WQ3wP1jDkr", 0) {
            AisMessage::ClassB(p) => {
                let m = p.motion;
                assert_eq!((p.mmsi, m.sog, m.cog, m.heading), (244_014_164, Some(Knots(0.0)), None, None));
                assert!((m.lon.unwrap().0 - 3_424_308.0 / 600_000.0).abs() < 1e-12);
                assert!(!p.carrier_sense);
            }
            other => panic!("{other:?}"),
        }
        match decode("B3aQ6Wh0086QhpWSk46g?wRUoP06", 0) {
            AisMessage::ClassB(p) => assert!(p.carrier_sense && p.motion.cog == Some(Degrees(280.3))),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn long_range_round_trips() {
        let l = LongRange {
            repeat: 0,
            mmsi: 538_006_255,
            accuracy: true,
            status: NavStatus(0),
            lon: Some(Degrees(4.5)),
            lat: Some(Degrees(-52.1)),
            sog: Some(Knots(14.0)),
            cog: Some(Degrees(271.0)),
            not_current: false,
        };
        let mut b = Bits::default();
        l.encode(&mut b);
        assert_eq!(b.len(), LongRange::BITS);
        assert_eq!(AisMessage::decode(&b), Ok(AisMessage::LongRange(l.clone())));
        let na = LongRange { lon: None, lat: None, sog: None, cog: None, ..l };
        let mut b = Bits::default();
        na.encode(&mut b);
        assert_eq!((b.int(44, 18), b.int(62, 17), b.uint(79, 6), b.uint(85, 9)), (108_600, 54_600, 63, 511));
        assert_eq!(AisMessage::decode(&b), Ok(AisMessage::LongRange(na)));
    }
}
