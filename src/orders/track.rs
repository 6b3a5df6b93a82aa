//! The track sentences (APB, RMB, XTE): what waypoint, bearing and
//! cross-track error mean for an autopilot that steers by them.
//!
//! - **While a manoeuvre is in force** the leg starts at own ship and runs
//!   [`LOOKAHEAD_M`] along the heading to steer to the waypoint `AVOID`:
//!   the cross-track error is 0 and the bearing to the waypoint is the
//!   heading to steer. pypilot steers APB's field 13 plus `xte.gain`
//!   (default 300 degrees per nautical mile) times the cross-track error of
//!   fields 3 and 4, capped at 0.15 nm, and only with `T` in field 14, in
//!   its `nav` mode (github.com/pypilot/pypilot: `pypilot/nmea.py`,
//!   `parse_nmea_apb`; `pypilot/sensors.py`, class `APB`); a pilot in
//!   track mode steers the error to zero: an error measured from the
//!   course line now would pull the ship back across the target's domain.
//! - **After it** (and whenever a course line is remembered) the leg is
//!   the course line the manoeuvre left: through own ship's position when
//!   the manoeuvre started, along the reference course. The waypoint
//!   `TRACK` lies on the line [`LOOKAHEAD_M`] ahead of own ship's foot on
//!   it, the cross-track error is own ship's offset from it, the heading to
//!   steer the line's course: a pilot in track mode (or pypilot's
//!   correction) brings the ship back onto the original course line.
//! - **NMEA 2000 gateways** (Yacht Devices YDNG-03, Actisense NGW-1) turn
//!   APB, RMB and XTE into PGNs 129283 (cross-track error) and 129284
//!   (navigation data) that Raymarine, B&G, Garmin and Simrad pilots follow
//!   in track mode (YDNG-03 user manual, YDNG03-003, Appendix D and section
//!   IX "Autopilot Control and Settings"): the same leg serves them.
//! - The line is forgotten once own ship is back on it ([`ON_LINE_M`]) or
//!   the watch has taken another course ([`NEW_COURSE`]) while no
//!   manoeuvre is in force; without a line the leg runs from own ship
//!   along the course held.

use crate::geo::{LocalFrame, Vec2};
use crate::nmea::{Apb, Bearing, FaaMode, Rmb, Validity, Xte, xte::split_xte};
use crate::state::{OwnState, World};
use crate::units::{Degrees, Knots, NauticalMiles, wrap_course, wrap_pi};

/// How far ahead the waypoint lies, metres (1 nm: far enough that its
/// bearing changes slowly, near enough that a plotter shows it on screen).
pub const LOOKAHEAD_M: f64 = 1852.0;
/// Own ship within this of the course line is back on it, metres (the
/// 0.01 nm a cross-track display resolves).
pub const ON_LINE_M: f64 = 18.52;
/// A course held this far (rad) from the line's, with no manoeuvre in
/// force, is the watch's new course: the line is dropped (5 deg).
pub const NEW_COURSE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// The waypoint identifiers (at most 8 characters, APB's field 10).
pub const WAYPOINT_AVOID: &str = "AVOID";
pub const WAYPOINT_TRACK: &str = "TRACK";
pub const WAYPOINT_ORIGIN: &str = "START";

/// A line in the local plane: a point and a course (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CourseLine {
    pub origin: Vec2,
    pub course: f64,
}

impl CourseLine {
    /// Signed offset of `p` from the line, metres: positive to starboard.
    pub fn offset(&self, p: Vec2) -> f64 {
        // (sin, cos) x (p - o): the cross product, positive to starboard of
        // a heading measured clockwise from north.
        -Vec2::from_heading(self.course).cross(p - self.origin)
    }
    /// How far along the line `p`'s foot lies, metres.
    pub fn along(&self, p: Vec2) -> f64 {
        Vec2::from_heading(self.course).dot(p - self.origin)
    }
    pub fn point(&self, along: f64) -> Vec2 {
        self.origin + Vec2::from_heading(self.course) * along
    }
}

/// One cycle's leg for the track sentences.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    pub waypoint: &'static str,
    /// Radians true.
    pub heading_to_steer: f64,
    /// The leg's own course, origin to waypoint, radians true.
    pub course: f64,
    /// Bearing from own ship to the waypoint, radians true.
    pub bearing: f64,
    /// Metres, positive: own ship to starboard of the leg.
    pub cross_track: f64,
    pub waypoint_pos: Vec2,
    pub range: f64,
    /// Speed toward the waypoint, m/s.
    pub closing: f64,
}

/// The course line remembered across cycles.
#[derive(Debug, Clone, Default)]
pub struct Track {
    line: Option<CourseLine>,
}

