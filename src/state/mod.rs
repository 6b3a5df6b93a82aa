//! What we believe now: own ship and the targets, from decoded sentences.
//!
//! [`Tracker::apply`] takes one sentence, the input it came from and the
//! time it arrived; [`Tracker::snapshot`] gives the consistent [`World`] at
//! one instant that the planner, the alarms and the advisories all use.
//! Pure: `now` (seconds on the daemon's clock, which in a replay is the
//! log's) is always an argument, so a replay is exact and tests need no
//! sleeps. Knows inputs only as a [`SourceId`], never a device; knows no
//! planner. SI inside; the sentences' units are converted on the way in.

pub mod ais;
pub mod freshness;
pub mod fusion;
pub mod own_ship;
pub mod plausibility;
pub mod sensors;
pub mod targets;

pub use freshness::{Reading, Timed};
pub use own_ship::{Fix, OwnShip, OwnState, Quantity};
pub use plausibility::Implausible;
pub use sensors::{HeadingSource, RateSource, Sensors, SpeedSource, VariationSource};
pub use targets::{TargetKey, Tracking};

use crate::config::{AisConfig, Freshness, FusionConfig, GgaPolicy, PlausibleLimits, Preferred};
use crate::geo::{Cpa, LatLon, Vec2, cpa};
use crate::nmea::Sentence;
use crate::nmea::ais::AisMessage;
use ais::{AisChange, AisTargets, FragmentError, Fragments};
pub use ais::{AisClass, AisIdentity, FragmentCounts};
use fusion::{Candidate, Fusion};
use own_ship::OwnTrack;
use targets::{TargetChange, Targets};

/// Which input a sentence came from: its index among the configured inputs
/// (or among the sources of a replayed log).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SourceId(pub u16);

impl SourceId {
    /// The source of every AIS target's [`TargetKey`] (whichever input
    /// relayed it: an MMSI is one ship on every input).
    pub const AIS: SourceId = SourceId(u16::MAX);
}

/// What a sentence changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Changed {
    /// An own-ship quantity was updated.
    OwnShip(Quantity),
    Target(TargetKey),
    TargetRemoved(TargetKey),
    /// An AIS message updated the ship with this MMSI.
    AisTarget(u32),
    /// An AIS fragment, kept until the rest of its message arrives.
    AisFragment,
    /// The bridge acknowledged one of our alarms.
    Acknowledged(u16),
    /// The sentence was read but changed nothing, and why.
    Ignored(Ignored),
}

/// Why a decoded sentence changed nothing (counted, logged at debug).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Ignored {
    /// Not a sentence the state uses (RSA, OSD, our own outputs coming back).
    NotUsed,
    /// The value field was empty or not a number, or the sensor said invalid.
    NoValue,
    /// GGA fix quality 0, or 6/7/8 not allowed.
    FixQuality,
    /// An invalid report from one input while another's value is fresh.
    InvalidFromOtherSource,
    /// A TTM without a target number.
    NoTargetNumber,
    /// A TTM reference target (R): not a ship to avoid.
    ReferenceTarget,
    /// A relative TTM bearing while own heading is not fresh.
    NeedsOwnHeading,
    /// A value the plausibility gates do not believe.
    Implausible(Implausible),
    /// A magnetic heading (HDG, HDM) with no variation from any sentence or
    /// the configuration.
    NoVariation,
    /// Own ship's AIS (VDO, or a VDM with own MMSI): never a target.
    OwnShipAis,
    /// An AIS fragment out of order or whose group was gone: the message dropped.
    AisFragmentLost,
    /// An AIS message whose bits are not a message of its type.
    AisPayload,
}

impl Ignored {
    pub fn as_str(self) -> &'static str {
        match self {
            Ignored::NotUsed => "not used",
            Ignored::NoValue => "no valid value",
            Ignored::FixQuality => "fix quality not accepted",
            Ignored::InvalidFromOtherSource => "invalid report while another input's value is fresh",
            Ignored::NoTargetNumber => "TTM without target number",
            Ignored::ReferenceTarget => "TTM reference target",
            Ignored::NeedsOwnHeading => "relative TTM bearing without own heading",
            Ignored::Implausible(why) => why.as_str(),
            Ignored::NoVariation => "magnetic heading without a variation",
            Ignored::OwnShipAis => "own ship's AIS",
            Ignored::AisFragmentLost => "AIS message with a lost fragment",
            Ignored::AisPayload => "AIS message too short or of no known type",
        }
    }
}

/// A target as the snapshot sees it, at the snapshot's instant.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetView {
    pub key: TargetKey,
    /// [`TargetKey::id`]: the number plans and alarms use.
    pub id: u32,
    pub name: Option<String>,
    pub tracking: Tracking,
    /// Target minus own position, metres.
    pub rel: Vec2,
    /// True velocity over the water, m/s (None: no usable vector).
    pub vel: Option<Vec2>,
    /// Seconds since the last report.
    pub age: f64,
    /// CPA and TCPA on straight courses (None without own or target motion).
    pub cpa: Option<Cpa>,
    /// The radar target this is, or is fused with.
    pub radar: Option<TargetKey>,
    /// Who the ship is, when AIS reports it.
    pub ais: Option<AisIdentity>,
}

