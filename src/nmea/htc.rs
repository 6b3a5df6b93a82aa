//! HTC: heading/track control command. pontus's rudder order goes out as HTC
//! in steering mode `R` (rudder control: angle and direction come from an
//! external device) with the rudder limit. The first 13 fields are shared
//! with HTD ([`HeadingControl`]).
//!
//! Rudder sign: the angle is unsigned on the wire with a direction letter;
//! [`HeadingControl::rudder`] gives it signed, negative to port, the RSA
//! convention.

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::{DegPerMin, Degrees, NauticalMiles};

/// HTC/HTD field 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RudderDirection {
    /// `L`: to port.
    Port,
    /// `R`: to starboard.
    Starboard,
}

/// HTC/HTD field 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SteeringMode {
    /// `M` manual.
    Manual,
    /// `S` stand-alone heading control.
    StandAlone,
    /// `H` heading control with an external heading to steer.
    HeadingControl,
    /// `T` track control.
    TrackControl,
    /// `R` rudder control: angle and direction from an external device.
    RudderControl,
}

/// HTC/HTD field 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TurnMode {
    /// `R` radius controlled.
    Radius,
    /// `T` turn-rate controlled.
    Rate,
    /// `N` not controlled.
    NotControlled,
}

/// HTC/HTD field 13.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HeadingReference {
    /// `T`
    True,
    /// `M`
    Magnetic,
}

/// HTC field 14.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HtcStatus {
    /// `R`: a status report (a reply to a query).
    Report,
    /// `C`: a command.
    Command,
}

macro_rules! letters {
    ($ty:ident { $($v:ident = $c:literal),* }) => {
        impl $ty {
            pub fn from_letter(c: u8) -> Option<$ty> {
                match c { $($c => Some($ty::$v),)* _ => None }
            }
            pub fn letter(self) -> u8 {
                match self { $($ty::$v => $c,)* }
            }
        }
    };
}

letters!(RudderDirection { Port = b'L', Starboard = b'R' });
letters!(SteeringMode {
    Manual = b'M',
    StandAlone = b'S',
    HeadingControl = b'H',
    TrackControl = b'T',
    RudderControl = b'R'
});
letters!(TurnMode { Radius = b'R', Rate = b'T', NotControlled = b'N' });
letters!(HeadingReference { True = b'T', Magnetic = b'M' });
letters!(HtcStatus { Report = b'R', Command = b'C' });

fn flag(c: u8) -> Option<bool> {
    match c {
        b'A' => Some(true),
        b'V' => Some(false),
        _ => None,
    }
}

/// Fields 1-13 of HTC and HTD.
///
/// ```text
///  1 override                A in use, V not in use
///  2 commanded rudder angle  degrees, unsigned
///  3 rudder direction        L port, R starboard
///  4 steering mode           M, S, H, T, R
///  5 turn mode               R radius, T rate, N not controlled
///  6 rudder limit            degrees, unsigned
///  7 off-heading limit       degrees, unsigned
///  8 radius of turn          nautical miles
///  9 rate of turn            degrees per minute
/// 10 heading to steer        degrees
/// 11 off-track limit         nautical miles, unsigned
/// 12 track                   degrees
/// 13 heading reference       T true, M magnetic
/// ```
/// Written with one decimal for angles and rates, two for nautical miles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeadingControl {
    /// `A`: the override is in use (the controller behaves as if manual).
    pub override_active: Option<bool>,
    pub rudder_angle: Option<Degrees>,
    pub rudder_direction: Option<RudderDirection>,
    pub steering_mode: Option<SteeringMode>,
    pub turn_mode: Option<TurnMode>,
    pub rudder_limit: Option<Degrees>,
    pub off_heading_limit: Option<Degrees>,
    pub radius_of_turn: Option<NauticalMiles>,
    pub rate_of_turn: Option<DegPerMin>,
    pub heading_to_steer: Option<Degrees>,
    pub off_track_limit: Option<NauticalMiles>,
    pub track: Option<Degrees>,
    pub heading_reference: Option<HeadingReference>,
}

