//! Static data: who a ship is and how big. Type 5 (class A static and
//! voyage), type 19 (class B extended: position and static in one) and
//! type 24 (class B static, in two parts).
//!
//! ```text
//! type 5 (424 bits)              type 24 A (160)        type 24 B (168)
//!   0  6 type, 6 2 repeat          0 ..  38 as type 5     0 ..  38 as type 5
//!   8 30 MMSI                     38  2 part (0)         38  2 part (1)
//!  38  2 AIS version              40 120 name            40  8 ship type
//!  40 30 IMO number                                      48 18 vendor id
//!  70 42 call sign (7 chars)     type 19 (312)           66  4 model, 70 20 serial
//! 112 120 name (20 chars)          0 .. 139 as type 18   90 42 call sign
//! 232  8 ship type               139  4 regional        132 30 dimensions
//! 240 30 dimensions              143 120 name           162  6 spare
//! 270  4 position fix type       263  8 ship type
//! 274 20 ETA month/day/h/min     271 30 dimensions
//! 294  8 draught, 0.1 m          301  4 fix type, 305 raim, dte, assigned, 4 spare
//! 302 120 destination, 422 DTE, 423 spare
//!
//! dimensions: 9 bits to bow, 9 to stern, 6 to port, 6 to starboard, metres
//! from the position reference (511 and 63 mean that much or more; 0 unknown)
//! ```

use super::position::ClassBPosition;
use super::{Bits, PayloadError};

/// Where the position reference sits on the hull, metres to each side; the
/// length is bow + stern, the beam port + starboard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dimensions {
    pub to_bow: u16,
    pub to_stern: u16,
    pub to_port: u8,
    pub to_starboard: u8,
}

impl Dimensions {
    fn decode(b: &Bits, at: usize) -> Option<Dimensions> {
        let d = Dimensions {
            to_bow: b.uint(at, 9) as u16,
            to_stern: b.uint(at + 9, 9) as u16,
            to_port: b.uint(at + 18, 6) as u8,
            to_starboard: b.uint(at + 24, 6) as u8,
        };
        // All zero is "not available".
        (d != Dimensions { to_bow: 0, to_stern: 0, to_port: 0, to_starboard: 0 }).then_some(d)
    }

    fn encode(d: Option<Dimensions>, b: &mut Bits) {
        let d = d.unwrap_or(Dimensions { to_bow: 0, to_stern: 0, to_port: 0, to_starboard: 0 });
        b.push_uint(u32::from(d.to_bow.min(511)), 9);
        b.push_uint(u32::from(d.to_stern.min(511)), 9);
        b.push_uint(u32::from(d.to_port.min(63)), 6);
        b.push_uint(u32::from(d.to_starboard.min(63)), 6);
    }

    /// Length overall, metres.
    pub fn length(&self) -> f64 {
        f64::from(self.to_bow) + f64::from(self.to_stern)
    }
    /// Beam, metres.
    pub fn beam(&self) -> f64 {
        f64::from(self.to_port) + f64::from(self.to_starboard)
    }
}

/// Type 5.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticVoyage {
    pub repeat: u8,
    pub mmsi: u32,
    /// None for 0 (not available).
    pub imo: Option<u32>,
    pub call_sign: Option<String>,
    pub name: Option<String>,
    /// None for 0 (not available).
    pub ship_type: Option<u8>,
    pub dimensions: Option<Dimensions>,
    /// Maximum present static draught, metres; None for 0.
    pub draught: Option<f64>,
    pub destination: Option<String>,
}

/// Some transmitters send type 5 two bits short (no DTE or spare); what
/// matters ends with the destination.
const TYPE_5_MIN_BITS: usize = 422;

impl StaticVoyage {
    pub fn decode(b: &Bits) -> Result<StaticVoyage, PayloadError> {
        b.need(5, TYPE_5_MIN_BITS)?;
        let imo = b.uint(40, 30);
        let ship_type = b.uint(232, 8) as u8;
        let draught = b.uint(294, 8);
        Ok(StaticVoyage {
            repeat: b.uint(6, 2) as u8,
            mmsi: b.uint(8, 30),
            imo: (imo != 0).then_some(imo),
            call_sign: b.text(70, 7),
            name: b.text(112, 20),
            ship_type: (ship_type != 0).then_some(ship_type),
            dimensions: Dimensions::decode(b, 240),
            draught: (draught != 0).then(|| f64::from(draught) / 10.0),
            destination: b.text(302, 20),
        })
    }