impl TargetView {
    /// Range, metres.
    pub fn range(&self) -> f64 {
        self.rel.norm()
    }
    /// Whether a plan must avoid this target.
    pub fn is_planned(&self) -> bool {
        self.tracking == Tracking::Tracked && self.vel.is_some()
    }

    /// The target as advisories name it: `TGT 3 / MMSI 230123456 "NORDIC
    /// STAR"` (radar and AIS), `TGT 3` (radar), `MMSI 230123456 "NORDIC
    /// STAR"` (AIS), the name only when known.
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if let Some(k) = &self.radar {
            parts.push(format!("TGT {}", k.id()));
        }
        if let Some(a) = &self.ais {
            parts.push(format!("MMSI {:09}", a.mmsi));
        }
        if parts.is_empty() {
            parts.push(format!("TGT {}", self.id));
        }
        let mut s = parts.join(" / ");
        if let Some(n) = self.name.as_deref().filter(|_| self.ais.is_some()) {
            s.push_str(&format!(" \"{n}\""));
        }
        s
    }
}

/// The number plans and alarms use for an AIS target: its MMSI, which no
/// radar target's number reaches (those stay below 65 536 000), or for an
/// MMSI below 100 000 000 (a group or coast station's form) one billion
/// more.
pub fn ais_id(mmsi: u32) -> u32 {
    if mmsi >= 100_000_000 { mmsi } else { 1_000_000_000 + mmsi }
}

/// One consistent picture at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The instant, seconds on the daemon's clock.
    pub now: f64,
    pub own: OwnShip,
    /// The plane's origin (the first valid fix).
    pub origin: Option<LatLon>,
    /// Every live target, in key order.
    pub targets: Vec<TargetView>,
}

/// The state: latest reports of own ship and every target.
#[derive(Debug, Clone)]
pub struct Tracker {
    freshness: Freshness,
    gga: GgaPolicy,
    own: OwnTrack,
    targets: Targets,
    gates: plausibility::Gates,
    ais_config: AisConfig,
    fusion_config: FusionConfig,
    fragments: Fragments,
    ais: AisTargets,
    fusion: Fusion,
}

impl Tracker {
    /// A tracker with the default `[limits]`.
    pub fn new(freshness: Freshness, gga: GgaPolicy) -> Tracker {
        let limits = crate::config::Config::default_limits();
        Tracker::with_limits(freshness, gga, limits)
    }

    /// The same tracker with these AIS and fusion settings.
    pub fn with_ais(mut self, ais: AisConfig, fusion: FusionConfig) -> Tracker {
        self.ais = AisTargets::new(ais.own_mmsi);
        self.ais_config = ais;
        self.fusion_config = fusion;
        self
    }

    /// A tracker that believes no value beyond `limits`.
    pub fn with_limits(freshness: Freshness, gga: GgaPolicy, limits: PlausibleLimits) -> Tracker {
        Tracker {
            freshness,
            gga,
            own: OwnTrack::default(),
            targets: Targets::default(),
            gates: plausibility::Gates::new(limits),
            ais_config: AisConfig::default(),
            fusion_config: FusionConfig::default(),
            fragments: Fragments::default(),
            ais: AisTargets::default(),
            fusion: Fusion::default(),
        }
    }

    /// The inputs whose values are not believed now (they keep failing the
    /// plausibility gates).
    pub fn distrusted(&self, now: f64) -> Vec<SourceId> {
        self.gates.distrusted(now)
    }

    /// The same tracker believing the own-ship sensors `sensors` names
    /// (the default: every source, in the order of [`Sensors::default`]).
    pub fn with_sensors(mut self, sensors: Sensors) -> Tracker {
        self.own = OwnTrack::new(sensors);
        self
    }

