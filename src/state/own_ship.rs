//! Own ship: position (projected into the local plane, whose origin is the
//! first valid fix), heading, rate of turn, speed and course over ground,
//! each the latest report with its time. Units become SI here: degrees to
//! radians, degrees per minute to radians per second, knots to m/s.
//!
//! Position comes from GGA, RMC and GLL; heading from HDT, THS, HDG and
//! HDM; rate of turn from ROT, else derived from the heading; speed from
//! VHW, else RMC's or VTG's speed over ground. Which source wins is
//! `[sensors]` (see [`super::sensors`]).
//!
//! An invalid report (GGA quality 0, or 6/7/8 unless allowed; RMC or GLL
//! status V; an FAA mode N, or E/M/S unless GGA's 6/7/8 are allowed; THS
//! mode V; ROT status V; an empty HDT, HDG, HDM or VHW) replaces the
//! value, so a sensor that says it has lost its fix is believed at once,
//! but only when it is the source of the current value or that value is
//! stale: a second GPS that has no fix does not blank the one that has.

use super::freshness::{Latest, Reading, Timed, read};
use super::sensors::{DerivedRate, HeadingSource, RateSource, Sensors, SpeedSource, VariationSource};
use super::{Ignored, SourceId};
use crate::config::{Freshness, GgaPolicy};
use crate::geo::{LatLon, LocalFrame, Vec2};
use crate::nmea::{FaaMode, FixQuality, Gga, Gll, Hdg, Hdm, Hdt, Rmc, Rot, Ths, ThsMode, Validity, Vhw, Vtg};
use crate::units::{Degrees, wrap_course};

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
    /// True heading by sentence kind ([`HeadingSource`] order), radians
    /// clockwise from true north.
    headings: [Option<Latest<f64>>; 4],
    /// The rate derived from each heading kind.
    derived: [DerivedRate; 4],
    /// Rate of turn from a ROT sensor, radians per second, positive turning
    /// to starboard.
    rate: Option<Latest<f64>>,
    /// Speed by source ([`SpeedSource`] order), m/s.
    speeds: [Option<Latest<f64>>; 3],
    /// Course over ground, radians.
    cog: Option<Latest<f64>>,
    /// The latest variation each sentence kind gave (HDG, RMC), radians
    /// east.
    variations: [Option<Latest<f64>>; 2],
    sensors: Sensors,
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
    /// Course over ground from RMC or VTG, radians (not used by plans).
    pub course_over_ground: Reading<f64>,
    /// The heading sentence in use (None: no heading fresh).
    pub heading_source: Option<HeadingSource>,
    /// Where the rate in use comes from.
    pub rate_source: Option<RateSource>,
    /// Where the speed in use comes from: through the water or over ground.
    pub speed_source: Option<SpeedSource>,
    /// Magnetic variation, radians, east positive: what makes magnetic
    /// headings true and true orders magnetic.
    pub variation: Reading<f64>,
    /// Where the variation in use comes from (None: none is fresh).
    pub variation_source: Option<VariationSource>,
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

