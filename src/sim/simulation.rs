//! The simulated world: own ship under its steering gear, moved by the one
//! model (`model::rk4_step`), targets on straight lines, and the scripted
//! faults of a test (a silent sensor line, a lost target, a manoeuvring
//! target). Pure: no I/O and no clock; time advances only by [`Simulation::step`].
//! Knows no NMEA: what the sensors measure is in [`super::sensors`].

use super::autopilot::Autopilot;
use super::noise::{Rng, SensorNoise};
use super::sensors::{Reading, Schedule, SensorRates, TargetReport, TrackStatus};
use super::servo::RudderServo;
use crate::geo::{LatLon, LocalFrame, Vec2, cpa};
use crate::model::{Closest, ShipParams, ShipState, closest_on_segment, rk4_step};
use crate::scenario::Scenario;
use crate::units::{Degrees, NauticalMiles};

/// The longest step the model takes, seconds: the steering gear and the
/// 10 Hz sensors are resolved at this step.
pub const MAX_STEP_S: f64 = 0.1;

/// 2024-03-15 10:00:00 UTC, the default start of simulated time (the month
/// the paper appeared): a fixed epoch, so that runs and recordings repeat.
pub const DEFAULT_START_UNIX_S: f64 = 1_710_496_800.0;

/// How a simulation is set up. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Where own ship starts: the origin of the scenario's plane. Default in
    /// the Great Belt (55.55 N, 10.95 E), where the paper's situations were
    /// recorded.
    pub origin: LatLon,
    /// How fast the rudder turns, rad/s (default 2.5 deg/s).
    pub rudder_rate_limit: f64,
    /// Sensor noise; `None` (the default) for exact readings.
    pub noise: Option<SensorNoise>,
    /// The ARPA's tracking errors at the IMO figures (bias on course and
    /// speed per target, noise on range and bearing); in place of `noise`'s
    /// range and bearing figures when set. `None` (the default): exact.
    pub tracker: Option<super::tracker::TrackerNoise>,
    /// UTC of the simulation's t = 0, Unix seconds (default
    /// [`DEFAULT_START_UNIX_S`]).
    pub start_unix: f64,
    /// The period of each sensor's sentences.
    pub rates: SensorRates,
    /// Targets farther than this are not reported by the ARPA, metres
    /// (default 24 nm).
    pub arpa_range: f64,
    /// Without a rudder order for this long, seconds, the steering gear
    /// puts the rudder amidships; `None` (the default) holds the last order,
    /// as a follow-up steering gear does.
    pub order_timeout: Option<f64>,
    /// Faults and events, applied when their time comes.
    pub events: Vec<Scheduled>,
    /// The targets as ARPA TTM (the default), AIS, or both.
    pub targets: super::ais::TargetWire,
    /// The targets' AIS transponders: class A (the default) or class B.
    pub ais_class: super::ais::AisUnit,
    /// Which sentences own ship's sensors send (default GGA, HDT, ROT, VHW).
    pub own_ship_form: super::sensors::OwnShipForm,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            origin: LatLon { lat_deg: 55.55, lon_deg: 10.95 },
            rudder_rate_limit: Degrees(2.5).radians(),
            noise: None,
            tracker: None,
            start_unix: DEFAULT_START_UNIX_S,
            rates: SensorRates::default(),
            arpa_range: NauticalMiles(24.0).metres(),
            order_timeout: None,
            events: Vec::new(),
            targets: super::ais::TargetWire::Ttm,
            ais_class: super::ais::AisUnit::A,
            own_ship_form: super::sensors::OwnShipForm::Bridge,
        }
    }
}

/// An event at `at` seconds of simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheduled {
    pub at: f64,
    pub event: SimEvent,
}

/// What a test can make happen in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimEvent {
    /// Every sensor falls silent for `duration` seconds (a serial line gone).
    SensorOutage { duration: f64 },
    /// The ARPA loses target `id`: one report with status L, then none.
    TargetLost { id: u32 },
    /// The ARPA acquires target `id` again under the target number `number`:
    /// one report with status Q (acquiring), then tracking.
    TargetReacquired { id: u32, number: u32 },
    /// Target `id` alters course (radians) and speed (m/s) at once.
    TargetManoeuvre { id: u32, course: f64, speed: f64 },
}

