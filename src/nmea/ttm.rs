//! TTM: tracked target message from a radar/ARPA. One target per sentence.
//!
//! Units: field 10 says whether distances and speeds are kilometres (`K`),
//! nautical miles (`N`) or statute miles (`S`). They are converted here, at
//! decode, so [`Ttm`] always holds nautical miles and knots; the unit the
//! wire used is kept in [`Ttm::units`] and encode converts back to it (an
//! empty unit field is read, and written, as nautical miles). Bearing and
//! course keep their T/R reference: relative values need own heading, course
//! and speed to become true, and that is the state layer's business.
//!
//! Forms: 13 fields (NMEA 2.x), 15 (NMEA 3+, UTC and acquisition), and 16 as
//! one real radar sends them (a trailing empty field, OpenCPN Hakefjord log).
//! radar_pi pads fields with spaces (`" 1"`, `" "`); spaces around a value
//! are dropped. Encode writes the 15-field form when the time or the
//! acquisition is known, else the 13-field form.

use super::fields::{FieldCursor, FieldWriter, NumberOrDash, UtcTime};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::{Degrees, Knots, METRES_PER_NM, METRES_PER_STATUTE_MILE, NauticalMiles};

/// True or relative (to own heading) reference of a bearing or course.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AngleReference {
    /// `T`
    True,
    /// `R`: a relative bearing; for TTM's course, the relative motion vector.
    Relative,
}

impl AngleReference {
    pub fn from_letter(c: u8) -> Option<AngleReference> {
        match c {
            b'T' => Some(AngleReference::True),
            b'R' => Some(AngleReference::Relative),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            AngleReference::True => b'T',
            AngleReference::Relative => b'R',
        }
    }
}

/// Distance and speed unit of TTM (field 10) and OSD (field 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DistanceUnit {
    /// `K`: kilometres, km/h.
    Kilometres,
    /// `N`: nautical miles, knots.
    NauticalMiles,
    /// `S`: statute miles, mph.
    StatuteMiles,
}

impl DistanceUnit {
    pub fn from_letter(c: u8) -> Option<DistanceUnit> {
        match c {
            b'K' => Some(DistanceUnit::Kilometres),
            b'N' => Some(DistanceUnit::NauticalMiles),
            b'S' => Some(DistanceUnit::StatuteMiles),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            DistanceUnit::Kilometres => b'K',
            DistanceUnit::NauticalMiles => b'N',
            DistanceUnit::StatuteMiles => b'S',
        }
    }
    fn metres(self) -> f64 {
        match self {
            DistanceUnit::Kilometres => 1000.0,
            DistanceUnit::NauticalMiles => METRES_PER_NM,
            DistanceUnit::StatuteMiles => METRES_PER_STATUTE_MILE,
        }
    }
    /// A distance (or a speed per hour) in this unit, as nautical miles
    /// (knots). Nautical miles pass unchanged, without a rounding step.
    pub fn to_nm(self, v: f64) -> f64 {
        match self {
            DistanceUnit::NauticalMiles => v,
            _ => NauticalMiles::from_metres(v * self.metres()).0,
        }
    }
    /// Nautical miles (knots) into this unit.
    pub fn from_nm(self, nm: f64) -> f64 {
        match self {
            DistanceUnit::NauticalMiles => nm,
            _ => NauticalMiles(nm).metres() / self.metres(),
        }
    }
}

/// `None` unit: nautical miles.
pub(crate) fn to_nm(unit: Option<DistanceUnit>, v: f64) -> f64 {
    unit.map_or(v, |u| u.to_nm(v))
}
pub(crate) fn from_nm(unit: Option<DistanceUnit>, v: f64) -> f64 {
    unit.map_or(v, |u| u.from_nm(v))
}

/// Target status (TTM field 12, TLL field 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetStatus {
    /// `L`: lost (radar_pi also uses it for a target merged with AIS).
    Lost,
    /// `Q`: query, being acquired.
    Query,
    /// `T`: tracking.
    Tracking,
}

impl TargetStatus {
    pub fn from_letter(c: u8) -> Option<TargetStatus> {
        match c {
            b'L' => Some(TargetStatus::Lost),
            b'Q' => Some(TargetStatus::Query),
            b'T' => Some(TargetStatus::Tracking),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            TargetStatus::Lost => b'L',
            TargetStatus::Query => b'Q',
            TargetStatus::Tracking => b'T',
        }
    }
}

