//! Sentences out: the plan in force and the world at one instant become
//! the order (by default the heading to steer, HTC in steering mode H; with
//! `steer = "rudder"` the plan's rudder during a manoeuvre, HTC in mode R
//! and ROR), the planned heading (HSC), the alarms (ALR), the advisory a
//! watch officer reads at a glance (TXT) and the plan detail ($PPNT). The
//! only place plans become sentences; pure: the time is an argument.
//!
//! Steering by heading: the heading to steer is that of the leg the plan
//! is on, or the one its current turn ends on ([`planned_heading`]); the
//! ship's autopilot turns through its rate-limited gear, which the
//! planner's instant rudder cannot (ARCHITECTURE.md, "How a manoeuvre is
//! steered").
//!
//! **Fail-safe:** no rudder order, and no heading to steer, unless own
//! ship's position, heading, rate of turn and speed are all fresh, a plan
//! is in force and the mode allows it; instead an alarm says why. Every
//! value passes `nmea::encode`, which refuses NaN and infinity, so none can
//! reach the wire.
//!
//! Alarm numbers are fixed per condition, so the bridge can acknowledge
//! and filter them:
//!
//! | number    | condition                                             |
//! |-----------|-------------------------------------------------------|
//! | 001       | replay mode: the data is a recording, not live        |
//! | 002       | planner infeasible: no plan keeps every target at Ds (a steering planner) |
//! | 003       | no valid plan in force (planner late or failing)      |
//! | 004       | own ship not answering the helm                       |
//! | 005       | order withdrawn: a steering planner sends no order    |
//! | 006       | recording down: lines held in memory                  |
//! | 010-013   | own-ship position, heading, rate of turn, speed invalid or stale |
//! | 020-099   | input lost or not trusted (implausible data): 020 + the input's index in the config |
//! | 100-999   | a target with CPA below Ds and TCPA within the horizon: 100 + its number when free |
//!
//! Their ALF identifiers, priorities and categories are [`alerts::ALERTS`]
//! (docs/alerts.md). An order withdrawn (stale data, no plan, a replay) is
//! said in each receiver's terms: HTC/HTD in stand-alone mode `S` with no
//! heading to steer, ROR with both statuses `V`, HSC empty, APB/RMB/XTE
//! with status `V` ([`track`]).

use crate::config::SteerBy;
use crate::nmea::{
    AlarmCondition, AlertCommand, AlertState, Alf, Alr, Hsc, Htc, Htd, Ppnt, Ror, Sentence, Txt, UtcTime,
    Validity,
};
use crate::plan::{Plan, ROW_STEP_S};
use crate::state::{Quantity, TargetKey, TargetView, World};
use crate::units::{Degrees, NauticalMiles, wrap_course, wrap_pi};
use alerts::Every;
use std::collections::{BTreeMap, HashMap};
use track::Track;

/// Whether the data is live or a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feed {
    Live,
    /// A replay emits no rudder order unless `allow_orders`, and says it is
    /// a replay with alarm 001.
    Replay {
        allow_orders: bool,
    },
}

pub const ALARM_REPLAY: u16 = 1;
pub const ALARM_INFEASIBLE: u16 = 2;
pub const ALARM_NO_PLAN: u16 = 3;
/// Own ship does not answer the helm: the heading ordered is not being
/// steered.
pub const ALARM_HELM: u16 = 4;
/// A steering planner sends no order this cycle.
pub const ALARM_WITHDRAWN: u16 = 5;
/// The recording is down: lines are held in memory, and lost past its limit.
pub const ALARM_RECORDING: u16 = 6;
/// Own-ship quantities: position, heading, rate, speed.
pub const ALARM_OWN_SHIP: u16 = 10;
/// Input `i` lost: 20 + i.
pub const ALARM_INPUT: u16 = 20;
/// The most inputs that get an alarm number of their own.
pub const MAX_INPUTS: usize = crate::config::MAX_INPUTS;
/// The first alarm number of targets.
pub const ALARM_TARGET: u16 = 100;

/// Turn rates below this count as steady, rad/s (0.05 deg/s, PROBLEM.md's
/// return tolerance).
const STEADY_RATE: f64 = 0.05 * std::f64::consts::PI / 180.0;

/// The limits the orders and alarms use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Ds, metres.
    pub safe_distance: f64,
    /// TCPA horizon of the target alarms, seconds.
    pub horizon_s: f64,
    /// The rudder limit sent in HTC, radians.
    pub max_rudder: f64,
    /// How a manoeuvre is steered: the heading to steer, or the rudder.
    pub steer: SteerBy,
    /// Seconds between repeats of an active alert (ALR, ALF) and of ALC.
    pub alert_repeat_s: f64,
    /// Seconds between heartbeats (HBT).
    pub heartbeat_s: f64,
    /// APB and XTE bearings magnetic (when the variation is known).
    pub apb_magnetic: bool,
}

/// The plan in force, how long ago it was planned, and the course it
/// returns to.
#[derive(Debug, Clone, Copy)]
pub struct InForce<'a> {
    pub plan: &'a Plan,
    /// Seconds since the plan's t = 0 (its snapshot).
    pub elapsed: f64,
    /// psi0, radians.
    pub reference_course: f64,
}

/// Everything one cycle's sentences are made from.
#[derive(Debug, Clone, Copy)]
pub struct Situation<'a> {
    pub world: &'a World,
    /// None: no valid plan in force.
    pub plan: Option<InForce<'a>>,
    pub feed: Feed,
    /// The configured planner steers (pmp, dp); false for the monitor.
    pub steering: bool,
    /// UTC now, seconds since the Unix epoch (only the time of day is sent).
    pub utc: f64,
    /// Inputs lost: index in the configuration and name.
    pub inputs_lost: &'a [(usize, &'a str)],
    /// Inputs not believed (they keep failing the plausibility gates):
    /// index and name. Their input alarm is raised, as for a lost one.
    pub inputs_distrusted: &'a [(usize, &'a str)],
    /// Magnetic variation, radians, east positive; None: not known.
    pub variation: Option<f64>,
    /// The recording cannot write its file (lines held in memory).
    pub recording_down: bool,
}

/// A target that threatens: CPA below Ds within the horizon, or already
/// inside Ds.
pub fn is_threat(t: &TargetView, limits: &Limits) -> bool {
    if !t.is_planned() {
        return false;
    }
    let closing = t
        .cpa
        .is_some_and(|c| c.distance < limits.safe_distance && c.tcpa >= 0.0 && c.tcpa <= limits.horizon_s);
    closing || t.range() < limits.safe_distance
}

/// The rudder of a plan `elapsed` seconds into it, radians: each row's
/// rudder holds to the next row, amidships after the last.
pub fn rudder_at(plan: &Plan, elapsed: f64) -> f64 {
    if elapsed.is_nan() || elapsed < 0.0 {
        return plan.rudder_now();
    }
    let i = (elapsed / ROW_STEP_S) as usize;
    match plan.rows.get(i) {
        Some(s) if i + 1 < plan.rows.len() => s.rudder,
        _ => 0.0,
    }
}

/// The heading to steer `elapsed` seconds into a plan: the heading of the
/// steady leg the ship is on, or the one the current turn ends on (a steady
/// leg, or the far point of a turn that swings back without one, where the
/// rate changes sign); on a boundary arc (a gentle turn, riding a target's
/// domain) the plan's heading [`BOUNDARY_LEAD_S`] ahead, so the autopilot
/// follows the arc rather than cutting across the domain to where it ends;
/// the reference course once the plan is done.
pub fn planned_heading(plan: &Plan, elapsed: f64, reference: f64) -> f64 {
    let i = (elapsed.max(0.0) / ROW_STEP_S) as usize;
    let rows = plan.rows.get(i..).unwrap_or(&[]);
    // The way the ship turns first (no sign: it does not turn).
    let turning = rows.iter().map(|s| s.state.r).find(|r| r.abs() >= STEADY_RATE).unwrap_or(0.0);
    // A full-rudder turn holds its rudder at the limit but for a row at each
    // switch; a boundary arc holds a few degrees (never none), row after
    // row, for the lead and more.
    let lead = (BOUNDARY_LEAD_S / ROW_STEP_S) as usize;
    let gentle = |k: usize| {
        rows.get(k..=k + lead)
            .is_some_and(|w| w.iter().all(|s| s.rudder != 0.0 && s.rudder.abs() < GENTLE_RUDDER))
    };
    rows.iter()
        .enumerate()
        .find_map(|(k, s)| {
            let steady = s.rudder == 0.0 && s.state.r.abs() < STEADY_RATE;
            // Turning the other way now: the turn has passed its far point.
            let reversed = s.state.r * turning < 0.0 && s.state.r.abs() >= STEADY_RATE;
            if steady || reversed {
                return Some(s.state.psi);
            }
            gentle(k).then(|| rows[k + lead].state.psi)
        })
        .unwrap_or(reference)
}