/// Stores `value` when there is one, else an invalid report (and says so).
fn report<T: Copy>(
    slot: &mut Option<Latest<T>>,
    value: Option<T>,
    src: SourceId,
    now: f64,
    limit: f64,
    why: Ignored,
) -> Result<(), Ignored> {
    match value {
        Some(value) => store(slot, Latest::Value(Timed { value, at: now, source: src }), now, limit),
        None => {
            store(slot, Latest::Invalid { at: now, source: src }, now, limit)?;
            Err(why)
        }
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Whether an FAA mode lets the data be used: N never; estimated, manual
/// and simulated only as GGA's qualities 6, 7 and 8 are allowed; a missing
/// mode (before NMEA 2.3) leaves it to the status.
fn faa_ok(mode: Option<FaaMode>, policy: &GgaPolicy) -> bool {
    match mode {
        None => true,
        Some(FaaMode::NotValid) => false,
        Some(FaaMode::Estimated) => policy.allow_dead_reckoning,
        Some(FaaMode::Manual) => policy.allow_manual,
        Some(FaaMode::Simulator) => policy.allow_simulator,
        Some(_) => true,
    }
}

/// The first source in `order` whose reading is fresh, else the first one
/// ever received (its problem is the one to report).
fn pick<K: Copy, T: Copy>(order: &[K], reading: impl Fn(K) -> Reading<T>) -> (Reading<T>, Option<K>) {
    let mut first_seen = None;
    for &k in order {
        let r = reading(k);
        if r.is_fresh() {
            return (r, Some(k));
        }
        if first_seen.is_none() && !matches!(r, Reading::Missing) {
            first_seen = Some(r);
        }
    }
    (first_seen.unwrap_or(Reading::Missing), None)
}

impl OwnTrack {
    /// An empty track that believes the sensors `sensors` names.
    pub fn new(sensors: Sensors) -> OwnTrack {
        OwnTrack { sensors, ..OwnTrack::default() }
    }

    /// The projection of the plane, set by the first valid fix.
    pub fn frame(&self) -> Option<&LocalFrame> {
        self.frame.as_ref()
    }

    fn position_report(
        &mut self,
        ok: bool,
        lat: Option<Degrees>,
        lon: Option<Degrees>,
        src: SourceId,
        now: f64,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        let latlon = match (lat, lon) {
            (Some(lat), Some(lon))
                if lat.0.is_finite() && lon.0.is_finite() && lat.0.abs() <= 90.0 && lon.0.abs() <= 180.0 =>
            {
                Some(LatLon { lat_deg: lat.0, lon_deg: lon.0 })
            }
            _ => None,
        };
        match (ok, latlon) {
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
                Err(if ok { Ignored::NoValue } else { Ignored::FixQuality })
            }
        }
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
        self.position_report(quality_ok, g.latitude, g.longitude, src, now, f)
    }

    /// RMC: position, and speed and course over ground, all valid only with
    /// status A and an FAA mode allowed; its variation is kept for magnetic
    /// headings either way (it is the chart's, not the fix's).
    pub fn apply_rmc(
        &mut self,
        r: &Rmc,
        src: SourceId,
        now: f64,
        policy: &GgaPolicy,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        self.variation_report(VariationSource::Rmc, r.variation, src, now);
        let ok = r.status == Some(Validity::Valid) && faa_ok(r.mode, policy);
        // The position's answer is RMC's: speed and course follow it.
        let _ =
            self.ground_track(ok.then_some((r.sog.map(|k| k.mps()), r.cog)), SpeedSource::Rmc, src, now, f);
        self.position_report(ok, r.latitude, r.longitude, src, now, f)
    }

    /// GLL: position, valid with status A and an FAA mode allowed.
    pub fn apply_gll(
        &mut self,
        g: &Gll,
        src: SourceId,
        now: f64,
        policy: &GgaPolicy,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        let ok = g.status == Some(Validity::Valid) && faa_ok(g.mode, policy);
        self.position_report(ok, g.latitude, g.longitude, src, now, f)
    }

    /// VTG: speed and course over ground, valid with an FAA mode allowed.
    pub fn apply_vtg(
        &mut self,
        v: &Vtg,
        src: SourceId,
        now: f64,
        policy: &GgaPolicy,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        let ok = faa_ok(v.mode, policy);
        let sog = v.sog.map(|k| k.mps()).or(v.sog_kmh.map(|k| k.mps()));
        self.ground_track(ok.then_some((sog, v.cog_true)), SpeedSource::Vtg, src, now, f)
    }

    /// Speed and course over ground, or None when the sentence says they
    /// are not valid.
    fn ground_track(
        &mut self,
        valid: Option<(Option<f64>, Option<Degrees>)>,
        kind: SpeedSource,
        src: SourceId,
        now: f64,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        let ok = valid.is_some();
        let (sog, cog) = valid.unwrap_or((None, None));
        let cog = cog.map(|d| d.0).and_then(finite).map(|d| wrap_course(d.to_radians()));
        // Course over ground is only a guess: its freshness is position's.
        let _ = report(&mut self.cog, cog, src, now, f.position_s, Ignored::NoValue);
        let sog = sog.and_then(finite).filter(|s| *s >= 0.0);
        let why = if ok { Ignored::NoValue } else { Ignored::FixQuality };
        report(&mut self.speeds[kind.index()], sog, src, now, f.speed_s, why)
    }

    /// A true heading (degrees, or None for an invalid report) of `kind`;
    /// the derived rate of that kind follows it.
    fn heading_report(
        &mut self,
        kind: HeadingSource,
        h: Option<f64>,
        src: SourceId,
        now: f64,
        f: &Freshness,
    ) -> Result<(), Ignored> {
        let k = kind.index();
        let value = h.and_then(finite).map(|deg| wrap_course(deg.to_radians()));
        let r = report(&mut self.headings[k], value, src, now, f.heading_s, Ignored::NoValue);
        match (value, &r) {
            (Some(psi), Ok(())) => {
                self.derived[k].push(psi, now, src, self.sensors.rate_time_constant_s, f.heading_s)
            }
            (None, Ok(()) | Err(Ignored::NoValue)) => self.derived[k].reset(),
            _ => {}
        }
        if !self.sensors.heading_sources.contains(&kind) {
            return r.and(Err(Ignored::NotUsed));
        }
        r
    }

    /// Keeps a sentence's variation (degrees east). An empty field leaves
    /// the last one to go stale: many receivers never fill it.
    fn variation_report(&mut self, kind: VariationSource, v: Option<Degrees>, src: SourceId, now: f64) {
        let slot = match kind {
            VariationSource::Hdg => 0,
            VariationSource::Rmc => 1,
            VariationSource::Config => return,
        };
        if let Some(v) = v.map(|d| d.0).and_then(finite).filter(|d| d.abs() <= 180.0) {
            self.variations[slot] =
                Some(Latest::Value(Timed { value: v.to_radians(), at: now, source: src }));
        }
    }

    /// The variation at `now`: the first source in `[sensors]
    /// variation_sources` that is fresh.
    fn variation_at(&self, now: f64, f: &Freshness) -> (Reading<f64>, Option<VariationSource>) {
        pick(&self.sensors.variation_sources, |k| match k {
            VariationSource::Hdg => read(self.variations[0].as_ref(), now, f.variation_s),
            VariationSource::Rmc => read(self.variations[1].as_ref(), now, f.variation_s),
            VariationSource::Config => match self.sensors.variation {
                Some(value) => Reading::Fresh { value, age: 0.0 },
                None => Reading::Missing,
            },
        })
    }

    /// The variation for a magnetic heading received at `now`, degrees east.
    fn variation_deg(&self, now: f64, f: &Freshness) -> Option<f64> {
        self.variation_at(now, f).0.fresh().map(f64::to_degrees)
    }

    pub fn apply_hdt(&mut self, h: &Hdt, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        self.heading_report(HeadingSource::Hdt, h.heading.map(|d| d.0), src, now, f)
    }

    pub fn apply_ths(&mut self, t: &Ths, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        // Estimated, manual and simulated headings are not a gyro's: only A.
        let ok = t.mode == Some(ThsMode::Autonomous);
        self.heading_report(HeadingSource::Ths, t.heading.filter(|_| ok).map(|d| d.0), src, now, f)
    }

    /// HDG: true = magnetic sensor heading + deviation (0 when not given) +
    /// variation. Without a variation from anywhere it is not used (and
    /// not taken for invalid either: the compass is fine).
    pub fn apply_hdg(&mut self, h: &Hdg, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        self.variation_report(VariationSource::Hdg, h.variation, src, now);
        let Some(mag) = h.heading.map(|d| d.0) else {
            return self.heading_report(HeadingSource::Hdg, None, src, now, f);
        };
        let Some(var) = self.variation_deg(now, f) else { return Err(Ignored::NoVariation) };
        let dev = h.deviation.map_or(0.0, |d| d.0);
        self.heading_report(HeadingSource::Hdg, Some(mag + dev + var), src, now, f)
    }

    /// HDM: true = magnetic heading + own ship's variation (from HDG, RMC
    /// or the configuration, in `variation_sources` order).
    pub fn apply_hdm(&mut self, h: &Hdm, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        let Some(mag) = h.heading.map(|d| d.0) else {
            return self.heading_report(HeadingSource::Hdm, None, src, now, f);
        };
        let Some(var) = self.variation_deg(now, f) else { return Err(Ignored::NoVariation) };
        self.heading_report(HeadingSource::Hdm, Some(mag + var), src, now, f)
    }

    pub fn apply_rot(&mut self, r: &Rot, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        // A missing status letter is taken as valid: the value is what counts.
        let valid = r.status != Some(Validity::Invalid);
        let rate = r.rate.map(|r| r.rad_per_s()).and_then(finite).filter(|_| valid);
        report(&mut self.rate, rate, src, now, f.rate_s, Ignored::NoValue)
    }

    pub fn apply_vhw(&mut self, v: &Vhw, src: SourceId, now: f64, f: &Freshness) -> Result<(), Ignored> {
        let speed = v.speed.map(|k| k.mps()).or(v.speed_kmh.map(|k| k.mps())).and_then(finite);
        // Astern through the water is not a speed a plan can use.
        let speed = speed.filter(|s| *s >= 0.0);
        report(&mut self.speeds[SpeedSource::Vhw.index()], speed, src, now, f.speed_s, Ignored::NoValue)
    }

    /// Own ship at `now`.
    pub fn at(&self, now: f64, f: &Freshness) -> OwnShip {
        let s = &self.sensors;
        let (heading, heading_source) =
            pick(&s.heading_sources, |k| read(self.headings[k.index()].as_ref(), now, f.heading_s));
        let (speed, speed_source) =
            pick(&s.speed_sources, |k| read(self.speeds[k.index()].as_ref(), now, f.speed_s));
        let rot = read(self.rate.as_ref(), now, f.rate_s);
        let derived = heading_source.filter(|_| s.derive_rate).and_then(|k| {
            let (value, at) = self.derived[k.index()].rate()?;
            Some((read(Some(&Latest::Value(Timed { value, at, source: SourceId(0) })), now, f.rate_s), k))
        });
        let (rate, rate_source) = match (rot, derived) {
            (r @ Reading::Fresh { .. }, _) => (r, Some(RateSource::Rot)),
            (_, Some((d @ Reading::Fresh { .. }, k))) => (d, Some(RateSource::Derived(k))),
            (Reading::Missing, Some((d, _))) => (d, None),
            (r, _) => (r, None),
        };
        let course_over_ground = read(self.cog.as_ref(), now, f.position_s);
        let mut position = read(self.position.as_ref(), now, f.position_s);
        // Dead reckoning over the fix's age keeps position and targets at
        // one instant; the age is at most the position limit. A speed over
        // ground is run along the course over ground when there is one.
        let track = match speed_source {
            Some(k) if k.is_over_ground() => course_over_ground.fresh().or(heading.fresh()),
            _ => heading.fresh(),
        };
        if let (Reading::Fresh { value, age }, Some(h), Some(v)) = (&mut position, track, speed.fresh()) {
            value.pos += Vec2::velocity(v, h) * *age;
            if let Some(frame) = &self.frame {
                value.latlon = frame.to_latlon(value.pos);
            }
        }
        let (variation, variation_source) = self.variation_at(now, f);
        OwnShip {
            position,
            heading,
            rate,
            speed,
            course_over_ground,
            heading_source,
            rate_source,
            speed_source,
            variation,
            variation_source,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ShipParams, ShipState, rk4_step};
    use crate::nmea::Sentence;
    use crate::nmea::tests_support::line;
    use crate::state::tests::sentence;

    fn freshness() -> Freshness {
        crate::config::Config::from_toml("").unwrap().freshness
    }

    /// Applies checksummed bodies from input 0 at `now`; each one's result.
    fn feed(t: &mut OwnTrack, bodies: &[&str], now: f64, policy: &GgaPolicy) -> Vec<Result<(), Ignored>> {
        let f = freshness();
        let src = SourceId(0);
        bodies
            .iter()
            .map(|b| match line(&sentence(b)) {
                Sentence::Gga(g) => t.apply_gga(&g, src, now, policy, &f),
                Sentence::Rmc(r) => t.apply_rmc(&r, src, now, policy, &f),
                Sentence::Gll(g) => t.apply_gll(&g, src, now, policy, &f),
                Sentence::Vtg(v) => t.apply_vtg(&v, src, now, policy, &f),
                Sentence::Hdt(h) => t.apply_hdt(&h, src, now, &f),
                Sentence::Ths(h) => t.apply_ths(&h, src, now, &f),
                Sentence::Hdg(h) => t.apply_hdg(&h, src, now, &f),
                Sentence::Hdm(h) => t.apply_hdm(&h, src, now, &f),
                Sentence::Rot(r) => t.apply_rot(&r, src, now, &f),
                Sentence::Vhw(v) => t.apply_vhw(&v, src, now, &f),
                other => panic!("not an own-ship sentence: {other:?}"),
            })
            .collect()
    }

    const RMC_000_6KN: &str = "GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,10.0,150324,2.0,W,A";

    fn deg(x: f64) -> f64 {
        x.to_degrees()
    }

    /// A yacht's instruments: RMC and a fluxgate HDG, no ROT, no log. Own
    /// ship is whole: heading made true with the HDG's deviation and
    /// variation, speed over ground from RMC, rate derived from HDG.
    #[test]
    fn rmc_and_hdg_without_rot_make_own_ship() {
        let p = GgaPolicy::default();
        let mut t = OwnTrack::default();
        for k in 0..=10 {
            let mag = 100.0 + 0.5 * k as f64;
            let hdg = format!("HCHDG,{mag:.1},1.0,E,3.0,W");
            let rmc = if k % 10 == 0 { vec![RMC_000_6KN] } else { vec![] };
            let r = feed(&mut t, &[rmc, vec![hdg.as_str()]].concat(), k as f64 * 0.1, &p);
            assert!(r.iter().all(Result::is_ok), "{r:?}");
        }
        let o = t.at(1.0, &freshness());
        let s = o.valid().expect("a whole own ship");
        assert!((deg(s.heading) - (105.0 + 1.0 - 3.0)).abs() < 1e-9, "{}", deg(s.heading));
        assert!((s.speed - crate::units::Knots(6.0).mps()).abs() < 1e-12);
        // 0.5 deg per 0.1 s: 5 deg/s, read at once (each difference is the same).
        assert!((deg(s.rate) - 5.0).abs() < 1e-9, "{}", deg(s.rate));
        assert_eq!(o.heading_source, Some(HeadingSource::Hdg));
        assert_eq!(o.rate_source, Some(RateSource::Derived(HeadingSource::Hdg)));
        assert_eq!(o.speed_source, Some(SpeedSource::Rmc));
        assert!((deg(o.course_over_ground.fresh().unwrap()) - 10.0).abs() < 1e-9);
        // With derive_rate off there is no rate, and so no own ship.
        let mut t2 = OwnTrack::new(Sensors { derive_rate: false, ..Sensors::default() });
        feed(&mut t2, &[RMC_000_6KN, "HCHDG,100.0,,,,", "HCHDG,100.0,,,,"], 0.0, &p);
        assert!(t2.at(0.0, &freshness()).valid().is_none());
    }

    /// HDM takes its variation from the latest HDG or RMC, else from the
    /// configuration; with none it is not used and says why.
    #[test]
    fn magnetic_headings_need_a_variation() {
        let p = GgaPolicy::default();
        let f = freshness();
        let mut t = OwnTrack::default();
        assert_eq!(feed(&mut t, &["APHDM,100.0,M"], 0.0, &p), [Err(Ignored::NoVariation)]);
        assert_eq!(feed(&mut t, &["HCHDG,100.0,,,,"], 0.0, &p), [Err(Ignored::NoVariation)]);
        assert!(matches!(t.at(0.0, &f).heading, Reading::Missing));
        feed(&mut t, &[RMC_000_6KN, "APHDM,100.0,M"], 1.0, &p);
        assert!((deg(t.at(1.0, &f).heading.fresh().unwrap()) - 98.0).abs() < 1e-9);
        feed(&mut t, &["HCHDG,50.0,,,4.0,E", "APHDM,100.0,M"], 2.0, &p);
        let o = t.at(2.0, &f);
        assert_eq!(o.heading_source, Some(HeadingSource::Hdg), "HDG before HDM by default");
        assert!((deg(o.heading.fresh().unwrap()) - 54.0).abs() < 1e-9);
        let hdm_only = Sensors { heading_sources: vec![HeadingSource::Hdm], ..Sensors::default() };
        let mut t = OwnTrack::new(hdm_only.clone());
        feed(&mut t, &["HCHDG,50.0,,,4.0,E", "APHDM,100.0,M"], 2.0, &p);
        assert!((deg(t.at(2.0, &f).heading.fresh().unwrap()) - 104.0).abs() < 1e-9);
        let mut t = OwnTrack::new(Sensors { variation: Some(-7f64.to_radians()), ..hdm_only });
        assert_eq!(feed(&mut t, &["APHDM,3.0,M"], 0.0, &p), [Ok(())]);
        assert!((deg(t.at(0.0, &f).heading.fresh().unwrap()) - 356.0).abs() < 1e-9);
        // An empty HDM is an invalid heading, as an empty HDT is.
        feed(&mut t, &["APHDM,,M"], 0.5, &p);
        assert!(matches!(t.at(0.5, &f).heading, Reading::Invalid { .. }));
    }

    /// The configured order decides; a stale or invalid first choice falls
    /// back to the next fresh one.
    #[test]
    fn heading_and_speed_sources_fall_back_in_order() {
        let p = GgaPolicy::default();
        let f = freshness();
        let mut t = OwnTrack::default();
        feed(&mut t, &["HEHDT,10.0,T", "HCHDG,30.0,,,0.0,E", "VWVHW,,T,,M,5.0,N,,K", RMC_000_6KN], 0.0, &p);
        let o = t.at(1.0, &f);
        assert_eq!((o.heading_source, o.speed_source), (Some(HeadingSource::Hdt), Some(SpeedSource::Vhw)));
        // HDT stops; HDG goes on: HDG after HDT's 2 s. The log stops: SOG after its 10 s.
        feed(&mut t, &["HCHDG,31.0,,,0.0,E", RMC_000_6KN], 9.0, &p);
        let o = t.at(9.5, &f);
        assert_eq!(o.heading_source, Some(HeadingSource::Hdg));
        assert!((deg(o.heading.fresh().unwrap()) - 31.0).abs() < 1e-9);
        assert_eq!(o.speed_source, Some(SpeedSource::Vhw));
        let o = t.at(10.5, &f);
        assert_eq!(o.speed_source, Some(SpeedSource::Rmc));
        assert!((o.speed.fresh().unwrap() - crate::units::Knots(6.0).mps()).abs() < 1e-12);
        // An empty HDT is invalid: HDG serves at once.
        feed(&mut t, &["HEHDT,,T", "HCHDG,32.0,,,0.0,E"], 11.0, &p);
        assert_eq!(t.at(11.0, &f).heading_source, Some(HeadingSource::Hdg));
        // The order is the configuration's: HDG first, and VTG only.
        let s = Sensors {
            heading_sources: vec![HeadingSource::Hdg, HeadingSource::Hdt],
            speed_sources: vec![SpeedSource::Vtg],
            ..Sensors::default()
        };
        let mut t = OwnTrack::new(s);
        let r = feed(
            &mut t,
            &["HEHDT,10.0,T", "HCHDG,30.0,,,0.0,E", "VWVHW,,T,,M,5.0,N,,K", "GPVTG,12.0,T,,M,,N,11.1,K,D"],
            0.0,
            &p,
        );
        assert!(r.iter().all(Result::is_ok), "{r:?}");
        let o = t.at(0.0, &f);
        assert_eq!((o.heading_source, o.speed_source), (Some(HeadingSource::Hdg), Some(SpeedSource::Vtg)));
        assert!((o.speed.fresh().unwrap() - 11.1 / 3.6).abs() < 1e-12);
        // A kind not listed is read (its variation kept) but never used.
        let mut t =
            OwnTrack::new(Sensors { heading_sources: vec![HeadingSource::Hdm], ..Sensors::default() });
        assert_eq!(feed(&mut t, &["HEHDT,10.0,T"], 0.0, &p), [Err(Ignored::NotUsed)]);
        assert!(matches!(t.at(0.0, &f).heading, Reading::Missing));
    }

    /// Status V and FAA mode N are invalid; estimated (E) only where GGA's
    /// dead reckoning is allowed; a missing mode leaves it to the status.
    #[test]
    fn status_and_mode_indicators_are_honoured() {
        let f = freshness();
        let strict = GgaPolicy::default();
        let dr = GgaPolicy { allow_dead_reckoning: true, ..GgaPolicy::default() };
        for (body, policy, valid) in [
            (RMC_000_6KN, &strict, true),
            ("GPRMC,120000.00,V,5430.0000,N,01840.0000,E,6.0,10.0,150324,,,A", &strict, false),
            ("GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,10.0,150324,,,N", &strict, false),
            ("GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,10.0,150324,,,E", &strict, false),
            ("GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,10.0,150324,,,E", &dr, true),
            ("GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,10.0,150324,,", &strict, true),
            ("GPGLL,5430.0000,N,01840.0000,E,120000.00,A,D", &strict, true),
            ("GPGLL,5430.0000,N,01840.0000,E,120000.00,V,N", &strict, false),
            ("GPGLL,5430.0000,N,01840.0000,E,120000.00,A,S", &strict, false),
            ("GPGLL,5430.0000,N,01840.0000,E,120000.00,A", &strict, true),
        ] {
            let mut t = OwnTrack::default();
            let r = feed(&mut t, &[body], 0.0, policy);
            let o = t.at(0.0, &f);
            assert_eq!(o.position.is_fresh(), valid, "{body}: {r:?}");
            if !valid {
                assert_eq!(r, [Err(Ignored::FixQuality)], "{body}");
                assert!(matches!(o.position, Reading::Invalid { .. }), "{body}");
            }
            if body.starts_with("GPRMC") {
                assert_eq!(t.at(0.0, &f).speed.is_fresh(), valid, "{body}: speed over ground");
            }
        }
        let mut t = OwnTrack::default();
        assert_eq!(feed(&mut t, &["GPVTG,12.0,T,,M,5.0,N,,K,N"], 0.0, &strict), [Err(Ignored::FixQuality)]);
        assert!(!t.at(0.0, &f).speed.is_fresh());
        assert_eq!(feed(&mut t, &["GPVTG,12.0,T,,M,5.0,N,,K"], 0.1, &strict), [Ok(())]);
        assert!(t.at(0.1, &f).speed.is_fresh());
    }

    /// The derived rate against the model's own during a turn: own ship
    /// (the default Nomoto ship at 10 m/s) put hard to starboard from a
    /// steady course, its heading sent as HDG with one decimal at 10 Hz
    /// and at 1 Hz. While the rate builds (10-40 s) the derived rate is the
    /// model's of `tau` earlier to 0.04 deg/s rms, 0.1 at worst (measured:
    /// 0.027 and 0.084 at 10 Hz, 0.026 and 0.065 at 1 Hz); in the steady
    /// turn (3.16 deg/s) it is the model's to 0.02 deg/s rms, the heading's
    /// rounding (measured 0.014 at 10 Hz, 0.013 at 1 Hz), unbiased.
    #[test]
    fn the_derived_rate_follows_the_model_s_in_a_turn() {
        let p = ShipParams::DEFAULT;
        let f = freshness();
        let tau = Sensors::default().rate_time_constant_s;
        for hz in [10.0f64, 1.0] {
            let mut t = OwnTrack::default();
            let mut x = ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 };
            let step = 0.01;
            let per_sample = (1.0 / hz / step).round() as usize;
            let mut rates = Vec::new();
            let (mut build, mut steady) = (Vec::new(), Vec::new());
            for k in 0..=(120.0 / step) as usize {
                let now = k as f64 * step;
                rates.push(x.r);
                if k % per_sample == 0 {
                    let mag = (crate::units::wrap_course(x.psi).to_degrees() * 10.0).round() / 10.0;
                    let body = format!("HCHDG,{:.1},,,0.0,E", if mag >= 360.0 { 0.0 } else { mag });
                    assert_eq!(feed(&mut t, &[body.as_str()], now, &GgaPolicy::default()), [Ok(())]);
                    if let Some(r) = t.at(now, &f).rate.fresh() {
                        let late = rates[((now - tau) / step).max(0.0).round() as usize];
                        if now > 10.0 && now < 40.0 {
                            build.push((r - late).to_degrees());
                        } else if now > 100.0 {
                            steady.push((r - x.r).to_degrees());
                        }
                    }
                }
                x = rk4_step(&p, &x, 10.0, p.max_rudder, step);
            }
            let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();
            let worst = |v: &[f64]| v.iter().fold(0.0f64, |m, e| m.max(e.abs()));
            let mean = steady.iter().sum::<f64>() / steady.len() as f64;
            eprintln!(
                "{hz} Hz: building {:.4} rms {:.4} worst, steady {:.4} rms {:.4} worst {mean:.5} mean (deg/s), steady rate {:.3} deg/s",
                rms(&build),
                worst(&build),
                rms(&steady),
                worst(&steady),
                x.r.to_degrees()
            );
            assert!(rms(&build) < 0.04 && worst(&build) < 0.1, "{hz} Hz: off the model's rate tau earlier");
            assert!(rms(&steady) < 0.02 && mean.abs() < 0.002, "{hz} Hz: off the steady turn's rate");
        }
    }
}
