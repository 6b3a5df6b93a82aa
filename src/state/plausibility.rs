//! Plausibility gates: whether a decoded value is believed before it
//! reaches own ship or a target.
//!
//! Two kinds of check, on the value in SI:
//! - physical ranges: a rate of turn beyond what the configured ship can
//!   turn, a speed beyond own ship's or a target's plausible maximum, a
//!   radar range beyond the radar's ([`PlausibleLimits`], `[limits]`);
//! - consistency with what is believed now, from any input: a fix farther
//!   from the dead-reckoned position than own ship can have gone since, a
//!   heading farther from the believed one than the ship can have turned, a
//!   target farther from where its last report puts it than it and own ship
//!   can have moved. A believed value that is stale is no reference: after
//!   `freshness` seconds of rejects the new value is believed, so a real
//!   jump (a GPS that was wrong before) is not refused for ever.
//!
//! Every sentence that carries a quantity goes through the same gate:
//! positions from GGA, RMC and GLL; own speed from VHW, RMC and VTG;
//! headings from HDT, THS, HDG and HDM (a magnetic one as the true heading
//! it becomes, with the variation the own-ship layer will use); targets from
//! TTM and AIS position reports ([`Gates::check_ais`]).
//!
//! A value that fails is rejected with its [`Implausible`] reason (counted
//! by the gateway). An input that keeps failing ([`DISTRUST_FAILURES`] in
//! [`DISTRUST_WINDOW_S`]) is distrusted: nothing it sends is believed, and
//! its input alarm is raised, until it has sent only plausible values for
//! [`TRUST_AGAIN_S`]. Pure: `now` is an argument.

use super::own_ship::OwnShip;
use super::targets::{TargetKey, Targets};
use super::{Reading, SourceId};
use crate::config::PlausibleLimits;
use crate::geo::{LatLon, LocalFrame, Vec2};
use crate::nmea::ais::AisMessage;
use crate::nmea::{AngleReference, FixQuality, Sentence, TargetStatus, Validity};
use crate::units::{Degrees, wrap_course, wrap_pi};
use std::collections::{BTreeMap, VecDeque};

/// A fix may lie this far from the dead-reckoned position however short
/// the time since the last, metres: GNSS error and multipath, with room.
pub const POSITION_SLACK_M: f64 = 100.0;
/// A heading may differ from the believed one by this much however short
/// the time, radians (10 deg): two compasses' disagreement, with room.
pub const HEADING_SLACK: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// A target may lie this far from where its last report puts it however
/// short the time, metres: a radar's plot jitter at short range.
pub const TARGET_SLACK_M: f64 = 100.0;
/// ...plus this fraction of its range: 1 deg of bearing error each way and
/// 1 % of range.
pub const TARGET_SLACK_OF_RANGE: f64 = 0.05;
/// An AIS long-range report (type 27) gives its position to a tenth of a
/// minute, metres: about 185 m of rounding, on top of [`TARGET_SLACK_M`].
pub const AIS_LONG_RANGE_SLACK_M: f64 = 200.0;
/// Failures of one input within [`DISTRUST_WINDOW_S`] after which nothing
/// it sends is believed: one bad sentence is noise, five in ten seconds are
/// a faulty or hostile source.
pub const DISTRUST_FAILURES: usize = 5;
/// Seconds over which an input's failures are counted.
pub const DISTRUST_WINDOW_S: f64 = 10.0;
/// Seconds of only plausible values after which a distrusted input is
/// believed again: long enough that a source failing once a second never
/// gets back in between its failures.
pub const TRUST_AGAIN_S: f64 = 10.0;

/// |x| at most `max`; false for NaN.
fn is_within(x: f64, max: f64) -> bool {
    x.abs() <= max
}

/// Why a value was not believed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Implausible {
    /// A rate of turn beyond what own ship can turn.
    RateOfTurn,
    /// Own speed beyond own ship's maximum.
    OwnSpeed,
    /// A target's speed beyond a target's maximum.
    TargetSpeed,
    /// A target range beyond the radar's.
    TargetRange,
    /// A fix farther than own ship can have gone since the last.
    PositionJump,
    /// A heading farther than own ship can have turned since the last.
    HeadingJump,
    /// A target farther than it can have moved since its last report.
    TargetJump,
    /// From an input that keeps failing: not believed until it is
    /// consistent again.
    Distrusted,
}

