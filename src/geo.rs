//! The local plane and the geometry of two ships in it.
//!
//! Positions live in a local east/north plane in metres (`Vec2`), projected
//! from latitude and longitude around an origin (`LocalFrame`). Headings and
//! courses are radians clockwise from true north, so the unit vector of a
//! heading is `(sin psi, cos psi)`. CPA and TCPA are computed here, once, for
//! every user: state, planners, orders and the simulator. Knows no NMEA.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A vector in the local plane: `east` (x) and `north` (y), metres or m/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec2 {
    pub east: f64,
    pub north: f64,
}

impl Vec2 {
    pub const ZERO: Vec2 = Vec2 { east: 0.0, north: 0.0 };

    pub const fn new(east: f64, north: f64) -> Self {
        Vec2 { east, north }
    }
    /// The unit vector of a heading (radians clockwise from north).
    pub fn from_heading(psi: f64) -> Self {
        let (s, c) = psi.sin_cos();
        Vec2 { east: s, north: c }
    }
    /// A velocity of `speed` along heading `psi`.
    pub fn velocity(speed: f64, psi: f64) -> Self {
        Vec2::from_heading(psi) * speed
    }
    pub fn dot(self, o: Vec2) -> f64 {
        self.east * o.east + self.north * o.north
    }
    /// The z component of the cross product `self x o` in (east, north).
    pub fn cross(self, o: Vec2) -> f64 {
        self.east * o.north - self.north * o.east
    }
    pub fn norm(self) -> f64 {
        // Not `hypot`: its overflow care costs several times a square root,
        // and distances on the local plane are far from overflow.
        self.norm2().sqrt()
    }
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// The bearing of this vector, radians clockwise from north in [0, 2 pi).
    pub fn bearing(self) -> f64 {
        crate::units::wrap_course(self.east.atan2(self.north))
    }
    pub fn is_finite(self) -> bool {
        self.east.is_finite() && self.north.is_finite()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.east + o.east, self.north + o.north)
    }
}
impl AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.east += o.east;
        self.north += o.north;
    }
}
impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.east - o.east, self.north - o.north)
    }
}
impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.east * k, self.north * k)
    }
}
impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.east, -self.north)
    }
}

/// Latitude and longitude in degrees, WGS84 (north and east positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLon {
    pub lat_deg: f64,
    pub lon_deg: f64,
}

/// An equirectangular projection around an origin: exact enough within the
/// 20 nm a collision-avoidance picture spans (error below 0.1 % there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: LatLon,
    metres_per_deg_lat: f64,
    metres_per_deg_lon: f64,
}

impl LocalFrame {
    /// Mean Earth radius used by the projection, metres.
    const EARTH_RADIUS_M: f64 = 6_371_008.8;

    pub fn new(origin: LatLon) -> Self {
        let m_per_deg = Self::EARTH_RADIUS_M * std::f64::consts::PI / 180.0;
        LocalFrame {
            origin,
            metres_per_deg_lat: m_per_deg,
            metres_per_deg_lon: m_per_deg * origin.lat_deg.to_radians().cos(),
        }
    }
    pub fn origin(&self) -> LatLon {
        self.origin
    }
    pub fn to_local(&self, p: LatLon) -> Vec2 {
        let mut dlon = p.lon_deg - self.origin.lon_deg;
        // Across the antimeridian the short way round is meant.
        if dlon > 180.0 {
            dlon -= 360.0;
        } else if dlon < -180.0 {
            dlon += 360.0;
        }
        Vec2::new(dlon * self.metres_per_deg_lon, (p.lat_deg - self.origin.lat_deg) * self.metres_per_deg_lat)
    }
    pub fn to_latlon(&self, v: Vec2) -> LatLon {
        let mut lon = self.origin.lon_deg + v.east / self.metres_per_deg_lon;
        if lon > 180.0 {
            lon -= 360.0;
        } else if lon <= -180.0 {
            lon += 360.0;
        }
        LatLon { lat_deg: self.origin.lat_deg + v.north / self.metres_per_deg_lat, lon_deg: lon }
    }
}

/// Closest point of approach of two ships on straight courses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cpa {
    /// Distance at the closest approach, metres.
    pub distance: f64,
    /// Time from now to the closest approach, seconds; negative once past it.
    pub tcpa: f64,
}