    /// Applies one sentence from input `src`, received at `now`, once the
    /// plausibility gates believe it.
    pub fn apply(&mut self, sentence: &Sentence, src: SourceId, now: f64) -> Changed {
        let f = &self.freshness;
        let own_now = self.own.at(now, f);
        let believed = plausibility::Believed {
            own: &own_now,
            frame: self.own.frame(),
            targets: &self.targets,
            target_limit_s: f.target_s,
        };
        if let Err(why) = self.gates.check(sentence, src, now, &believed) {
            return Changed::Ignored(Ignored::Implausible(why));
        }
        let own = |r: Result<(), Ignored>, q| match r {
            Ok(()) => Changed::OwnShip(q),
            Err(why) => Changed::Ignored(why),
        };
        match sentence {
            Sentence::Gga(g) => own(self.own.apply_gga(g, src, now, &self.gga, f), Quantity::Position),
            Sentence::Hdt(h) => own(self.own.apply_hdt(h, src, now, f), Quantity::Heading),
            Sentence::Ths(t) => own(self.own.apply_ths(t, src, now, f), Quantity::Heading),
            Sentence::Rot(r) => own(self.own.apply_rot(r, src, now, f), Quantity::Rate),
            Sentence::Vhw(v) => own(self.own.apply_vhw(v, src, now, f), Quantity::Speed),
            Sentence::Rmc(r) => own(self.own.apply_rmc(r, src, now, &self.gga, f), Quantity::Position),
            Sentence::Gll(g) => own(self.own.apply_gll(g, src, now, &self.gga, f), Quantity::Position),
            Sentence::Vtg(v) => own(self.own.apply_vtg(v, src, now, &self.gga, f), Quantity::Speed),
            Sentence::Hdg(h) => own(self.own.apply_hdg(h, src, now, f), Quantity::Heading),
            Sentence::Hdm(h) => own(self.own.apply_hdm(h, src, now, f), Quantity::Heading),
            Sentence::Ttm(t) => {
                let o = self.own.at(now, f);
                self.targets.expire(now, f.target_s);
                let changed = match self.targets.apply_ttm(t, src, now, o.heading.fresh(), o.velocity()) {
                    Ok(TargetChange::Updated(k)) => Changed::Target(k),
                    Ok(TargetChange::Removed(k)) => Changed::TargetRemoved(k),
                    Err(why) => Changed::Ignored(why),
                };
                if !matches!(changed, Changed::Ignored(_)) {
                    self.fuse(now);
                }
                changed
            }
            Sentence::Vdm(v) => self.apply_ais(v, src, false, now),
            Sentence::Vdo(v) => self.apply_ais(v, src, true, now),
            Sentence::Ack(a) => Changed::Acknowledged(a.alarm),
            _ => Changed::Ignored(Ignored::NotUsed),
        }
    }

    /// One VDM/VDO fragment: joined with the others of its message, and the
    /// whole message applied to the AIS targets.
    fn apply_ais(&mut self, v: &crate::nmea::Vdm, src: SourceId, own: bool, now: f64) -> Changed {
        let bits = match self.fragments.push(v, src, own, now) {
            Ok(b) => b,
            Err(FragmentError::Pending) => return Changed::AisFragment,
            Err(FragmentError::Lost) => return Changed::Ignored(Ignored::AisFragmentLost),
            Err(FragmentError::Payload(_)) => return Changed::Ignored(Ignored::AisPayload),
        };
        let Ok(message) = AisMessage::decode(&bits) else { return Changed::Ignored(Ignored::AisPayload) };
        self.ais.expire(now, &self.ais_config);
        let last = self
            .ais
            .get(message.mmsi())
            .filter(|s| !AisTargets::is_stale(s, now, &self.ais_config))
            .and_then(|s| s.position.map(|(at, heard)| (at, s.velocity(), heard)));
        // Own ship's VDO is never a target: nothing to judge it against.
        if !own && let Err(why) = self.gates.check_ais(&message, last, now) {
            return Changed::Ignored(Ignored::Implausible(why));
        }
        match self.ais.apply(&message, src, own, now) {
            Ok(AisChange::Position(mmsi)) => {
                self.fuse(now);
                Changed::AisTarget(mmsi)
            }
            Ok(AisChange::Static(mmsi)) => Changed::AisTarget(mmsi),
            Err(why) => Changed::Ignored(why),
        }
    }

    /// Re-pairs radar and AIS targets at `now` (both carried to it).
    fn fuse(&mut self, now: f64) {
        let radar: Vec<Candidate<TargetKey>> = self
            .radar_views(now)
            .into_iter()
            .map(|v| Candidate { key: v.key, pos: v.rel, vel: v.vel })
            .collect();
        let Some(ais) = self.ais_views(now) else { return };
        // Stale AIS targets too: a pair holds while its AIS target is only
        // late (the radar's position is then used), not gone.
        let ais: Vec<Candidate<u32>> = ais
            .into_iter()
            .filter_map(|v| Some(Candidate { key: v.ais.as_ref()?.mmsi, pos: v.rel, vel: v.vel }))
            .collect();
        self.fusion.update(&radar, &ais, &self.fusion_config);
    }

    /// Every radar target at `now`.
    fn radar_views(&self, now: f64) -> Vec<TargetView> {
        let f = &self.freshness;
        let own_vel = self.own.at(now, f).velocity();
        self.targets
            .live(now, f.target_s)
            .map(|(key, t)| {
                let dt = now - t.at;
                let rel = match t.rel_vel {
                    Some(rv) if dt > 0.0 => t.rel + rv * dt,
                    _ => t.rel,
                };
                let cpa = match (t.vel, own_vel) {
                    (Some(v), Some(ov)) => Some(cpa(rel, v - ov)),
                    _ => None,
                };
                TargetView {
                    key: *key,
                    id: key.id(),
                    name: t.name.clone(),
                    tracking: t.tracking,
                    rel,
                    vel: t.vel,
                    age: dt.max(0.0),
                    cpa,
                    radar: Some(*key),
                    ais: None,
                }
            })
            .collect()
    }