/// Below this rudder (radians), never amidships, held for
/// [`BOUNDARY_LEAD_S`] of rows, a plan turns gently: it rides a target's
/// domain on a boundary arc.
const GENTLE_RUDDER: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// How far ahead on a boundary arc the heading to steer is taken, seconds
/// (about the time the autopilot takes to follow a change of heading).
pub const BOUNDARY_LEAD_S: f64 = 10.0;

/// The largest heading change from the reference along the plan, signed
/// (positive to starboard), radians.
pub fn alteration(plan: &Plan, reference: f64) -> f64 {
    plan.rows
        .iter()
        .map(|s| wrap_pi(s.state.psi - reference))
        .fold(0.0, |a: f64, d| if d.abs() > a.abs() { d } else { a })
}

/// A course as a watch officer reads it: three digits, 000-359.
fn course3(rad: f64) -> String {
    let d = Degrees::course_from_radians(rad).0.round() as i64;
    format!("{:03}", d.rem_euclid(360))
}

/// hh:mm of a Unix time.
fn hhmm(utc: f64) -> String {
    let s = utc.rem_euclid(86_400.0) as u64;
    format!("{:02}:{:02}", s / 3600, s / 60 % 60)
}

fn utc_time(utc: f64) -> Option<UtcTime> {
    UtcTime::from_seconds_of_day(utc.rem_euclid(86_400.0))
}

fn nm(m: f64) -> f64 {
    NauticalMiles::from_metres(m).0
}

pub mod alerts;
pub mod duty;
pub mod identity;
pub mod signalk;
pub mod track;

/// One alarm's state.
#[derive(Debug, Clone, PartialEq)]
struct AlarmState {
    active: bool,
    acknowledged: bool,
    /// Silenced by an ACN `S` (ALF state S until acknowledged).
    silenced: bool,
    /// Responsibility taken by a central alert management (ACN `O`).
    transferred: bool,
    /// UTC of the last change of condition.
    changed: f64,
    text: String,
    /// ALF's description of it ([`Condition::brief`]).
    brief: String,
    /// A cleared alarm is sent once as not exceeded, then forgotten.
    announce_clear: bool,
    /// The target the alarm is about (its ALF instance).
    target: Option<u32>,
    /// ALF's revision counter: 1-99, one up per change.
    revision: u8,
    /// Changed since last sent: goes out this cycle.
    dirty: bool,
    /// UTC of the last ALR/ALF of it.
    last_sent: Option<f64>,
}

impl AlarmState {
    fn touch(&mut self) {
        self.dirty = true;
        self.revision = if self.revision >= 99 { 1 } else { self.revision + 1 };
    }

    fn alf_state(&self) -> AlertState {
        match (self.active, self.acknowledged, self.transferred, self.silenced) {
            (false, ..) => AlertState::Normal,
            (true, _, true, _) => AlertState::ActiveTransferred,
            (true, true, ..) => AlertState::ActiveAcknowledged,
            (true, false, _, true) => AlertState::ActiveSilenced,
            (true, false, _, false) => AlertState::ActiveUnacknowledged,
        }
    }
}

/// A condition that holds this cycle: its alarm number, the target it is
/// about, and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    pub alarm: u16,
    pub target: Option<u32>,
    /// ALR's text (at most [`alr::MAX_TEXT_LEN`](crate::nmea::alr::MAX_TEXT_LEN)).
    pub text: String,
    /// ALF's shorter description: the text where it fits, else what tells
    /// the target apart ([`identity::Identity::brief`]).
    pub brief: String,
}

/// An alarm that changed this cycle, for the log.
#[derive(Debug, Clone, PartialEq)]
pub struct AlarmChange {
    pub alarm: u16,
    pub raised: bool,
    pub text: String,
}

/// The alarms: which are active, since when, and which the bridge has
/// acknowledged (ACK, ACN). An alarm that clears and comes back must be
/// acknowledged again.
#[derive(Debug, Clone, Default)]
pub struct Alarms {
    book: BTreeMap<u16, AlarmState>,
    targets: HashMap<TargetKey, u16>,
    /// Raised and cleared since the last [`Alarms::take_changes`].
    changes: Vec<AlarmChange>,
    sequence: u8,
}

impl Alarms {
    /// Acknowledges alarm `n`; false if it is not active.
    pub fn acknowledge(&mut self, n: u16) -> bool {
        match self.book.get_mut(&n) {
            Some(a) if a.active => {
                if !a.acknowledged {
                    a.acknowledged = true;
                    a.touch();
                }
                true
            }
            _ => false,
        }
    }

    /// An ACN from a central alert management: the alerts of `identifier`
    /// (and `instance`, or every instance) acknowledged, silenced, taken
    /// over or asked for again. False if none of them is active.
    pub fn command(&mut self, identifier: u32, instance: Option<u32>, command: AlertCommand) -> bool {
        let mut known = false;
        for (n, a) in self.book.iter_mut() {
            let Some(k) = alerts::kind(*n) else { continue };
            if !a.active
                || k.identifier != identifier
                || instance.is_some_and(|i| i != alerts::instance(*n, a.target))
            {
                continue;
            }
            known = true;
            match command {
                AlertCommand::Acknowledge if !a.acknowledged => a.acknowledged = true,
                AlertCommand::Silence if !a.silenced => a.silenced = true,
                AlertCommand::Transfer if !a.transferred => a.transferred = true,
                AlertCommand::Request => {
                    a.dirty = true;
                    continue;
                }
                _ => continue,
            }
            a.touch();
        }
        known
    }

    /// The alarm number of a target: 100 + its number when that is free,
    /// else the lowest free one, kept while the alarm lives.
    fn target_number(&mut self, key: TargetKey) -> u16 {
        if let Some(n) = self.targets.get(&key) {
            return *n;
        }
        let taken: Vec<u16> = self.targets.values().copied().collect();
        let preferred = ALARM_TARGET + key.number % (1000 - ALARM_TARGET);
        let n = if !taken.contains(&preferred) {
            preferred
        } else {
            (ALARM_TARGET..=999).find(|n| !taken.contains(n)).unwrap_or(999)
        };
        self.targets.insert(key, n);
        n
    }

    /// Sets the active alarms to `active` at `utc` and returns the ALR and
    /// ALF sentences due: each alarm that changed (raised, acknowledged,
    /// silenced, cleared: a cleared one once), and each active one not sent
    /// for `repeat_s`.
    fn update(&mut self, active: &[Condition], utc: f64, repeat_s: f64) -> (Vec<Alr>, Vec<Alf>) {
        for (n, a) in self.book.iter_mut() {
            if a.active && !active.iter().any(|c| c.alarm == *n) {
                a.active = false;
                a.acknowledged = false;
                a.silenced = false;
                a.transferred = false;
                a.changed = utc;
                a.announce_clear = true;
                a.touch();
                self.changes.push(AlarmChange { alarm: *n, raised: false, text: a.text.clone() });
            }
        }
        for c in active {
            let a = self.book.entry(c.alarm).or_insert(AlarmState {
                active: false,
                acknowledged: false,
                silenced: false,
                transferred: false,
                changed: utc,
                text: String::new(),
                brief: String::new(),
                announce_clear: false,
                target: c.target,
                revision: 0,
                dirty: false,
                last_sent: None,
            });
            if !a.active {
                a.active = true;
                a.acknowledged = false;
                a.announce_clear = false;
                a.changed = utc;
                a.touch();
                self.changes.push(AlarmChange { alarm: c.alarm, raised: true, text: c.text.clone() });
            }
            a.target = c.target;
            a.text.clone_from(&c.text);
            a.brief.clone_from(&c.brief);
        }
        let (mut alr, mut alf) = (Vec::new(), Vec::new());
        for (n, a) in self.book.iter_mut() {
            let repeat = a.active && a.last_sent.is_none_or(|t| utc - t >= repeat_s || utc < t);
            if !(a.dirty || repeat) {
                continue;
            }
            a.dirty = false;
            a.last_sent = Some(utc);
            alr.push(Alr {
                time: utc_time(a.changed),
                alarm: *n,
                condition: if a.active { AlarmCondition::Exceeded } else { AlarmCondition::NotExceeded },
                acknowledged: a.acknowledged,
                text: a.text.clone(),
            });
            if let Some(k) = alerts::kind(*n) {
                self.sequence = (self.sequence + 1) % 10;
                let inst = alerts::instance(*n, a.target);
                alf.extend(alerts::alf(
                    k,
                    inst,
                    a.alf_state(),
                    utc_time(a.changed),
                    a.revision.max(1),
                    self.sequence,
                    &a.brief,
                ));
            }
            if !a.active {
                a.announce_clear = false;
            }
        }
        self.book.retain(|_, a| a.active || a.announce_clear);
        let live: Vec<u16> = self.book.keys().copied().collect();
        self.targets.retain(|_, n| live.contains(n));
        (alr, alf)
    }