    pub fn encode(&self, b: &mut Bits) {
        b.push_uint(5, 6);
        b.push_uint(u32::from(self.repeat), 2);
        b.push_uint(self.mmsi, 30);
        // AIS version 2 (ITU-R M.1371-5).
        b.push_uint(2, 2);
        b.push_uint(self.imo.unwrap_or(0), 30);
        b.push_text(self.call_sign.as_deref(), 7);
        b.push_text(self.name.as_deref(), 20);
        b.push_uint(u32::from(self.ship_type.unwrap_or(0)), 8);
        Dimensions::encode(self.dimensions, b);
        // Fix type 1 (GPS); ETA not available (month 0, day 0, hour 24, minute 60).
        b.push_uint(1, 4);
        b.push_uint(0, 4);
        b.push_uint(0, 5);
        b.push_uint(24, 5);
        b.push_uint(60, 6);
        let draught = self.draught.filter(|d| d.is_finite() && *d > 0.0);
        b.push_uint(draught.map_or(0, |d| ((d * 10.0).round() as u32).min(255)), 8);
        b.push_text(self.destination.as_deref(), 20);
        b.push_uint(0, 2);
    }
}

/// Class B static data: type 24 part A or B, or type 19's static part.
/// A part carries only what it carries; the rest is None.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticB {
    pub repeat: u8,
    pub mmsi: u32,
    /// Type 24's part: 0 (A: name), 1 (B: the rest); None for type 19.
    pub part: Option<u8>,
    pub name: Option<String>,
    pub ship_type: Option<u8>,
    pub call_sign: Option<String>,
    pub dimensions: Option<Dimensions>,
}

impl StaticB {
    /// Part A is 160 bits; some units send 168.
    const PART_A_BITS: usize = 160;
    const PART_B_BITS: usize = 162;

    pub fn decode_24(b: &Bits) -> Result<StaticB, PayloadError> {
        b.need(24, 40)?;
        let part = b.uint(38, 2) as u8;
        let base = StaticB {
            repeat: b.uint(6, 2) as u8,
            mmsi: b.uint(8, 30),
            part: Some(part),
            name: None,
            ship_type: None,
            call_sign: None,
            dimensions: None,
        };
        match part {
            0 => {
                b.need(24, Self::PART_A_BITS)?;
                Ok(StaticB { name: b.text(40, 20), ..base })
            }
            1 => {
                b.need(24, Self::PART_B_BITS)?;
                let ship_type = b.uint(40, 8) as u8;
                // An auxiliary craft (MMSI 98MIDxxxx) sends its mother
                // ship's MMSI where the dimensions go.
                let auxiliary = base.mmsi / 10_000_000 == 98;
                Ok(StaticB {
                    ship_type: (ship_type != 0).then_some(ship_type),
                    call_sign: b.text(90, 7),
                    dimensions: if auxiliary { None } else { Dimensions::decode(b, 132) },
                    ..base
                })
            }
            p => Err(PayloadError::Part(p)),
        }
    }

    pub fn encode_24(&self, b: &mut Bits) {
        b.push_uint(24, 6);
        b.push_uint(u32::from(self.repeat), 2);
        b.push_uint(self.mmsi, 30);
        if self.part == Some(0) {
            b.push_uint(0, 2);
            b.push_text(self.name.as_deref(), 20);
        } else {
            b.push_uint(1, 2);
            b.push_uint(u32::from(self.ship_type.unwrap_or(0)), 8);
            // Vendor id, model, serial: none.
            b.push_uint(0, 18 + 4 + 20);
            b.push_text(self.call_sign.as_deref(), 7);
            Dimensions::encode(self.dimensions, b);
            b.push_uint(0, 6);
        }
    }
}

const TYPE_19_BITS: usize = 312;

/// Type 19: the class B position (as type 18 has it) and static data.
pub fn decode_19(b: &Bits) -> Result<(ClassBPosition, StaticB), PayloadError> {
    b.need(19, TYPE_19_BITS)?;
    let p = ClassBPosition::decode_common(b);
    let ship_type = b.uint(263, 8) as u8;
    let s = StaticB {
        repeat: p.repeat,
        mmsi: p.mmsi,
        part: None,
        name: b.text(143, 20),
        ship_type: (ship_type != 0).then_some(ship_type),
        call_sign: None,
        dimensions: Dimensions::decode(b, 271),
    };
    Ok((p, s))
}

pub fn encode_19(p: &ClassBPosition, s: &StaticB, b: &mut Bits) {
    p.encode_common(19, b);
    b.push_uint(0, 4);
    b.push_text(s.name.as_deref(), 20);
    b.push_uint(u32::from(s.ship_type.unwrap_or(0)), 8);
    Dimensions::encode(s.dimensions, b);
    b.push_uint(1, 4);
    b.push_uint(0, 1 + 1 + 1 + 4);
}

#[cfg(test)]
mod tests {
    use super::super::{AisMessage, Motion};
    use super::*;
    use crate::units::{Degrees, Knots};

    fn bits(fragments: &[(&str, u8)]) -> Bits {
        let mut b = Bits::default();
        for (p, fill) in fragments {
            b.extend(&Bits::from_armour(p.as_bytes(), *fill).unwrap());
        }
        b
    }