impl Implausible {
    pub fn as_str(self) -> &'static str {
        match self {
            Implausible::RateOfTurn => "implausible rate of turn",
            Implausible::OwnSpeed => "implausible own speed",
            Implausible::TargetSpeed => "implausible target speed",
            Implausible::TargetRange => "target range beyond the radar's",
            Implausible::PositionJump => "position jump",
            Implausible::HeadingJump => "heading jump",
            Implausible::TargetJump => "target jump",
            Implausible::Distrusted => "input distrusted",
        }
    }
}

/// One input's record of failures.
#[derive(Debug, Clone, Default)]
struct Trust {
    /// Times of the failures within the window.
    failures: VecDeque<f64>,
    /// While distrusted: the last failure.
    distrusted_since_failure: Option<f64>,
}

impl Trust {
    fn fail(&mut self, now: f64) {
        self.failures.push_back(now);
        while self.failures.front().is_some_and(|t| now - t > DISTRUST_WINDOW_S) {
            self.failures.pop_front();
        }
        if self.distrusted_since_failure.is_some() || self.failures.len() >= DISTRUST_FAILURES {
            self.distrusted_since_failure = Some(now);
        }
    }
    /// Whether the input is distrusted at `now` (lifting it once it has
    /// been clean long enough).
    fn distrusted(&mut self, now: f64) -> bool {
        match self.distrusted_since_failure {
            Some(t) if now - t >= TRUST_AGAIN_S => {
                self.distrusted_since_failure = None;
                self.failures.clear();
                false
            }
            Some(_) => true,
            None => false,
        }
    }
}

/// The gates, and each input's trust.
#[derive(Debug, Clone)]
pub struct Gates {
    limits: PlausibleLimits,
    trust: BTreeMap<SourceId, Trust>,
}

/// What the gates compare a value with: own ship and the targets as
/// believed at the value's arrival.
pub struct Believed<'a> {
    pub own: &'a OwnShip,
    pub frame: Option<&'a LocalFrame>,
    pub targets: &'a Targets,
    pub target_limit_s: f64,
}

impl Gates {
    pub fn new(limits: PlausibleLimits) -> Gates {
        Gates { limits, trust: BTreeMap::new() }
    }

    /// Whether `sentence` from `src` at `now` is believed.
    pub fn check(
        &mut self,
        sentence: &Sentence,
        src: SourceId,
        now: f64,
        believed: &Believed,
    ) -> Result<(), Implausible> {
        let verdict = self.judge(sentence, src, now, believed);
        let trust = self.trust.entry(src).or_default();
        match verdict {
            Err(why) => {
                trust.fail(now);
                Err(why)
            }
            Ok(()) if trust.distrusted(now) => Err(Implausible::Distrusted),
            Ok(()) => Ok(()),
        }
    }

    /// The inputs distrusted at `now`.
    pub fn distrusted(&self, now: f64) -> Vec<SourceId> {
        self.trust
            .iter()
            .filter(|(_, t)| t.distrusted_since_failure.is_some_and(|at| now - at < TRUST_AGAIN_S))
            .map(|(s, _)| *s)
            .collect()
    }

