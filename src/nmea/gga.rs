//! GGA: GPS fix data (time, position, fix quality). Own ship's position.
//! Decode and encode only; whether a fix is good enough is the state
//! layer's call (quality 0, and 6/7/8 unless allowed, are invalid there).

use super::fields::{FieldCursor, FieldWriter, UtcTime};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::Degrees;

/// GGA quality indicator (field 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FixQuality {
    /// 0: no fix.
    Invalid,
    /// 1: GPS (SPS).
    Gps,
    /// 2: differential GPS.
    Dgps,
    /// 3: PPS.
    Pps,
    /// 4: RTK fixed.
    RtkFixed,
    /// 5: RTK float.
    RtkFloat,
    /// 6: dead reckoning (estimated).
    DeadReckoning,
    /// 7: manual input.
    Manual,
    /// 8: simulator.
    Simulator,
}

impl FixQuality {
    pub fn from_digit(c: u8) -> Option<FixQuality> {
        Some(match c {
            b'0' => FixQuality::Invalid,
            b'1' => FixQuality::Gps,
            b'2' => FixQuality::Dgps,
            b'3' => FixQuality::Pps,
            b'4' => FixQuality::RtkFixed,
            b'5' => FixQuality::RtkFloat,
            b'6' => FixQuality::DeadReckoning,
            b'7' => FixQuality::Manual,
            b'8' => FixQuality::Simulator,
            _ => return None,
        })
    }
    pub fn digit(self) -> u8 {
        match self {
            FixQuality::Invalid => b'0',
            FixQuality::Gps => b'1',
            FixQuality::Dgps => b'2',
            FixQuality::Pps => b'3',
            FixQuality::RtkFixed => b'4',
            FixQuality::RtkFloat => b'5',
            FixQuality::DeadReckoning => b'6',
            FixQuality::Manual => b'7',
            FixQuality::Simulator => b'8',
        }
    }
}

/// `$--GGA,hhmmss.ss,llll.ll,a,yyyyy.yy,a,x,xx,x.x,x.x,M,x.x,M,x.x,xxxx*hh`
///
/// ```text
///  1 UTC time            hhmmss(.ss)
///  2 latitude            ddmm.mmmm     3 N/S
///  4 longitude           dddmm.mmmm    5 E/W
///  6 quality             0-8 (FixQuality)
///  7 satellites in use   xx
///  8 HDOP                x.x
///  9 altitude MSL        x.x metres   10 M
/// 11 geoid separation    x.x metres   12 M
/// 13 DGPS age            x.x seconds
/// 14 DGPS station        0000-1023
/// ```
/// 14 fields; 13 are accepted without the DGPS station, as the Saab R4 in
/// gpsd's saab-r4.log sends them. A Raytheon RN300 15th field is refused, as
/// marnav does.
/// Written: lat/lon with 4 decimals of minutes, metres and HDOP with 1
/// decimal, the unit letters only beside a value.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Gga {
    pub time: Option<UtcTime>,
    /// North positive.
    pub latitude: Option<Degrees>,
    /// East positive.
    pub longitude: Option<Degrees>,
    pub quality: Option<FixQuality>,
    pub satellites: Option<u32>,
    pub hdop: Option<f64>,
    pub altitude_m: Option<f64>,
    pub geoid_separation_m: Option<f64>,
    pub dgps_age_s: Option<f64>,
    pub dgps_station: Option<u32>,
}

impl Gga {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Gga, DecodeError> {
        let time = c.time("UTC time")?;
        let latitude = c.lat("latitude")?;
        let longitude = c.lon("longitude")?;
        let quality = c.letter("quality", FixQuality::from_digit, "a quality 0-8")?;
        let satellites = c.uint("satellites", 99, "a count 0-99")?;
        let hdop = c.unsigned("HDOP")?;
        let altitude_m = c.f64("altitude")?;
        c.literal("altitude unit", b'M', "M")?;
        let geoid_separation_m = c.f64("geoid separation")?;
        c.literal("geoid separation unit", b'M', "M")?;
        let dgps_age_s = c.unsigned("DGPS age")?;
        let dgps_station = c.uint("DGPS station", 1023, "a station 0000-1023")?;
        Ok(Gga {
            time,
            latitude,
            longitude,
            quality,
            satellites,
            hdop,
            altitude_m,
            geoid_separation_m,
            dgps_age_s,
            dgps_station,
        })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.time(self.time);
        w.lat("latitude", self.latitude)?;
        w.lon("longitude", self.longitude)?;
        w.letter(self.quality.map(FixQuality::digit));
        w.uint("satellites", self.satellites, 2, 99)?;
        w.unsigned("HDOP", self.hdop, 1)?;
        w.f64("altitude", self.altitude_m, 1)?;
        w.letter(self.altitude_m.map(|_| b'M'));
        w.f64("geoid separation", self.geoid_separation_m, 1)?;
        w.letter(self.geoid_separation_m.map(|_| b'M'));
        w.unsigned("DGPS age", self.dgps_age_s, 1)?;
        w.uint("DGPS station", self.dgps_station, 4, 1023)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn decodes_a_fix() {
        let Sentence::Gga(g) = line("$GNGGA,203415.000,6325.6138,N,01021.4290,E,1,8,2.42,72.5,M,41.5,M,,*7C")
        else {
            panic!("not GGA")
        };
        assert_eq!(g.time, UtcTime::new(20, 34, 15, 0));
        assert!((g.latitude.unwrap().0 - (63.0 + 25.6138 / 60.0)).abs() < 1e-12);
        assert!((g.longitude.unwrap().0 - (10.0 + 21.4290 / 60.0)).abs() < 1e-12);
        assert_eq!((g.quality, g.satellites, g.hdop), (Some(FixQuality::Gps), Some(8), Some(2.42)));
        assert_eq!(
            (g.altitude_m, g.geoid_separation_m, g.dgps_age_s, g.dgps_station),
            (Some(72.5), Some(41.5), None, None)
        );
    }

    #[test]
    fn empty_and_invalid() {
        let Sentence::Gga(g) = line("$GPGGA,,,,,,0,,,,M,,M,,*66") else { panic!("not GGA") };
        assert_eq!(g, Gga { quality: Some(FixQuality::Invalid), ..Gga::default() });
        for bad in [
            "$GPGGA,034225.077,3356.4650,S,15124.5567,E,12,03,9.7,-25.0,M,21.0,M,,0000*63",
            "$GPGGA,034225.077,A,S,15124.5567,E,1,03,9.7,-25.0,M,21.0,M,,0000*3A",
        ] {
            rejected(bad);
        }
    }

    #[test]
    fn encodes_like_marnav() {
        let gp = Talker::new("GP").unwrap();
        let g = Gga { latitude: Some(Degrees(-12.345)), ..Gga::default() };
        assert_eq!(encode(&Sentence::Gga(g), &gp).unwrap(), "$GPGGA,,1220.7000,S,,,,,,,,,,,*2D\r\n");
        let g = Gga { time: UtcTime::new(12, 34, 56, 0), ..Gga::default() };
        assert_eq!(encode(&Sentence::Gga(g), &gp).unwrap(), "$GPGGA,123456,,,,,,,,,,,,,*51\r\n");
    }
}
