//! Units at the edges, converted in one place.
//!
//! Inside pontus every quantity is SI: metres, seconds, radians, metres per
//! second, radians per second. Knots, nautical miles, degrees and degrees per
//! minute exist only where a file or a sentence is read or written, and they
//! are turned into SI by the functions here and nowhere else. The newtypes
//! carry an edge unit across an API so it cannot be mistaken for an SI value.

use std::f64::consts::{PI, TAU};

/// Metres in one international nautical mile.
pub const METRES_PER_NM: f64 = 1852.0;
/// Metres per second in one knot.
pub const MPS_PER_KNOT: f64 = 1852.0 / 3600.0;
/// Metres in one statute mile (TTM unit `S`).
pub const METRES_PER_STATUTE_MILE: f64 = 1609.344;
/// Radians in one degree, for the planners' guess lists written in degrees.
pub const RAD_PER_DEG: f64 = PI / 180.0;

/// A distance in nautical miles, as files and sentences give it.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct NauticalMiles(pub f64);
/// A speed in knots, as files and sentences give it.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Knots(pub f64);
/// An angle in degrees (a course, a heading, a bearing or a rudder angle).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Degrees(pub f64);
/// A speed in kilometres per hour (VHW field 7, TTM unit `K`).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct KmPerHour(pub f64);
/// A rate of turn in degrees per minute, the unit of NMEA ROT.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct DegPerMin(pub f64);
/// A rate of turn in degrees per second, the unit of plan files.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct DegPerSec(pub f64);

impl NauticalMiles {
    pub fn metres(self) -> f64 {
        self.0 * METRES_PER_NM
    }
    pub fn from_metres(m: f64) -> Self {
        NauticalMiles(m / METRES_PER_NM)
    }
}

impl Knots {
    pub fn mps(self) -> f64 {
        self.0 * MPS_PER_KNOT
    }
    pub fn from_mps(v: f64) -> Self {
        Knots(v / MPS_PER_KNOT)
    }
}

impl KmPerHour {
    pub fn mps(self) -> f64 {
        self.0 / 3.6
    }
    pub fn from_mps(v: f64) -> Self {
        KmPerHour(v * 3.6)
    }
}

impl Degrees {
    pub fn radians(self) -> f64 {
        self.0.to_radians()
    }
    pub fn from_radians(r: f64) -> Self {
        Degrees(r.to_degrees())
    }
    /// A course or heading as NMEA and plan files write it: in [0, 360).
    pub fn course_from_radians(r: f64) -> Self {
        let d = wrap_course(r).to_degrees();
        // Rounding can carry 359.99999 to 360.0 when printed; keep it below.
        Degrees(if d >= 360.0 { 0.0 } else { d })
    }
}

impl DegPerMin {
    pub fn rad_per_s(self) -> f64 {
        (self.0 / 60.0).to_radians()
    }
    pub fn from_rad_per_s(r: f64) -> Self {
        DegPerMin(r.to_degrees() * 60.0)
    }
}

impl DegPerSec {
    pub fn rad_per_s(self) -> f64 {
        self.0.to_radians()
    }
    pub fn from_rad_per_s(r: f64) -> Self {
        DegPerSec(r.to_degrees())
    }
}

/// An angle wrapped into (-pi, pi]: the signed difference of two headings.
pub fn wrap_pi(a: f64) -> f64 {
    let mut x = a.rem_euclid(TAU);
    if x > PI {
        x -= TAU;
    }
    x
}

/// An angle wrapped into [0, 2 pi): a course.
pub fn wrap_course(a: f64) -> f64 {
    let x = a.rem_euclid(TAU);
    if x >= TAU { 0.0 } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_trip() {
        assert!((NauticalMiles(1.0).metres() - 1852.0).abs() < 1e-12);
        assert!((Knots(20.0).mps() - 10.288_888_888).abs() < 1e-6);
        assert!((DegPerMin(60.0).rad_per_s() - 1f64.to_radians()).abs() < 1e-15);
        assert!((Knots::from_mps(Knots(13.0).mps()).0 - 13.0).abs() < 1e-12);
    }

    #[test]
    fn wrapping() {
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert!((wrap_course(-0.5) - (TAU - 0.5)).abs() < 1e-12);
        assert_eq!(Degrees::course_from_radians(-1e-18).0, 0.0);
    }
}