/// How the target was acquired (field 15).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Acquisition {
    /// `A`
    Automatic,
    /// `M`
    Manual,
    /// `R`
    Reported,
}

impl Acquisition {
    pub fn from_letter(c: u8) -> Option<Acquisition> {
        match c {
            b'A' => Some(Acquisition::Automatic),
            b'M' => Some(Acquisition::Manual),
            b'R' => Some(Acquisition::Reported),
            _ => None,
        }
    }
    pub fn letter(self) -> u8 {
        match self {
            Acquisition::Automatic => b'A',
            Acquisition::Manual => b'M',
            Acquisition::Reported => b'R',
        }
    }
}

/// Time to CPA (field 9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tcpa {
    /// Minutes; negative when the CPA lies in the past.
    Minutes(f64),
    /// A lone `-`: range increasing, the CPA has passed.
    Passed,
}

/// `$--TTM,xx,x.x,x.x,a,x.x,x.x,a,x.x,x.x,a,c--c,a,a,hhmmss.ss,a*hh`
///
/// ```text
///  1 target number      0-999
///  2 distance           in field 10's unit     (held as nautical miles)
///  3 bearing            degrees                 4 T true / R relative
///  5 speed              field 10's unit per h  (held as knots)
///  6 course             degrees                 7 T true / R relative
///  8 CPA distance       field 10's unit        (held as nautical miles)
///  9 TCPA               minutes, or `-`
/// 10 units              K km, N nm, S statute miles
/// 11 name               text
/// 12 status             L lost, Q query, T tracking
/// 13 reference target   R, else empty
/// 14 UTC of data        hhmmss.ss              (15- and 16-field forms)
/// 15 acquisition        A auto, M manual, R reported
/// 16 (empty)            a real radar's trailing field
/// ```
/// Every field may be empty (Furuno FR-10: "may be blank, yet still valid");
/// whether a target is usable is the state layer's call. Written with 3
/// decimals for distances, 2 for speed and TCPA, 1 for angles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ttm {
    pub target: Option<u16>,
    pub distance: Option<NauticalMiles>,
    pub bearing: Option<Degrees>,
    pub bearing_reference: Option<AngleReference>,
    pub speed: Option<Knots>,
    pub course: Option<Degrees>,
    pub course_reference: Option<AngleReference>,
    pub cpa: Option<NauticalMiles>,
    pub tcpa: Option<Tcpa>,
    /// The unit of the wire (decode) or to write (encode); None = empty field, nm.
    pub units: Option<DistanceUnit>,
    pub name: Option<String>,
    pub status: Option<TargetStatus>,
    /// `R`: a fixed reference target, not to be avoided.
    pub reference: bool,
    pub time: Option<UtcTime>,
    pub acquisition: Option<Acquisition>,
}

