//! HDT: heading, true. Own ship's heading from a gyro or GNSS compass.
//! HDT has no status: an empty heading is its only "invalid" signal
//! (gpsd hemi.log sends `$GPHDT,,T` for long stretches).

use super::fields::{FieldCursor, FieldWriter};
use super::{DecodeError, DecodeOptions, EncodeError};
use crate::units::Degrees;

/// `$--HDT,x.x,T*hh`
///
/// ```text
/// 1 heading   degrees true, 0-360
/// 2 T         (marnav and Signal K leave it empty with an empty heading)
/// ```
/// Written with one decimal; the `T` only beside a heading.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hdt {
    pub heading: Option<Degrees>,
}

impl Hdt {
    pub fn decode(c: &mut FieldCursor<'_>, _: &DecodeOptions) -> Result<Hdt, DecodeError> {
        let heading = c.angle("heading")?;
        c.literal("reference", b'T', "T")?;
        Ok(Hdt { heading })
    }

    pub fn encode(&self, w: &mut FieldWriter) -> Result<(), EncodeError> {
        w.angle("heading", self.heading)?;
        w.letter(self.heading.map(|_| b'T'));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::Sentence;
    use crate::nmea::tests_support::{line, rejected};

    #[test]
    fn decodes() {
        assert_eq!(line("$GPHDT,123.456,T*32"), Sentence::Hdt(Hdt { heading: Some(Degrees(123.456)) }));
        assert_eq!(line("$GPHDT,,T*1B"), Sentence::Hdt(Hdt { heading: None }));
        assert_eq!(line("$IIHDT,,*58"), Sentence::Hdt(Hdt { heading: None }));
        for bad in ["$GPHDT,123.456,X*3E", "$GPHDT,XXX,T*43", "$GPHDT,400.0,T*31"] {
            let e = rejected(bad);
            assert!(e.detail.starts_with("HDT field"), "{bad}: {e}");
        }
    }
}