    /// The active alerts as ALC lists them: identifier, instance, revision.
    fn listed(&self) -> Vec<(u32, u32, u8)> {
        self.book
            .iter()
            .filter(|(_, a)| a.active)
            .filter_map(|(n, a)| {
                alerts::kind(*n).map(|k| (k.identifier, alerts::instance(*n, a.target), a.revision.max(1)))
            })
            .collect()
    }

    /// The number of a target's alarm while it is active.
    fn active_target(&self, key: TargetKey) -> Option<u16> {
        let n = *self.targets.get(&key)?;
        self.book.get(&n).is_some_and(|a| a.active).then_some(n)
    }

    /// Active alarm numbers.
    pub fn active(&self) -> Vec<u16> {
        self.book.iter().filter(|(_, a)| a.active).map(|(n, _)| *n).collect()
    }

    /// Active alarms with their texts and whether acknowledged.
    pub fn active_texts(&self) -> Vec<(u16, &str, bool)> {
        self.book
            .iter()
            .filter(|(_, a)| a.active)
            .map(|(n, a)| (*n, a.text.as_str(), a.acknowledged))
            .collect()
    }

    /// The alarms raised and cleared since the last call.
    pub fn take_changes(&mut self) -> Vec<AlarmChange> {
        std::mem::take(&mut self.changes)
    }
}

/// Turns situations into sentences, remembering the alarms between cycles.
#[derive(Debug, Clone)]
pub struct Orders {
    limits: Limits,
    alarms: Alarms,
    helm: Helm,
    track: Track,
    alc: Every,
    alc_sequence: u8,
    hbt: Every,
    hbt_sequence: u8,
    /// The heading to steer ordered this cycle (radians true), if any.
    ordered: Option<f64>,
}

/// Heading ordered this far off the heading steered (rad) is an order
/// still to answer.
const HELM_TOLERANCE: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// An answering ship closes the gap by this much (rad)...
const HELM_CLOSING: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// ...within this long (s): a 2.5 deg/s gear and a slow ship close 5 deg
/// in well under half a minute.
const HELM_WAIT_S: f64 = 60.0;

/// Whether own ship answers the helm. An order it does not follow (the
/// autopilot not in the mode the order needs, a steering failure, a log
/// replayed with orders on) is told to the bridge, rather than left for
/// each cycle's plan to chase: a plan made for a ship that turns, given to
/// one that does not, changes from cycle to cycle, and may change side.
#[derive(Debug, Default, Clone, Copy)]
struct Helm {
    /// Since when the gap has not closed, and how wide it was then.
    open: Option<(f64, f64)>,
}

impl Helm {
    /// The gap `error` (rad) between the heading ordered and the heading
    /// steered at `now`, None while no order is sent; true once the gap has
    /// stayed over the tolerance without closing for `HELM_WAIT_S`.
    fn not_answering(&mut self, now: f64, error: Option<f64>) -> bool {
        let Some(e) = error.map(f64::abs).filter(|e| *e > HELM_TOLERANCE) else {
            self.open = None;
            return false;
        };
        match self.open {
            Some((since, was)) if e > was - HELM_CLOSING => now - since >= HELM_WAIT_S,
            _ => {
                self.open = Some((now, e));
                false
            }
        }
    }
}

/// The key a sentence waits under in a sampled output: one per kind, one
/// per alarm number (per alert and sentence of ALF, per sentence of ALC);
/// the kind is the part before the first `:`.
pub fn key(s: &Sentence) -> String {
    match s {
        Sentence::Alr(a) => format!("ALR:{:03}", a.alarm),
        Sentence::Txt(t) => format!("TXT:{}", t.id),
        Sentence::Alf(a) => format!("ALF:{}:{}:{}", a.identifier, a.instance.unwrap_or(0), a.number),
        Sentence::Alc(a) => format!("ALC:{}", a.number),
        other => other.id().to_string(),
    }
}

/// The kind of a key: `ALR:107` is `ALR`.
pub fn kind_of_key(key: &str) -> &str {
    key.split(':').next().unwrap_or(key)
}

impl Orders {
    pub fn new(limits: Limits) -> Orders {
        Orders {
            limits,
            alarms: Alarms::default(),
            helm: Helm::default(),
            track: Track::default(),
            alc: Every::default(),
            alc_sequence: 0,
            hbt: Every::default(),
            hbt_sequence: 0,
            ordered: None,
        }
    }

    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// An ACK from the bridge.
    pub fn acknowledge(&mut self, alarm: u16) -> bool {
        self.alarms.acknowledge(alarm)
    }

    pub fn alarms(&self) -> &Alarms {
        &self.alarms
    }

    pub fn alarms_mut(&mut self) -> &mut Alarms {
        &mut self.alarms
    }

    /// An ACN from a central alert management.
    pub fn alert_command(&mut self, identifier: u32, instance: Option<u32>, command: AlertCommand) -> bool {
        self.alarms.command(identifier, instance, command)
    }

    /// The heading to steer ordered in the last cycle, radians true.
    pub fn ordered_heading(&self) -> Option<f64> {
        self.ordered
    }

    /// The rudder to order now, radians, or None when none may be sent.
    pub fn rudder_order(&self, s: &Situation) -> Option<f64> {
        let allowed = match s.feed {
            Feed::Live => true,
            Feed::Replay { allow_orders } => allow_orders,
        };
        if !allowed || !s.steering {
            return None;
        }
        s.world.own.valid()?;
        let f = s.plan?;
        let r = rudder_at(f.plan, f.elapsed).clamp(-self.limits.max_rudder, self.limits.max_rudder);
        r.is_finite().then_some(r)
    }