/// CPA and TCPA of a target relative to own ship: `rel_pos` is the target's
/// position minus own position, `rel_vel` the target's velocity minus own.
/// With no relative motion the distance never changes and TCPA is 0.
pub fn cpa(rel_pos: Vec2, rel_vel: Vec2) -> Cpa {
    let v2 = rel_vel.norm2();
    if v2 < 1e-12 {
        return Cpa { distance: rel_pos.norm(), tcpa: 0.0 };
    }
    let tcpa = -rel_pos.dot(rel_vel) / v2;
    Cpa { distance: (rel_pos + rel_vel * tcpa).norm(), tcpa }
}

/// The distance between the axis-aligned box `lo`..`hi` and the box of the
/// segment `a`-`b` (zero where they overlap): a lower bound on how close
/// anything in the one comes to anything on the other, for culling.
pub fn box_gap(lo: Vec2, hi: Vec2, a: Vec2, b: Vec2) -> f64 {
    let gap_e = (a.east.min(b.east) - hi.east).max(lo.east - a.east.max(b.east)).max(0.0);
    let gap_n = (a.north.min(b.north) - hi.north).max(lo.north - a.north.max(b.north)).max(0.0);
    (gap_e * gap_e + gap_n * gap_n).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{Knots, NauticalMiles};

    #[test]
    fn heading_vectors_follow_the_compass() {
        let e = Vec2::from_heading(std::f64::consts::FRAC_PI_2);
        assert!((e.east - 1.0).abs() < 1e-12 && e.north.abs() < 1e-12);
        assert!((Vec2::new(-1.0, 0.0).bearing().to_degrees() - 270.0).abs() < 1e-9);
    }

    #[test]
    fn projection_round_trips_and_scales() {
        let f = LocalFrame::new(LatLon { lat_deg: 55.5, lon_deg: 11.0 });
        let p = LatLon { lat_deg: 55.6, lon_deg: 11.1 };
        let v = f.to_local(p);
        let back = f.to_latlon(v);
        assert!((back.lat_deg - p.lat_deg).abs() < 1e-12);
        assert!((back.lon_deg - p.lon_deg).abs() < 1e-12);
        // One minute of latitude is very nearly one nautical mile.
        let m = f.to_local(LatLon { lat_deg: 55.5 + 1.0 / 60.0, lon_deg: 11.0 });
        assert!((m.north - 1852.0).abs() < 5.0, "{}", m.north);
    }

    // IMO ARPA performance-standard style geometries (IMO MSC.192(79) test
    // scenarios): own ship 10 kn north, a target placed so its CPA and TCPA
    // are known in closed form.
    #[test]
    fn arpa_geometries() {
        let own_v = Vec2::velocity(Knots(10.0).mps(), 0.0);
        // Scenario 1: head-on, target 8 nm ahead on reciprocal course at 20 kn:
        // CPA 0 after 8 nm / 30 kn = 16 min.
        let tgt_v = Vec2::velocity(Knots(20.0).mps(), std::f64::consts::PI);
        let c = cpa(Vec2::new(0.0, NauticalMiles(8.0).metres()), tgt_v - own_v);
        assert!(c.distance < 1e-6);
        assert!((c.tcpa - 16.0 * 60.0).abs() < 1e-6);
        // Scenario 2: target crossing from starboard at 90 deg relative course,
        // 2 nm east of own track's point 2 nm ahead, same speed: meets after 12 min.
        let tgt_v = Vec2::velocity(Knots(10.0).mps(), 1.5 * std::f64::consts::PI);
        let c = cpa(Vec2::new(NauticalMiles(2.0).metres(), NauticalMiles(2.0).metres()), tgt_v - own_v);
        assert!(c.distance < 1e-6);
        assert!((c.tcpa - 12.0 * 60.0).abs() < 1e-6);
        // Scenario 3: overtaking target 1 nm to starboard, 1 nm ahead, 5 kn
        // north: it falls astern; CPA 1 nm abeam after 1 nm / 5 kn = 12 min.
        let tgt_v = Vec2::velocity(Knots(5.0).mps(), 0.0);
        let c = cpa(Vec2::new(NauticalMiles(1.0).metres(), NauticalMiles(1.0).metres()), tgt_v - own_v);
        assert!((c.distance - 1852.0).abs() < 1e-6);
        assert!((c.tcpa - 12.0 * 60.0).abs() < 1e-6);
        // Scenario 4: target passed, opening: TCPA negative.
        let c = cpa(Vec2::new(0.0, -1000.0), Vec2::new(0.0, -1.0));
        assert!(c.tcpa < 0.0);
        // Same course and speed: distance constant, TCPA 0.
        let c = cpa(Vec2::new(300.0, 400.0), Vec2::ZERO);
        assert!((c.distance - 500.0).abs() < 1e-9 && c.tcpa == 0.0);
    }
}
