//! Own ship: position (projected into the local plane, whose origin is the
//! first valid fix), heading, rate of turn and speed through water, each
//! the latest report with its time. Units become SI here: degrees to
//! radians, degrees per minute to radians per second, knots to m/s.
//!
//! An invalid report (GGA quality 0, or 6/7/8 unless allowed; THS mode V;
//! ROT status V; an empty HDT or VHW) replaces the value, so a sensor that
//! says it has lost its fix is believed at once, but only when it is the
//! source of the current value or that value is stale: a second GPS that
//! has no fix does not blank the one that has.

use super::freshness::{Latest, Reading, Timed, read};
use super::{Ignored, SourceId};
use crate::config::{Freshness, GgaPolicy};
use crate::geo::{LatLon, LocalFrame, Vec2};
use crate::nmea::{FixQuality, Gga, Hdt, Rot, Ths, ThsMode, Validity, Vhw};
use crate::units::wrap_course;

/// A position fix: in the plane and as received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    pub pos: Vec2,
    pub latlon: LatLon,
}

/// The latest report of each own-ship quantity.
#[derive(Debug, Clone, Default)]
pub struct OwnTrack {
    frame: Option<LocalFrame>,
    position: Option<Latest<Fix>>,
    /// Radians clockwise from true north.
    heading: Option<Latest<f64>>,
    /// Radians per second, positive turning to starboard.
    rate: Option<Latest<f64>>,
    /// Speed through water, m/s.
    speed: Option<Latest<f64>>,
}

/// Own ship as the snapshot sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShip {
    /// In the local plane, dead-reckoned from the fix to the snapshot time
    /// when heading and speed are fresh.
    pub position: Reading<Fix>,
    pub heading: Reading<f64>,
    pub rate: Reading<f64>,
    pub speed: Reading<f64>,
}

/// Own ship's state when every quantity is fresh: what a plan starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnState {
    pub pos: Vec2,
    pub latlon: LatLon,
    pub heading: f64,
    pub rate: f64,
    pub speed: f64,
}

impl OwnShip {
    /// Own ship's state, only when position, heading, rate and speed are
    /// all fresh: no plan and no rudder order is made from less.
    pub fn valid(&self) -> Option<OwnState> {
        let fix = self.position.fresh()?;
        Some(OwnState {
            pos: fix.pos,
            latlon: fix.latlon,
            heading: self.heading.fresh()?,
            rate: self.rate.fresh()?,
            speed: self.speed.fresh()?,
        })
    }
    /// Own velocity through the water, when heading and speed are fresh.
    pub fn velocity(&self) -> Option<Vec2> {
        Some(Vec2::velocity(self.speed.fresh()?, self.heading.fresh()?))
    }
    /// What is wrong, quantity by quantity (empty when all is fresh).
    pub fn problems(&self) -> Vec<(Quantity, &'static str)> {
        [
            (Quantity::Position, self.position.problem()),
            (Quantity::Heading, self.heading.problem()),
            (Quantity::Rate, self.rate.problem()),
            (Quantity::Speed, self.speed.problem()),
        ]
        .into_iter()
        .filter_map(|(q, p)| p.map(|p| (q, p)))
        .collect()
    }
}

/// An own-ship quantity, for alarms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    Position,
    Heading,
    Rate,
    Speed,
}

impl Quantity {
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Position => "POSITION",
            Quantity::Heading => "HEADING",
            Quantity::Rate => "RATE OF TURN",
            Quantity::Speed => "SPEED",
        }
    }
}