    /// Every AIS target with a position at `now`, placed against own
    /// ship's fresh position; None while that is not known.
    fn ais_views(&self, now: f64) -> Option<Vec<TargetView>> {
        let own = self.own.at(now, &self.freshness);
        let own_pos = own.position.fresh()?.pos;
        let frame = self.own.frame()?;
        let own_vel = own.velocity();
        let views = self
            .ais
            .live(now, &self.ais_config)
            .filter_map(|s| {
                let (latlon, at) = s.position?;
                let dt = now - at;
                let vel = s.velocity();
                let mut pos = frame.to_local(latlon);
                if let Some(v) = vel.filter(|_| dt > 0.0) {
                    pos += v * dt;
                }
                let rel = pos - own_pos;
                let cpa = match (vel, own_vel) {
                    (Some(v), Some(ov)) => Some(cpa(rel, v - ov)),
                    _ => None,
                };
                let stale = AisTargets::is_stale(s, now, &self.ais_config);
                Some(TargetView {
                    key: TargetKey { source: SourceId::AIS, number: s.slot },
                    id: ais_id(s.identity.mmsi),
                    name: s.identity.name.clone(),
                    tracking: if stale { Tracking::Stale } else { Tracking::Tracked },
                    rel,
                    vel,
                    age: dt.max(0.0),
                    cpa,
                    radar: None,
                    ais: Some(s.identity.clone()),
                })
            })
            .collect();
        Some(views)
    }

    /// The world at `now`: own ship read against the freshness limits, every
    /// target carried forward to `now` with its CPA and TCPA. A radar target
    /// and the AIS target fused with it are one target: the preferred
    /// source's position and motion while it is current (else the other's),
    /// the radar's number, AIS's identity.
    pub fn snapshot(&self, now: f64) -> World {
        let own = self.own.at(now, &self.freshness);
        let mut targets = self.radar_views(now);
        let mut ais = self.ais_views(now).unwrap_or_default();
        for t in targets.iter_mut() {
            let Some(mmsi) = self.fusion.mmsi_of(&t.key) else { continue };
            let Some(i) = ais.iter().position(|a| a.ais.as_ref().is_some_and(|x| x.mmsi == mmsi)) else {
                continue;
            };
            let a = ais.remove(i);
            let use_ais = match self.fusion_config.prefer {
                Preferred::Ais => a.tracking == Tracking::Tracked || t.tracking != Tracking::Tracked,
                Preferred::Radar => t.tracking != Tracking::Tracked && a.tracking == Tracking::Tracked,
            };
            if use_ais {
                t.rel = a.rel;
                t.vel = a.vel;
                t.age = a.age;
                t.cpa = a.cpa;
                t.tracking = a.tracking;
            }
            t.name = a.name.or(t.name.take());
            t.ais = a.ais;
        }
        targets.extend(ais);
        World { now, own, origin: self.own.frame().map(|fr| fr.origin()), targets }
    }

    /// AIS fragment counts (joined, lost, timed out).
    pub fn fragment_counts(&self) -> FragmentCounts {
        self.fragments.counts()
    }

    /// Radar/AIS pairs held now.
    pub fn fused_pairs(&self) -> Vec<(TargetKey, u32)> {
        self.fusion.pairs().collect()
    }