impl Track {
    pub fn line(&self) -> Option<CourseLine> {
        self.line
    }

    /// This cycle's leg. `manoeuvre`: Some(own ship's offset from where
    /// the plan started, metres) while a manoeuvre is under way; `heading`
    /// the heading to steer, `reference` the course the plan returns to.
    pub fn leg(&mut self, own: &OwnState, manoeuvre: Option<Vec2>, heading: f64, reference: f64) -> Leg {
        if let Some(flown) = manoeuvre {
            if self.line.is_none_or(|l| wrap_pi(l.course - reference).abs() > 1e-9) {
                self.line = Some(CourseLine { origin: own.pos - flown, course: reference });
            }
            let wp = own.pos + Vec2::from_heading(heading) * LOOKAHEAD_M;
            return Leg {
                waypoint: WAYPOINT_AVOID,
                heading_to_steer: heading,
                course: heading,
                bearing: heading,
                cross_track: 0.0,
                waypoint_pos: wp,
                range: LOOKAHEAD_M,
                closing: own.speed * (own.heading - heading).cos(),
            };
        }
        if let Some(l) = self.line {
            let off = l.offset(own.pos);
            if off.abs() < ON_LINE_M || wrap_pi(l.course - heading).abs() > NEW_COURSE {
                self.line = None;
            }
        }
        let line = self.line.unwrap_or(CourseLine { origin: own.pos, course: heading });
        let wp = line.point(line.along(own.pos) + LOOKAHEAD_M);
        let to = wp - own.pos;
        let bearing = to.bearing();
        Leg {
            waypoint: WAYPOINT_TRACK,
            heading_to_steer: line.course,
            course: line.course,
            bearing,
            cross_track: line.offset(own.pos),
            waypoint_pos: wp,
            range: to.norm(),
            closing: own.speed * (own.heading - bearing).cos(),
        }
    }
}

fn degrees(rad: f64, variation: Option<f64>) -> Bearing {
    match variation {
        Some(v) => Bearing { degrees: Degrees::course_from_radians(wrap_course(rad - v)), magnetic: true },
        None => Bearing::true_(Degrees::course_from_radians(rad)),
    }
}

/// The leg as APB. `magnetic`: the variation (radians, east positive) when
/// the receiver wants magnetic bearings and it is known.
pub fn apb(leg: &Leg, magnetic: Option<f64>) -> Apb {
    let (xte, steer) = split_xte(NauticalMiles::from_metres(leg.cross_track));
    Apb {
        status: Some(Validity::Valid),
        cycle_lock: Some(Validity::Valid),
        xte: Some(xte),
        steer: Some(steer),
        arrived: Some(false),
        perpendicular_passed: Some(false),
        bearing_origin_to_destination: Some(degrees(leg.course, magnetic)),
        destination: leg.waypoint.to_string(),
        bearing_to_destination: Some(degrees(leg.bearing, magnetic)),
        heading_to_steer: Some(degrees(leg.heading_to_steer, magnetic)),
        mode: Some(FaaMode::Autonomous),
    }
}

/// The leg as RMB (true bearing); the waypoint's position needs the plane's
/// frame.
pub fn rmb(leg: &Leg, frame: Option<&LocalFrame>) -> Rmb {
    let (xte, steer) = split_xte(NauticalMiles::from_metres(leg.cross_track));
    let at = frame.map(|f| f.to_latlon(leg.waypoint_pos));
    Rmb {
        status: Some(Validity::Valid),
        xte: Some(xte),
        steer: Some(steer),
        origin: WAYPOINT_ORIGIN.to_string(),
        destination: leg.waypoint.to_string(),
        lat: at.map(|p| Degrees(p.lat_deg)),
        lon: at.map(|p| Degrees(p.lon_deg)),
        range: Some(NauticalMiles::from_metres(leg.range)),
        bearing: Some(Degrees::course_from_radians(leg.bearing)),
        closing: Some(Knots::from_mps(leg.closing)),
        arrived: Some(false),
        mode: Some(FaaMode::Autonomous),
    }
}

pub fn xte(leg: &Leg) -> Xte {
    let (m, steer) = split_xte(NauticalMiles::from_metres(leg.cross_track));
    Xte {
        status: Some(Validity::Valid),
        cycle_lock: Some(Validity::Valid),
        magnitude: Some(m),
        steer: Some(steer),
        mode: Some(FaaMode::Autonomous),
    }
}