    /// This cycle's sentences, rudder order first.
    pub fn cycle(&mut self, s: &Situation) -> Vec<Sentence> {
        let mut out = Vec::new();
        let mut gap = None;
        let limit = Degrees::from_radians(self.limits.max_rudder);
        self.ordered = None;
        if let (Some(rudder), Some(f), Some(own)) = (self.rudder_order(s), s.plan, s.world.own.valid()) {
            let h = planned_heading(f.plan, f.elapsed, f.reference_course);
            gap = Some(crate::units::wrap_pi(h - own.heading));
            self.ordered = Some(h);
            let manoeuvring = f.plan.is_manoeuvre() && f.elapsed < f.plan.return_time;
            let htc = if manoeuvring && self.limits.steer == SteerBy::Rudder {
                // `steer = "rudder"`: the plan's rudder is ordered (mode R).
                let deg = Degrees::from_radians(rudder);
                out.push(Sentence::Htc(Htc::rudder_order(deg, limit)));
                out.push(Sentence::Ror(Ror::single(deg)));
                Htc::rudder_order(deg, limit)
            } else {
                // Steering by heading, and outside a manoeuvre always: the
                // autopilot steers the heading (mode H) at its gear's pace,
                // and pontus never fights it with a rudder of its own.
                let htc = Htc::heading_order(Degrees::course_from_radians(h), limit);
                out.push(Sentence::Htc(htc.clone()));
                htc
            };
            out.push(Sentence::Hsc(Hsc {
                heading_true: Some(Degrees::course_from_radians(h)),
                // Signal K drops an HSC without both pairs.
                heading_magnetic: s.variation.map(|v| Degrees::course_from_radians(wrap_course(h - v))),
            }));
            out.push(Sentence::Htd(htd(htc, Validity::Valid, Some(own.heading))));
            let flown = manoeuvring.then(|| plan_offset(f.plan, f.elapsed));
            let leg = self.track.leg(&own, flown, h, f.reference_course);
            let magnetic = s.variation.filter(|_| self.limits.apb_magnetic);
            out.push(Sentence::Apb(track::apb(&leg, magnetic)));
            let frame = s.world.origin.map(crate::geo::LocalFrame::new);
            out.push(Sentence::Rmb(track::rmb(&leg, frame.as_ref())));
            out.push(Sentence::Xte(track::xte(&leg)));
        } else if s.steering {
            // Withdrawn: each receiver is told so in its own terms rather
            // than left steering the last order it heard.
            let htc = Htc::withdrawn(limit);
            out.push(Sentence::Htc(htc.clone()));
            if self.limits.steer == SteerBy::Rudder {
                out.push(Sentence::Ror(Ror::withdrawn()));
            }
            out.push(Sentence::Hsc(Hsc::default()));
            out.push(Sentence::Htd(htd(htc, Validity::Invalid, s.world.own.heading.fresh())));
            out.push(Sentence::Apb(track::apb_withdrawn(s.world)));
            out.push(Sentence::Rmb(track::rmb_withdrawn()));
            out.push(Sentence::Xte(track::xte_withdrawn()));
        }
        let helm = self.helm.not_answering(s.world.now, gap);
        let active = self.conditions(s, helm);
        let (alr, alf) = self.alarms.update(&active, s.utc, self.limits.alert_repeat_s);
        out.extend(alr.into_iter().map(Sentence::Alr));
        out.extend(alf.into_iter().map(Sentence::Alf));
        if self.alc.due(s.utc, self.limits.alert_repeat_s) {
            self.alc_sequence = (self.alc_sequence + 1) % 100;
            out.extend(alerts::alc(&self.alarms.listed(), self.alc_sequence).into_iter().map(Sentence::Alc));
        }
        if self.hbt.due(s.utc, self.limits.heartbeat_s) {
            self.hbt_sequence = (self.hbt_sequence + 1) % 10;
            let normal = s.world.own.valid().is_some() && !matches!(s.feed, Feed::Replay { .. });
            out.push(Sentence::Hbt(alerts::hbt(self.limits.heartbeat_s, normal, self.hbt_sequence)));
        }
        out.push(Sentence::Txt(Txt::new(1, 1, 1, speed_named(self.advisory(s), s))));
        if let Some(f) = s.plan {
            out.push(Sentence::Ppnt(ppnt(f)));
        }
        out
    }

    /// The alarm conditions that hold now, with their texts.
    fn conditions(&mut self, s: &Situation, not_answering: bool) -> Vec<Condition> {
        let mut v = Vec::new();
        if let Feed::Replay { allow_orders } = s.feed {
            let orders = if allow_orders { "ORDERS ON" } else { "NO ORDERS" };
            v.push(plain(ALARM_REPLAY, format!("PONTUS REPLAY: NOT LIVE DATA; {orders}")));
        }
        let own_valid = s.world.own.valid().is_some();
        // The monitor holds course by design: its plan's shortfall is the
        // target alarms' business, not a planner failure.
        if let Some(f) = s.plan
            && !f.plan.feasible
            && own_valid
            && s.steering
        {
            v.push(plain(ALARM_INFEASIBLE, "PLANNER INFEASIBLE: SAFE DISTANCE NOT KEPT".to_string()));
        }
        if s.plan.is_none() && own_valid {
            v.push(plain(ALARM_NO_PLAN, "NO VALID PLAN IN FORCE".to_string()));
        }
        if not_answering {
            v.push(plain(ALARM_HELM, "OWN SHIP NOT ANSWERING THE HELM".to_string()));
        }
        if s.steering && self.ordered.is_none() {
            v.push(plain(ALARM_WITHDRAWN, "STEERING ORDER WITHDRAWN: AUTOPILOT STAND-ALONE".to_string()));
        }
        if s.recording_down {
            v.push(plain(ALARM_RECORDING, "RECORDING DOWN: LINES HELD IN MEMORY".to_string()));
        }
        for (q, why) in s.world.own.problems() {
            let n = ALARM_OWN_SHIP
                + match q {
                    Quantity::Position => 0,
                    Quantity::Heading => 1,
                    Quantity::Rate => 2,
                    Quantity::Speed => 3,
                };
            v.push(plain(n, format!("OWN SHIP {} {why}: NO RUDDER ORDER", q.as_str())));
        }
        for (i, name) in s.inputs_lost {
            if *i < MAX_INPUTS {
                v.push(plain(ALARM_INPUT + *i as u16, format!("INPUT {name} LOST")));
            }
        }
        for (i, name) in s.inputs_distrusted {
            if *i < MAX_INPUTS {
                v.push(plain(ALARM_INPUT + *i as u16, format!("INPUT {name} IMPLAUSIBLE: NOT TRUSTED")));
            }
        }
        for t in s.world.targets.iter().filter(|t| is_threat(t, &self.limits)) {
            let n = self.alarms.target_number(t.key);
            let rest = match t.cpa {
                Some(c) if c.tcpa >= 0.0 => {
                    format!("CPA {:.2}NM TCPA {:.1}MIN", nm(c.distance), c.tcpa / 60.0)
                }
                _ => format!("INSIDE SAFE DISTANCE {:.2}NM", nm(t.range())),
            };
            v.push(target_condition(n, t, &rest));
        }
        // A target alarmed on that cannot be judged now (no CPA: own ship's
        // motion or the target's vector stale or invalid) keeps its alarm:
        // the threat is unknown, not gone.
        for t in s.world.targets.iter().filter(|t| t.cpa.is_none() && !is_threat(t, &self.limits)) {
            if let Some(n) = self.alarms.active_target(t.key) {
                v.push(target_condition(n, t, "CPA UNKNOWN: DATA STALE"));
            }
        }
        v.sort_by_key(|c| c.alarm);
        v.dedup_by_key(|c| c.alarm);
        v
    }

    /// The advisory: what to do, in a watch officer's words (at most 61
    /// characters, TXT's limit).
    fn advisory(&self, s: &Situation) -> String {
        let problems = s.world.own.problems();
        if let Some((q, why)) = problems.first() {
            return format!("NO ADVICE: OWN SHIP {} {why}", q.as_str());
        }
        let worst = s.world.targets.iter().filter(|t| is_threat(t, &self.limits)).min_by(|a, b| {
            a.cpa.map_or(a.range(), |c| c.distance).total_cmp(&b.cpa.map_or(b.range(), |c| c.distance))
        });
        let Some(f) = s.plan else {
            return match worst {
                Some(t) => threat_words("NO PLAN; ", t),
                None => "NO PLAN".to_string(),
            };
        };
        let steps = f.plan.rows.len().saturating_sub(1) as f64 * ROW_STEP_S;
        if f.plan.is_manoeuvre() && f.elapsed < steps {
            let alt = alteration(f.plan, f.reference_course);
            let side = if alt >= 0.0 { "STBD" } else { "PORT" };
            let back = s.utc - f.elapsed + f.plan.return_time;
            if let Some(prefix) = duty::prefix(f.plan, &s.world.targets) {
                let alter = format!("ALTER {:03.0} {side}", Degrees::from_radians(alt.abs()).0.round());
                // A plan that holds on first (the stand-on vessel) says
                // until when.
                let start = f.plan.rows.iter().find(|r| r.rudder != 0.0).map_or(0.0, |r| r.t);
                let hold = (start - f.elapsed > ROW_STEP_S)
                    .then(|| (course3(f.reference_course), hhmm(s.utc - f.elapsed + start)));
                let head = duty::head(&prefix, &alter, hold);
                let rest = [
                    format!("BACK ON {} AT {}", course3(f.reference_course), hhmm(back)),
                    format!("DEV {:.1}NM", nm(f.plan.final_deviation.abs())),
                ];
                return duty::advisory(f.plan, head, &rest, crate::nmea::txt::MAX_TEXT_LEN);
            }
            let mut text = format!(
                "ALTER {:03.0} {side}; BACK ON {} AT {}; DEV {:.1}NM",
                Degrees::from_radians(alt.abs()).0.round(),
                course3(f.reference_course),
                hhmm(back),
                nm(f.plan.final_deviation.abs()),
            );
            if !f.plan.feasible {
                text.push_str("; UNSAFE");
            }
            return text;
        }
        let hold = course3(f.reference_course);
        match worst {
            Some(t) => threat_words(&format!("HOLD {hold}; "), t),
            None => {
                let n = s.world.targets.len();
                format!("CLEAR; HOLD {hold}; {n} TGT{}", if n == 1 { "" } else { "S" })
            }
        }
    }
}