    /// gpsd ais_unpack_sixbit.log and its .chk.
    #[test]
    fn type_5_from_gpsd() {
        let b =
            bits(&[("53aDpaT000010;CKKB0h4Q8TpLDr222222222216<P:656rd07Tai0CKk5hD", 0), ("Q1C`8888880", 2)]);
        match AisMessage::decode(&b).unwrap() {
            AisMessage::StaticVoyage(s) => {
                assert_eq!((s.mmsi, s.imo, s.ship_type), (244_660_390, None, Some(70)));
                assert_eq!((s.call_sign.as_deref(), s.name.as_deref()), (Some("PB4664"), Some("LAHRINGEN")));
                let d = s.dimensions.unwrap();
                assert_eq!((d.to_bow, d.to_stern, d.to_port, d.to_starboard), (100, 10, 6, 5));
                assert_eq!((s.draught, s.destination.as_deref()), (Some(3.0), Some("R'DAM/LWARDEN")));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn type_19_and_24_from_gpsd() {
        match AisMessage::decode(&bits(&[("C6:W26h00:9RAr4THs4cTRv0jbhBL@bOSQWii0000000S4862S0P", 0)]))
            .unwrap()
        {
            AisMessage::ClassBExtended(p, s) => {
                assert_eq!(
                    (p.mmsi, p.motion.heading, p.motion.cog),
                    (413_778_459, Some(Degrees(69.0)), Some(Degrees(69.7)))
                );
                assert_eq!((s.name.as_deref(), s.ship_type), (Some("YUXINHUO10388"), Some(70)));
                assert_eq!(s.dimensions.map(|d| (d.length(), d.beam())), Some((78.0, 11.0)));
            }
            other => panic!("{other:?}"),
        }
        match AisMessage::decode(&bits(&[("H39sGlTU7B=40054;omlo0103314", 0)])).unwrap() {
            AisMessage::StaticB(s) => {
                assert_eq!(
                    (s.mmsi, s.part, s.ship_type, s.call_sign.as_deref()),
                    (211_736_530, Some(1), Some(37), Some("DK7547"))
                );
                assert_eq!(s.dimensions.map(|d| (d.to_bow, d.to_stern)), Some((8, 3)));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn encodings_round_trip() {
        let dims = Some(Dimensions { to_bow: 150, to_stern: 30, to_port: 12, to_starboard: 14 });
        let s = StaticVoyage {
            repeat: 0,
            mmsi: 230_123_456,
            imo: Some(9_321_483),
            call_sign: Some("OJAB2".into()),
            name: Some("NORDIC STAR".into()),
            ship_type: Some(70),
            dimensions: dims,
            draught: Some(8.4),
            destination: Some("HELSINKI".into()),
        };
        let mut b = Bits::default();
        s.encode(&mut b);
        assert_eq!(b.len(), 424);
        assert_eq!(AisMessage::decode(&b), Ok(AisMessage::StaticVoyage(s)));
        for part in [0, 1] {
            let s = StaticB {
                repeat: 0,
                mmsi: 211_736_530,
                part: Some(part),
                name: (part == 0).then(|| "LIBERTAS".into()),
                ship_type: (part == 1).then_some(37),
                call_sign: (part == 1).then(|| "DK7547".into()),
                dimensions: if part == 1 { dims } else { None },
            };
            let mut b = Bits::default();
            s.encode_24(&mut b);
            assert_eq!(b.len(), if part == 0 { 160 } else { 168 });
            assert_eq!(AisMessage::decode(&b), Ok(AisMessage::StaticB(s)));
        }
        let p = ClassBPosition {
            repeat: 0,
            mmsi: 413_778_459,
            motion: Motion {
                sog: Some(Knots(6.1)),
                accuracy: true,
                lon: Some(Degrees(120.18)),
                lat: Some(Degrees(31.9)),
                cog: Some(Degrees(69.7)),
                heading: Some(Degrees(69.0)),
                second: 60,
            },
            carrier_sense: false,
        };
        let st = StaticB {
            repeat: 0,
            mmsi: p.mmsi,
            part: None,
            name: Some("X".into()),
            ship_type: Some(70),
            call_sign: None,
            dimensions: dims,
        };
        let mut b = Bits::default();
        encode_19(&p, &st, &mut b);
        assert_eq!(b.len(), 312);
        assert_eq!(AisMessage::decode(&b), Ok(AisMessage::ClassBExtended(p, st)));
        let mut bad = Bits::default();
        bad.push_uint(24, 6);
        bad.push_uint(0, 32);
        bad.push_uint(2, 2);
        bad.push_uint(0, 160);
        assert_eq!(AisMessage::decode(&bad), Err(PayloadError::Part(2)));
    }
}