impl HeadingControl {
    /// The commanded rudder, signed: negative to port. None without an angle;
    /// an angle without a direction is taken as given (0 needs none).
    pub fn rudder(&self) -> Option<Degrees> {
        let a = self.rudder_angle?.0;
        Some(Degrees(match self.rudder_direction {
            Some(RudderDirection::Port) => -a,
            _ => a,
        }))
    }

    pub(crate) fn decode(c: &mut FieldCursor<'_>) -> Result<HeadingControl, DecodeError> {
        Ok(HeadingControl {
            override_active: c.letter("override", flag, "A or V")?,
            rudder_angle: c.f64_in("commanded rudder angle", 0.0, 90.0, "degrees 0-90")?.map(Degrees),
            rudder_direction: c.letter("rudder direction", RudderDirection::from_letter, "L or R")?,
            steering_mode: c.letter("steering mode", SteeringMode::from_letter, "M, S, H, T or R")?,
            turn_mode: c.letter("turn mode", TurnMode::from_letter, "R, T or N")?,
            rudder_limit: c.f64_in("rudder limit", 0.0, 90.0, "degrees 0-90")?.map(Degrees),
            off_heading_limit: c.f64_in("off-heading limit", 0.0, 180.0, "degrees 0-180")?.map(Degrees),
            radius_of_turn: c.unsigned("radius of turn")?.map(NauticalMiles),
            rate_of_turn: c.f64("rate of turn")?.map(DegPerMin),
            heading_to_steer: c.angle("heading to steer")?,
            off_track_limit: c.unsigned("off-track limit")?.map(NauticalMiles),
            track: c.angle("track")?,
            heading_reference: c.letter("heading reference", HeadingReference::from_letter, "T or M")?,
        })
    }

    pub(crate) fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.letter(self.override_active.map(|a| if a { b'A' } else { b'V' }));
        w.f64_in("commanded rudder angle", self.rudder_angle.map(|d| d.0), 1, 0.0, 90.0, "0-90 degrees")?;
        w.letter(self.rudder_direction.map(RudderDirection::letter));
        w.letter(self.steering_mode.map(SteeringMode::letter));
        w.letter(self.turn_mode.map(TurnMode::letter));
        w.f64_in("rudder limit", self.rudder_limit.map(|d| d.0), 1, 0.0, 90.0, "0-90 degrees")?;
        w.f64_in("off-heading limit", self.off_heading_limit.map(|d| d.0), 1, 0.0, 180.0, "0-180 degrees")?;
        w.unsigned("radius of turn", self.radius_of_turn.map(|d| d.0), 2)?;
        w.f64("rate of turn", self.rate_of_turn.map(|r| r.0), 1)?;
        w.angle("heading to steer", self.heading_to_steer)?;
        w.unsigned("off-track limit", self.off_track_limit.map(|d| d.0), 2)?;
        w.angle("track", self.track)?;
        w.letter(self.heading_reference.map(HeadingReference::letter));
        Ok(())
    }
}

/// `$--HTC,A,x.x,a,a,a,x.x,x.x,x.x,x.x,x.x,x.x,x.x,a,a*hh`
///
/// Fields 1-13 as in [`HeadingControl`], then
/// ```text
/// 14 sentence status   R report, C command (Furuno RD50; marine-api's
///                      13-field form has none, and is accepted)
/// ```
/// Always written with 14 fields.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Htc {
    pub control: HeadingControl,
    pub status: Option<HtcStatus>,
}

impl Htc {
    /// pontus's rudder order: steering mode R, the rudder signed (negative
    /// to port), the rudder limit, override not in use, a command.
    pub fn rudder_order(rudder: Degrees, limit: Degrees) -> Htc {
        Htc {
            control: HeadingControl {
                override_active: Some(false),
                rudder_angle: Some(Degrees(rudder.0.abs())),
                rudder_direction: Some(if rudder.0 < 0.0 {
                    RudderDirection::Port
                } else {
                    RudderDirection::Starboard
                }),
                steering_mode: Some(SteeringMode::RudderControl),
                rudder_limit: Some(limit),
                heading_reference: Some(HeadingReference::True),
                ..HeadingControl::default()
            },
            status: Some(HtcStatus::Command),
        }
    }

