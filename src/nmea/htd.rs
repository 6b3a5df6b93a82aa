//! HTD: heading/track control data, the autopilot's report of what it is
//! doing: HTC's 13 fields plus limit statuses and the vessel heading. Read as
//! feedback on our rudder order.

use super::fields::{FieldCursor, FieldWriter};
use super::htc::HeadingControl;
use super::{DecodeError, DecodeOptions, EncodeError, Validity};
use crate::units::Degrees;

/// `$--HTD,A,x.x,a,a,a,x.x,x.x,x.x,x.x,x.x,x.x,x.x,a,A,A,A,x.x*hh`
///
/// Fields 1-13 as in [`HeadingControl`], then
/// ```text
/// 14 rudder status        A within limits, V limit reached
/// 15 off-heading status   A / V
/// 16 off-track status     A / V
/// 17 vessel heading       degrees
/// 18 (empty)              marine-api's vector has a trailing empty field
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Htd {
    pub control: HeadingControl,
    pub rudder_status: Option<Validity>,
    pub off_heading_status: Option<Validity>,
    pub off_track_status: Option<Validity>,
    pub heading: Option<Degrees>,
}

impl Htd {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Htd, DecodeError> {
        let control = HeadingControl::decode(c)?;
        let rudder_status = c.letter("rudder status", Validity::from_letter, "A or V")?;
        let off_heading_status = c.letter("off-heading status", Validity::from_letter, "A or V")?;
        let off_track_status = c.letter("off-track status", Validity::from_letter, "A or V")?;
        let heading = c.angle("vessel heading")?;
        c.empty("trailing field")?;
        Ok(Htd { control, rudder_status, off_heading_status, off_track_status, heading })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        self.control.encode(w)?;
        w.letter(self.rudder_status.map(Validity::letter));
        w.letter(self.off_heading_status.map(Validity::letter));
        w.letter(self.off_track_status.map(Validity::letter));
        w.angle("vessel heading", self.heading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::htc::{HeadingReference, RudderDirection, SteeringMode};
    use crate::nmea::{Sentence, tests_support::line};

    #[test]
    fn decodes_marine_api_vector() {
        let Sentence::Htd(h) = line("$AGHTD,V,0.1,R,M,,15.0,15.0,,,,,,T,A,A,A,90.3,*39") else {
            panic!("not HTD")
        };
        assert_eq!(h.control.override_active, Some(false));
        assert_eq!(h.control.rudder_angle, Some(Degrees(0.1)));
        assert_eq!(h.control.rudder_direction, Some(RudderDirection::Starboard));
        assert_eq!(h.control.steering_mode, Some(SteeringMode::Manual));
        assert_eq!((h.control.turn_mode, h.control.rudder_limit), (None, Some(Degrees(15.0))));
        assert_eq!(h.control.heading_reference, Some(HeadingReference::True));
        assert_eq!((h.rudder_status, h.heading), (Some(Validity::Valid), Some(Degrees(90.3))));
    }
}