/// One second of own ship's realised track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Seconds of simulated time.
    pub t: f64,
    pub state: ShipState,
    /// The rudder angle at `t`, radians.
    pub rudder: f64,
    /// The rudder ordered at `t`, radians.
    pub order: f64,
}

/// A target as the world moves it and the ARPA tracks it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SimTarget {
    id: u32,
    /// The ARPA's number for it (the scenario id until re-acquired).
    number: u32,
    /// Position at `base_t`, metres.
    base_pos: Vec2,
    base_t: f64,
    vel: Vec2,
    course: f64,
    track: TrackStatus,
    /// The ARPA's next report announces this track state (L or Q) once.
    announce: Option<TrackStatus>,
    /// The closest approach so far, exact between model steps.
    closest: Option<Closest>,
}

impl SimTarget {
    fn at(&self, t: f64) -> Vec2 {
        self.base_pos + self.vel * (t - self.base_t)
    }
}

/// The closed-loop world. Build with [`Simulation::new`], then alternate
/// [`Simulation::step`], [`Simulation::readings`] (or `sensor_sentences`)
/// and rudder orders.
#[derive(Debug, Clone)]
pub struct Simulation {
    ship: ShipParams,
    speed: f64,
    course: f64,
    own: ShipState,
    t: f64,
    servo: RudderServo,
    /// Heading control, while the last order was a heading (HTC mode H).
    autopilot: Option<Autopilot>,
    targets: Vec<SimTarget>,
    frame: LocalFrame,
    options: SimOptions,
    schedule: Schedule,
    rng: Option<Rng>,
    /// Each target's tracking errors, scenario order (empty without
    /// `options.tracker`).
    track_errors: Vec<super::tracker::TrackError>,
    /// Events not yet applied, soonest last.
    pending: Vec<Scheduled>,
    /// Sensors are silent until this time.
    silent_until: f64,
    last_order_t: Option<f64>,
    track: Vec<TrackPoint>,
    /// Every target's true position at each track point, scenario order.
    target_track: Vec<Vec<Vec2>>,
    next_track_t: f64,
    /// The targets' and own ship's AIS transponders.
    pub(super) transponders: super::ais::Transponders,
}

impl Simulation {
    pub fn new(scenario: &Scenario, options: SimOptions) -> Self {
        let targets = scenario
            .targets
            .iter()
            .map(|t| SimTarget {
                id: t.id,
                number: t.id,
                base_pos: t.pos,
                base_t: 0.0,
                vel: t.vel,
                course: t.course,
                track: TrackStatus::Tracking,
                announce: None,
                closest: None,
            })
            .collect();
        let mut pending: Vec<Scheduled> =
            options.events.iter().copied().filter(|e| e.at.is_finite()).collect();
        pending.sort_by(|a, b| b.at.total_cmp(&a.at));
        let own = ShipState { pos: Vec2::ZERO, psi: scenario.own_course, r: 0.0 };
        let mut sim = Simulation {
            ship: scenario.ship,
            speed: scenario.own_speed,
            course: scenario.own_course,
            own,
            t: 0.0,
            servo: RudderServo::new(scenario.ship.max_rudder, options.rudder_rate_limit),
            autopilot: None,
            targets,
            frame: LocalFrame::new(options.origin),
            schedule: Schedule::new(options.rates),
            rng: options.noise.map(|n| Rng::new(n.seed)),
            track_errors: options
                .tracker
                .map_or_else(Vec::new, |n| scenario.targets.iter().map(|t| n.track(t.id)).collect()),
            pending,
            silent_until: f64::NEG_INFINITY,
            last_order_t: None,
            track: Vec::new(),
            target_track: Vec::new(),
            next_track_t: 0.0,
            transponders: Default::default(),
            options,
        };
        sim.apply_due_events();
        sim.update_closest(0.0, own.pos, 0.0, own.pos);
        sim.record_track();
        sim
    }