    /// Whether an AIS position report is believed: its speed within a
    /// target's maximum, and its position no farther from where the ship's
    /// last current report (`last`: its position, velocity and time) puts
    /// it than a target's maximum speed can have gone since. A ship whose
    /// last report is stale is no reference. Not counted against the
    /// input's trust: an AIS receiver relays every ship in radio range, and
    /// one ship's bad reports (or a spoofer on the channel) must not silence
    /// the others.
    pub fn check_ais(
        &self,
        m: &AisMessage,
        last: Option<(LatLon, Option<Vec2>, f64)>,
        now: f64,
    ) -> Result<(), Implausible> {
        let l = &self.limits;
        let (lat, lon, sog, slack) = match m {
            AisMessage::ClassA(p) => (p.motion.lat, p.motion.lon, p.motion.sog, TARGET_SLACK_M),
            AisMessage::ClassB(p) | AisMessage::ClassBExtended(p, _) => {
                (p.motion.lat, p.motion.lon, p.motion.sog, TARGET_SLACK_M)
            }
            AisMessage::LongRange(r) => (r.lat, r.lon, r.sog, TARGET_SLACK_M + AIS_LONG_RANGE_SLACK_M),
            _ => return Ok(()),
        };
        if let Some(s) = sog.map(|k| k.mps())
            && !is_within(s, l.target_max_speed)
        {
            return Err(Implausible::TargetSpeed);
        }
        let (Some(lat), Some(lon), Some((at, vel, heard))) = (lat, lon, last) else { return Ok(()) };
        if !(lat.0.is_finite() && lon.0.is_finite() && lat.0.abs() <= 90.0 && lon.0.abs() <= 180.0) {
            return Ok(());
        }
        let dt = (now - heard).max(0.0);
        let frame = LocalFrame::new(at);
        let predicted = vel.unwrap_or(Vec2::ZERO) * dt;
        let new = frame.to_local(LatLon { lat_deg: lat.0, lon_deg: lon.0 });
        let allowed = slack + l.target_max_speed * dt;
        if (new - predicted).norm() <= allowed { Ok(()) } else { Err(Implausible::TargetJump) }
    }

    fn judge(&self, sentence: &Sentence, src: SourceId, now: f64, b: &Believed) -> Result<(), Implausible> {
        let l = &self.limits;
        let within = |x: f64, max: f64, why| if x.abs() <= max { Ok(()) } else { Err(why) };
        match sentence {
            Sentence::Rot(r) => match r.rate.filter(|_| r.status != Some(Validity::Invalid)) {
                Some(rate) => within(rate.rad_per_s(), l.max_rate_of_turn, Implausible::RateOfTurn),
                None => Ok(()),
            },
            Sentence::Vhw(v) => {
                let speed = v.speed.map(|k| k.mps()).or(v.speed_kmh.map(|k| k.mps()));
                match speed {
                    Some(s) => within(s, l.max_speed, Implausible::OwnSpeed),
                    None => Ok(()),
                }
            }
            Sentence::Hdt(h) => self.heading(h.heading.map(|d| d.radians()), b),
            Sentence::Ths(t) => self.heading(t.heading.map(|d| d.radians()), b),
            // A magnetic heading is judged true, with the variation the
            // own-ship layer will use: without one it is not a heading yet.
            Sentence::Hdg(h) => {
                let var = h.variation.map(|d| d.radians()).or(b.own.variation.fresh());
                let dev = h.deviation.map_or(0.0, |d| d.radians());
                self.heading(h.heading.zip(var).map(|(m, v)| m.radians() + dev + v), b)
            }
            Sentence::Hdm(h) => {
                self.heading(h.heading.zip(b.own.variation.fresh()).map(|(m, v)| m.radians() + v), b)
            }
            // A report that says it has no fix is the own-ship layer's to
            // handle: its figures are not a position.
            Sentence::Gga(g) if matches!(g.quality, None | Some(FixQuality::Invalid)) => Ok(()),
            Sentence::Gga(g) => self.position(g.latitude, g.longitude, b),
            Sentence::Rmc(r) if r.status != Some(Validity::Valid) => Ok(()),
            Sentence::Rmc(r) => {
                if let Some(s) = r.sog.map(|k| k.mps()) {
                    within(s, l.max_speed, Implausible::OwnSpeed)?;
                }
                self.position(r.latitude, r.longitude, b)
            }
            Sentence::Gll(g) if g.status != Some(Validity::Valid) => Ok(()),
            Sentence::Gll(g) => self.position(g.latitude, g.longitude, b),
            Sentence::Vtg(v) => match v.sog.map(|k| k.mps()).or(v.sog_kmh.map(|k| k.mps())) {
                Some(s) => within(s, l.max_speed, Implausible::OwnSpeed),
                None => Ok(()),
            },
            Sentence::Ttm(t) => self.target(t, src, now, b),
            _ => Ok(()),
        }
    }