    /// pontus's order outside a manoeuvre: steering mode H, the heading to
    /// steer (true), the rudder limit, a command. The autopilot holds it.
    pub fn heading_order(heading: Degrees, limit: Degrees) -> Htc {
        Htc {
            control: HeadingControl {
                override_active: Some(false),
                steering_mode: Some(SteeringMode::HeadingControl),
                rudder_limit: Some(limit),
                heading_to_steer: Some(heading),
                heading_reference: Some(HeadingReference::True),
                ..HeadingControl::default()
            },
            status: Some(HtcStatus::Command),
        }
    }

    /// pontus's order withdrawn: steering mode S (the controller steers
    /// its own set heading, stand-alone), no rudder and no heading to steer
    /// from pontus, a command. IEC 61162-1 has no status letter in HTC: the
    /// mode is how a heading controller is told the external order is gone.
    pub fn withdrawn(limit: Degrees) -> Htc {
        Htc {
            control: HeadingControl {
                override_active: Some(false),
                steering_mode: Some(SteeringMode::StandAlone),
                rudder_limit: Some(limit),
                heading_reference: Some(HeadingReference::True),
                ..HeadingControl::default()
            },
            status: Some(HtcStatus::Command),
        }
    }

    /// Whether this commands the steering: a steering mode other than
    /// stand-alone (a [`Htc::withdrawn`] order is none), and not a report.
    pub fn is_order(&self) -> bool {
        self.control.steering_mode.is_some_and(|m| m != SteeringMode::StandAlone)
            && self.status != Some(HtcStatus::Report)
    }

    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Htc, DecodeError> {
        let control = HeadingControl::decode(c)?;
        let status = c.letter("sentence status", HtcStatus::from_letter, "R or C")?;
        Ok(Htc { control, status })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        self.control.encode(w)?;
        w.letter(self.status.map(HtcStatus::letter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::{line, rejected};
    use crate::nmea::{Sentence, Talker, encode};

    #[test]
    fn withdrawn_and_reports_are_no_order() {
        assert!(Htc::rudder_order(Degrees(-5.0), Degrees(35.0)).is_order());
        assert!(Htc::heading_order(Degrees(35.0), Degrees(35.0)).is_order());
        assert!(!Htc::withdrawn(Degrees(35.0)).is_order());
        let mut report = Htc::heading_order(Degrees(35.0), Degrees(35.0));
        report.status = Some(HtcStatus::Report);
        assert!(!report.is_order());
        assert!(!Htc::default().is_order());
    }

    #[test]
    fn rudder_order_round_trip() {
        let h = Htc::rudder_order(Degrees(-5.0), Degrees(35.0));
        let s = encode(&Sentence::Htc(h.clone()), &Talker::new("II").unwrap()).unwrap();
        assert!(s.starts_with("$IIHTC,V,5.0,L,R,,35.0,,,,,,,T,C*"), "{s}");
        let Sentence::Htc(back) = line(&s) else { panic!("not HTC") };
        assert_eq!(back, h);
        assert_eq!(back.control.rudder(), Some(Degrees(-5.0)));
        let e = encode(
            &Sentence::Htc(Htc::rudder_order(Degrees(f64::NAN), Degrees(35.0))),
            &Talker::new("II").unwrap(),
        );
        assert!(e.is_err());
        let e = encode(
            &Sentence::Htc(Htc::rudder_order(Degrees(95.0), Degrees(35.0))),
            &Talker::new("II").unwrap(),
        );
        assert!(e.is_err());
    }

    #[test]
    fn thirteen_field_form_and_bad_letters() {
        let Sentence::Htc(h) = line("$AGHTC,V,0.1,R,M,,15.0,15.0,,,,,,T*47") else { panic!("not HTC") };
        assert_eq!((h.control.steering_mode, h.status), (Some(SteeringMode::Manual), None));
        rejected("$AGHTC,V,0.1,X,M,,15.0,15.0,,,,,,T*4D");
    }
}