    /// Seconds of simulated time since the start.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// UTC now, Unix seconds.
    pub fn unix_time(&self) -> f64 {
        self.options.start_unix + self.t
    }
    pub fn options(&self) -> &SimOptions {
        &self.options
    }
    /// Own ship's true state in the local plane (origin: its start).
    pub fn own(&self) -> ShipState {
        self.own
    }
    /// Own ship's speed through the water, m/s (constant).
    pub fn own_speed(&self) -> f64 {
        self.speed
    }
    /// The course own ship started on, radians.
    pub fn initial_course(&self) -> f64 {
        self.course
    }
    pub fn ship(&self) -> &ShipParams {
        &self.ship
    }
    /// Own ship's true geographic position.
    pub fn own_position(&self) -> LatLon {
        self.frame.to_latlon(self.own.pos)
    }
    pub fn frame(&self) -> &LocalFrame {
        &self.frame
    }
    /// The rudder angle now, radians, positive to starboard.
    pub fn rudder(&self) -> f64 {
        self.servo.angle()
    }
    /// The rudder angle ordered, radians.
    pub fn rudder_order(&self) -> f64 {
        self.servo.order()
    }
    /// When the last rudder order came, seconds of simulated time.
    pub fn last_order_time(&self) -> Option<f64> {
        self.last_order_t
    }
    /// Own ship's track, one point a second from t = 0.
    pub fn track(&self) -> &[TrackPoint] {
        &self.track
    }
    /// The targets' true positions at the times of [`Simulation::track`],
    /// one row per track point, targets in the scenario's order.
    pub fn target_track(&self) -> &[Vec<Vec2>] {
        &self.target_track
    }
    /// The targets' scenario ids, in the order of [`Simulation::target_track`].
    pub fn target_ids(&self) -> Vec<u32> {
        self.targets.iter().map(|t| t.id).collect()
    }
    /// Whether the sensors are silent now (a scripted outage).
    pub fn sensors_silent(&self) -> bool {
        self.t < self.silent_until
    }

    /// Every target's true position now: (scenario id, position).
    pub fn target_positions(&self) -> Vec<(u32, Vec2)> {
        self.targets.iter().map(|t| (t.id, t.at(self.t))).collect()
    }

    /// Every target's true velocity now, m/s, scenario order.
    pub fn target_velocities(&self) -> Vec<Vec2> {
        self.targets.iter().map(|t| t.vel).collect()
    }

    /// The closest approach of every target so far, over the continuous
    /// track: (scenario id, distance in metres, time in seconds).
    pub fn closest_approaches(&self) -> Vec<(u32, f64, f64)> {
        self.targets
            .iter()
            .map(|t| match t.closest {
                Some(c) => (t.id, c.distance(), c.t),
                None => (t.id, f64::INFINITY, 0.0),
            })
            .collect()
    }

    /// Orders the rudder: `rudder` radians, positive to starboard, clamped
    /// to the ship's limit (the autopilot, if it was steering, lets go).
    /// Returns false, and changes nothing, for a value that is not a finite
    /// number.
    pub fn command_rudder(&mut self, rudder: f64) -> bool {
        let ok = self.servo.set_order(rudder);
        if ok {
            self.autopilot = None;
            self.last_order_t = Some(self.t);
        }
        ok
    }

    /// Orders a heading: the autopilot steers `heading` radians with at
    /// most `limit` radians of rudder (not finite: the ship's limit).
    /// Returns false, and changes nothing, for a heading that is not finite.
    pub fn command_heading(&mut self, heading: f64, limit: f64) -> bool {
        if !heading.is_finite() {
            return false;
        }
        let ap = Autopilot::new(&self.ship, crate::units::wrap_course(heading), limit);
        self.servo.set_order(ap.rudder(self.own.psi, self.own.r));
        self.autopilot = Some(ap);
        self.last_order_t = Some(self.t);
        true
    }

    /// The heading the autopilot steers, radians, while it steers.
    pub fn heading_order(&self) -> Option<f64> {
        self.autopilot.map(|a| a.heading)
    }

    /// Advances the world by `dt` seconds (in model steps of at most
    /// [`MAX_STEP_S`]; events fall on the step boundary at or after their
    /// time). A `dt` that is not a positive number does nothing.
    pub fn step(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let n = (dt / MAX_STEP_S - 1e-9).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        // Whole nanoseconds: ten thousand 0.1 s steps still end on 1000 s.
        let t_end = ((self.t + dt) * 1e9).round() / 1e9;
        for i in 0..n {
            if let Some(ap) = &self.autopilot {
                self.servo.set_order(ap.rudder(self.own.psi, self.own.r));
            } else if let (Some(timeout), Some(last)) = (self.options.order_timeout, self.last_order_t)
                && self.t - last >= timeout
                && self.servo.order() != 0.0
            {
                self.servo.set_order(0.0);
            }
            let held = self.servo.advance(h);
            let before = self.own;
            let t0 = self.t;
            self.own = rk4_step(&self.ship, &self.own, self.speed, held, h);
            // The last step lands on the end exactly, whatever the rounding.
            self.t = if i + 1 == n { t_end } else { t0 + h };
            self.update_closest(t0, before.pos, self.t, self.own.pos);
            self.apply_due_events();
            self.record_track();
        }
    }

