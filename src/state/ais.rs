//! AIS targets: fragments joined into messages, and every other ship's
//! latest position, motion and identity, keyed by MMSI.
//!
//! A message of more than one fragment is put back together from VDM/VDO
//! sentences of the same input, sequence id and channel, in order. Several
//! groups may be open at once (interleaved); a fragment out of order, a
//! group restarted before it ended, or a group not finished within
//! [`FRAGMENT_TIMEOUT_S`] is dropped whole and counted in
//! [`FragmentCounts`]: a message with a lost fragment is never read.
//!
//! Positions are kept as latitude and longitude and put into the local
//! plane only by the snapshot, so a target heard before own ship's first
//! fix is placed correctly once it arrives. Not-available values (heading
//! 511, SOG 102.3, COG 360, lon 181, lat 91) are absent; a ship without a
//! position is not a target yet. Own ship's VDO, and any VDM with own
//! ship's MMSI, never becomes a target.
//!
//! Freshness follows the reporting intervals of ITU-R M.1371-5 Table 1
//! (the IMO's): a target is stale (shown, not planned) after
//! `stale_after` times the interval its last report implies, and gone
//! after `lost_after` times it. Pure: `now` is always an argument.

use super::{Ignored, SourceId};
use crate::config::AisConfig;
use crate::geo::{LatLon, Vec2};
use crate::nmea::Vdm;
use crate::nmea::ais::{AisMessage, Bits, Dimensions, NavStatus, PayloadError};
use crate::units::{Degrees, Knots};
use std::collections::BTreeMap;

/// Seconds within which a message's fragments must all arrive. A
/// transponder sends them in consecutive slots (26.7 ms each) and a
/// receiver relays them at once; 5 s still covers a multiplexer that
/// buffers a second or two.
pub const FRAGMENT_TIMEOUT_S: f64 = 5.0;

/// Open fragment groups held at most; a flood of first fragments that never
/// finish cannot grow memory past this (the oldest is dropped and counted).
pub const MAX_OPEN_GROUPS: usize = 64;

/// Seconds a ship heard only by static data (type 5 or 24, no position)
/// is remembered: two of type 5's 6-minute intervals.
pub const STATIC_ONLY_KEEP_S: f64 = 720.0;

/// AIS targets held at most (a busy port has a few hundred in range); past
/// it, the one heard longest ago is dropped.
pub const MAX_AIS_TARGETS: usize = 2000;

/// What happened to fragments, counted for the daemon's statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FragmentCounts {
    /// Messages put together from more than one fragment.
    pub joined: u64,
    /// Groups dropped for a missing, repeated or out-of-order fragment.
    pub lost: u64,
    /// Groups dropped unfinished after [`FRAGMENT_TIMEOUT_S`].
    pub timed_out: u64,
    /// Groups dropped to stay within [`MAX_OPEN_GROUPS`].
    pub overflow: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct GroupKey {
    source: SourceId,
    own: bool,
    sequence: Option<u8>,
    channel: Option<u8>,
}

#[derive(Debug, Clone)]
struct Group {
    fragments: u8,
    next: u8,
    bits: Bits,
    started: f64,
}

/// The fragments of messages not yet whole.
#[derive(Debug, Clone, Default)]
pub struct Fragments {
    open: BTreeMap<GroupKey, Group>,
    counts: FragmentCounts,
}

/// Why a fragment gave no message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FragmentError {
    /// The fragment is kept until the rest arrive.
    Pending,
    /// It broke its group (out of order, or its group is gone): both dropped.
    Lost,
    /// Its payload is not six-bit armour, or has too many fill bits.
    Payload(PayloadError),
}