    /// Targets held (live or not yet expired).
    pub fn target_count(&self) -> usize {
        self.targets.len()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::nmea::ais::AisMessage;
    use crate::nmea::tests_support::line;
    use crate::units::{Knots, NauticalMiles};

    /// A checksummed sentence from its body.
    pub(crate) fn sentence(body: &str) -> String {
        format!("${body}*{:02X}", crate::nmea::checksum(body.as_bytes()))
    }

    fn tracker() -> Tracker {
        let c = crate::config::Config::from_toml("").unwrap();
        Tracker::new(c.freshness, c.gga)
    }

    fn feed(t: &mut Tracker, lines: &[&str], now: f64) -> Vec<Changed> {
        lines.iter().map(|l| t.apply(&line(&sentence(l)), SourceId(0), now)).collect()
    }

    const OWN_000_10KN: [&str; 4] = [
        "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,",
        "HEHDT,0.0,T",
        "TIROT,0.0,A",
        "VWVHW,,T,,M,10.0,N,18.5,K",
    ];

    #[test]
    fn own_ship_fresh_then_stale_per_quantity() {
        let mut t = tracker();
        let ch = feed(&mut t, &OWN_000_10KN, 100.0);
        assert_eq!(
            ch,
            [
                Changed::OwnShip(Quantity::Position),
                Changed::OwnShip(Quantity::Heading),
                Changed::OwnShip(Quantity::Rate),
                Changed::OwnShip(Quantity::Speed)
            ]
        );
        let w = t.snapshot(101.0);
        let s = w.own.valid().expect("all fresh");
        assert_eq!(s.heading, 0.0);
        assert!((s.speed - Knots(10.0).mps()).abs() < 1e-12);
        // Dead-reckoned one second north from the origin fix.
        assert!((s.pos.north - Knots(10.0).mps()).abs() < 1e-9 && s.pos.east.abs() < 1e-9);
        assert!((w.origin.unwrap().lat_deg - 54.5).abs() < 1e-12);
        // Heading and rate go stale after 2 s, position after 5 s, speed after 10 s.
        let w = t.snapshot(102.5);
        assert!(w.own.valid().is_none());
        let p: Vec<Quantity> = w.own.problems().into_iter().map(|(q, _)| q).collect();
        assert_eq!(p, [Quantity::Heading, Quantity::Rate]);
        let p = t.snapshot(111.0).own.problems();
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|(_, why)| *why == "STALE"));
    }

    #[test]
    fn invalid_reports() {
        let mut t = tracker();
        feed(&mut t, &OWN_000_10KN, 0.0);
        // Quality 0, and 6 (dead reckoning) unless allowed: invalid.
        for gga in [
            "GPGGA,120001.00,5430.0000,N,01840.0000,E,0,08,0.9,10.0,M,30.0,M,,",
            "GPGGA,120001.00,5430.0000,N,01840.0000,E,6,08,0.9,10.0,M,30.0,M,,",
            "GPGGA,120001.00,5430.0000,N,01840.0000,E,8,08,0.9,10.0,M,30.0,M,,",
        ] {
            feed(&mut t, &OWN_000_10KN, 0.0);
            assert_eq!(feed(&mut t, &[gga], 0.5), [Changed::Ignored(Ignored::FixQuality)]);
            assert!(matches!(t.snapshot(0.5).own.position, Reading::Invalid { .. }), "{gga}");
        }
        let c = crate::config::Config::from_toml("[gga]\nallow_dead_reckoning = true\n").unwrap();
        let mut dr = Tracker::new(c.freshness, c.gga);
        let ch = feed(&mut dr, &["GPGGA,120001.00,5430.0000,N,01840.0000,E,6,08,0.9,10.0,M,30.0,M,,"], 0.0);
        assert_eq!(ch, [Changed::OwnShip(Quantity::Position)]);
        // Empty HDT, THS mode V, ROT status V: the quantity is invalid.
        feed(&mut t, &OWN_000_10KN, 1.0);
        feed(&mut t, &["HEHDT,,T", "TIROT,3.0,V"], 1.5);
        let o = t.snapshot(1.5).own;
        assert!(matches!(o.heading, Reading::Invalid { .. }) && matches!(o.rate, Reading::Invalid { .. }));
        feed(&mut t, &["GNTHS,12.0,A"], 1.6);
        assert!((t.snapshot(1.6).own.heading.fresh().unwrap() - 12f64.to_radians()).abs() < 1e-12);
        feed(&mut t, &["GNTHS,12.0,V"], 1.7);
        assert!(!t.snapshot(1.7).own.heading.is_fresh());
        // An invalid report from a second input does not blank a fresh value.
        feed(&mut t, &OWN_000_10KN, 2.0);
        let hdt = line(&sentence("HEHDT,,T"));
        assert_eq!(t.apply(&hdt, SourceId(1), 2.1), Changed::Ignored(Ignored::InvalidFromOtherSource));
        assert!(t.snapshot(2.1).own.heading.is_fresh());
    }

    #[test]
    fn rot_and_vhw_units() {
        let mut t = tracker();
        feed(&mut t, &["TIROT,-30.0,A", "VWVHW,,T,,M,,N,18.52,K"], 0.0);
        let o = t.snapshot(0.0).own;
        assert!((o.rate.fresh().unwrap() + 0.5f64.to_radians()).abs() < 1e-12);
        assert!((o.speed.fresh().unwrap() - 18.52 / 3.6).abs() < 1e-12);
    }

    /// TTM from own ship's figures: range and bearing, and the target's
    /// vector as the true one (`T`) or the relative motion vector (`R`).
    fn ttm(
        n: u16,
        range_nm: f64,
        brg: f64,
        spd_kn: f64,
        crs: f64,
        refs: (char, char),
        status: char,
    ) -> String {
        format!(
            "RATTM,{n:02},{range_nm:.3},{brg:.1},{},{spd_kn:.2},{crs:.1},{},,,N,,{status},,,A",
            refs.0, refs.1
        )
    }

    /// Own ship at `course`/`speed`, and one target on a relative course and
    /// speed, sent both as its true vector and as the relative one.
    fn arpa_case(
        own_course: f64,
        own_kn: f64,
        range_nm: f64,
        brg: f64,
        rel_course: f64,
        rel_kn: f64,
    ) -> [Cpa; 2] {
        let own_v = Vec2::velocity(Knots(own_kn).mps(), own_course.to_radians());
        let rel_v = Vec2::velocity(Knots(rel_kn).mps(), rel_course.to_radians());
        let true_v = own_v + rel_v;
        let (tc, tk) = (true_v.bearing().to_degrees(), Knots::from_mps(true_v.norm()).0);
        let own = [
            "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,".to_string(),
            format!("HEHDT,{own_course:.1},T"),
            "TIROT,0.0,A".to_string(),
            format!("VWVHW,,T,,M,{own_kn:.1},N,,K"),
        ];
        let mut out = [Cpa { distance: 0.0, tcpa: 0.0 }; 2];
        let rel_c = crate::units::wrap_course((rel_course - own_course).to_radians()).to_degrees();
        for (i, l) in [
            ttm(1, range_nm, brg, tk, tc, ('T', 'T'), 'T'),
            ttm(1, range_nm, brg, rel_kn, rel_c, ('T', 'R'), 'T'),
        ]
        .iter()
        .enumerate()
        {
            let mut t = tracker();
            let own: Vec<&str> = own.iter().map(String::as_str).collect();
            feed(&mut t, &own, 0.0);
            assert_eq!(
                feed(&mut t, &[l], 0.0),
                [Changed::Target(TargetKey { source: SourceId(0), number: 1 })]
            );
            out[i] = t.snapshot(0.0).targets[0].cpa.expect("cpa");
        }
        out
    }

    // The four test scenarios of the IMO ARPA performance standard
    // (resolution A.823(19), Annex 1; kept by MSC.192(79)): own course and
    // speed, target range and bearing, and the target's relative course and
    // speed. The expected CPA and TCPA follow in closed form.
    #[test]
    fn imo_arpa_test_scenarios() {
        let nm = NauticalMiles(1.0).metres();
        for (own_c, own_kn, range, brg, rel_c, rel_kn, cpa_nm, tcpa_min) in [
            // 1: own 000/10 kn, target 8 nm ahead closing at 20 kn on 180: collision in 24 min.
            (0.0, 10.0, 8.0, 0.0, 180.0, 20.0, 0.0, 24.0),
            // 2: own 000/10 kn, target 1 nm ahead moving 090 at 10 kn relative: CPA now, 1 nm.
            (0.0, 10.0, 1.0, 0.0, 90.0, 10.0, 1.0, 0.0),
            // 3: own 000/5 kn, target 8 nm on 045 closing on 225 at 20 kn.
            (0.0, 5.0, 8.0, 45.0, 225.0, 20.0, 0.0, 24.0),
            // 4: own 000/25 kn, the same relative motion.
            (0.0, 25.0, 8.0, 45.0, 225.0, 20.0, 0.0, 24.0),
            // And with own heading 090 (relative vectors turn with it).
            (
                90.0,
                12.0,
                6.0,
                30.0,
                250.0,
                15.0,
                6.0 * (40f64.to_radians()).sin(),
                6.0 * 40f64.to_radians().cos() / 15.0 * 60.0,
            ),
        ] {
            for c in arpa_case(own_c, own_kn, range, brg, rel_c, rel_kn) {
                // The TTM fields carry 3 decimals of nm and 0.1 degree.
                assert!((c.distance - cpa_nm * nm).abs() < 20.0, "{own_c} {brg}: cpa {} m", c.distance);
                assert!((c.tcpa - tcpa_min * 60.0).abs() < 3.0, "{own_c} {brg}: tcpa {} s", c.tcpa);
            }
        }
    }

    #[test]
    fn target_lifecycle() {
        let mut t = tracker();
        feed(&mut t, &OWN_000_10KN, 0.0);
        let k = |n| TargetKey { source: SourceId(0), number: n };
        // Relative bearing: 10 deg to starboard of heading 000.
        let l = ttm(3, 2.0, 10.0, 10.0, 180.0, ('R', 'T'), 'T');
        assert_eq!(feed(&mut t, &[&l], 0.0), [Changed::Target(k(3))]);
        let w = t.snapshot(0.0);
        assert!((w.targets[0].rel.bearing().to_degrees() - 10.0).abs() < 1e-9);
        assert!(w.targets[0].is_planned());
        // Carried forward: 10 kn south against own 10 kn north, 20 s later.
        let w = t.snapshot(20.0);
        let closing = 2.0 * Knots(10.0).mps() * 20.0;
        assert!((w.targets[0].rel.north - (2.0 * 1852.0 * 10f64.to_radians().cos() - closing)).abs() < 1e-6);
        // Q: shown, not planned.
        feed(&mut t, &[&ttm(4, 3.0, 90.0, 5.0, 270.0, ('T', 'T'), 'Q')], 1.0);
        let w = t.snapshot(1.0);
        assert_eq!(w.targets.len(), 2);
        assert!(!w.targets[1].is_planned() && w.targets[1].tracking == Tracking::Acquiring);
        // L removes; R (reference target) is refused and removes.
        assert_eq!(
            feed(&mut t, &[&ttm(3, 2.0, 10.0, 10.0, 180.0, ('T', 'T'), 'L')], 2.0),
            [Changed::TargetRemoved(k(3))]
        );
        let r = "RATTM,04,3.0,90.0,T,0.0,0.0,T,,,N,,T,R,,A";
        assert_eq!(feed(&mut t, &[r], 2.0), [Changed::Ignored(Ignored::ReferenceTarget)]);
        assert!(t.snapshot(2.0).targets.is_empty());
        // Timeout: 30 s by default.
        feed(&mut t, &[&ttm(5, 3.0, 90.0, 5.0, 270.0, ('T', 'T'), 'T')], 10.0);
        assert_eq!(t.snapshot(40.0).targets.len(), 1);
        assert!(t.snapshot(40.5).targets.is_empty());
        // Targets of two inputs with the same number are two targets.
        let l = line(&sentence(&ttm(5, 1.0, 0.0, 1.0, 0.0, ('T', 'T'), 'T')));
        assert_eq!(
            t.apply(&l, SourceId(1), 11.0),
            Changed::Target(TargetKey { source: SourceId(1), number: 5 })
        );
        let ids: Vec<u32> = t.snapshot(11.0).targets.iter().map(|x| x.id).collect();
        assert_eq!(ids, [5, 1005]);
    }

    #[test]
    fn relative_bearing_needs_own_heading() {
        let mut t = tracker();
        let l = ttm(3, 2.0, 10.0, 10.0, 180.0, ('R', 'T'), 'T');
        assert_eq!(feed(&mut t, &[&l], 0.0), [Changed::Ignored(Ignored::NeedsOwnHeading)]);
        // A true target without own motion: placed, but no CPA.
        feed(&mut t, &[&ttm(3, 2.0, 10.0, 10.0, 180.0, ('T', 'T'), 'T')], 0.0);
        let w = t.snapshot(0.0);
        assert!(w.targets[0].cpa.is_none() && w.targets[0].vel.is_some());
    }

    #[test]
    fn ack_and_unused() {
        let mut t = tracker();
        assert_eq!(feed(&mut t, &["BNACK,101"], 0.0), [Changed::Acknowledged(101)]);
        assert_eq!(feed(&mut t, &["IIRSA,10.5,A,,V"], 0.0), [Changed::Ignored(Ignored::NotUsed)]);
    }

    /// The VDM lines of one AIS message, from our encoder.
    fn vdm_lines(m: &AisMessage, vdo: bool) -> Vec<String> {
        let (payload, fill) = m.encode().unwrap().to_armour();
        let parts = crate::nmea::ais::fragment(&payload, fill, crate::nmea::ais::FRAGMENT_CHARS);
        let n = parts.len() as u8;
        parts
            .into_iter()
            .enumerate()
            .map(|(i, (p, f))| {
                let v = crate::nmea::Vdm {
                    fragments: n,
                    fragment: i as u8 + 1,
                    sequence: (n > 1).then_some(1),
                    channel: Some(b'A'),
                    payload: p,
                    fill_bits: f,
                };
                let s = if vdo { Sentence::Vdo(v) } else { Sentence::Vdm(v) };
                crate::nmea::encode(&s, &crate::nmea::Talker::new("AI").unwrap()).unwrap()
            })
            .collect()
    }

    fn ais_feed(t: &mut Tracker, m: &AisMessage, vdo: bool, now: f64) -> Vec<Changed> {
        vdm_lines(m, vdo).iter().map(|l| t.apply(&line(l.trim_end()), SourceId(1), now)).collect()
    }

    fn class_a(mmsi: u32, lat: f64, lon: f64, kn: f64, cog: f64) -> AisMessage {
        use crate::units::Degrees;
        let mut p = crate::nmea::ais::ClassAPosition::under_way(
            mmsi,
            Degrees(lat),
            Degrees(lon),
            Knots(kn),
            Degrees(cog),
        );
        p.motion.second = 0;
        AisMessage::ClassA(p)
    }

    /// A ship 2 nm north of own ship's fix heading south at 12 kn, first by
    /// AIS alone, then also by radar: one target, AIS's position and
    /// identity under the radar's number; own ship's VDO is never a target.
    #[test]
    fn ais_targets_in_the_plane_and_fused_with_radar() {
        let mut t = tracker();
        let lat = 54.5 + 2.0 / 60.0;
        // Heard before own ship's first fix: kept, placed once the fix arrives.
        assert_eq!(
            ais_feed(&mut t, &class_a(230_123_456, lat, 18.0 + 40.0 / 60.0, 12.0, 180.0), false, 0.0),
            [Changed::AisTarget(230_123_456)]
        );
        assert!(t.snapshot(0.0).targets.is_empty());
        feed(&mut t, &OWN_000_10KN, 0.0);
        let statics = AisMessage::StaticVoyage(crate::nmea::ais::StaticVoyage {
            repeat: 0,
            mmsi: 230_123_456,
            imo: None,
            call_sign: Some("OJAB2".into()),
            name: Some("NORDIC STAR".into()),
            ship_type: Some(70),
            dimensions: None,
            draught: None,
            destination: None,
        });
        assert_eq!(
            ais_feed(&mut t, &statics, false, 0.5),
            [Changed::AisFragment, Changed::AisTarget(230_123_456)]
        );
        ais_feed(&mut t, &class_a(230_123_456, lat, 18.0 + 40.0 / 60.0, 12.0, 180.0), false, 1.0);
        // Own ship's transponder: never a target.
        assert_eq!(
            ais_feed(&mut t, &class_a(257_000_000, 54.5, 18.0 + 40.0 / 60.0, 10.0, 0.0), true, 1.0),
            [Changed::Ignored(Ignored::OwnShipAis)]
        );
        let w = t.snapshot(1.0);
        assert_eq!(w.targets.len(), 1);
        let a = &w.targets[0];
        // 2 minutes of latitude north of the fix, less own ship's second at 10 kn.
        let north = crate::geo::LocalFrame::new(w.origin.unwrap())
            .to_local(crate::geo::LatLon { lat_deg: lat, lon_deg: 18.0 + 40.0 / 60.0 })
            .north;
        assert!(
            (a.rel.north - (north - Knots(10.0).mps())).abs() < 0.5 && a.rel.east.abs() < 0.5,
            "{:?}",
            a.rel
        );
        assert!((a.vel.unwrap().north + Knots(12.0).mps()).abs() < 1e-9);
        assert!(a.is_planned() && a.radar.is_none());
        assert_eq!((a.id, a.label()), (230_123_456, "MMSI 230123456 \"NORDIC STAR\"".to_string()));
        let closing = (Knots(10.0).mps() + Knots(12.0).mps()) * a.cpa.unwrap().tcpa;
        assert!((closing - a.rel.north).abs() < 1e-6);
        // The radar sees it 60 m off, true vector 181 deg / 12.4 kn.
        let range_nm = (a.rel.north - 60.0) / 1852.0;
        feed(&mut t, &[&ttm(3, range_nm, 0.0, 12.4, 181.0, ('T', 'T'), 'T')], 1.0);
        assert_eq!(t.fused_pairs(), [(TargetKey { source: SourceId(0), number: 3 }, 230_123_456)]);
        let w = t.snapshot(1.0);
        assert_eq!(w.targets.len(), 1, "{:?}", w.targets);
        let f = &w.targets[0];
        assert_eq!((f.id, f.label()), (3, "TGT 3 / MMSI 230123456 \"NORDIC STAR\"".to_string()));
        assert!((f.rel.north - a.rel.north).abs() < 1e-9, "AIS's position is preferred");
        // Radar preferred: the radar's position, AIS's identity.
        let c = crate::config::Config::from_toml("[fusion]\nprefer = \"radar\"\n").unwrap();
        let mut r = Tracker::new(c.freshness, c.gga).with_ais(c.ais, c.fusion);
        feed(&mut r, &OWN_000_10KN, 0.0);
        ais_feed(&mut r, &statics, false, 0.5);
        ais_feed(&mut r, &class_a(230_123_456, lat, 18.0 + 40.0 / 60.0, 12.0, 180.0), false, 1.0);
        feed(&mut r, &[&ttm(3, range_nm, 0.0, 12.4, 181.0, ('T', 'T'), 'T')], 1.0);
        let w = r.snapshot(1.0);
        assert_eq!(w.targets.len(), 1);
        assert!((w.targets[0].rel.north - (a.rel.north - 60.0)).abs() < 2.0 && w.targets[0].ais.is_some());
        // AIS silent, the radar still reporting: past 3 intervals of 10 s
        // the fused target takes the radar's position, still one target.
        feed(&mut t, &OWN_000_10KN, 31.5);
        let dr = a.rel.north - Knots(12.0).mps() * 30.5;
        feed(&mut t, &[&ttm(3, (dr - 60.0) / 1852.0, 0.0, 12.4, 181.0, ('T', 'T'), 'T')], 31.5);
        let w = t.snapshot(31.5);
        assert_eq!(w.targets.len(), 1, "{:?}", w.targets);
        assert!((w.targets[0].rel.north - (dr - 60.0)).abs() < 1.0 && w.targets[0].is_planned());
        assert_eq!(w.targets[0].ais.as_ref().map(|i| i.mmsi), Some(230_123_456));
        let mut solo = tracker();
        feed(&mut solo, &OWN_000_10KN, 0.0);
        ais_feed(&mut solo, &class_a(230_123_456, lat, 18.0 + 40.0 / 60.0, 12.0, 180.0), false, 0.0);
        feed(&mut solo, &OWN_000_10KN, 30.5);
        assert_eq!(solo.snapshot(30.5).targets[0].tracking, Tracking::Stale);
        assert!(!solo.snapshot(30.5).targets[0].is_planned());
        feed(&mut solo, &OWN_000_10KN, 60.5);
        assert!(solo.snapshot(60.5).targets.is_empty());
    }
}