    /// What the sensors report at `now` (seconds of simulated time, normally
    /// [`Simulation::time`]): each sensor whose period has come round, read
    /// from the present state. Nothing during a sensor outage.
    pub fn readings(&mut self, now: f64) -> Vec<Reading> {
        let due = self.schedule.due(now);
        if now < self.silent_until || !due.any() {
            return Vec::new();
        }
        let utc = self.options.start_unix + now;
        let noise = self.options.noise;
        let mut out = Vec::new();
        let own_vel = Vec2::velocity(self.speed, self.own.psi);
        if due.position {
            let mut p = self.own.pos;
            if let Some(n) = noise {
                p += Vec2::new(self.gauss(n.position), self.gauss(n.position));
            }
            out.push(Reading::Position { utc, position: self.frame.to_latlon(p) });
        }
        if due.heading {
            let e = noise.map_or(0.0, |n| n.heading);
            let heading = crate::units::wrap_course(self.own.psi + self.gauss(e));
            out.push(Reading::Heading { heading });
        }
        if due.rate {
            let e = noise.map_or(0.0, |n| n.rate);
            let rate = self.own.r + self.gauss(e);
            out.push(Reading::RateOfTurn { rate });
        }
        if due.speed {
            let e = noise.map_or(0.0, |n| n.speed);
            let speed = (self.speed + self.gauss(e)).max(0.0);
            let heading = crate::units::wrap_course(self.own.psi);
            out.push(Reading::WaterSpeed { speed, heading });
        }
        if due.arpa && self.options.targets.sends_ttm() {
            for i in 0..self.targets.len() {
                if let Some(r) = self.report(i, own_vel, utc) {
                    out.push(Reading::Target(r));
                }
            }
        }
        out
    }

    /// The ARPA's report of target `i`, or none (lost, or out of range).
    fn report(&mut self, i: usize, own_vel: Vec2, utc: f64) -> Option<TargetReport> {
        let tg = self.targets[i];
        let status = match (tg.announce, tg.track) {
            (Some(s), _) => s,
            (None, TrackStatus::Lost) => return None,
            (None, s) => s,
        };
        let rel = tg.at(self.t) - self.own.pos;
        if rel.norm() > self.options.arpa_range && status != TrackStatus::Lost {
            return None;
        }
        self.targets[i].announce = None;
        let mut c = cpa(rel, tg.vel - own_vel);
        let (mut distance, mut bearing) = (rel.norm(), rel.bearing());
        let (mut speed, mut course) = (tg.vel.norm(), crate::units::wrap_course(tg.course));
        if let Some(e) = self.track_errors.get_mut(i) {
            let truth = super::tracker::Observed { range: distance, bearing, course, speed };
            let o = e.observe(truth);
            (distance, bearing, course, speed) = (o.range, o.bearing, o.course, o.speed);
            // The tracker's CPA is of its own picture.
            c = cpa(Vec2::from_heading(bearing) * distance, Vec2::velocity(speed, course) - own_vel);
        } else if let Some(n) = self.options.noise {
            distance = (distance * (1.0 + self.gauss(n.range_fraction))).max(0.0);
            bearing = crate::units::wrap_course(bearing + self.gauss(n.bearing));
        }
        Some(TargetReport {
            number: tg.number,
            distance,
            bearing,
            speed,
            course,
            cpa: c.distance,
            tcpa: c.tcpa,
            status,
            utc,
        })
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        match &mut self.rng {
            Some(r) if sigma > 0.0 => sigma * r.gaussian(),
            _ => 0.0,
        }
    }