/// An advice made from speed over ground (no fresh log) says so: the plan
/// then steers by the ground track, which differs from the water track by
/// the current.
fn speed_named(mut text: String, s: &Situation) -> String {
    const MARK: &str = "; SOG";
    let over_ground = s.world.own.speed_source.is_some_and(|k| k.is_over_ground());
    if over_ground
        && !text.starts_with("NO ADVICE")
        && text.len() + MARK.len() <= crate::nmea::txt::MAX_TEXT_LEN
    {
        text.push_str(MARK);
    }
    text
}

/// A condition with no target.
fn plain(alarm: u16, text: String) -> Condition {
    Condition { alarm, target: None, brief: text.clone(), text }
}

/// A target's condition: the target named ([`identity`]) before `rest`,
/// within ALR's and ALF's lengths.
fn target_condition(alarm: u16, t: &TargetView, rest: &str) -> Condition {
    let id = identity::Identity::of(t);
    Condition {
        alarm,
        target: Some(t.id),
        text: id.with(rest, crate::nmea::alr::MAX_TEXT_LEN),
        brief: id.brief(rest, crate::nmea::alf::MAX_DESCRIPTION_LEN),
    }
}

/// HTD beside an HTC: the same command fields, the statuses, own heading.
fn htd(htc: Htc, status: Validity, heading: Option<f64>) -> Htd {
    Htd {
        control: htc.control,
        rudder_status: Some(status),
        off_heading_status: Some(status),
        off_track_status: Some(status),
        heading: heading.map(Degrees::course_from_radians),
    }
}

/// Where own ship is `elapsed` seconds into a plan, relative to its start.
fn plan_offset(plan: &Plan, elapsed: f64) -> crate::geo::Vec2 {
    let i = (elapsed.max(0.0) / ROW_STEP_S) as usize;
    plan.rows.get(i).or(plan.rows.last()).map_or(crate::geo::Vec2::ZERO, |r| r.state.pos)
}

/// The advisory's `prefix` and the worst target in TXT's length.
fn threat_words(prefix: &str, t: &TargetView) -> String {
    let rest = match t.cpa {
        Some(c) if c.tcpa >= 0.0 => {
            format!("CPA {:.2}NM IN {:.0}MIN", nm(c.distance), (c.tcpa / 60.0).ceil())
        }
        _ => format!("AT {:.2}NM", nm(t.range())),
    };
    let room = crate::nmea::txt::MAX_TEXT_LEN.saturating_sub(prefix.len());
    format!("{prefix}{}", identity::Identity::of(t).with(&rest, room))
}