impl Fragments {
    /// Adds one fragment from input `source` (`own`: a VDO); the whole
    /// message's bits when this was its last fragment.
    pub fn push(&mut self, v: &Vdm, source: SourceId, own: bool, now: f64) -> Result<Bits, FragmentError> {
        self.expire(now);
        let bits = Bits::from_armour(v.payload.as_bytes(), v.fill_bits).map_err(FragmentError::Payload)?;
        if v.fragments <= 1 {
            return Ok(bits);
        }
        let key = GroupKey { source, own, sequence: v.sequence, channel: v.channel };
        if v.fragment == 1 {
            if self.open.remove(&key).is_some() {
                // A new message under the same id: the old one lost its end.
                self.counts.lost += 1;
            }
            if self.open.len() >= MAX_OPEN_GROUPS {
                let oldest =
                    self.open.iter().min_by(|a, b| a.1.started.total_cmp(&b.1.started)).map(|(k, _)| *k);
                if let Some(k) = oldest {
                    self.open.remove(&k);
                    self.counts.overflow += 1;
                }
            }
            self.open.insert(key, Group { fragments: v.fragments, next: 2, bits, started: now });
            return Err(FragmentError::Pending);
        }
        let Some(mut g) = self.open.remove(&key) else {
            // Its first fragment never came (or its group was dropped).
            self.counts.lost += 1;
            return Err(FragmentError::Lost);
        };
        if g.fragments != v.fragments || g.next != v.fragment {
            self.counts.lost += 1;
            return Err(FragmentError::Lost);
        }
        g.bits.extend(&bits);
        if v.fragment == v.fragments {
            self.counts.joined += 1;
            return Ok(g.bits);
        }
        g.next += 1;
        self.open.insert(key, g);
        Err(FragmentError::Pending)
    }

    /// Drops groups older than [`FRAGMENT_TIMEOUT_S`] (or from the future,
    /// on a replay clock that went back).
    pub fn expire(&mut self, now: f64) {
        let before = self.open.len();
        self.open
            .retain(|_, g| now - g.started <= FRAGMENT_TIMEOUT_S && g.started <= now + FRAGMENT_TIMEOUT_S);
        self.counts.timed_out += (before - self.open.len()) as u64;
    }

    pub fn counts(&self) -> FragmentCounts {
        self.counts
    }
    /// Groups waiting for more fragments.
    pub fn open(&self) -> usize {
        self.open.len()
    }
}

/// Which kind of station sent a ship's last position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AisClass {
    /// Types 1, 2, 3.
    A,
    /// Type 18 from a SOTDMA unit.
    BSotdma,
    /// Type 18 from a carrier-sense unit, and type 19.
    BCs,
    /// Type 27 only (no recent high-resolution report).
    LongRange,
}

// Reporting intervals of ITU-R M.1371-5, Table 1, seconds.
/// Class A at anchor or moored, moving no faster than 3 kn.
const A_STATIONARY_S: f64 = 180.0;
/// Class A, 0-14 kn (3 1/3 s while changing course).
const A_SLOW_S: f64 = 10.0;
const A_SLOW_TURNING_S: f64 = 10.0 / 3.0;
/// Class A, 14-23 kn (2 s while changing course).
const A_MEDIUM_S: f64 = 6.0;
/// Class A above 23 kn, and 14-23 kn while changing course.
const A_FAST_S: f64 = 2.0;
/// Class B (both kinds) at 2 kn or less.
const B_SLOW_S: f64 = 180.0;
/// Class B CS above 2 kn, and SOTDMA at 2-14 kn.
const B_S: f64 = 30.0;
/// Class B SOTDMA at 14-23 kn, and above.
const B_SOTDMA_MEDIUM_S: f64 = 15.0;
const B_SOTDMA_FAST_S: f64 = 5.0;
/// Type 27 is broadcast every 3 minutes.
const LONG_RANGE_S: f64 = 180.0;