/// The order withdrawn, in APB's terms: status V (Signal K and the NMEA
/// 2000 gateways drop the sentence). pypilot reads field 13 whatever the
/// status (`parse_nmea_apb` reads no status field), so it carries own
/// heading when known: pypilot holds the heading it is on rather than the
/// last order; with no heading known the field is empty and pypilot, which
/// cannot parse it, keeps its last command.
pub fn apb_withdrawn(world: &World) -> Apb {
    let own = world.own.heading.fresh().map(|h| Bearing::true_(Degrees::course_from_radians(h)));
    Apb {
        status: Some(Validity::Invalid),
        cycle_lock: Some(Validity::Invalid),
        xte: Some(NauticalMiles(0.0)),
        steer: Some(crate::nmea::SteerDirection::Right),
        arrived: Some(false),
        perpendicular_passed: Some(false),
        bearing_origin_to_destination: None,
        destination: String::new(),
        bearing_to_destination: None,
        heading_to_steer: own,
        mode: Some(FaaMode::NotValid),
    }
}

pub fn rmb_withdrawn() -> Rmb {
    Rmb { status: Some(Validity::Invalid), mode: Some(FaaMode::NotValid), ..Rmb::default() }
}

pub fn xte_withdrawn() -> Xte {
    Xte {
        status: Some(Validity::Invalid),
        cycle_lock: Some(Validity::Invalid),
        mode: Some(FaaMode::NotValid),
        ..Xte::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::LatLon;

    fn own(east: f64, north: f64, heading: f64) -> OwnState {
        OwnState {
            pos: Vec2::new(east, north),
            latlon: LatLon { lat_deg: 0.0, lon_deg: 0.0 },
            heading,
            rate: 0.0,
            speed: 5.0,
        }
    }

    /// A manoeuvre to starboard off a course of 000 and back: while it is
    /// under way the leg is the heading to steer with no cross-track error;
    /// after it the cross-track error is the offset from the line the
    /// manoeuvre left, to starboard, steer left, the heading the line's.
    #[test]
    fn the_line_the_manoeuvre_left_is_the_track_afterwards() {
        let mut t = Track::default();
        let alter = 35f64.to_radians();
        let leg = t.leg(&own(0.0, 100.0, 0.0), Some(Vec2::new(0.0, 100.0)), alter, 0.0);
        assert_eq!((leg.waypoint, leg.cross_track), (WAYPOINT_AVOID, 0.0));
        assert!((leg.bearing - alter).abs() < 1e-12);
        assert_eq!(t.line(), Some(CourseLine { origin: Vec2::ZERO, course: 0.0 }));
        // Later in the same manoeuvre (a replan from further on): the line stays.
        t.leg(&own(300.0, 900.0, alter), Some(Vec2::new(10.0, 10.0)), alter, 0.0);
        assert_eq!(t.line().map(|l| l.origin), Some(Vec2::ZERO));
        // Done, 600 m to starboard of the line, on the course again.
        let leg = t.leg(&own(600.0, 3000.0, 0.0), None, 0.0, 0.0);
        assert_eq!(leg.waypoint, WAYPOINT_TRACK);
        assert!((leg.cross_track - 600.0).abs() < 1e-9, "{leg:?}");
        assert!(leg.bearing > std::f64::consts::PI, "the waypoint lies to port: {leg:?}");
        assert!(
            (leg.waypoint_pos.east).abs() < 1e-9
                && (leg.waypoint_pos.north - 3000.0 - LOOKAHEAD_M).abs() < 1e-9
        );
        let a = apb(&leg, None);
        assert_eq!(a.steer, Some(crate::nmea::SteerDirection::Left));
        assert!((a.xte.unwrap().0 - 600.0 / 1852.0).abs() < 1e-12);
        assert_eq!(a.heading_to_steer, Some(Bearing::true_(Degrees(0.0))));
        // Back on the line: forgotten, the leg runs from own ship.
        let leg = t.leg(&own(10.0, 5000.0, 0.0), None, 0.0, 0.0);
        assert!(t.line().is_none() && leg.cross_track == 0.0, "{leg:?}");
    }

    #[test]
    fn a_new_course_of_the_watch_drops_the_line() {
        let mut t = Track::default();
        t.leg(&own(0.0, 0.0, 0.0), Some(Vec2::ZERO), 0.5, 0.0);
        t.leg(&own(500.0, 800.0, 0.0), None, 0.0, 0.0);
        assert!(t.line().is_some());
        t.leg(&own(500.0, 900.0, 1.0), None, 1.0, 1.0);
        assert!(t.line().is_none());
    }

    #[test]
    fn magnetic_bearings_take_the_variation() {
        let mut t = Track::default();
        let leg = t.leg(&own(0.0, 0.0, 0.1), None, 0.1, 0.1);
        let a = apb(&leg, Some(3f64.to_radians()));
        let h = a.heading_to_steer.unwrap();
        assert!(h.magnetic && (h.degrees.0 - (0.1f64.to_degrees() - 3.0)).abs() < 1e-9, "{h:?}");
    }
}