    fn update_closest(&mut self, t0: f64, own0: Vec2, t1: f64, own1: Vec2) {
        for tg in &mut self.targets {
            let c = closest_on_segment(t0, own0 - tg.at(t0), t1, own1 - tg.at(t1));
            if tg.closest.is_none_or(|b| c.distance() < b.distance()) {
                tg.closest = Some(c);
            }
        }
    }

    fn apply_due_events(&mut self) {
        while let Some(e) = self.pending.last().copied() {
            if e.at > self.t + 1e-9 {
                break;
            }
            self.pending.pop();
            self.apply(e.event);
        }
    }

    fn apply(&mut self, event: SimEvent) {
        let t = self.t;
        match event {
            SimEvent::SensorOutage { duration } => {
                if duration.is_finite() && duration > 0.0 {
                    self.silent_until = self.silent_until.max(t + duration);
                }
            }
            SimEvent::TargetLost { id } => {
                if let Some(tg) = self.targets.iter_mut().find(|x| x.id == id) {
                    tg.track = TrackStatus::Lost;
                    tg.announce = Some(TrackStatus::Lost);
                }
            }
            SimEvent::TargetReacquired { id, number } => {
                if let Some(tg) = self.targets.iter_mut().find(|x| x.id == id) {
                    tg.number = number;
                    tg.track = TrackStatus::Tracking;
                    tg.announce = Some(TrackStatus::Query);
                }
            }
            SimEvent::TargetManoeuvre { id, course, speed } => {
                if let Some(tg) = self.targets.iter_mut().find(|x| x.id == id)
                    && course.is_finite()
                    && speed.is_finite()
                    && speed >= 0.0
                {
                    tg.base_pos = tg.at(t);
                    tg.base_t = t;
                    tg.vel = Vec2::velocity(speed, course);
                    tg.course = course;
                }
            }
        }
    }