/// The interval at which a ship reporting `sog` knots (None: not
/// available, read as under way slowly) is to send its next position.
pub fn expected_interval(
    class: AisClass,
    sog_kn: Option<f64>,
    status: Option<NavStatus>,
    turning: bool,
) -> f64 {
    let kn = sog_kn.unwrap_or(0.0);
    match class {
        AisClass::A if status.is_some_and(NavStatus::is_stationary) && kn <= 3.0 => A_STATIONARY_S,
        AisClass::A if kn > 23.0 => A_FAST_S,
        AisClass::A if kn > 14.0 => {
            if turning {
                A_FAST_S
            } else {
                A_MEDIUM_S
            }
        }
        AisClass::A => {
            if turning {
                A_SLOW_TURNING_S
            } else {
                A_SLOW_S
            }
        }
        AisClass::BSotdma | AisClass::BCs if kn <= 2.0 => B_SLOW_S,
        AisClass::BCs => B_S,
        AisClass::BSotdma if kn > 23.0 => B_SOTDMA_FAST_S,
        AisClass::BSotdma if kn > 14.0 => B_SOTDMA_MEDIUM_S,
        AisClass::BSotdma => B_S,
        AisClass::LongRange => LONG_RANGE_S,
    }
}

/// Who a ship is, from its static messages, and its heading.
#[derive(Debug, Clone, PartialEq)]
pub struct AisIdentity {
    pub mmsi: u32,
    pub name: Option<String>,
    pub call_sign: Option<String>,
    pub ship_type: Option<u8>,
    pub dimensions: Option<Dimensions>,
    /// True heading, radians; None when not available.
    pub heading: Option<f64>,
    pub class: AisClass,
}

/// One ship as AIS last reported it.
#[derive(Debug, Clone, PartialEq)]
pub struct AisShip {
    pub identity: AisIdentity,
    pub source: SourceId,
    /// The last position and when it arrived.
    pub position: Option<(LatLon, f64)>,
    /// Speed over ground, m/s.
    pub sog: Option<f64>,
    /// Course over ground, radians.
    pub cog: Option<f64>,
    pub status: Option<NavStatus>,
    pub turning: bool,
    /// The last time anything was heard from it.
    pub heard: f64,
    /// The number of its [`super::TargetKey`] (on [`SourceId::AIS`]).
    pub slot: u16,
}

impl AisShip {
    /// Velocity over ground, m/s: none without SOG, or without COG unless
    /// the ship is stopped.
    pub fn velocity(&self) -> Option<Vec2> {
        match (self.sog, self.cog) {
            (Some(s), Some(c)) => Some(Vec2::velocity(s, c)),
            (Some(0.0), None) => Some(Vec2::ZERO),
            _ => None,
        }
    }

    /// Seconds between the position reports its last one implies.
    pub fn interval(&self) -> f64 {
        let kn = self.sog.map(|s| Knots::from_mps(s).0);
        expected_interval(self.identity.class, kn, self.status, self.turning)
    }
}

/// A position report in SI, whichever message type carried it.
struct Report {
    class: AisClass,
    lat: Option<Degrees>,
    lon: Option<Degrees>,
    sog: Option<Knots>,
    cog: Option<Degrees>,
    heading: Option<Degrees>,
    status: Option<NavStatus>,
    turning: bool,
}

/// What one message did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AisChange {
    /// A ship's position (and motion) was updated.
    Position(u32),
    /// Only its identity or dimensions.
    Static(u32),
}

/// Every AIS ship heard, by MMSI.
#[derive(Debug, Clone, Default)]
pub struct AisTargets {
    ships: BTreeMap<u32, AisShip>,
    own_mmsi: Option<u32>,
}

impl AisTargets {
    pub fn new(own_mmsi: Option<u32>) -> AisTargets {
        AisTargets { ships: BTreeMap::new(), own_mmsi }
    }

    /// Own ship's MMSI, configured or learnt from its VDO.
    pub fn own_mmsi(&self) -> Option<u32> {
        self.own_mmsi
    }