    /// A fix against the dead-reckoned position: no farther than own ship's
    /// maximum speed can have taken it since the last fix, plus the slack.
    fn position(&self, lat: Option<Degrees>, lon: Option<Degrees>, b: &Believed) -> Result<(), Implausible> {
        match (lat, lon, b.own.position, b.frame) {
            (Some(lat), Some(lon), Reading::Fresh { value: fix, age }, Some(frame))
                if lat.0.is_finite() && lon.0.is_finite() && lat.0.abs() <= 90.0 && lon.0.abs() <= 180.0 =>
            {
                let pos = frame.to_local(LatLon { lat_deg: lat.0, lon_deg: lon.0 });
                let allowed = POSITION_SLACK_M + self.limits.max_speed * age;
                if (pos - fix.pos).norm() <= allowed { Ok(()) } else { Err(Implausible::PositionJump) }
            }
            _ => Ok(()),
        }
    }

    fn heading(&self, new: Option<f64>, b: &Believed) -> Result<(), Implausible> {
        match (new.filter(|h| h.is_finite()), b.own.heading) {
            (Some(h), Reading::Fresh { value, age }) => {
                let allowed = HEADING_SLACK + self.limits.max_rate_of_turn * age;
                if wrap_pi(h - value).abs() <= allowed { Ok(()) } else { Err(Implausible::HeadingJump) }
            }
            _ => Ok(()),
        }
    }