/// Stores a report unless it is an invalid one from another source while
/// the current value is still fresh.
fn store<T: Copy>(slot: &mut Option<Latest<T>>, new: Latest<T>, now: f64, limit: f64) -> Result<(), Ignored> {
    if let (Latest::Invalid { source, .. }, Some(Latest::Value(cur))) = (&new, slot.as_ref())
        && cur.source != *source
        && now - cur.at <= limit
    {
        return Err(Ignored::InvalidFromOtherSource);
    }
    *slot = Some(new);
    Ok(())
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl OwnTrack {
    /// The projection of the plane, set by the first valid fix.
    pub fn frame(&self) -> Option<&LocalFrame> {
        self.frame.as_ref()
    }

    pub fn apply_gga(
        &mut self,
        g: &Gga,
        src: SourceId,
        now: f64,
        policy: &GgaPolicy,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        let quality_ok = match g.quality {
            None | Some(FixQuality::Invalid) => false,
            Some(FixQuality::DeadReckoning) => policy.allow_dead_reckoning,
            Some(FixQuality::Manual) => policy.allow_manual,
            Some(FixQuality::Simulator) => policy.allow_simulator,
            Some(_) => true,
        };
        let latlon = match (g.latitude, g.longitude) {
            (Some(lat), Some(lon))
                if lat.0.is_finite() && lon.0.is_finite() && lat.0.abs() <= 90.0 && lon.0.abs() <= 180.0 =>
            {
                Some(LatLon { lat_deg: lat.0, lon_deg: lon.0 })
            }
            _ => None,
        };
        match (quality_ok, latlon) {
            (true, Some(ll)) => {
                let frame = *self.frame.get_or_insert_with(|| LocalFrame::new(ll));
                let fix = Fix { pos: frame.to_local(ll), latlon: ll };
                store(
                    &mut self.position,
                    Latest::Value(Timed { value: fix, at: now, source: src }),
                    now,
                    f.position_s,
                )
            }
            _ => {
                store(&mut self.position, Latest::Invalid { at: now, source: src }, now, f.position_s)?;
                Err(if quality_ok { Ignored::NoValue } else { Ignored::FixQuality })
            }
        }
    }

    fn heading_report(
        &mut self,
        h: Option<f64>,
        src: SourceId,
        now: f64,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        match h.and_then(finite) {
            Some(deg) => store(
                &mut self.heading,
                Latest::Value(Timed { value: wrap_course(deg.to_radians()), at: now, source: src }),
                now,
                f.heading_s,
            ),
            None => {
                store(&mut self.heading, Latest::Invalid { at: now, source: src }, now, f.heading_s)?;
                Err(Ignored::NoValue)
            }
        }
    }

    pub fn apply_hdt(&mut self, h: &Hdt, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        self.heading_report(h.heading.map(|d| d.0), src, now, f)
    }

    pub fn apply_ths(&mut self, t: &Ths, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        // Estimated, manual and simulated headings are not a gyro's: only A.
        let ok = t.mode == Some(ThsMode::Autonomous);
        self.heading_report(t.heading.filter(|_| ok).map(|d| d.0), src, now, f)
    }

    pub fn apply_rot(&mut self, r: &Rot, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        // A missing status letter is taken as valid: the value is what counts.
        let valid = r.status != Some(Validity::Invalid);
        match r.rate.map(|r| r.rad_per_s()).and_then(finite).filter(|_| valid) {
            Some(rate) => store(
                &mut self.rate,
                Latest::Value(Timed { value: rate, at: now, source: src }),
                now,
                f.rate_s,
            ),
            None => {
                store(&mut self.rate, Latest::Invalid { at: now, source: src }, now, f.rate_s)?;
                Err(Ignored::NoValue)
            }
        }
    }

    pub fn apply_vhw(&mut self, v: &Vhw, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        let speed = v.speed.map(|k| k.mps()).or(v.speed_kmh.map(|k| k.mps())).and_then(finite);
        match speed {
            // Astern through the water is not a speed a plan can use.
            Some(s) if s >= 0.0 => store(
                &mut self.speed,
                Latest::Value(Timed { value: s, at: now, source: src }),
                now,
                f.speed_s,
            ),
            _ => {
                store(&mut self.speed, Latest::Invalid { at: now, source: src }, now, f.speed_s)?;
                Err(Ignored::NoValue)
            }
        }
    }

    /// Own ship at `now`.
    pub fn at(&self, now: f64, f: &Freshness) -> OwnShip {
        let heading = read(self.heading.as_ref(), now, f.heading_s);
        let speed = read(self.speed.as_ref(), now, f.speed_s);
        let mut position = read(self.position.as_ref(), now, f.position_s);
        // Dead reckoning over the fix's age keeps position and targets at
        // one instant; the age is at most the position limit.
        if let (Reading::Fresh { value, age }, Some(h), Some(v)) =
            (&mut position, heading.fresh(), speed.fresh())
        {
            value.pos += Vec2::velocity(v, h) * *age;
            if let Some(frame) = &self.frame {
                value.latlon = frame.to_latlon(value.pos);
            }
        }
        OwnShip { position, heading, rate: read(self.rate.as_ref(), now, f.rate_s), speed }
    }
}