impl Ttm {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Ttm, DecodeError> {
        let target = c.uint("target number", 999, "a target number 0-999")?.map(|t| t as u16);
        let distance = c.unsigned("distance")?;
        let bearing = c.angle("bearing")?;
        let bearing_reference = c.letter("bearing reference", AngleReference::from_letter, "T or R")?;
        let speed = c.unsigned("speed")?;
        let course = c.angle("course")?;
        let course_reference = c.letter("course reference", AngleReference::from_letter, "T or R")?;
        let cpa = c.unsigned("CPA distance")?;
        let tcpa = c.number_or_dash("TCPA")?.map(|t| match t {
            NumberOrDash::Number(m) => Tcpa::Minutes(m),
            NumberOrDash::Dash => Tcpa::Passed,
        });
        let units = c.letter("units", DistanceUnit::from_letter, "K, N or S")?;
        let name = c.text("name")?;
        let status = c.letter("status", TargetStatus::from_letter, "L, Q or T")?;
        let reference = c.literal("reference target", b'R', "R or empty")?;
        let time = c.time("UTC of data")?;
        let acquisition = c.letter("acquisition", Acquisition::from_letter, "A, M or R")?;
        c.empty("trailing field")?;
        let nm = |v: Option<f64>| v.map(|v| NauticalMiles(to_nm(units, v)));
        Ok(Ttm {
            target,
            distance: nm(distance),
            bearing,
            bearing_reference,
            speed: speed.map(|v| Knots(to_nm(units, v))),
            course,
            course_reference,
            cpa: nm(cpa),
            tcpa,
            units,
            name,
            status,
            reference,
            time,
            acquisition,
        })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        let u = self.units;
        w.uint("target number", self.target.map(u32::from), 2, 999)?;
        w.unsigned("distance", self.distance.map(|d| from_nm(u, d.0)), 3)?;
        w.angle("bearing", self.bearing)?;
        w.letter(self.bearing_reference.map(AngleReference::letter));
        w.unsigned("speed", self.speed.map(|s| from_nm(u, s.0)), 2)?;
        w.angle("course", self.course)?;
        w.letter(self.course_reference.map(AngleReference::letter));
        w.unsigned("CPA distance", self.cpa.map(|d| from_nm(u, d.0)), 3)?;
        let tcpa = self.tcpa.map(|t| match t {
            Tcpa::Minutes(m) => NumberOrDash::Number(m),
            Tcpa::Passed => NumberOrDash::Dash,
        });
        w.number_or_dash("TCPA", tcpa, 2)?;
        w.letter(u.map(DistanceUnit::letter));
        w.text("name", self.name.as_deref(), 32)?;
        w.letter(self.status.map(TargetStatus::letter));
        w.letter(self.reference.then_some(b'R'));
        if self.time.is_some() || self.acquisition.is_some() {
            w.time(self.time);
            w.letter(self.acquisition.map(Acquisition::letter));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    fn ttm(s: &str) -> Ttm {
        match line(s) {
            Sentence::Ttm(t) => t,
            other => panic!("not TTM: {other:?}"),
        }
    }

    #[test]
    fn all_forms() {
        // 16 fields from a real radar.
        let t = ttm("$RATTM,11,11.4,13.6,T,7.0,20.0,T,0.0,0.0,N,,Q,,154125.82,A,*17");
        assert_eq!(
            (t.target, t.distance, t.status),
            (Some(11), Some(NauticalMiles(11.4)), Some(TargetStatus::Query))
        );
        assert_eq!((t.time, t.acquisition), (UtcTime::new(15, 41, 25, 820), Some(Acquisition::Automatic)));
        // 13 fields, all empty.
        assert_eq!(ttm("$GPTTM,,,,,,,,,,,,,*76"), Ttm::default());
        // radar_pi with spaces and an empty bearing reference.
        let t = ttm("$RATTM, 1,1.033854,237.500000,,5.76,176.3,T, , ,N,ARPA 1,T, *22");
        assert_eq!((t.target, t.bearing, t.bearing_reference), (Some(1), Some(Degrees(237.5)), None));
        assert_eq!((t.cpa, t.tcpa, t.name.as_deref(), t.reference), (None, None, Some("ARPA 1"), false));
    }

    #[test]
    fn units_and_tcpa() {
        let t = ttm("$RATTM,100,1.852,45.0,R,18.52,300.0,R,0.3,-,K,,T,R,235959.50,M*5B");
        assert_eq!(t.target, Some(100));
        assert!((t.distance.unwrap().0 - 1.0).abs() < 1e-12);
        assert!((t.speed.unwrap().0 - 10.0).abs() < 1e-12);
        assert_eq!(
            (t.tcpa, t.reference, t.units),
            (Some(Tcpa::Passed), true, Some(DistanceUnit::Kilometres))
        );
        let back = encode(&Sentence::Ttm(t.clone()), &Talker::new("RA").unwrap()).unwrap();
        assert_eq!(back, "$RATTM,100,1.852,45.0,R,18.52,300.0,R,0.300,-,K,,T,R,235959.50,M*5B\r\n");
        for bad in [
            "$RATTM,x02,1.43,170.5,T,0.16,264.4,T,1.42,36.9,N,,T,,,M*52",
            "$RATTM,02,1.43,170.5,xT,0.16,264.4,T,1.42,36.9,N,,T,,,M*52",
            "$RATTM,02,1.43,170.5,T,0.16,264.4,T,1.42,36.9,xN,,T,,,M*52",
            "$RATTM,02,1.43,170.5,T,0.16,264.4,T,1.42,36.9,N,,T,,x,M*52",
        ] {
            rejected(bad);
        }
    }
}