    /// Applies a whole message from input `src` (`own`: from a VDO).
    pub fn apply(
        &mut self,
        m: &AisMessage,
        src: SourceId,
        own: bool,
        now: f64,
    ) -> Result<AisChange, Ignored> {
        let mmsi = m.mmsi();
        if own {
            if matches!(m, AisMessage::ClassA(_) | AisMessage::ClassB(_) | AisMessage::ClassBExtended(..)) {
                self.own_mmsi = Some(mmsi);
            }
            self.ships.remove(&mmsi);
            return Err(Ignored::OwnShipAis);
        }
        if self.own_mmsi == Some(mmsi) {
            return Err(Ignored::OwnShipAis);
        }
        let report = match m {
            AisMessage::ClassA(p) => Some(Report {
                class: AisClass::A,
                lat: p.motion.lat,
                lon: p.motion.lon,
                sog: p.motion.sog,
                cog: p.motion.cog,
                heading: p.motion.heading,
                status: Some(p.status),
                turning: p.is_turning(),
            }),
            AisMessage::ClassB(p) | AisMessage::ClassBExtended(p, _) => Some(Report {
                class: if p.carrier_sense || matches!(m, AisMessage::ClassBExtended(..)) {
                    AisClass::BCs
                } else {
                    AisClass::BSotdma
                },
                lat: p.motion.lat,
                lon: p.motion.lon,
                sog: p.motion.sog,
                cog: p.motion.cog,
                heading: p.motion.heading,
                status: None,
                turning: false,
            }),
            AisMessage::LongRange(l) if !l.not_current => Some(Report {
                class: AisClass::LongRange,
                lat: l.lat,
                lon: l.lon,
                sog: l.sog,
                cog: l.cog,
                heading: None,
                status: Some(l.status),
                turning: false,
            }),
            AisMessage::LongRange(_) => return Err(Ignored::NoValue),
            AisMessage::StaticVoyage(_) | AisMessage::StaticB(_) => None,
            AisMessage::Other { .. } => return Err(Ignored::NotUsed),
        };
        self.make_room(mmsi);
        let slot = self.free_slot(mmsi);
        let ship = self.ships.entry(mmsi).or_insert_with(|| AisShip {
            identity: AisIdentity {
                mmsi,
                name: None,
                call_sign: None,
                ship_type: None,
                dimensions: None,
                heading: None,
                class: AisClass::A,
            },
            source: src,
            position: None,
            sog: None,
            cog: None,
            status: None,
            turning: false,
            heard: now,
            slot,
        });
        ship.heard = now;
        let id = &mut ship.identity;
        match m {
            AisMessage::StaticVoyage(s) => {
                id.name = s.name.clone().or(id.name.take());
                id.call_sign = s.call_sign.clone().or(id.call_sign.take());
                id.ship_type = s.ship_type.or(id.ship_type);
                id.dimensions = s.dimensions.or(id.dimensions);
            }
            AisMessage::StaticB(s) | AisMessage::ClassBExtended(_, s) => {
                id.name = s.name.clone().or(id.name.take());
                id.call_sign = s.call_sign.clone().or(id.call_sign.take());
                id.ship_type = s.ship_type.or(id.ship_type);
                id.dimensions = s.dimensions.or(id.dimensions);
            }
            _ => {}
        }
        let Some(r) = report else { return Ok(AisChange::Static(mmsi)) };
        // A long-range report is coarse (1/10 minute, whole knots): it
        // stands in only when no better report is current.
        if r.class == AisClass::LongRange
            && ship.identity.class != AisClass::LongRange
            && ship.position.is_some_and(|(_, at)| now - at <= ship.interval())
        {
            return Err(Ignored::NotUsed);
        }
        let (Some(lat), Some(lon)) = (r.lat, r.lon) else {
            // No position: the ship is known, its track unchanged.
            return Err(Ignored::NoValue);
        };
        ship.identity.class = r.class;
        ship.identity.heading = r.heading.map(Degrees::radians);
        ship.position = Some((LatLon { lat_deg: lat.0, lon_deg: lon.0 }, now));
        ship.sog = r.sog.map(Knots::mps);
        ship.cog = r.cog.map(Degrees::radians);
        ship.status = r.status;
        ship.turning = r.turning;
        ship.source = src;
        Ok(AisChange::Position(mmsi))
    }

    /// The lowest slot number no ship holds, or the ship's own.
    fn free_slot(&self, mmsi: u32) -> u16 {
        if let Some(s) = self.ships.get(&mmsi) {
            return s.slot;
        }
        let mut taken: Vec<u16> = self.ships.values().map(|s| s.slot).collect();
        taken.sort_unstable();
        let mut n = 1u16;
        for t in taken {
            if t == n {
                n = n.saturating_add(1);
            } else if t > n {
                break;
            }
        }
        n
    }