/// The plan detail of the plan in force, times counted from now.
fn ppnt(f: InForce) -> Ppnt {
    let p = f.plan;
    let manoeuvre = p.is_manoeuvre();
    let start = p.rows.iter().find(|s| s.rudder != 0.0).map(|s| (s.t - f.elapsed).max(0.0));
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    Ppnt {
        alteration: Degrees(finite(Degrees::from_radians(alteration(p, f.reference_course)).0)),
        time_to_start_s: if manoeuvre { start.map(finite) } else { None },
        time_to_return_s: if manoeuvre { Some(finite((p.return_time - f.elapsed).max(0.0))) } else { None },
        final_deviation_m: finite(p.final_deviation),
        path_loss_m: finite(p.path_loss),
        method: p.method,
        solve_ms: finite(p.solve_ms.max(0.0)),
        feasible: p.feasible,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{RudderArc, ShipParams, ShipState, Target};
    use crate::nmea::{FramerOptions, Talker, decode_line, encode};
    use crate::plan::TerminalMode;
    use crate::plan::{HoldCourse, Method, Planner, Problem, finish};
    use crate::state::{SourceId, Tracker};

    /// A ship that turns toward the order (even slowly, 5 deg at a time)
    /// answers; one whose heading stays or goes the other way does not,
    /// after a minute; an order within 10 deg, or none, is answered.
    #[test]
    fn the_helm_is_answered_while_the_gap_closes() {
        let deg = |d: f64| d.to_radians();
        let mut h = Helm::default();
        // Closing from 50 deg at 0.2 deg/s: 5 deg every 25 s.
        assert!((0..250).all(|t| !h.not_answering(t as f64, Some(deg(50.0 - 0.2 * t as f64)))));
        let mut h = Helm::default();
        let stuck: Vec<bool> = (0..=70).map(|t| h.not_answering(t as f64, Some(deg(-48.0)))).collect();
        assert!(!stuck[59] && stuck[60] && stuck[70], "{stuck:?}");
        // The order dropped (or met): the watch starts again.
        assert!(!h.not_answering(71.0, None) && !h.not_answering(72.0, Some(deg(-48.0))));
        let mut h = Helm::default();
        assert!((0..100).all(|t| !h.not_answering(t as f64, Some(deg(9.0)))));
        let mut h = Helm::default();
        let away: Vec<bool> =
            (0..=60).map(|t| h.not_answering(t as f64, Some(deg(20.0 + 0.5 * t as f64)))).collect();
        assert!(!away[59] && away[60]);
    }
    const LIMITS: Limits = Limits {
        safe_distance: 1852.0,
        horizon_s: 1200.0,
        max_rudder: 35.0 * std::f64::consts::PI / 180.0,
        steer: SteerBy::Rudder,
        alert_repeat_s: 30.0,
        heartbeat_s: 30.0,
        apb_magnetic: false,
    };

    fn sentence(body: &str) -> Sentence {
        let l = format!("${body}*{:02X}", crate::nmea::checksum(body.as_bytes()));
        decode_line(&l, &FramerOptions::default(), &Default::default()).unwrap()
    }

    /// A world: own ship 000 at 10 kn, fresh at t = 0, and the given TTMs.
    fn world(ttms: &[&str], at: f64) -> World {
        let c = crate::config::Config::from_toml("").unwrap();
        let mut t = Tracker::new(c.freshness, c.gga);
        for b in [
            "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,",
            "HEHDT,0.0,T",
            "TIROT,0.0,A",
            "VWVHW,,T,,M,10.0,N,,K",
        ]
        .iter()
        .chain(ttms)
        {
            t.apply(&sentence(b), SourceId(0), 0.0);
        }
        t.snapshot(at)
    }

    fn problem(w: &World) -> Problem {
        let own = w.own.valid().unwrap();
        Problem {
            ship: ShipParams::DEFAULT,
            start: ShipState { pos: crate::geo::Vec2::ZERO, psi: own.heading, r: own.rate },
            speed: own.speed,
            course: own.heading,
            mode: TerminalMode::ReturnToCourse,
            safe_distance: 1852.0,
            domain: crate::model::Domain::Circle { radius: 1852.0 },
            shape: crate::model::Shape::Circle { radius: 1852.0 },
            targets: w
                .targets
                .iter()
                .filter(|t| t.is_planned())
                .filter_map(|t| Some(Target { id: t.id, pos: t.rel, vel: t.vel?, course: t.vel?.bearing() }))
                .collect(),
            remembered: Vec::new(),
            margins: Vec::new(),
            time: 0.0,
            rules: None,
        }
    }

    /// A plan that turns to starboard for 20 s, back for 20 s.
    fn turn(p: &Problem) -> Plan {
        let arcs = [
            RudderArc { duration: 20.0, rudder: 0.3 },
            RudderArc { duration: 20.0, rudder: -0.3 },
            RudderArc { duration: 60.0, rudder: 0.0 },
        ];
        finish(p, Method::Pmp, p.speed, &arcs, Default::default())
    }

    const COLLISION: &str = "RATTM,07,3.000,0.0,T,10.00,180.0,T,,,N,,T,,,A";

    /// A live cycle at midnight UTC with `plan` in force from its start.
    fn live<'a>(world: &'a World, plan: &'a Plan, steering: bool) -> Situation<'a> {
        Situation {
            world,
            plan: Some(InForce { plan, elapsed: 0.0, reference_course: 0.0 }),
            feed: Feed::Live,
            steering,
            utc: 0.0,
            inputs_lost: &[],
            inputs_distrusted: &[],
            variation: None,
            recording_down: false,
        }
    }

    fn wire(s: &[Sentence]) -> Vec<String> {
        let ii = Talker::new("II").unwrap();
        s.iter().map(|x| encode(x, &ii).unwrap_or_else(|e| panic!("{x:?}: {e}"))).collect()
    }

    #[test]
    fn collision_course_raises_its_alarm_and_orders_follow_the_plan() {
        let w = world(&[COLLISION], 0.0);
        let plan = turn(&problem(&w));
        let mut o = Orders::new(LIMITS);
        let s = Situation { utc: 12.0 * 3600.0 + 40.0 * 60.0, ..live(&w, &plan, true) };
        let out = wire(&o.cycle(&s));
        assert!(out[0].starts_with("$IIHTC,V,17.2,R,R,,35.0,,,,,,,T,C*"), "{out:?}");
        assert!(out[1].starts_with("$IIROR,17.2,A,,V,B*"), "{out:?}");
        assert!(out[2].starts_with("$IIHSC,"), "{out:?}");
        assert!(
            out.iter().any(|l| l.starts_with("$IIALR,124000,107,A,V,TGT 7 CPA 0.00NM TCPA 9.0MIN")),
            "{out:?}"
        );
        let txt = out.iter().find(|l| l.starts_with("$IITXT")).unwrap();
        assert!(txt.contains("ALTER ") && txt.contains(" STBD; BACK ON 000 AT 12:4"), "{txt}");
        assert!(out.last().unwrap().starts_with("$PPNT,"), "{out:?}");
        for l in &out {
            assert!(l.len() <= 82, "{l}");
            decode_line(l, &FramerOptions::default(), &Default::default()).unwrap();
        }
        // Acknowledged: the next ALR says so; cleared: sent once as V, then gone.
        assert!(o.acknowledge(107));
        let out = wire(&o.cycle(&s));
        assert!(out.iter().any(|l| l.starts_with("$IIALR,124000,107,A,A,")), "{out:?}");
        let clear = world(&[], 0.0);
        let s2 = Situation { world: &clear, utc: s.utc + 5.0, ..s };
        let out = wire(&o.cycle(&s2));
        assert!(out.iter().any(|l| l.starts_with("$IIALR,124005,107,V,V,")), "{out:?}");
        let out = wire(&o.cycle(&s2));
        assert!(!out.iter().any(|l| l.contains(",107,")), "{out:?}");
        // 002 is still active, unchanged: not sent again until 30 s on.
        assert!(!out.iter().any(|l| l.contains(",002,")), "{out:?}");
        let s3 = Situation { utc: s.utc + 30.0, ..s2 };
        let out = wire(&o.cycle(&s3));
        assert!(out.iter().any(|l| l.contains(",002,A,V,PLANNER INFEASIBLE")), "{out:?}");
        assert!(!o.acknowledge(107));
    }

    /// With the gyro stale, a target on a collision course cannot be
    /// judged: its alarm stays raised (the threat is unknown, not gone)
    /// until the heading is fresh again and the target is judged clear.
    #[test]
    fn a_target_alarm_stays_raised_while_own_ship_data_are_stale() {
        let w = world(&[COLLISION], 0.0);
        let mut o = Orders::new(LIMITS);
        let plan = turn(&problem(&w));
        let s = Situation { plan: None, steering: false, ..live(&w, &plan, false) };
        o.cycle(&s);
        assert!(o.alarms().active().contains(&107));
        let stale = world(&[COLLISION], 3.0);
        assert!(stale.targets[0].cpa.is_none() && !stale.own.heading.is_fresh());
        // The alarm stays active every cycle the data stay stale, and its
        // repetition says the CPA is unknown.
        for k in 0..5 {
            let out = wire(&o.cycle(&Situation { world: &stale, utc: s.utc + 1.0 + k as f64, ..s }));
            assert!(o.alarms().active().contains(&107), "cycle {k}: {out:?}");
        }
        let out = wire(&o.cycle(&Situation { world: &stale, utc: s.utc + 31.0, ..s }));
        assert!(out.iter().any(|l| l.contains(",107,A,") && l.contains("CPA UNKNOWN")), "{out:?}");
        // A target first seen while own ship is stale raises nothing.
        let mut fresh_orders = Orders::new(LIMITS);
        fresh_orders.cycle(&Situation { world: &stale, ..s });
        assert!(!fresh_orders.alarms().active().contains(&107));
        // Fresh again, and clear: the alarm clears.
        let clear = world(&["RATTM,07,3.000,90.0,T,10.00,90.0,T,,,N,,T,,,A"], 0.0);
        let out = wire(&o.cycle(&Situation { world: &clear, utc: 9.0, ..s }));
        assert!(out.iter().any(|l| l.contains(",107,V,")), "{out:?}");
        assert!(!o.alarms().active().contains(&107));
    }

    #[test]
    fn a_recording_that_is_down_and_a_distrusted_input_raise_their_alarms() {
        let w = world(&[], 0.0);
        let plan = turn(&problem(&w));
        let mut o = Orders::new(LIMITS);
        let s =
            Situation { recording_down: true, inputs_distrusted: &[(3, "radar")], ..live(&w, &plan, true) };
        let out = wire(&o.cycle(&s));
        assert!(out.iter().any(|l| l.contains(",006,A,V,RECORDING DOWN")), "{out:?}");
        assert!(out.iter().any(|l| l.contains(",023,A,V,INPUT radar IMPLAUSIBLE: NOT TRUSTED")), "{out:?}");
        let out = wire(&o.cycle(&live(&w, &plan, true)));
        assert!(
            out.iter().any(|l| l.contains(",006,V,")) && out.iter().any(|l| l.contains(",023,V,")),
            "{out:?}"
        );
    }

    #[test]
    fn no_rudder_order_without_valid_own_ship_or_in_replay() {
        let w = world(&[COLLISION], 0.0);
        let plan = turn(&problem(&w));
        let stale = world(&[COLLISION], 3.0);
        let mut o = Orders::new(LIMITS);
        let live = live(&w, &plan, true);
        for (s, alarm) in [
            (Situation { world: &stale, ..live }, "OWN SHIP HEADING STALE: NO RUDDER ORDER"),
            (Situation { feed: Feed::Replay { allow_orders: false }, ..live }, "PONTUS REPLAY"),
            (Situation { plan: None, ..live }, "NO VALID PLAN IN FORCE"),
            (Situation { inputs_lost: &[(2, "gps")], steering: false, ..live }, "INPUT gps LOST"),
        ] {
            let out = wire(&o.cycle(&s));
            // No order: the withdrawal in each receiver's terms where a
            // steering planner runs, nothing from the monitor.
            let orders: Vec<&String> =
                out.iter().filter(|l| ["HTC", "ROR", "HSC", "APB"].iter().any(|k| l[3..6] == **k)).collect();
            if s.steering {
                assert!(orders.iter().any(|l| l.starts_with("$IIHTC,V,,,S,,35.0,,,,,,,T,C*")), "{out:?}");
                assert!(orders.iter().any(|l| l.starts_with("$IIROR,,V,,V,B*")), "{out:?}");
                assert!(orders.iter().any(|l| l.starts_with("$IIHSC,,,,*")), "{out:?}");
                assert!(orders.iter().any(|l| l.starts_with("$IIAPB,V,V,")), "{out:?}");
                assert!(o.alarms().active().contains(&ALARM_WITHDRAWN), "{out:?}");
            } else {
                assert!(orders.is_empty(), "{out:?}");
            }
            assert!(out.iter().any(|l| l.contains("ALR") && l.contains(alarm)), "{alarm}: {out:?}");
        }
        let replay = Situation { feed: Feed::Replay { allow_orders: true }, ..live };
        let out = wire(&o.cycle(&replay));
        assert!(
            out[0].contains("HTC") && out.iter().any(|l| l.contains(",001,A,V,PONTUS REPLAY")),
            "{out:?}"
        );
        // The lost input's alarm is 020 + its index.
        let s = Situation { inputs_lost: &[(2, "gps")], ..live };
        assert!(wire(&o.cycle(&s)).iter().any(|l| l.contains(",022,A,V,INPUT gps LOST")));
        // The first withdrawal raised 005, in words, once.
        let mut fresh = Orders::new(LIMITS);
        let out = wire(&fresh.cycle(&Situation { world: &stale, ..live }));
        assert!(out.iter().any(|l| l.contains(",005,A,V,STEERING ORDER WITHDRAWN")), "{out:?}");
    }

    #[test]
    fn monitor_holds_course_and_advises() {
        let w = world(&[COLLISION, "RATTM,08,6.000,90.0,T,0.00,0.0,T,,,N,,T,,,A"], 0.0);
        let plan = HoldCourse.plan(&problem(&w));
        let mut o = Orders::new(LIMITS);
        let out = wire(&o.cycle(&live(&w, &plan, false)));
        assert!(!out.iter().any(|l| l.contains("HTC")));
        let txt = out.iter().find(|l| l.contains("TXT")).unwrap();
        assert!(txt.contains("HOLD 000; TGT 7 CPA 0.00NM IN 9MIN"), "{txt}");
        let ppnt = out.iter().find(|l| l.starts_with("$PPNT")).unwrap();
        assert!(ppnt.starts_with("$PPNT,0.0,,,0.0,0.0,hold,0.0,V*"), "{ppnt}");
        // Target 8 is stationary 6 nm abeam: no alarm for it.
        assert!(!out.iter().any(|l| l.contains(",108,")));
    }

    /// Without a log the plan runs on RMC's speed over ground, and the
    /// advisory says so; with the log it says nothing of it.
    #[test]
    fn an_advice_on_speed_over_ground_says_so() {
        let c = crate::config::Config::from_toml("").unwrap();
        let mut t = Tracker::new(c.freshness, c.gga);
        for b in [
            "GPRMC,120000.00,A,5430.0000,N,01840.0000,E,10.0,0.0,150324,,,A",
            "HEHDT,0.0,T",
            "TIROT,0.0,A",
            COLLISION,
        ] {
            t.apply(&sentence(b), SourceId(0), 0.0);
        }
        let w = t.snapshot(0.0);
        assert_eq!(w.own.speed_source, Some(crate::state::SpeedSource::Rmc));
        let plan = HoldCourse.plan(&problem(&w));
        let out = wire(&Orders::new(LIMITS).cycle(&live(&w, &plan, false)));
        let txt = out.iter().find(|l| l.contains("TXT")).unwrap();
        assert!(txt.contains("HOLD 000; TGT 7 CPA 0.00NM IN 9MIN; SOG*"), "{txt}");
        let w = world(&[COLLISION], 0.0);
        let out = wire(&Orders::new(LIMITS).cycle(&live(&w, &plan, false)));
        assert!(!out.iter().any(|l| l.contains("SOG")), "{out:?}");
        // VTG's speed over ground, position from GGA: the same mark.
        let mut t = Tracker::new(c.freshness, c.gga);
        for b in [
            "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,",
            "GPVTG,0.0,T,,M,10.0,N,,K,A",
            "HEHDT,0.0,T",
            "TIROT,0.0,A",
            COLLISION,
        ] {
            t.apply(&sentence(b), SourceId(0), 0.0);
        }
        let w = t.snapshot(0.0);
        assert_eq!(w.own.speed_source, Some(crate::state::SpeedSource::Vtg));
        let out = wire(&Orders::new(LIMITS).cycle(&live(&w, &plan, false)));
        let txt = out.iter().find(|l| l.contains("TXT")).unwrap();
        assert!(txt.contains("; SOG*"), "{txt}");
    }

    // Outside a manoeuvre the order is a heading to steer (mode H), never a
    // rudder of pontus's own against the autopilot.
    #[test]
    fn no_manoeuvre_orders_the_course_not_the_rudder() {
        let w = world(&[COLLISION], 0.0);
        let plan = HoldCourse.plan(&problem(&w));
        let mut o = Orders::new(LIMITS);
        let out = wire(&o.cycle(&live(&w, &plan, true)));
        let htc = out.iter().find(|l| l.contains("HTC")).expect("an HTC");
        match crate::nmea::decode_line(htc, &Default::default(), &Default::default()) {
            Ok(Sentence::Htc(h)) => {
                assert_eq!(h.control.steering_mode, Some(crate::nmea::htc::SteeringMode::HeadingControl));
                assert!(h.control.heading_to_steer.is_some_and(|d| d.0.abs() < 1e-9));
            }
            other => panic!("not an HTC: {other:?}"),
        }
        assert!(!out.iter().any(|l| l.contains("ROR")), "{out:?}");
    }

    /// The steering rule, by the daemon's clock: a plan accepted at t0 = 100 s
    /// steered by heading (the default) orders the heading its turn ends on
    /// in mode H while the turn is under way and the course once the plan is
    /// done, never a rudder of its own; `steer = "rudder"` orders the plan's
    /// rudder in mode R until the return.
    #[test]
    fn a_manoeuvre_is_steered_by_heading_unless_the_rudder_is_asked_for() {
        use crate::daemon::steering::{PlanSettings, Steering};
        let c = crate::config::Config::from_toml("").unwrap();
        assert_eq!(c.steer, SteerBy::Heading);
        let w = world(&[COLLISION], 0.0);
        let plan = turn(&problem(&w));
        let mut steering = Steering::new(PlanSettings { valid_s: 1e6, ..PlanSettings::from_config(&c) });
        let t0 = 100.0;
        assert!(steering.accept(plan.clone(), t0, 0.0));
        let order = |steer: SteerBy, now: f64| -> Vec<String> {
            let mut o = Orders::new(Limits { steer, ..LIMITS });
            let s = Situation {
                world: &w,
                plan: steering.in_force(now),
                feed: Feed::Live,
                steering: true,
                utc: 0.0,
                inputs_lost: &[],
                inputs_distrusted: &[],
                variation: None,
                recording_down: false,
            };
            wire(&o.cycle(&s)).into_iter().filter(|l| l.contains("HTC") || l.contains("ROR")).collect()
        };
        let htc = |l: &str| match decode_line(l, &FramerOptions::default(), &Default::default()) {
            Ok(Sentence::Htc(h)) => h,
            other => panic!("not an HTC: {other:?}"),
        };
        // The turn swings to 032 and settles on 356: its far point first.
        let far = plan.rows.iter().map(|r| r.state.psi).fold(f64::NEG_INFINITY, f64::max);
        for now in [t0, t0 + 5.0, t0 + 25.0] {
            let out = order(SteerBy::Heading, now);
            assert_eq!(out.len(), 1, "{now}: {out:?}");
            let h = htc(&out[0]);
            assert_eq!(h.control.steering_mode, Some(crate::nmea::htc::SteeringMode::HeadingControl));
            let to = h.control.heading_to_steer.unwrap().0;
            assert!((to - Degrees::course_from_radians(far).0).abs() < 0.05, "{now}: {to}");
            assert!(to > 10.0, "{now}: the turn goes to starboard, {to}");
            let out = order(SteerBy::Rudder, now);
            assert_eq!(
                htc(&out[0]).control.steering_mode,
                Some(crate::nmea::htc::SteeringMode::RudderControl)
            );
            assert!(out[1].contains("ROR"), "{out:?}");
        }
        // After the return time both steer the course the plan returns to.
        for steer in [SteerBy::Heading, SteerBy::Rudder] {
            let out = order(steer, t0 + plan.return_time + 1.0);
            let h = htc(&out[0]);
            assert_eq!(h.control.steering_mode, Some(crate::nmea::htc::SteeringMode::HeadingControl));
            assert_eq!(out.len(), 1, "{out:?}");
        }
    }

    /// A turn that swings back without a steady leg: the heading to steer is
    /// its far point, not the course it comes back to.
    #[test]
    fn the_heading_to_steer_of_an_out_and_back_turn_is_its_far_point() {
        let w = world(&[], 0.0);
        let p = problem(&w);
        let arcs = [
            RudderArc { duration: 20.0, rudder: 0.3 },
            RudderArc { duration: 40.0, rudder: -0.3 },
            RudderArc { duration: 20.0, rudder: 0.3 },
            RudderArc { duration: 60.0, rudder: 0.0 },
        ];
        let plan = finish(&p, Method::Pmp, p.speed, &arcs, Default::default());
        let far = plan.rows.iter().map(|r| r.state.psi).fold(f64::NEG_INFINITY, f64::max);
        let h = planned_heading(&plan, 0.0, 0.0);
        assert!(far > 0.2 && (h - far).abs() < 0.01, "steer {h}, far point {far}");
        // Past the far point: the heading the swing back ends on.
        let back = planned_heading(&plan, 50.0, 0.0);
        assert!(back < h - 0.1, "{back} {h}");
    }

    /// On a boundary arc (a few degrees of rudder held row after row) the
    /// heading to steer leads the plan by `BOUNDARY_LEAD_S`; it does not
    /// jump to where the gentle turn ends.
    #[test]
    fn a_gentle_turn_is_steered_a_little_ahead() {
        let w = world(&[COLLISION], 0.0);
        let p = problem(&w);
        let arcs = [RudderArc { duration: 120.0, rudder: 0.05 }, RudderArc { duration: 120.0, rudder: 0.0 }];
        let plan = finish(&p, Method::Pmp, p.speed, &arcs, Default::default());
        let lead = (BOUNDARY_LEAD_S / ROW_STEP_S) as usize;
        for at in [0usize, 40, 100] {
            let h = planned_heading(&plan, at as f64 * ROW_STEP_S, 0.0);
            assert_eq!(h, plan.rows[at + lead].state.psi, "{at}");
        }
        let end = plan.rows.iter().map(|r| r.state.psi).fold(f64::NEG_INFINITY, f64::max);
        assert!(planned_heading(&plan, 0.0, 0.0) < 0.2 * end, "steers for the end of the arc");
    }

    #[test]
    fn plan_rows_in_time() {
        let w = world(&[COLLISION], 0.0);
        let plan = turn(&problem(&w));
        assert_eq!(rudder_at(&plan, 0.4 * ROW_STEP_S), plan.rows[0].rudder);
        assert_eq!(rudder_at(&plan, 25.0 * ROW_STEP_S), plan.rows[25].rudder);
        assert_eq!(rudder_at(&plan, 1e6), 0.0);
        assert_eq!(rudder_at(&plan, f64::NAN), plan.rows[0].rudder);
        // Turning: the heading the turn ends on, its far point where the
        // rate changes sign, then the first steady row.
        let reversal = plan.rows.iter().position(|s| s.state.r < -STEADY_RATE).unwrap();
        assert_eq!(planned_heading(&plan, 0.0, 0.0), plan.rows[reversal].state.psi);
        let steady = plan.rows.iter().position(|s| s.rudder == 0.0 && s.state.r.abs() < STEADY_RATE).unwrap();
        assert!(steady > 40, "{steady}");
        let after = (reversal + 1) as f64 * ROW_STEP_S;
        assert_eq!(planned_heading(&plan, after, 0.0), plan.rows[steady].state.psi);
        assert!(alteration(&plan, 0.0) > 0.0);
        assert_eq!(planned_heading(&plan, 1e6, 0.25), 0.25);
        assert_eq!(course3(-1e-9), "000");
        assert_eq!(course3(359.6f64.to_radians()), "000");
        assert_eq!(hhmm(86_400.0 + 3600.0 * 12.0 + 41.0 * 60.0 + 59.0), "12:41");
    }

    /// An order out goes out in every receiver's terms, the same heading:
    /// HTC (mode H), HSC with both pairs once the variation is known, HTD,
    /// APB (true, with the waypoint ahead on the heading while the
    /// manoeuvre is under way), RMB and XTE.
    #[test]
    fn one_heading_in_every_receivers_terms() {
        let w = world(&[COLLISION], 0.0);
        let plan = turn(&problem(&w));
        let mut o = Orders::new(Limits { steer: SteerBy::Heading, ..LIMITS });
        let s = Situation { variation: Some(4f64.to_radians()), ..live(&w, &plan, true) };
        let out = o.cycle(&s);
        let h = o.ordered_heading().expect("an order");
        let deg = Degrees::course_from_radians(h).0;
        let find = |id: &str| out.iter().find(|x| x.id() == id).unwrap_or_else(|| panic!("no {id}: {out:?}"));
        let Sentence::Hsc(hsc) = find("HSC") else { unreachable!() };
        assert!((hsc.heading_true.unwrap().0 - deg).abs() < 1e-9);
        assert!((hsc.heading_magnetic.unwrap().0 - (deg - 4.0)).abs() < 1e-9, "{hsc:?}");
        let Sentence::Apb(apb) = find("APB") else { unreachable!() };
        assert_eq!(apb.status, Some(Validity::Valid));
        assert_eq!(apb.heading_to_steer.map(|b| (b.degrees.0 - deg).abs() < 1e-9), Some(true));
        assert_eq!((apb.destination.as_str(), apb.xte.map(|x| x.0)), (track::WAYPOINT_AVOID, Some(0.0)));
        let Sentence::Rmb(rmb) = find("RMB") else { unreachable!() };
        assert!(rmb.lat.is_some() && (rmb.bearing.unwrap().0 - deg).abs() < 1e-9, "{rmb:?}");
        assert!(matches!(find("XTE"), Sentence::Xte(_)) && matches!(find("HTD"), Sentence::Htd(_)));
        // All of it on the wire, and read back.
        for l in wire(&out) {
            assert!(!l.contains('^'), "{l}");
            decode_line(&l, &FramerOptions::default(), &Default::default())
                .unwrap_or_else(|e| panic!("{l}: {e}"));
        }
    }

    /// ALR and ALF of an alarm: on change and every `alert_repeat_s`, not
    /// every cycle; an ACN acknowledges (ALF state A, revision up); ALC
    /// lists the active alerts every interval, HBT beats every interval.
    #[test]
    fn alerts_go_out_on_change_and_at_the_repeat_interval() {
        let w = world(&[COLLISION], 0.0);
        let plan = HoldCourse.plan(&problem(&w));
        let mut o = Orders::new(LIMITS);
        let mut sent = Vec::new();
        for t in 0..=70 {
            let s = Situation { utc: 1000.0 + f64::from(t), ..live(&w, &plan, false) };
            if t == 40 {
                assert!(o.alert_command(10100, Some(7), AlertCommand::Acknowledge));
            }
            for l in wire(&o.cycle(&s)) {
                sent.push((t, l));
            }
        }
        let when = |p: &str| -> Vec<i32> {
            sent.iter().filter(|(_, l)| l.starts_with(p)).map(|(t, _)| *t).collect()
        };
        assert_eq!(when("$IIALR,001640,107,A,V,"), [0, 30]);
        assert_eq!(when("$IIALR,001640,107,A,A,"), [40, 70]);
        assert_eq!(when("$IIALF,2,1,"), [0, 30, 40, 70], "{sent:?}");
        let alf: Vec<&String> =
            sent.iter().filter(|(t, l)| *t == 40 && l.starts_with("$IIALF,2,1,")).map(|(_, l)| l).collect();
        assert!(alf[0].contains(",A,A,A,PNT,10100,7,2,0,CPA/TCPA*"), "{alf:?}");
        assert_eq!(when("$IIALC,"), [0, 30, 60]);
        assert!(
            sent.iter().any(|(t, l)| *t == 0 && l.starts_with("$IIALC,01,01,01,1,PNT,10100,7,1*")),
            "{sent:?}"
        );
        assert_eq!(when("$IIHBT,30.0,A,"), [0, 30, 60]);
        assert!(!o.alert_command(10100, Some(8), AlertCommand::Acknowledge));
    }
}