    fn target(&self, t: &crate::nmea::Ttm, src: SourceId, now: f64, b: &Believed) -> Result<(), Implausible> {
        let l = &self.limits;
        if t.status == Some(TargetStatus::Lost) || t.reference {
            return Ok(());
        }
        let range = t.distance.map(|d| d.metres());
        if let Some(r) = range
            && !is_within(r, l.radar_max_range)
        {
            return Err(Implausible::TargetRange);
        }
        if let Some(s) = t.speed.map(|s| s.mps()) {
            // A relative vector is the target's motion less own ship's.
            let max = match t.course_reference {
                Some(AngleReference::Relative) => l.target_max_speed + l.max_speed,
                _ => l.target_max_speed,
            };
            if !is_within(s, max) {
                return Err(Implausible::TargetSpeed);
            }
        }
        let (Some(range), Some(number), Some(bearing)) = (range, t.target, t.bearing.map(|d| d.radians()))
        else {
            return Ok(());
        };
        let bearing = match t.bearing_reference {
            Some(AngleReference::Relative) => match b.own.heading.fresh() {
                Some(h) => h + bearing,
                None => return Ok(()),
            },
            _ => bearing,
        };
        let key = TargetKey { source: src, number };
        let Some((_, last)) = b.targets.live(now, b.target_limit_s).find(|(k, _)| **k == key) else {
            return Ok(());
        };
        let dt = (now - last.at).max(0.0);
        let predicted = last.rel + last.rel_vel.unwrap_or(Vec2::ZERO) * dt;
        let rel = Vec2::from_heading(wrap_course(bearing)) * range;
        let allowed =
            TARGET_SLACK_M + TARGET_SLACK_OF_RANGE * range + (l.target_max_speed + l.max_speed) * dt;
        if (rel - predicted).norm() <= allowed { Ok(()) } else { Err(Implausible::TargetJump) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::tests_support::line;
    use crate::state::{Changed, Ignored, Tracker};

    fn sentence(body: &str) -> Sentence {
        line(&format!("${body}*{:02X}", crate::nmea::checksum(body.as_bytes())))
    }

    fn tracker() -> Tracker {
        let c = crate::config::Config::from_toml("").unwrap();
        Tracker::with_limits(c.freshness, c.gga, c.limits)
    }

    fn apply(t: &mut Tracker, body: &str, src: u16, now: f64) -> Changed {
        t.apply(&sentence(body), SourceId(src), now)
    }

    fn rejected(why: Implausible) -> Changed {
        Changed::Ignored(Ignored::Implausible(why))
    }

    const OWN: [&str; 4] = [
        "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,",
        "HEHDT,10.0,T",
        "TIROT,-12.0,A",
        "VWVHW,,T,,M,10.0,N,,K",
    ];

    fn own(t: &mut Tracker, now: f64) {
        for l in OWN {
            assert!(matches!(apply(t, l, 0, now), Changed::OwnShip(_)), "{l}");
        }
    }

    /// ROT 99999 deg/min, VHW 500 kn and a TTM range of 10^9 nm are not
    /// believed: each is rejected by its reason and the value before it
    /// stays.
    #[test]
    fn values_beyond_the_ship_and_the_radar_are_rejected() {
        let mut t = tracker();
        own(&mut t, 0.0);
        assert_eq!(apply(&mut t, "TIROT,99999.0,A", 0, 0.5), rejected(Implausible::RateOfTurn));
        assert_eq!(apply(&mut t, "TIROT,-99999.0,A", 0, 0.5), rejected(Implausible::RateOfTurn));
        assert_eq!(apply(&mut t, "VWVHW,,T,,M,500.0,N,,K", 0, 0.5), rejected(Implausible::OwnSpeed));
        assert_eq!(apply(&mut t, "VWVHW,,T,,M,,N,926.0,K", 0, 0.5), rejected(Implausible::OwnSpeed));
        let far = "RATTM,01,1000000000,45.0,T,10.0,180.0,T,,,N,,T,,,A";
        assert_eq!(apply(&mut t, far, 0, 0.5), rejected(Implausible::TargetRange));
        let fast = "RATTM,02,3.0,45.0,T,300.0,180.0,T,,,N,,T,,,A";
        assert_eq!(apply(&mut t, fast, 0, 0.5), rejected(Implausible::TargetSpeed));
        let o = t.snapshot(0.5).own;
        assert!((o.rate.fresh().unwrap() - (-12.0f64 / 60.0).to_radians()).abs() < 1e-12);
        assert!((o.speed.fresh().unwrap() - crate::units::Knots(10.0).mps()).abs() < 1e-12);
        assert!(t.snapshot(0.5).targets.is_empty());
        // The ship's own limits come from [limits]: 300 deg/min is beyond the
        // default ship's 288, within a configured 400.
        let c = crate::config::Config::from_toml("[limits]\nmax_rate_of_turn_deg_min = 400\n").unwrap();
        let mut wide = Tracker::with_limits(c.freshness, c.gga, c.limits);
        assert!(matches!(apply(&mut wide, "TIROT,300.0,A", 0, 0.0), Changed::OwnShip(_)));
        // Seven failures in a second: the input is distrusted now.
        assert_eq!(apply(&mut t, "TIROT,300.0,A", 0, 0.6), rejected(Implausible::RateOfTurn));
        assert_eq!(apply(&mut t, "TIROT,250.0,A", 0, 0.7), rejected(Implausible::Distrusted));
        // Values within the limits pass.
        let mut t = tracker();
        own(&mut t, 0.0);
        assert!(matches!(apply(&mut t, "TIROT,250.0,A", 0, 0.7), Changed::OwnShip(_)));
        assert!(matches!(apply(&mut t, "VWVHW,,T,,M,35.0,N,,K", 0, 0.7), Changed::OwnShip(_)));
    }

    /// A heading 60 deg off the believed one a second later, from the same
    /// input or another, is a jump no turn explains; once the believed
    /// heading is stale, the new one is believed.
    #[test]
    fn a_heading_jump_against_the_rate_of_turn_is_rejected() {
        let mut t = tracker();
        own(&mut t, 0.0);
        assert_eq!(apply(&mut t, "HEHDT,70.0,T", 0, 1.0), rejected(Implausible::HeadingJump));
        assert_eq!(apply(&mut t, "GNTHS,310.0,A", 1, 1.0), rejected(Implausible::HeadingJump));
        // 4.8 deg/s for a second and 10 deg of slack: 14 deg is within.
        assert!(matches!(apply(&mut t, "HEHDT,24.0,T", 0, 1.0), Changed::OwnShip(_)));
        let h = t.snapshot(1.0).own.heading.fresh().unwrap().to_degrees();
        assert!((h - 24.0).abs() < 1e-9, "{h}");
        // Stale after 2 s: the next heading is believed whatever it is.
        assert!(matches!(apply(&mut t, "HEHDT,200.0,T", 0, 3.5), Changed::OwnShip(_)));
    }

    /// A fix 5 nm from where the last one and the speed put own ship, and a
    /// target 2 nm from where its last report and its motion put it, are
    /// rejected.
    #[test]
    fn position_and_target_jumps_are_rejected() {
        let mut t = tracker();
        own(&mut t, 0.0);
        let jump = "GPGGA,120001.00,5435.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,";
        assert_eq!(apply(&mut t, jump, 0, 1.0), rejected(Implausible::PositionJump));
        // 10 kn for a second is 5 m: a fix 30 m on passes.
        let near = "GPGGA,120001.00,5430.0162,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,";
        assert!(matches!(apply(&mut t, near, 0, 1.0), Changed::OwnShip(_)));
        // A quality-0 report with empty figures is not a jump.
        let lost = "GPGGA,120002.00,,,,,0,00,,,M,,M,,";
        assert_eq!(apply(&mut t, lost, 0, 2.0), Changed::Ignored(Ignored::FixQuality));

        let mut t = tracker();
        own(&mut t, 0.0);
        let ttm = |range: f64, brg: f64| format!("RATTM,07,{range:.3},{brg:.1},T,12.0,270.0,T,,,N,,T,,,A");
        assert!(matches!(apply(&mut t, &ttm(4.0, 45.0), 0, 0.0), Changed::Target(_)));
        assert_eq!(apply(&mut t, &ttm(6.0, 45.0), 0, 1.0), rejected(Implausible::TargetJump));
        assert_eq!(apply(&mut t, &ttm(4.0, 75.0), 0, 1.0), rejected(Implausible::TargetJump));
        assert!(matches!(apply(&mut t, &ttm(4.01, 45.2), 0, 1.0), Changed::Target(_)));
        // The same number from another input is another target.
        assert!(matches!(apply(&mut t, &ttm(6.0, 45.0), 1, 1.0), Changed::Target(_)));
    }

    /// An input that keeps failing is distrusted: even its plausible values
    /// are not believed, and it is named, until it has sent only plausible
    /// values for TRUST_AGAIN_S. Another input is not touched.
    #[test]
    fn an_input_that_keeps_failing_is_distrusted_until_consistent_again() {
        let mut t = tracker();
        own(&mut t, 0.0);
        for k in 0..DISTRUST_FAILURES {
            let now = 0.1 * k as f64;
            assert_eq!(apply(&mut t, "TIROT,99999.0,A", 1, now), rejected(Implausible::RateOfTurn));
        }
        assert_eq!(t.distrusted(1.0), [SourceId(1)]);
        assert_eq!(apply(&mut t, "TIROT,5.0,A", 1, 1.0), rejected(Implausible::Distrusted));
        assert!(matches!(apply(&mut t, "TIROT,6.0,A", 0, 1.0), Changed::OwnShip(_)));
        // A failure while distrusted starts the clean time again.
        assert_eq!(apply(&mut t, "TIROT,99999.0,A", 1, 5.0), rejected(Implausible::RateOfTurn));
        assert_eq!(apply(&mut t, "TIROT,5.0,A", 1, 14.0), rejected(Implausible::Distrusted));
        assert_eq!(t.distrusted(14.0), [SourceId(1)]);
        assert!(t.distrusted(15.0).is_empty());
        assert!(matches!(apply(&mut t, "TIROT,5.0,A", 1, 15.0), Changed::OwnShip(_)));
        // Four failures in the window are noise, not distrust.
        for k in 0..DISTRUST_FAILURES - 1 {
            apply(&mut t, "TIROT,99999.0,A", 0, 20.0 + k as f64);
        }
        assert!(t.distrusted(24.0).is_empty());
        assert!(matches!(apply(&mut t, "TIROT,5.0,A", 0, 24.0), Changed::OwnShip(_)));
    }

    /// A yacht's own ship: RMC (variation 3 W), HDG, no ROT.
    fn yacht(t: &mut Tracker, now: f64) {
        for l in ["GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,100.0,150324,3.0,W,A", "HCHDG,100.0,,,,"] {
            assert!(matches!(apply(t, l, 0, now), Changed::OwnShip(_)), "{l}");
        }
    }

    /// RMC, GLL and VTG go through the same gates as GGA and VHW: a speed
    /// over ground of 500 kn, and fixes 5 nm from where the last fix and
    /// the speed put own ship a second later, are rejected by reason and
    /// the believed values stay.
    #[test]
    fn rmc_gll_and_vtg_are_gated_as_gga_and_vhw_are() {
        let mut t = tracker();
        yacht(&mut t, 0.0);
        let fast = "GPRMC,120001.00,A,5430.0000,N,01840.0000,E,500.0,100.0,150324,3.0,W,A";
        assert_eq!(apply(&mut t, fast, 0, 1.0), rejected(Implausible::OwnSpeed));
        // (From two inputs, so that neither fails often enough to be distrusted.)
        assert_eq!(apply(&mut t, "GPVTG,100.0,T,,M,500.0,N,,K,A", 1, 1.0), rejected(Implausible::OwnSpeed));
        assert_eq!(apply(&mut t, "GPVTG,100.0,T,,M,,N,926.0,K,A", 1, 1.0), rejected(Implausible::OwnSpeed));
        let jump = "GPRMC,120001.00,A,5435.0000,N,01840.0000,E,6.0,100.0,150324,3.0,W,A";
        assert_eq!(apply(&mut t, jump, 0, 1.0), rejected(Implausible::PositionJump));
        let gll = "GPGLL,5435.0000,N,01840.0000,E,120001.00,A,A";
        assert_eq!(apply(&mut t, gll, 1, 1.0), rejected(Implausible::PositionJump));
        let o = t.snapshot(1.0).own;
        assert!((o.speed.fresh().unwrap() - crate::units::Knots(6.0).mps()).abs() < 1e-12);
        assert!(o.position.fresh().unwrap().pos.norm() < 10.0, "the fix of 0 s, dead-reckoned 1 s");
        // Plausible ones pass; a report that says it has no fix is no jump.
        let near = "GPRMC,120001.00,A,5430.0010,N,01840.0000,E,6.5,100.0,150324,3.0,W,A";
        assert!(matches!(apply(&mut t, near, 0, 1.0), Changed::OwnShip(_)));
        assert!(matches!(apply(&mut t, "GPVTG,100.0,T,,M,6.4,N,,K,A", 0, 1.0), Changed::OwnShip(_)));
        let void = "GPRMC,120002.00,V,5435.0000,N,01840.0000,E,500.0,100.0,150324,,,N";
        assert_eq!(apply(&mut t, void, 0, 2.0), Changed::Ignored(Ignored::FixQuality));
    }

    /// HDG and HDM are judged as true headings (with the variation they
    /// will be made true with): 60 deg off the believed one a second later
    /// is a heading jump.
    #[test]
    fn magnetic_heading_jumps_are_rejected() {
        let mut t = tracker();
        yacht(&mut t, 0.0);
        assert!((t.snapshot(0.0).own.heading.fresh().unwrap().to_degrees() - 97.0).abs() < 1e-9);
        assert_eq!(apply(&mut t, "HCHDG,160.0,,,,", 0, 1.0), rejected(Implausible::HeadingJump));
        assert_eq!(apply(&mut t, "HCHDG,160.0,,,3.0,W", 0, 1.0), rejected(Implausible::HeadingJump));
        assert_eq!(apply(&mut t, "APHDM,40.0,M", 1, 1.0), rejected(Implausible::HeadingJump));
        assert_eq!(apply(&mut t, "GNTHS,157.0,A", 1, 1.0), rejected(Implausible::HeadingJump));
        assert!((t.snapshot(1.0).own.heading.fresh().unwrap().to_degrees() - 97.0).abs() < 1e-9);
        // A turn the ship can make passes: 105 magnetic is 102 true.
        assert!(matches!(apply(&mut t, "HCHDG,105.0,,,,", 0, 1.0), Changed::OwnShip(_)));
        assert!(matches!(apply(&mut t, "APHDM,104.0,M", 1, 1.0), Changed::OwnShip(_)));
    }

    fn ais(t: &mut Tracker, m: crate::nmea::ais::AisMessage, now: f64) -> Changed {
        let (payload, fill) = m.encode().unwrap().to_armour();
        let v = crate::nmea::Vdm {
            fragments: 1,
            fragment: 1,
            sequence: None,
            channel: Some(b'A'),
            payload,
            fill_bits: fill,
        };
        let l = crate::nmea::encode(&Sentence::Vdm(v), &crate::nmea::Talker::new("AI").unwrap()).unwrap();
        t.apply(&line(l.trim_end()), SourceId(2), now)
    }

    fn class_a(lat: f64, kn: f64) -> crate::nmea::ais::AisMessage {
        use crate::nmea::ais::{AisMessage, ClassAPosition};
        use crate::units::{Degrees, Knots};
        let mut p =
            ClassAPosition::under_way(230_123_456, Degrees(lat), Degrees(18.7), Knots(kn), Degrees(0.0));
        p.motion.second = 0;
        AisMessage::ClassA(p)
    }

    fn class_b(lat: f64, kn: f64) -> crate::nmea::ais::AisMessage {
        use crate::units::{Degrees, Knots};
        let mut p = crate::nmea::ais::ClassBPosition::under_way(
            261_000_123,
            Degrees(lat),
            Degrees(18.6),
            Knots(kn),
            Degrees(0.0),
        );
        (p.motion.accuracy, p.motion.second) = (false, 0);
        crate::nmea::ais::AisMessage::ClassB(p)
    }

    /// An AIS target that jumps 20 nm in 10 s, or reports 300 kn, is not
    /// believed (counted by reason) and stays where its last report puts
    /// it; one moving as it said it would is; once its last report is
    /// stale, a new position is believed wherever it is. The AIS input is
    /// not distrusted for one ship's reports.
    #[test]
    fn ais_targets_that_jump_or_fly_are_rejected() {
        let mut t = tracker();
        own(&mut t, 0.0);
        let mmsi = 230_123_456;
        assert_eq!(ais(&mut t, class_a(54.6, 12.0), 0.0), Changed::AisTarget(mmsi));
        own(&mut t, 10.0);
        let before = t.snapshot(10.0).targets[0].rel;
        for k in 0..DISTRUST_FAILURES + 2 {
            let now = 10.0 + 0.1 * k as f64;
            assert_eq!(
                ais(&mut t, class_a(54.6 + 20.0 / 60.0, 12.0), now),
                rejected(Implausible::TargetJump)
            );
        }
        assert_eq!(ais(&mut t, class_a(54.6, 300.0), 10.0), rejected(Implausible::TargetSpeed));
        let w = t.snapshot(10.0);
        assert_eq!(w.targets.len(), 1);
        assert!((w.targets[0].rel - before).norm() < 1e-6, "{:?}", w.targets[0].rel);
        // 12 kn north for 10 s is 62 m.
        let on = 54.6 + 62.0 / 1852.0 / 60.0;
        assert_eq!(ais(&mut t, class_a(on, 12.0), 10.0), Changed::AisTarget(mmsi));
        assert!(t.distrusted(11.0).is_empty());
        // Stale after 3 intervals of 10 s: the far position is believed.
        assert_eq!(ais(&mut t, class_a(54.6 + 20.0 / 60.0, 12.0), 41.0), Changed::AisTarget(mmsi));
        // Class B the same.
        assert_eq!(ais(&mut t, class_b(54.4, 6.0), 50.0), Changed::AisTarget(261_000_123));
        assert_eq!(ais(&mut t, class_b(54.2, 6.0), 60.0), rejected(Implausible::TargetJump));
    }
}
