//! The simulated ships' AIS transponders: each target sends its class A
//! position (type 1) at the reporting interval its speed calls for and its
//! static data (type 5, two fragments) every 6 minutes, or as a class B CS
//! unit ([`AisUnit::B`]) its position (type 18) every 30 s under way and
//! its static data (type 24, parts A and B) every 6 minutes; own ship's
//! transponder (class A) its own position as VDO. What goes out instead of, or
//! beside, the ARPA's TTM is [`TargetWire`].
//!
//! Positions are the true ones (AIS reports GNSS positions; the ARPA's
//! noise does not apply), written at AIS's resolution: 1/10000 minute,
//! 0.1 kn, 0.1 degree.

use super::simulation::Simulation;
use crate::nmea::ais::{
    self, AisMessage, ClassAPosition, ClassBPosition, Dimensions, NavStatus, StaticB, StaticVoyage,
};
use crate::nmea::{Sentence, Talker, Vdm};
use crate::state::ais::{AisClass, expected_interval};
use crate::units::{Degrees, Knots};

/// How the simulator reports the targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum TargetWire {
    /// ARPA TTM sentences only.
    #[default]
    Ttm,
    /// AIS VDM messages only (types 1 and 5).
    Ais,
    /// Both, for the same ships.
    Both,
}

impl TargetWire {
    pub fn sends_ttm(self) -> bool {
        self != TargetWire::Ais
    }
    pub fn sends_ais(self) -> bool {
        self != TargetWire::Ttm
    }
}

/// The class of the targets' AIS transponders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum AisUnit {
    /// Class A: types 1 and 5, at class A's intervals.
    #[default]
    A,
    /// Class B CS: types 18 and 24, at class B's intervals.
    B,
}

/// The talker of an AIS transponder (mobile station).
pub const AIS: Talker = Talker::Standard(*b"AI");

/// The simulated targets' MMSIs: Denmark's MID (219), where the paper's
/// situations lie, then the scenario id.
pub const TARGET_MMSI_BASE: u32 = 219_000_000;
/// Own ship's MMSI.
pub const OWN_MMSI: u32 = 219_999_999;

/// Seconds between type 5 reports (ITU-R M.1371-5 Table 4: 6 minutes).
pub const STATIC_INTERVAL_S: f64 = 360.0;

/// Seconds between one target's first report and the next target's, so
/// the transponders do not all speak in the same 0.1 s tick.
const STAGGER_S: f64 = 0.1;

/// The MMSI of scenario target `id`.
pub fn target_mmsi(id: u32) -> u32 {
    TARGET_MMSI_BASE + id % 1_000_000
}

/// When each transponder next reports.
#[derive(Debug, Clone, Default)]
pub struct Transponders {
    /// (next position, next static) per target, scenario order.
    next: Vec<(f64, f64)>,
    own_next: f64,
    /// The next multi-fragment sequence id, 0-9.
    sequence: u8,
    /// Alternates the channel, as transponders do.
    channel_b: bool,
}

fn class_a(mmsi: u32, lat_lon: crate::geo::LatLon, speed: f64, course: f64) -> AisMessage {
    let cog = Degrees::course_from_radians(course);
    let (lat, lon) = (Degrees(lat_lon.lat_deg), Degrees(lat_lon.lon_deg));
    let mut p = ClassAPosition::under_way(mmsi, lat, lon, Knots::from_mps(speed), cog);
    p.motion.heading = Some(Degrees(cog.0.round() % 360.0));
    AisMessage::ClassA(p)
}

/// A class B CS unit's type 18 position report.
fn class_b(mmsi: u32, lat_lon: crate::geo::LatLon, speed: f64, course: f64) -> AisMessage {
    let cog = Degrees::course_from_radians(course);
    let (lat, lon) = (Degrees(lat_lon.lat_deg), Degrees(lat_lon.lon_deg));
    let mut p = ClassBPosition::under_way(mmsi, lat, lon, Knots::from_mps(speed), cog);
    p.motion.heading = Some(Degrees(cog.0.round() % 360.0));
    AisMessage::ClassB(p)
}

