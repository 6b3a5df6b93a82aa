//! TLL: target latitude and longitude, a radar target by position (the same
//! target numbers as TTM).

use super::fields::{FieldCursor, FieldWriter, UtcTime};
use super::ttm::TargetStatus;
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::Degrees;

/// `$--TLL,xx,llll.ll,a,yyyyy.yy,a,c--c,hhmmss.ss,a,a*hh`
///
/// ```text
/// 1 target number   0-999
/// 2 latitude        ddmm.mmmm   3 N/S
/// 4 longitude       dddmm.mmmm  5 E/W
/// 6 name            text
/// 7 UTC of data     hhmmss.ss
/// 8 status          L lost, Q query, T tracking
/// 9 reference       R, else empty
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tll {
    pub target: Option<u16>,
    pub latitude: Option<Degrees>,
    pub longitude: Option<Degrees>,
    pub name: Option<String>,
    pub time: Option<UtcTime>,
    pub status: Option<TargetStatus>,
    pub reference: bool,
}

impl Tll {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Tll, DecodeError> {
        let target = c.uint("target number", 999, "a target number 0-999")?.map(|t| t as u16);
        let latitude = c.lat("latitude")?;
        let longitude = c.lon("longitude")?;
        let name = c.text("name")?;
        let time = c.time("UTC of data")?;
        let status = c.letter("status", TargetStatus::from_letter, "L, Q or T")?;
        let reference = c.literal("reference target", b'R', "R or empty")?;
        Ok(Tll { target, latitude, longitude, name, time, status, reference })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.uint("target number", self.target.map(u32::from), 2, 999)?;
        w.lat("latitude", self.latitude)?;
        w.lon("longitude", self.longitude)?;
        w.text("name", self.name.as_deref(), 32)?;
        w.time(self.time);
        w.letter(self.status.map(TargetStatus::letter));
        w.letter(self.reference.then_some(b'R'));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::{Sentence, decode_line, tests_support::line};

    #[test]
    fn decodes() {
        let Sentence::Tll(t) = line("$RATLL,1,3646.54266,N,00235.37778,W,test,020915,L,R*78") else {
            panic!("not TLL")
        };
        assert_eq!(
            (t.target, t.name.as_deref(), t.status, t.reference),
            (Some(1), Some("test"), Some(TargetStatus::Lost), true)
        );
        assert!((t.longitude.unwrap().0 + 2.5896296666666667).abs() < 1e-12);
        assert!(
            decode_line(
                "$RATLL,1,3646.54266,N,00235.37778,W,test,020915,xL,R*00",
                &Default::default(),
                &Default::default()
            )
            .is_err()
        );
    }
}