    fn record_track(&mut self) {
        if self.t + 1e-9 >= self.next_track_t {
            self.track.push(TrackPoint {
                t: self.t,
                state: self.own,
                rudder: self.servo.angle(),
                order: self.servo.order(),
            });
            self.target_track.push(self.targets.iter().map(|x| x.at(self.t)).collect());
            self.next_track_t = (self.t + 1e-9).floor() + 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{RudderArc, fly};
    use crate::units::{DegPerSec, Knots};

    fn scenario(name: &str) -> Scenario {
        let path = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        Scenario::load(std::path::Path::new(&path)).unwrap()
    }

    fn close(a: ShipState, b: ShipState) -> bool {
        (a.pos - b.pos).norm() < 1e-6 && (a.psi - b.psi).abs() < 1e-9 && (a.r - b.r).abs() < 1e-9
    }

    #[test]
    fn own_motion_is_the_model_flown_under_the_same_rudder() {
        let s = scenario("lisowski2024-j2");
        let mut sim = Simulation::new(&s, SimOptions::default());
        sim.command_rudder(Degrees(20.0).radians());
        // 40 s in steps of 2 s: the gear ramps at 2.5 deg/s for 8 s, then
        // holds. In the model's 0.1 s steps the ramp holds its mean over each
        // step, (k + 1/2) * 0.25 deg.
        for _ in 0..20 {
            sim.step(2.0);
        }
        let mut arcs: Vec<RudderArc> = (0..80)
            .map(|k| RudderArc { duration: 0.1, rudder: Degrees((k as f64 + 0.5) * 0.25).radians() })
            .collect();
        arcs.extend((0..320).map(|_| RudderArc { duration: 0.1, rudder: Degrees(20.0).radians() }));
        let start = ShipState { pos: Vec2::ZERO, psi: s.own_course, r: 0.0 };
        let flown = fly(&s.ship, start, s.own_speed, &arcs, MAX_STEP_S);
        let end = flown.last().unwrap();
        assert!((end.t - 40.0).abs() < 1e-9 && (sim.time() - 40.0).abs() < 1e-12);
        assert!(close(sim.own(), end.state), "{:?} vs {:?}", sim.own(), end.state);
        // The one-second track agrees with the flown samples at whole seconds.
        assert_eq!(sim.track().len(), 41);
        for p in sim.track() {
            let k = (p.t * 10.0).round() as usize;
            assert!(close(p.state, flown[k].state), "at {}", p.t);
        }
        // With no rate limit a held rudder is exactly one constant arc.
        let opts = SimOptions { rudder_rate_limit: f64::INFINITY, ..SimOptions::default() };
        let mut sim = Simulation::new(&s, opts);
        sim.command_rudder(-s.ship.max_rudder);
        sim.step(60.0);
        let arc = [RudderArc { duration: 60.0, rudder: -s.ship.max_rudder }];
        let flown = fly(&s.ship, start, s.own_speed, &arc, MAX_STEP_S);
        assert!(close(sim.own(), flown.last().unwrap().state));
        // Hard to port at about 3.2 deg/s steady.
        let r = DegPerSec::from_rad_per_s(sim.own().r).0;
        assert!((r + 3.2).abs() < 0.1, "{r}");
    }

    #[test]
    fn arpa_figures_are_geo_cpa_of_the_true_state() {
        let s = scenario("lisowski2024-j18");
        let mut sim = Simulation::new(&s, SimOptions::default());
        sim.command_rudder(Degrees(10.0).radians());
        let first = sim.readings(0.0);
        assert_eq!(first.len(), 4 + s.targets.len());
        // Target 4 of j = 18 starts 0.95 nm away and already past its CPA.
        assert!(first.iter().any(|r| matches!(r, Reading::Target(t) if t.number == 4 && t.tcpa < 0.0)));
        sim.step(27.0);
        assert_eq!(sim.readings(sim.time()).len(), 4 + s.targets.len());
        sim.step(2.95);
        assert!(sim.readings(sim.time()).iter().all(|r| !matches!(r, Reading::Target(_))));
        sim.step(0.05);
        let now = sim.time();
        let own = sim.own();
        let own_vel = Vec2::velocity(s.own_speed, own.psi);
        let reports: Vec<TargetReport> = sim
            .readings(now)
            .into_iter()
            .filter_map(|r| if let Reading::Target(t) = r { Some(t) } else { None })
            .collect();
        assert_eq!(reports.len(), s.targets.len());
        for (rep, tg) in reports.iter().zip(&s.targets) {
            let rel = tg.at(now) - own.pos;
            let c = cpa(rel, tg.vel - own_vel);
            assert_eq!(rep.number, tg.id);
            assert!((rep.distance - rel.norm()).abs() < 1e-9);
            assert!((rep.bearing - rel.bearing()).abs() < 1e-12);
            assert!((rep.cpa - c.distance).abs() < 1e-9 && (rep.tcpa - c.tcpa).abs() < 1e-9);
            assert!((rep.speed - tg.vel.norm()).abs() < 1e-12);
            assert!((rep.course - tg.course).abs() < 1e-12);
            assert_eq!(rep.status, TrackStatus::Tracking);
            assert!((rep.utc - (DEFAULT_START_UNIX_S + 30.0)).abs() < 1e-6);
        }
    }

    #[test]
    fn sensors_report_at_their_rates() {
        let s = scenario("lisowski2024-j2");
        let mut sim = Simulation::new(&s, SimOptions::default());
        let mut counts = std::collections::BTreeMap::new();
        for i in 0..600 {
            if i > 0 {
                sim.step(0.1);
            }
            for r in sim.readings(sim.time()) {
                let k = match r {
                    Reading::Position { .. } => "gga",
                    Reading::Heading { .. } => "hdt",
                    Reading::RateOfTurn { .. } => "rot",
                    Reading::WaterSpeed { .. } => "vhw",
                    Reading::Target(_) => "ttm",
                };
                *counts.entry(k).or_insert(0) += 1;
            }
        }
        // 60 s (t = 0 .. 59.9): 60 fixes, 600 headings, 20 sweeps of 2 targets.
        let expect: std::collections::BTreeMap<_, _> =
            [("gga", 60), ("hdt", 600), ("rot", 600), ("vhw", 60), ("ttm", 40)].into_iter().collect();
        assert_eq!(counts, expect);
    }

    #[test]
    fn position_follows_the_local_frame() {
        let s = scenario("lisowski2024-j2");
        let mut sim = Simulation::new(&s, SimOptions::default());
        sim.step(180.0);
        // 20 kn north for 3 min: 1 nm, one minute of latitude.
        let fix = sim.readings(sim.time()).into_iter().find_map(|r| match r {
            Reading::Position { position, utc } => Some((position, utc)),
            _ => None,
        });
        let (p, utc) = fix.unwrap();
        assert!((p.lat_deg - (55.55 + 1.0 / 60.0)).abs() < 3e-5, "{p:?}");
        assert!((p.lon_deg - 10.95).abs() < 1e-12);
        assert_eq!(utc, DEFAULT_START_UNIX_S + 180.0);
        let back = sim.frame().to_local(p);
        assert!((back - sim.own().pos).norm() < 1e-6);
    }

    #[test]
    fn scripted_faults() {
        let s = scenario("lisowski2024-j2");
        let events = vec![
            Scheduled { at: 10.0, event: SimEvent::SensorOutage { duration: 10.0 } },
            Scheduled { at: 30.0, event: SimEvent::TargetLost { id: 1 } },
            Scheduled { at: 45.0, event: SimEvent::TargetReacquired { id: 1, number: 11 } },
            Scheduled {
                at: 60.0,
                event: SimEvent::TargetManoeuvre { id: 2, course: 0.0, speed: Knots(5.0).mps() },
            },
        ];
        let mut sim = Simulation::new(&s, SimOptions { events, ..SimOptions::default() });
        let mut ttm = Vec::new();
        let mut silent = Vec::new();
        for i in 0..900 {
            if i > 0 {
                sim.step(0.1);
            }
            let now = sim.time();
            let rs = sim.readings(now);
            if rs.is_empty() && (now * 10.0).round() as i64 % 10 == 0 {
                silent.push(now.round() as i64);
            }
            for r in rs {
                if let Reading::Target(t) = r {
                    ttm.push((now.round() as i64, t.number, t.status));
                }
            }
        }
        assert_eq!(silent, (10..20).collect::<Vec<_>>());
        let of = |n: u32| ttm.iter().filter(|x| x.1 == n).map(|x| (x.0, x.2)).collect::<Vec<_>>();
        use TrackStatus::*;
        assert_eq!(
            of(1),
            vec![
                (0, Tracking),
                (3, Tracking),
                (6, Tracking),
                (9, Tracking),
                (21, Tracking),
                (24, Tracking),
                (27, Tracking),
                (30, Lost)
            ]
        );
        assert_eq!(of(11).first(), Some(&(45, Query)));
        assert!(of(11)[1..].iter().all(|x| x.1 == Tracking) && of(11).len() == 15);
        // The manoeuvring target's report shows the new course and speed.
        let pos_before = sim.target_positions()[1].1;
        sim.step(10.0);
        let moved = sim.target_positions()[1].1 - pos_before;
        assert!((moved.north - 10.0 * Knots(5.0).mps()).abs() < 1e-9 && moved.east.abs() < 1e-9);
    }

    #[test]
    fn closest_approach_is_exact_over_the_track() {
        // Held course: the tracked minimum is the straight-line CPA.
        let s = scenario("lisowski2024-j2");
        let mut sim = Simulation::new(&s, SimOptions::default());
        sim.step(1200.0);
        let own_vel = Vec2::velocity(s.own_speed, s.own_course);
        for ((id, d, at), tg) in sim.closest_approaches().into_iter().zip(&s.targets) {
            let c = cpa(tg.pos, tg.vel - own_vel);
            assert_eq!(id, tg.id);
            assert!((d - c.distance).abs() < 1e-6 && (at - c.tcpa).abs() < 1e-6, "{id}: {d} {at} vs {c:?}");
        }
    }

    #[test]
    fn noise_is_seeded_and_of_the_size_asked() {
        let s = scenario("lisowski2024-j2");
        let noisy = |seed| SimOptions { noise: Some(SensorNoise::typical(seed)), ..SimOptions::default() };
        let run = |opts: SimOptions| {
            let mut sim = Simulation::new(&s, opts);
            let mut out = Vec::new();
            for i in 0..3000 {
                if i > 0 {
                    sim.step(0.1);
                }
                let truth = sim.own();
                for r in sim.readings(sim.time()) {
                    out.push((truth, sim.frame().to_local(sim.own_position()), r));
                }
            }
            out
        };
        let (a, b, c) = (run(noisy(1)), run(noisy(1)), run(noisy(2)));
        assert_eq!(a, b);
        assert_ne!(a, c);
        let n = SensorNoise::typical(1);
        let (mut heading, mut position) = (Vec::new(), Vec::new());
        for (truth, own, r) in &a {
            match r {
                Reading::Heading { heading: h } => heading.push(crate::units::wrap_pi(h - truth.psi)),
                Reading::Position { position: p, .. } => {
                    position.push((sim_frame().to_local(*p) - *own).east)
                }
                _ => {}
            }
        }
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        assert!((rms(&heading) / n.heading - 1.0).abs() < 0.1, "{}", rms(&heading));
        assert!((rms(&position) / n.position - 1.0).abs() < 0.25, "{}", rms(&position));
        // Without noise every reading is the truth.
        for (truth, _, r) in run(SimOptions::default()) {
            if let Reading::Heading { heading: h } = r {
                assert!((h - truth.psi).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn tracker_noise_biases_course_and_speed_per_target_and_is_seeded() {
        let s = scenario("lisowski2024-j2");
        let opts = |seed| SimOptions {
            tracker: Some(crate::sim::tracker::TrackerNoise::imo(seed)),
            ..SimOptions::default()
        };
        let reports = |o: SimOptions| {
            let mut sim = Simulation::new(&s, o);
            let mut out = Vec::new();
            for i in 0..600 {
                if i > 0 {
                    sim.step(0.1);
                }
                for r in sim.readings(sim.time()) {
                    if let Reading::Target(t) = r {
                        out.push(t);
                    }
                }
            }
            out
        };
        let (a, b, c) = (reports(opts(3)), reports(opts(3)), reports(opts(4)));
        assert!(a.len() >= 2 * 10, "{} reports", a.len());
        assert_eq!(a, b);
        assert_ne!(a, c);
        for tg in &s.targets {
            let of: Vec<_> = a.iter().filter(|r| r.number == tg.id).collect();
            // A bias: the same course error in every report of the target.
            assert!(of.windows(2).all(|w| w[0].course == w[1].course));
            assert!(of[0].course != crate::units::wrap_course(tg.course));
            // Range noise: not the same twice.
            assert!(of.windows(2).any(|w| w[0].distance != w[1].distance));
        }
        // Exact without it.
        let exact = reports(SimOptions::default());
        assert!(exact.iter().all(|r| {
            s.targets.iter().any(|t| t.id == r.number && r.course == crate::units::wrap_course(t.course))
        }));
    }

    fn sim_frame() -> LocalFrame {
        LocalFrame::new(SimOptions::default().origin)
    }

    #[test]
    fn a_heading_order_is_steered_by_the_autopilot() {
        let s = scenario("lisowski2024-j2");
        let mut sim = Simulation::new(&s, SimOptions::default());
        assert!(sim.command_heading(Degrees(-30.0).radians(), Degrees(20.0).radians()));
        assert!((sim.heading_order().unwrap() - Degrees(330.0).radians()).abs() < 1e-12);
        sim.step(1.0);
        assert!(sim.rudder_order() < 0.0 && sim.rudder_order() >= -Degrees(20.0).radians() - 1e-12);
        sim.step(179.0);
        let off = crate::units::wrap_pi(sim.own().psi - Degrees(330.0).radians()).to_degrees();
        assert!(off.abs() < 0.5, "{off}");
        // A rudder order takes over from the autopilot.
        sim.command_rudder(Degrees(5.0).radians());
        assert!(sim.heading_order().is_none());
        sim.step(10.0);
        assert!((sim.rudder() - Degrees(5.0).radians()).abs() < 1e-12);
        assert!(!sim.command_heading(f64::NAN, 0.3));
    }

    #[test]
    fn order_timeout_puts_the_rudder_amidships() {
        let s = scenario("lisowski2024-j2");
        let opts = SimOptions { order_timeout: Some(5.0), ..SimOptions::default() };
        let mut sim = Simulation::new(&s, opts);
        sim.command_rudder(Degrees(10.0).radians());
        assert!(!sim.command_rudder(f64::INFINITY));
        sim.step(4.0);
        assert!((sim.rudder() - Degrees(10.0).radians()).abs() < 1e-12);
        sim.step(10.0);
        assert_eq!(sim.rudder_order(), 0.0);
        assert!(sim.rudder().abs() < 1e-12);
        sim.step(f64::NAN);
        sim.step(-1.0);
        assert!((sim.time() - 14.0).abs() < 1e-9);
    }
}