/// Target `id`'s static data, call sign and dimensions as its class sends
/// them: one type 5, or type 24's parts A and B.
fn static_data(unit: AisUnit, mmsi: u32, id: u32) -> Vec<AisMessage> {
    let call_sign = Some(format!("OZ{:04}", id % 10_000));
    let name = Some(format!("TARGET {id}"));
    let dimensions = Some(Dimensions { to_bow: 120, to_stern: 30, to_port: 12, to_starboard: 12 });
    match unit {
        AisUnit::A => vec![AisMessage::StaticVoyage(StaticVoyage {
            repeat: 0,
            mmsi,
            imo: None,
            call_sign,
            name,
            ship_type: Some(70),
            dimensions,
            draught: Some(8.0),
            destination: None,
        })],
        AisUnit::B => vec![
            AisMessage::StaticB(StaticB {
                repeat: 0,
                mmsi,
                part: Some(0),
                name,
                ship_type: None,
                call_sign: None,
                dimensions: None,
            }),
            AisMessage::StaticB(StaticB {
                repeat: 0,
                mmsi,
                part: Some(1),
                name: None,
                ship_type: Some(37),
                call_sign,
                dimensions,
            }),
        ],
    }
}

impl Transponders {
    /// The VDM (or VDO) sentences of one message.
    fn sentences(&mut self, m: &AisMessage, own: bool) -> Vec<(Talker, Sentence)> {
        let Some(bits) = m.encode() else { return Vec::new() };
        let (payload, fill) = bits.to_armour();
        let parts = ais::fragment(&payload, fill, ais::FRAGMENT_CHARS);
        let n = parts.len() as u8;
        let sequence = (n > 1).then(|| {
            let s = self.sequence;
            self.sequence = (s + 1) % 10;
            s
        });
        self.channel_b = !self.channel_b;
        let channel = Some(if self.channel_b { b'B' } else { b'A' });
        parts
            .into_iter()
            .enumerate()
            .map(|(i, (payload, fill_bits))| {
                let v = Vdm { fragments: n, fragment: i as u8 + 1, sequence, channel, payload, fill_bits };
                (AIS, if own { Sentence::Vdo(v) } else { Sentence::Vdm(v) })
            })
            .collect()
    }
}

