//! How old a value may be: every own-ship quantity is a [`Timed`] value
//! that the snapshot reads as a [`Reading`] against its freshness limit.
//! Pure: `now` is always an argument.

/// A value and the time it was received (seconds on the daemon's clock),
/// with the input it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timed<T> {
    pub value: T,
    pub at: f64,
    pub source: super::SourceId,
}

/// What the state believes about one quantity at a given time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reading<T> {
    /// Received within its limit.
    Fresh { value: T, age: f64 },
    /// Received, but longer ago than its limit: not to be used.
    Stale { value: T, age: f64 },
    /// The last report said the sensor has no valid value (GGA quality 0,
    /// THS mode V, ROT status V, an empty HDT).
    Invalid { age: f64 },
    /// Never received.
    Missing,
}

impl<T: Copy> Reading<T> {
    /// The value, only when fresh.
    pub fn fresh(&self) -> Option<T> {
        match *self {
            Reading::Fresh { value, .. } => Some(value),
            _ => None,
        }
    }
    pub fn is_fresh(&self) -> bool {
        matches!(self, Reading::Fresh { .. })
    }
    /// A word for alarms and logs.
    pub fn problem(&self) -> Option<&'static str> {
        match self {
            Reading::Fresh { .. } => None,
            Reading::Stale { .. } => Some("STALE"),
            Reading::Invalid { .. } => Some("INVALID"),
            Reading::Missing => Some("MISSING"),
        }
    }
}

/// One quantity's latest report: a value, or the time it was declared
/// invalid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Latest<T> {
    Value(Timed<T>),
    Invalid { at: f64, source: super::SourceId },
}

/// Reads the latest report of a quantity at `now` against `limit` seconds.
/// A report from the future (a replay clock going backwards) counts as
/// just received.
pub fn read<T: Copy>(latest: Option<&Latest<T>>, now: f64, limit: f64) -> Reading<T> {
    match latest {
        None => Reading::Missing,
        Some(Latest::Invalid { at, .. }) => Reading::Invalid { age: (now - at).max(0.0) },
        Some(Latest::Value(t)) => {
            let age = (now - t.at).max(0.0);
            if age <= limit {
                Reading::Fresh { value: t.value, age }
            } else {
                Reading::Stale { value: t.value, age }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::SourceId;

    #[test]
    fn fresh_stale_invalid_missing() {
        let v = Latest::Value(Timed { value: 1.0, at: 10.0, source: SourceId(0) });
        assert_eq!(read(Some(&v), 12.0, 2.0), Reading::Fresh { value: 1.0, age: 2.0 });
        assert_eq!(read(Some(&v), 12.5, 2.0), Reading::Stale { value: 1.0, age: 2.5 });
        assert_eq!(read(Some(&v), 9.0, 2.0), Reading::Fresh { value: 1.0, age: 0.0 });
        let i: Latest<f64> = Latest::Invalid { at: 3.0, source: SourceId(0) };
        assert_eq!(read(Some(&i), 4.0, 2.0), Reading::Invalid { age: 1.0 });
        assert_eq!(read::<f64>(None, 4.0, 2.0), Reading::Missing);
        assert_eq!(Reading::<f64>::Missing.problem(), Some("MISSING"));
    }
}