    fn make_room(&mut self, mmsi: u32) {
        if self.ships.len() < MAX_AIS_TARGETS || self.ships.contains_key(&mmsi) {
            return;
        }
        let oldest = self.ships.iter().min_by(|a, b| a.1.heard.total_cmp(&b.1.heard)).map(|(k, _)| *k);
        if let Some(k) = oldest {
            self.ships.remove(&k);
        }
    }

    /// Drops ships past `lost_after` intervals, and static-only ones after
    /// [`STATIC_ONLY_KEEP_S`].
    pub fn expire(&mut self, now: f64, cfg: &AisConfig) {
        self.ships.retain(|_, s| match s.position {
            Some((_, at)) => now - at <= cfg.lost_after * s.interval(),
            None => now - s.heard <= STATIC_ONLY_KEEP_S,
        });
    }

    /// Every ship with a position, not yet gone at `now`.
    pub fn live<'a>(&'a self, now: f64, cfg: &'a AisConfig) -> impl Iterator<Item = &'a AisShip> + 'a {
        self.ships
            .values()
            .filter(move |s| s.position.is_some_and(|(_, at)| now - at <= cfg.lost_after * s.interval()))
    }

    /// Whether a ship's last position is older than `stale_after` intervals.
    pub fn is_stale(ship: &AisShip, now: f64, cfg: &AisConfig) -> bool {
        ship.position.is_none_or(|(_, at)| now - at > cfg.stale_after * ship.interval())
    }

    pub fn get(&self, mmsi: u32) -> Option<&AisShip> {
        self.ships.get(&mmsi)
    }
    pub fn len(&self) -> usize {
        self.ships.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ships.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::ais::{ClassAPosition, Motion, StaticVoyage};

    fn vdm(fragments: u8, fragment: u8, sequence: Option<u8>, channel: u8, payload: &str, fill: u8) -> Vdm {
        Vdm {
            fragments,
            fragment,
            sequence,
            channel: Some(channel),
            payload: payload.into(),
            fill_bits: fill,
        }
    }

    const T5_1: &str = "53aDpaT000010;CKKB0h4Q8TpLDr222222222216<P:656rd07Tai0CKk5hD";
    const T5_2: &str = "Q1C`8888880";
    const T5B_1: &str = "53a=JT41haoI0GKSG6058=@T>1=Dq8U<F222220V1pR847<:0<hCDm1DQ0CH8888";
    const T5B_2: &str = "8888882";

    fn name_of(b: Bits) -> Option<String> {
        match AisMessage::decode(&b) {
            Ok(AisMessage::StaticVoyage(s)) => s.name,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn interleaved_groups_join_by_sequence_and_channel() {
        let mut f = Fragments::default();
        let s = SourceId(0);
        assert_eq!(f.push(&vdm(2, 1, Some(7), b'B', T5_1, 0), s, false, 0.0), Err(FragmentError::Pending));
        // Another message under another id, and one under the same id on the other channel.
        assert_eq!(f.push(&vdm(2, 1, Some(2), b'B', T5B_1, 0), s, false, 0.1), Err(FragmentError::Pending));
        assert_eq!(f.push(&vdm(2, 1, Some(7), b'A', T5B_1, 0), s, false, 0.1), Err(FragmentError::Pending));
        // A one-fragment message in between passes straight through.
        assert!(f.push(&vdm(1, 1, None, b'A', "13aDp<PP000IwSlN?Wm@0?wN2<1T", 0), s, false, 0.2).is_ok());
        assert_eq!(
            name_of(f.push(&vdm(2, 2, Some(2), b'B', T5B_2, 2), s, false, 0.3).unwrap()).as_deref(),
            Some("ARCTIC SUNRISE")
        );
        assert_eq!(
            name_of(f.push(&vdm(2, 2, Some(7), b'B', T5_2, 2), s, false, 0.3).unwrap()).as_deref(),
            Some("LAHRINGEN")
        );
        assert_eq!(
            name_of(f.push(&vdm(2, 2, Some(7), b'A', T5B_2, 2), s, false, 0.4).unwrap()).as_deref(),
            Some("ARCTIC SUNRISE")
        );
        // The same id on another input is another group.
        assert_eq!(
            f.push(&vdm(2, 1, Some(7), b'B', T5_1, 0), SourceId(1), false, 0.5),
            Err(FragmentError::Pending)
        );
        assert_eq!(f.push(&vdm(2, 2, Some(7), b'B', T5_2, 2), s, false, 0.5), Err(FragmentError::Lost));
        assert_eq!(f.counts(), FragmentCounts { joined: 3, lost: 1, timed_out: 0, overflow: 0 });
        assert_eq!(f.open(), 1);
    }

    #[test]
    fn lost_and_late_fragments_drop_their_group() {
        let mut f = Fragments::default();
        let s = SourceId(0);
        // Fragment 2 of 3 lost: 3 arrives out of order, the group goes.
        f.push(&vdm(3, 1, Some(1), b'A', "5", 0), s, false, 0.0).unwrap_err();
        assert_eq!(f.push(&vdm(3, 3, Some(1), b'A', "5", 0), s, false, 0.1), Err(FragmentError::Lost));
        assert_eq!(f.open(), 0);
        // A second message under the same id before the first ended.
        f.push(&vdm(2, 1, Some(4), b'A', T5_1, 0), s, false, 1.0).unwrap_err();
        f.push(&vdm(2, 1, Some(4), b'A', T5_1, 0), s, false, 1.1).unwrap_err();
        assert_eq!(
            name_of(f.push(&vdm(2, 2, Some(4), b'A', T5_2, 2), s, false, 1.2).unwrap()).as_deref(),
            Some("LAHRINGEN")
        );
        // The end arriving after the timeout finds no group.
        f.push(&vdm(2, 1, Some(5), b'A', T5_1, 0), s, false, 10.0).unwrap_err();
        assert_eq!(
            f.push(&vdm(2, 2, Some(5), b'A', T5_2, 2), s, false, 10.0 + FRAGMENT_TIMEOUT_S + 0.1),
            Err(FragmentError::Lost)
        );
        assert_eq!(f.counts(), FragmentCounts { joined: 1, lost: 3, timed_out: 1, overflow: 0 });
        // Too many fill bits for the payload.
        assert!(matches!(f.push(&vdm(1, 1, None, b'A', "5", 5), s, false, 20.0), Ok(b) if b.len() == 1));
        // A flood of first fragments stays bounded.
        for k in 0..(MAX_OPEN_GROUPS as u16 + 10) {
            f.push(&vdm(2, 1, Some(1), b'A', "5", 0), SourceId(k), false, 30.0).unwrap_err();
        }
        assert_eq!((f.open(), f.counts().overflow), (MAX_OPEN_GROUPS, 10));
    }

    fn class_a(mmsi: u32, kn: Option<f64>, status: u8) -> AisMessage {
        let p = ClassAPosition::under_way(mmsi, Degrees(55.6), Degrees(10.95), Knots(0.0), Degrees(90.0));
        let motion = Motion { sog: kn.map(Knots), accuracy: false, second: 10, ..p.motion };
        AisMessage::ClassA(ClassAPosition { status: NavStatus(status), motion, ..p })
    }

    fn cfg() -> AisConfig {
        AisConfig::default()
    }

    #[test]
    fn reporting_intervals() {
        use AisClass::*;
        assert_eq!(expected_interval(A, Some(0.1), Some(NavStatus::AT_ANCHOR), false), 180.0);
        assert_eq!(expected_interval(A, Some(5.0), Some(NavStatus::AT_ANCHOR), false), 10.0);
        assert_eq!(expected_interval(A, Some(12.0), Some(NavStatus(0)), false), 10.0);
        assert!((expected_interval(A, Some(12.0), Some(NavStatus(0)), true) - 10.0 / 3.0).abs() < 1e-12);
        assert_eq!(expected_interval(A, Some(20.0), None, false), 6.0);
        assert_eq!(expected_interval(A, Some(20.0), None, true), 2.0);
        assert_eq!(expected_interval(A, Some(30.0), None, false), 2.0);
        assert_eq!(expected_interval(BCs, Some(1.0), None, false), 180.0);
        assert_eq!(expected_interval(BCs, Some(20.0), None, false), 30.0);
        assert_eq!(expected_interval(BSotdma, Some(20.0), None, false), 15.0);
        assert_eq!(expected_interval(BSotdma, Some(25.0), None, false), 5.0);
        assert_eq!(expected_interval(LongRange, Some(12.0), None, false), 180.0);
    }

    #[test]
    fn stale_then_gone_by_interval() {
        let c = cfg();
        let mut t = AisTargets::default();
        assert_eq!(
            t.apply(&class_a(230_123_456, Some(12.0), 0), SourceId(0), false, 0.0),
            Ok(AisChange::Position(230_123_456))
        );
        // Moored at 0 kn: 3 minutes between reports.
        t.apply(&class_a(230_000_001, Some(0.0), 5), SourceId(0), false, 0.0).unwrap();
        let under_way = t.get(230_123_456).unwrap().clone();
        assert_eq!(under_way.interval(), 10.0);
        assert!(!AisTargets::is_stale(&under_way, c.stale_after * 10.0, &c));
        assert!(AisTargets::is_stale(&under_way, c.stale_after * 10.0 + 0.1, &c));
        assert_eq!(t.live(c.lost_after * 10.0, &c).count(), 2);
        t.expire(c.lost_after * 10.0 + 0.1, &c);
        assert_eq!(
            t.live(c.lost_after * 10.0 + 0.1, &c).map(|s| s.identity.mmsi).collect::<Vec<_>>(),
            [230_000_001]
        );
        t.expire(c.lost_after * 180.0 + 0.1, &c);
        assert!(t.is_empty());
    }

    #[test]
    fn not_available_is_absent_and_own_ship_never_a_target() {
        let mut t = AisTargets::default();
        let mut m = class_a(230_123_456, None, 0);
        if let AisMessage::ClassA(p) = &mut m {
            p.motion.cog = None;
        }
        t.apply(&m, SourceId(0), false, 0.0).unwrap();
        let s = t.get(230_123_456).unwrap();
        assert_eq!((s.sog, s.cog, s.identity.heading, s.velocity()), (None, None, None, None));
        if let AisMessage::ClassA(p) = &mut m {
            p.motion.lat = None;
        }
        assert_eq!(t.apply(&m, SourceId(0), false, 1.0), Err(Ignored::NoValue));
        // Own ship's VDO teaches its MMSI; a VDM with it is refused too.
        let own = class_a(257_000_000, Some(10.0), 0);
        assert_eq!(t.apply(&own, SourceId(0), true, 2.0), Err(Ignored::OwnShipAis));
        assert_eq!(t.apply(&own, SourceId(0), false, 2.0), Err(Ignored::OwnShipAis));
        assert_eq!((t.own_mmsi(), t.len()), (Some(257_000_000), 1));
    }

    #[test]
    fn static_data_joins_the_position_and_slots_are_reused() {
        let mut t = AisTargets::default();
        let s = AisMessage::StaticVoyage(StaticVoyage {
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
        assert_eq!(t.apply(&s, SourceId(0), false, 0.0), Ok(AisChange::Static(230_123_456)));
        assert_eq!(t.live(0.0, &cfg()).count(), 0);
        t.apply(&class_a(230_123_456, Some(12.0), 0), SourceId(0), false, 1.0).unwrap();
        t.apply(&class_a(230_000_002, Some(12.0), 0), SourceId(0), false, 1.0).unwrap();
        let a = t.get(230_123_456).unwrap();
        assert_eq!((a.identity.name.as_deref(), a.slot), (Some("NORDIC STAR"), 1));
        assert_eq!(t.get(230_000_002).unwrap().slot, 2);
        t.expire(1000.0, &cfg());
        t.apply(&class_a(230_000_003, Some(12.0), 0), SourceId(0), false, 1000.0).unwrap();
        assert_eq!(t.get(230_000_003).unwrap().slot, 1);
    }
}