impl Simulation {
    /// The AIS sentences due at `now`: each target's position at its
    /// reporting interval, its static data every 6 minutes, own ship's
    /// VDO; none unless [`TargetWire::sends_ais`], or while the sensors
    /// are silent.
    pub fn ais_sentences(&mut self, now: f64) -> Vec<(Talker, Sentence)> {
        if !self.options().targets.sends_ais() || self.sensors_silent() || !now.is_finite() {
            return Vec::new();
        }
        let ids = self.target_ids();
        let positions = self.target_positions();
        let velocities = self.target_velocities();
        let frame = *self.frame();
        let (own_pos, own_speed, own_psi) = (self.own_position(), self.own_speed(), self.own().psi);
        let unit = self.options().ais_class;
        let mut tx = std::mem::take(&mut self.transponders);
        if tx.next.len() != ids.len() {
            tx.next = (0..ids.len()).map(|i| (i as f64 * STAGGER_S, i as f64 * STAGGER_S)).collect();
        }
        let mut out = Vec::new();
        // Half a tick: a time due in decimal is due, whatever its rounding.
        let due = |t: f64| t <= now + 0.05;
        for (i, ((id, pos), vel)) in ids.iter().zip(&positions).zip(&velocities).enumerate() {
            let mmsi = target_mmsi(*id);
            let (next_pos, next_static) = tx.next[i];
            if due(next_pos) {
                let (m, class) = match unit {
                    AisUnit::A => {
                        (class_a(mmsi, frame.to_latlon(pos.1), vel.norm(), vel.bearing()), AisClass::A)
                    }
                    AisUnit::B => {
                        (class_b(mmsi, frame.to_latlon(pos.1), vel.norm(), vel.bearing()), AisClass::BCs)
                    }
                };
                out.extend(tx.sentences(&m, false));
                let kn = Knots::from_mps(vel.norm()).0;
                let interval =
                    expected_interval(class, Some(kn), Some(NavStatus::UNDER_WAY_USING_ENGINE), false);
                tx.next[i].0 =
                    next_pos + interval * ((now - next_pos) / interval).floor().max(0.0) + interval;
            }
            if due(next_static) {
                for m in static_data(unit, mmsi, *id) {
                    out.extend(tx.sentences(&m, false));
                }
                tx.next[i].1 = next_static
                    + STATIC_INTERVAL_S * (((now - next_static) / STATIC_INTERVAL_S).floor().max(0.0) + 1.0);
            }
        }
        if due(tx.own_next) {
            let m = class_a(OWN_MMSI, own_pos, own_speed, own_psi);
            out.extend(tx.sentences(&m, true));
            let kn = Knots::from_mps(own_speed).0;
            let interval =
                expected_interval(AisClass::A, Some(kn), Some(NavStatus::UNDER_WAY_USING_ENGINE), false);
            tx.own_next = now + interval;
        }
        self.transponders = tx;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::{DecodeOptions, FramerOptions, decode_line, encode};
    use crate::scenario::Scenario;
    use crate::sim::SimOptions;
    use crate::sim::record::TICK_S;
    use crate::state::SourceId;
    use crate::state::ais::Fragments;

    fn j2(targets: TargetWire) -> Simulation {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
        let options = SimOptions { targets, ..SimOptions::default() };
        Simulation::new(&Scenario::load(std::path::Path::new(path)).unwrap(), options)
    }

    /// Ten minutes of the j = 2 situation as AIS: every line decodes, the
    /// reports come at the interval of each ship's speed, type 5 every 6
    /// minutes in two fragments that join, own ship only as VDO, and the
    /// positions are the ships' true ones.
    #[test]
    fn targets_as_ais_at_their_reporting_intervals() {
        let mut sim = j2(TargetWire::Ais);
        let mut f = Fragments::default();
        let mut positions: std::collections::BTreeMap<u32, Vec<f64>> = Default::default();
        let (mut statics, mut vdo, mut ttm) = (0, 0, 0);
        for k in 0..6000 {
            if k > 0 {
                sim.step(TICK_S);
            }
            let now = sim.time();
            for (talker, s) in sim.sensor_sentences(now) {
                let line = encode(&s, &talker).unwrap();
                assert!(line.len() <= crate::nmea::MAX_SENTENCE_LEN, "{line}");
                let back = decode_line(line.trim_end(), &FramerOptions::default(), &DecodeOptions::default())
                    .unwrap();
                let (v, own) = match back {
                    Sentence::Vdm(v) => (v, false),
                    Sentence::Vdo(v) => (v, true),
                    Sentence::Ttm(_) => {
                        ttm += 1;
                        continue;
                    }
                    _ => continue,
                };
                let Ok(bits) = f.push(&v, SourceId(0), own, now) else { continue };
                match AisMessage::decode(&bits).unwrap() {
                    AisMessage::ClassA(p) if own => {
                        assert_eq!(p.mmsi, OWN_MMSI);
                        vdo += 1;
                    }
                    AisMessage::ClassA(p) => {
                        let id = p.mmsi - TARGET_MMSI_BASE;
                        let truth = sim.target_positions().into_iter().find(|t| t.0 == id).unwrap().1;
                        let at = sim.frame().to_local(crate::geo::LatLon {
                            lat_deg: p.motion.lat.unwrap().0,
                            lon_deg: p.motion.lon.unwrap().0,
                        });
                        // 1/10000 minute is 0.19 m of latitude.
                        assert!((at - truth).norm() < 0.5, "{id}: {at:?} {truth:?}");
                        positions.entry(id).or_default().push(now);
                    }
                    AisMessage::StaticVoyage(s) => {
                        assert_eq!(s.name, Some(format!("TARGET {}", s.mmsi - TARGET_MMSI_BASE)));
                        statics += 1;
                    }
                    other => panic!("{other:?}"),
                }
            }
        }
        assert_eq!(ttm, 0);
        let n = sim.target_ids().len();
        assert_eq!(statics, 2 * n, "at 0 and 360 s");
        assert_eq!(f.counts().joined, 2 * n as u64);
        // Own ship at 20 kn: every 6 s.
        assert_eq!(vdo, 100);
        for (id, v) in sim.target_ids().iter().zip(sim.target_velocities()) {
            let kn = Knots::from_mps(v.norm()).0;
            let want = if kn > 23.0 {
                2.0
            } else if kn > 14.0 {
                6.0
            } else {
                10.0
            };
            let times = &positions[id];
            for w in times.windows(2) {
                assert!((w[1] - w[0] - want).abs() < 1e-6, "target {id} at {kn} kn: {w:?}");
            }
            assert_eq!(times.len() as f64, (600.0 / want).ceil(), "target {id}");
        }
    }

    /// Class B CS: type 18 every 30 s (the j = 2 ships are all above 2 kn),
    /// type 24 parts A and B at 0 and 360 s, which the state takes as a
    /// class B CS ship with its name, call sign and dimensions.
    #[test]
    fn class_b_targets_send_types_18_and_24() {
        let options = SimOptions { targets: TargetWire::Ais, ais_class: AisUnit::B, ..SimOptions::default() };
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
        let mut sim = Simulation::new(&Scenario::load(std::path::Path::new(path)).unwrap(), options);
        let mut f = Fragments::default();
        let mut ships = crate::state::ais::AisTargets::new(Some(OWN_MMSI));
        let (mut t18, mut a24, mut b24) = (0, 0, 0);
        for k in 0..6000 {
            if k > 0 {
                sim.step(TICK_S);
            }
            let now = sim.time();
            for (talker, s) in sim.sensor_sentences(now) {
                let line = encode(&s, &talker).unwrap();
                let back = decode_line(line.trim_end(), &FramerOptions::default(), &DecodeOptions::default())
                    .unwrap();
                let Sentence::Vdm(v) = back else { continue };
                let Ok(bits) = f.push(&v, SourceId(0), false, now) else { continue };
                let m = AisMessage::decode(&bits).unwrap();
                match &m {
                    AisMessage::ClassB(p) => {
                        assert!(p.carrier_sense);
                        t18 += 1;
                    }
                    AisMessage::StaticB(s) if s.part == Some(0) => a24 += 1,
                    AisMessage::StaticB(_) => b24 += 1,
                    other => panic!("{other:?}"),
                }
                ships.apply(&m, SourceId(0), false, now).unwrap();
            }
        }
        let n = sim.target_ids().len();
        assert_eq!((t18, a24, b24), (20 * n, 2 * n, 2 * n));
        for id in sim.target_ids() {
            let s = ships.get(target_mmsi(id)).unwrap();
            assert_eq!(s.identity.class, AisClass::BCs);
            assert_eq!(s.interval(), 30.0);
            assert_eq!(s.identity.name, Some(format!("TARGET {id}")));
            assert!(s.identity.call_sign.is_some() && s.identity.dimensions.is_some());
        }
    }

    #[test]
    fn both_sends_ttm_and_ais_for_the_same_ships() {
        let mut sim = j2(TargetWire::Both);
        // The transponders speak a tick apart.
        let mut s = sim.sensor_sentences(0.0);
        sim.step(TICK_S);
        s.extend(sim.sensor_sentences(sim.time()));
        let n = sim.target_ids().len();
        assert_eq!(s.iter().filter(|(_, s)| matches!(s, Sentence::Ttm(_))).count(), n);
        // A type 1 each (one sentence), a type 5 each (two), own VDO.
        assert_eq!(s.iter().filter(|(_, s)| matches!(s, Sentence::Vdm(_))).count(), 3 * n);
        assert_eq!(s.iter().filter(|(_, s)| matches!(s, Sentence::Vdo(_))).count(), 1);
        let mut ttm = j2(TargetWire::Ttm);
        assert!(
            ttm.sensor_sentences(0.0).iter().all(|(_, s)| !matches!(s, Sentence::Vdm(_) | Sentence::Vdo(_)))
        );
    }
}
