//! Radar targets from TTM, keyed by (input, target number), held relative
//! to own ship with their true velocity over the water.
//!
//! A TTM gives range and bearing from own ship, and the target's course
//! and speed. Either may be relative:
//! - a relative bearing (`R`) is measured from own heading, so the true
//!   bearing is own heading plus it;
//! - a relative course (`R`) is the target's relative motion vector (Furuno
//!   FAR-28x7; OpenCPN PR#3429), its direction taken, like a relative
//!   bearing, from own heading. The true velocity is own velocity (heading
//!   and speed through water) plus that vector: adding own heading to the
//!   course alone, as OpenCPN does, is wrong for the speed.
//!
//! An empty reference letter is taken as true (radar_pi leaves it empty).
//! Status `L` removes a target (radar_pi also sends L for a target merged
//! with AIS: it is gone from the radar's list either way); `Q` keeps it
//! shown but not planned against; a reference target (`R`) is not a ship
//! to avoid and is dropped. The radar's own CPA and TCPA are not used:
//! `geo::cpa` computes them, the same for every consumer.

use super::{Ignored, SourceId};
use crate::geo::Vec2;
use crate::nmea::{AngleReference, TargetStatus, Ttm};
use crate::units::wrap_course;
use std::collections::BTreeMap;

/// A target's key: the input it came from and the radar's number for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TargetKey {
    pub source: SourceId,
    pub number: u16,
}

impl TargetKey {
    /// A number unique across inputs, for plans and alarms: the radar's own
    /// number for the first input, plus 1000 for each input after it.
    pub fn id(&self) -> u32 {
        u32::from(self.source.0) * 1000 + u32::from(self.number)
    }
}

/// Whether a target is planned against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tracking {
    /// Tracked: planned against and alarmed on.
    Tracked,
    /// Being acquired (`Q`): shown, not planned against.
    Acquiring,
    /// An AIS target whose reports stopped for longer than its reporting
    /// interval allows: shown where it would be now, not planned against.
    Stale,
}

/// One target as last reported.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Target minus own position when reported, metres.
    pub rel: Vec2,
    /// Velocity over the water, m/s; None when the TTM had no course or
    /// speed, or they were relative and own motion was unknown.
    pub vel: Option<Vec2>,
    /// Relative velocity (target minus own) when reported, to carry `rel`
    /// forward between reports; None when own motion was unknown.
    pub rel_vel: Option<Vec2>,
    pub tracking: Tracking,
    pub name: Option<String>,
    pub at: f64,
    /// When the radar first reported it under this key (its track's age).
    pub since: f64,
}

/// Every target, in key order (so snapshots and alarms are stable).
#[derive(Debug, Clone, Default)]
pub struct Targets {
    tracks: BTreeMap<TargetKey, Track>,
}

/// What one TTM did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetChange {
    Updated(TargetKey),
    Removed(TargetKey),
}

impl Targets {
    /// Applies a TTM; `own_heading` and `own_vel` are own ship's fresh
    /// heading and velocity, needed for relative bearings and courses.
    pub fn apply_ttm(
        &mut self,
        t: &Ttm,
        src: SourceId,
        now: f64,
        own_heading: Option<f64>,
        own_vel: Option<Vec2>,
    ) -> Result<TargetChange, Ignored> {
        let number = t.target.ok_or(Ignored::NoTargetNumber)?;
        let key = TargetKey { source: src, number };
        if t.status == Some(TargetStatus::Lost) || t.reference {
            self.tracks.remove(&key);
            return if t.reference { Err(Ignored::ReferenceTarget) } else { Ok(TargetChange::Removed(key)) };
        }
        let range = t.distance.map(|d| d.metres()).filter(|d| d.is_finite()).ok_or(Ignored::NoValue)?;
        let bearing = t.bearing.map(|b| b.radians()).filter(|b| b.is_finite()).ok_or(Ignored::NoValue)?;
        let bearing = match t.bearing_reference {
            Some(AngleReference::Relative) => own_heading.ok_or(Ignored::NeedsOwnHeading)? + bearing,
            _ => bearing,
        };
        let rel = Vec2::from_heading(wrap_course(bearing)) * range;
        let (vel, rel_vel) = match (t.speed.map(|s| s.mps()), t.course.map(|c| c.radians())) {
            (Some(s), Some(c)) if s.is_finite() && c.is_finite() => match t.course_reference {
                Some(AngleReference::Relative) => match (own_heading, own_vel) {
                    (Some(h), Some(ov)) => {
                        let rv = Vec2::velocity(s, wrap_course(h + c));
                        (Some(ov + rv), Some(rv))
                    }
                    _ => (None, None),
                },
                _ => {
                    let v = Vec2::velocity(s, wrap_course(c));
                    (Some(v), own_vel.map(|ov| v - ov))
                }
            },
            _ => (None, None),
        };
        let tracking = match t.status {
            Some(TargetStatus::Query) => Tracking::Acquiring,
            _ => Tracking::Tracked,
        };
        let since = self.tracks.get(&key).map_or(now, |old| old.since.min(now));
        self.tracks.insert(key, Track { rel, vel, rel_vel, tracking, name: t.name.clone(), at: now, since });
        Ok(TargetChange::Updated(key))
    }

    /// Drops targets not reported for `limit` seconds.
    pub fn expire(&mut self, now: f64, limit: f64) {
        self.tracks.retain(|_, t| now - t.at <= limit);
    }

    /// Targets reported within `limit` seconds of `now`.
    pub fn live(&self, now: f64, limit: f64) -> impl Iterator<Item = (&TargetKey, &Track)> {
        self.tracks.iter().filter(move |(_, t)| now - t.at <= limit)
    }

    pub fn len(&self) -> usize {
        self.tracks.len()
    }
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }
}
