//! The gateway's core, without I/O: bytes of each input through its
//! framer, the decoder and the tracker; every cycle a snapshot, a problem
//! for the planner, and the sentences out. The live daemon and the replay
//! both drive this one type, so a replay goes through the same pipeline.
//! Pure: every time is an argument (`now` on the daemon's clock, `utc` the
//! wall time written into sentences).

use super::steering::{PlanSettings, Steering};
use crate::config::{ChecksumPolicy, Config, InputConfig, InputKind, Peer, RotUnit};
use crate::nmea::{
    self, DecodeOptions, Frame, Framer, FramerOptions, Reject, RejectCounts, RejectReason, TagBlock, TagTime,
    Talker,
};
use crate::orders::{Feed, Limits, Orders, Situation};
use crate::plan::{Plan, Problem};
use crate::state::{Changed, Ignored, SourceId, Tracker, World};
use std::collections::HashMap;

/// Rejects of one reason logged at warn per input before the rest go to
/// debug.
pub const WARN_REJECTS: u64 = 5;

/// One input as the core sees it.
#[derive(Debug)]
struct Input {
    name: String,
    framer: Framer,
    decode: DecodeOptions,
    silence_s: f64,
    rejects: RejectCounts,
    /// Open now (device present, socket bound, connected).
    open: bool,
    /// Whether an open has been tried (READY waits for every input's try).
    tried: bool,
    /// The input ended for good (end of standard input).
    ended: bool,
    /// Since when the input is open.
    opened_at: f64,
    last_line: Option<f64>,
    /// Source addresses taken (empty: any).
    allow: Vec<Peer>,
    /// Sentence kinds taken.
    sentences: Vec<String>,
    /// Refused by the source policy, by reason.
    refused: HashMap<Refused, u64>,
    /// The socket's last cumulative kernel drop count.
    kernel_drops: u32,
}

/// Why the source policy refused what an input brought.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Refused {
    /// From a source address the input's `allow` does not list.
    SourceNotAllowed,
    /// A sentence kind the input's `sentences` does not list (a radar
    /// input sending HDT; ACK from an input not named for it).
    SentenceNotAllowed,
}

impl Refused {
    pub fn as_str(self) -> &'static str {
        match self {
            Refused::SourceNotAllowed => "source address not allowed",
            Refused::SentenceNotAllowed => "sentence kind not allowed from this input",
        }
    }
}

impl Input {
    fn new(cfg: &InputConfig) -> Input {
        let framing = FramerOptions {
            require_checksum: cfg.checksum == ChecksumPolicy::Required,
            ..FramerOptions::default()
        };
        let rot_unit = match cfg.rot_unit {
            RotUnit::DegPerMin => nmea::RotUnit::DegPerMin,
            RotUnit::DegPerSec => nmea::RotUnit::DegPerSec,
        };
        Input {
            name: cfg.name.clone(),
            framer: Framer::new(framing),
            decode: DecodeOptions { rot_unit },
            silence_s: cfg.silence_s,
            rejects: RejectCounts::new(),
            open: false,
            tried: false,
            ended: false,
            opened_at: 0.0,
            last_line: None,
            allow: match &cfg.kind {
                InputKind::Udp { allow, .. } => allow.clone(),
                _ => Vec::new(),
            },
            sentences: cfg.sentences.clone(),
            refused: HashMap::new(),
            kernel_drops: 0,
        }
    }

    /// Lost: gone, or open but silent past its limit.
    fn lost(&self, now: f64) -> bool {
        if !self.tried {
            return false;
        }
        if !self.open || self.ended {
            return true;
        }
        now - self.last_line.unwrap_or(self.opened_at).max(self.opened_at) > self.silence_s
    }
}

/// Counters the daemon logs and reports.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Lines received: framed, or rejected by the framer.
    pub lines: u64,
    pub frames: u64,
    pub sentences: u64,
    pub rejects: RejectCounts,
    pub ignored: HashMap<&'static str, u64>,
    pub cycles: u64,
    pub plans: u64,
    pub overruns: u64,
    pub refused_plans: u64,
    /// Sentences `nmea::encode` refused (should stay 0).
    pub encode_errors: u64,
    pub acks: u64,
    /// Datagrams and sentences the source policy refused, by reason.
    pub refused: HashMap<&'static str, u64>,
    /// Datagrams the kernel dropped on the inputs' sockets (SO_RXQ_OVFL).
    pub kernel_drops: u64,
    /// Lines the recording could not keep (it was down and its memory full).
    pub record_drops: u64,
    /// Cycles handled later than the daemon's limit after their time.
    pub late_cycles: u64,
    /// The latest any cycle was handled after its time, seconds.
    pub max_late_s: f64,
}

/// A new manoeuvre in a watch officer's words: `ALTER 035 STBD for TGT 1
/// CPA 0.4NM` (the target the plan passes closest, at that distance), the
/// target named as the alarms name it among `targets` (`TGT 3 / MMSI
/// 230123456 "NORDIC STAR"` where AIS gives them).
pub fn manoeuvre_words(plan: &Plan, reference: f64, targets: &[crate::state::TargetView]) -> String {
    let alt = crate::orders::alteration(plan, reference);
    let side = if alt >= 0.0 { "STBD" } else { "PORT" };
    let deg = crate::units::Degrees::from_radians(alt.abs()).0.round();
    let closest = plan.passings.iter().min_by(|a, b| a.min_distance.total_cmp(&b.min_distance));
    // Held to the COLREGs: the leading duty first and a breach after, as
    // the advisory has them.
    let duty = crate::orders::duty::prefix(plan, targets).unwrap_or_default();
    let breach = crate::orders::duty::breach(plan).map(|b| format!("; {b}")).unwrap_or_default();
    let words = match closest {
        Some(p) => format!(
            "{duty}ALTER {deg:03.0} {side} for {} CPA {:.1}NM",
            targets.iter().find(|t| t.id == p.target_id).map_or_else(
                || format!("TGT {}", p.target_id),
                |t| crate::orders::identity::Identity::of(t).full()
            ),
            crate::units::NauticalMiles::from_metres(p.min_distance).0
        ),
        None => format!("{duty}ALTER {deg:03.0} {side}"),
    };
    words + &breach
}

/// One sentence ready for the outputs: the key it waits under and the line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outgoing {
    pub key: String,
    pub line: String,
}

/// The pipeline's state between events.
#[derive(Debug)]
pub struct Gateway {
    inputs: Vec<Input>,
    tracker: Tracker,
    orders: Orders,
    steering: Steering,
    feed: Feed,
    steering_planner: bool,
    talker: Talker,
    record: bool,
    stats: Stats,
    /// Some output takes Signal K deltas.
    signalk: bool,
    recording_down: bool,
}

impl Gateway {
    /// A gateway for `config`'s inputs. `steering_planner`: the planner
    /// orders the rudder (pmp, dp), not only monitors.
    pub fn new(config: &Config, feed: Feed, steering_planner: bool) -> Gateway {
        Gateway {
            inputs: config.inputs.iter().map(Input::new).collect(),
            tracker: Tracker::with_limits(config.freshness, config.gga, config.limits)
                .with_sensors(config.sensors.clone())
                .with_ais(config.ais, config.fusion),
            orders: Orders::new(Limits {
                safe_distance: config.safe_distance,
                horizon_s: config.horizon_s,
                max_rudder: config.ship.max_rudder,
                steer: config.steer,
                alert_repeat_s: config.alerts.repeat_s,
                heartbeat_s: config.alerts.heartbeat_s,
                apb_magnetic: config.autopilot.magnetic,
            }),
            signalk: config.outputs.iter().any(|o| o.format == crate::config::OutputFormat::SignalK),
            steering: Steering::new(PlanSettings::from_config(config)),
            feed,
            steering_planner,
            // The config checked it: two upper-case letters or digits.
            talker: Talker::new(&config.talker).unwrap_or(Talker::Standard(*b"II")),
            record: config.record.is_some(),
            stats: Stats::default(),
            recording_down: false,
        }
    }

    /// Adds an input (a source found in a replayed log); returns its index.
    pub fn add_input(&mut self, cfg: &InputConfig, now: f64) -> usize {
        let mut i = Input::new(cfg);
        i.open = true;
        i.tried = true;
        i.opened_at = now;
        self.inputs.push(i);
        self.inputs.len() - 1
    }

    pub fn input_count(&self) -> usize {
        self.inputs.len()
    }

    pub fn input_name(&self, i: usize) -> Option<&str> {
        self.inputs.get(i).map(|x| x.name.as_str())
    }

    /// Whether every input has had its first try at opening.
    pub fn all_tried(&self) -> bool {
        self.inputs.iter().all(|i| i.tried)
    }

    pub fn input_up(&mut self, input: usize, now: f64) {
        if let Some(i) = self.inputs.get_mut(input) {
            if !i.open {
                tracing::info!(input = %i.name, "input open");
            }
            i.open = true;
            i.tried = true;
            i.opened_at = now;
        }
    }

    pub fn input_down(&mut self, input: usize, why: &str) {
        if let Some(i) = self.inputs.get_mut(input) {
            if i.open || !i.tried {
                tracing::warn!(input = %i.name, "input lost: {why}");
            } else {
                tracing::debug!(input = %i.name, "input still lost: {why}");
            }
            i.open = false;
            i.tried = true;
        }
    }

    pub fn input_ended(&mut self, input: usize) {
        if let Some(i) = self.inputs.get_mut(input) {
            tracing::info!(input = %i.name, "input ended");
            i.ended = true;
            i.tried = true;
            // What is left in the framer is a last line without its end.
            let rest = i.framer.flush();
            self.frames(input, rest, f64::NAN, 0.0);
        }
    }

    /// Bytes from `input` received at `now` (`utc` for the recording).
    /// Returns the recording's lines: each framed sentence with a TAG
    /// block of input name and receive time (empty unless recording).
    pub fn bytes(&mut self, input: usize, bytes: &[u8], now: f64, utc: f64) -> Vec<String> {
        let Some(i) = self.inputs.get_mut(input) else { return Vec::new() };
        let results = i.framer.push(bytes);
        self.frames(input, results, now, utc)
    }

    /// Bytes from `input` that came from the socket address `from` (a UDP
    /// datagram): refused, counted and not recorded unless the input's
    /// allow-list takes `from`; otherwise as [`Gateway::bytes`].
    pub fn bytes_from(
        &mut self,
        input: usize,
        from: std::net::SocketAddr,
        bytes: &[u8],
        now: f64,
        utc: f64,
    ) -> Vec<String> {
        let Some(i) = self.inputs.get(input) else { return Vec::new() };
        if !i.allow.is_empty() && !i.allow.iter().any(|p| p.admits(from)) {
            let name = i.name.clone();
            let n = self.refuse(input, Refused::SourceNotAllowed);
            if n <= WARN_REJECTS {
                tracing::warn!(input = %name, %from, count = n, "refused: datagram from a source not allowed");
            } else {
                tracing::debug!(input = %name, %from, count = n, "refused: datagram from a source not allowed");
            }
            return Vec::new();
        }
        self.bytes(input, bytes, now, utc)
    }

    /// The cumulative count of datagrams the kernel dropped on `input`'s
    /// socket; the increase is counted (and warned of).
    pub fn kernel_drops(&mut self, input: usize, count: u32) {
        let Some(i) = self.inputs.get_mut(input) else { return };
        let new = count.wrapping_sub(i.kernel_drops);
        i.kernel_drops = count;
        if new > 0 && new < u32::MAX / 2 {
            self.stats.kernel_drops += u64::from(new);
            tracing::warn!(input = %i.name, dropped = new, total = self.stats.kernel_drops, "the kernel dropped datagrams: input faster than the daemon reads");
        }
    }

    /// A cycle handled `late` seconds after its time; counted (and warned
    /// of) when later than `limit`.
    pub fn cycle_late(&mut self, late: f64, limit: f64) {
        if late.is_finite() {
            self.stats.max_late_s = self.stats.max_late_s.max(late);
            if late > limit {
                self.stats.late_cycles += 1;
                tracing::warn!(late_s = late, late_cycles = self.stats.late_cycles, "cycle late");
            }
        }
    }

    /// The recording's health: down (its alarm raised), and its count of
    /// lines it could not keep.
    pub fn set_recording(&mut self, down: bool, dropped: u64) {
        self.recording_down = down;
        self.stats.record_drops = dropped;
    }

    /// Counts a refusal; the input's count of that reason.
    fn refuse(&mut self, input: usize, why: Refused) -> u64 {
        *self.stats.refused.entry(why.as_str()).or_default() += 1;
        match self.inputs.get_mut(input) {
            Some(i) => {
                let n = i.refused.entry(why).or_default();
                *n += 1;
                *n
            }
            None => 0,
        }
    }

    /// Per-input refusals by the source policy.
    pub fn refused(&self, input: usize) -> Option<&HashMap<Refused, u64>> {
        self.inputs.get(input).map(|i| &i.refused)
    }

    /// A whole line from `input` (a replayed log's), framed on its own.
    pub fn line(&mut self, input: usize, line: &[u8], now: f64) {
        let Some(i) = self.inputs.get_mut(input) else { return };
        let mut results = i.framer.push(line);
        results.extend(i.framer.flush());
        self.frames(input, results, now, 0.0);
    }

    fn frames(
        &mut self,
        input: usize,
        results: Vec<Result<Frame, Reject>>,
        now: f64,
        utc: f64,
    ) -> Vec<String> {
        let mut recorded = Vec::new();
        self.stats.lines += results.len() as u64;
        for r in results {
            match r {
                Ok(frame) => {
                    if self.record {
                        recorded.push(self.recording_line(input, &frame, utc));
                    }
                    self.frame(input, &frame, now);
                }
                Err(rej) => self.reject(input, &rej),
            }
        }
        recorded
    }

    fn recording_line(&self, input: usize, frame: &Frame, utc: f64) -> String {
        let name = self.inputs.get(input).map_or("", |i| i.name.as_str());
        let ms = (utc * 1000.0).round();
        let time = (ms.is_finite() && ms.abs() < 1e15).then(|| TagTime::from_millis(ms as i64));
        match TagBlock::new(Some(name), time) {
            Ok(tag) => format!("{}{}", tag.to_wire(), frame.raw()),
            Err(_) => frame.raw().to_string(),
        }
    }

    fn reject(&mut self, input: usize, rej: &Reject) {
        self.stats.rejects.add(rej.reason);
        let Some(i) = self.inputs.get_mut(input) else { return };
        i.rejects.add(rej.reason);
        let n = i.rejects.get(rej.reason);
        if n <= WARN_REJECTS {
            let more = if n == WARN_REJECTS { " (further rejects of this reason at debug)" } else { "" };
            tracing::warn!(input = %i.name, reason = %rej.reason, "rejected: {rej}{more}");
        } else {
            tracing::debug!(input = %i.name, reason = %rej.reason, count = n, "rejected: {rej}");
        }
    }

    fn frame(&mut self, input: usize, frame: &Frame, now: f64) {
        self.stats.frames += 1;
        let Some(i) = self.inputs.get_mut(input) else { return };
        if now.is_finite() {
            i.last_line = Some(now);
        }
        let sentence = match nmea::decode(frame, &i.decode) {
            Ok(s) => s,
            Err(e) => {
                let rej = e.to_reject(frame);
                // An unknown sentence is normal traffic (RMC, GSV, AIS): debug only.
                if rej.reason == RejectReason::UnknownSentence {
                    self.stats.rejects.add(rej.reason);
                    i.rejects.add(rej.reason);
                    tracing::debug!(input = %i.name, "not decoded: {rej}");
                } else {
                    self.reject(input, &rej);
                }
                return;
            }
        };
        self.stats.sentences += 1;
        if !i.sentences.iter().any(|k| k == sentence.id()) {
            let name = i.name.clone();
            let n = self.refuse(input, Refused::SentenceNotAllowed);
            let id = sentence.id();
            if n <= WARN_REJECTS {
                tracing::warn!(input = %name, sentence = id, count = n, "refused: sentence kind not allowed from this input");
            } else {
                tracing::debug!(input = %name, sentence = id, count = n, "refused: sentence kind not allowed");
            }
            return;
        }
        let Some(i) = self.inputs.get(input) else { return };
        if let nmea::Sentence::Acn(a) = &sentence {
            self.stats.acks += 1;
            let known = self.orders.alert_command(a.identifier, a.instance, a.command);
            tracing::info!(
                alert = a.identifier,
                instance = a.instance,
                known,
                "alert command {:?}",
                a.command
            );
            return;
        }
        let at = if now.is_finite() { now } else { i.last_line.unwrap_or(0.0) };
        match self.tracker.apply(&sentence, SourceId(input as u16), at) {
            Changed::Acknowledged(n) => {
                self.stats.acks += 1;
                let known = self.orders.acknowledge(n);
                tracing::info!(alarm = n, known, "alarm acknowledged");
            }
            Changed::Ignored(why) => {
                *self.stats.ignored.entry(why.as_str()).or_default() += 1;
                if why != Ignored::NotUsed {
                    tracing::debug!(input = %i.name, sentence = sentence.id(), "ignored: {}", why.as_str());
                }
            }
            _ => {}
        }
    }

    /// Per-input reject counts.
    pub fn rejects(&self, input: usize) -> Option<RejectCounts> {
        self.inputs.get(input).map(|i| i.rejects)
    }

    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The snapshot of the world at `now`.
    pub fn snapshot(&self, now: f64) -> World {
        self.tracker.snapshot(now)
    }

    /// AIS fragments joined, lost and timed out so far.
    pub fn ais_fragments(&self) -> crate::state::FragmentCounts {
        self.tracker.fragment_counts()
    }

    /// The problem for the planner from `world`, with the reference course
    /// it returns to; None unless own ship's state is valid.
    pub fn problem(&self, world: &World) -> Option<Problem> {
        let p = self.steering.problem(world)?;
        if !p.margins.is_empty() {
            let each: Vec<String> =
                p.targets.iter().zip(&p.margins).map(|(t, m)| format!("{}: {m:.0}", t.id)).collect();
            tracing::debug!(margins_m = %each.join(", "), "robust margin per target");
        }
        Some(p)
    }

    /// A plan for the problem of the snapshot at `t0`, with the planner's
    /// reference course; `on_time`: it came within the budget. A late plan
    /// is counted, and its cycle has gone out with the plan in force; it is
    /// still put in force for the cycles after: it was made from a newer
    /// snapshot than that plan (the planner runs one problem at a time), and
    /// it is followed on its own clock from `t0`.
    pub fn plan_done(&mut self, plan: Plan, t0: f64, reference: f64, on_time: bool) {
        if !on_time {
            self.stats.overruns += 1;
            tracing::warn!(
                solve_ms = plan.solve_ms,
                overruns = self.stats.overruns,
                "planner overran its budget: its cycle went out with the plan in force, \
                 this plan is in force from the next"
            );
        }
        let was_manoeuvring = self
            .steering
            .in_force(t0)
            .is_some_and(|f| f.plan.is_manoeuvre() && f.elapsed < f.plan.return_time);
        // The snapshot only for a new manoeuvre: the targets' names.
        let words = (!was_manoeuvring && plan.is_manoeuvre())
            .then(|| manoeuvre_words(&plan, reference, &self.tracker.snapshot(t0).targets));
        if self.steering.accept(plan, t0, reference) {
            self.stats.plans += 1;
            if let Some(w) = words {
                tracing::info!("{w}");
            }
        } else {
            self.stats.refused_plans += 1;
            tracing::error!("planner returned a plan with values that are not finite: refused");
        }
    }

    /// This cycle's sentences from `world` and the plan in force at `now`.
    pub fn outputs(&mut self, world: &World, now: f64, utc: f64) -> Vec<Outgoing> {
        self.stats.cycles += 1;
        let lost: Vec<(usize, String)> = self
            .inputs
            .iter()
            .enumerate()
            .filter(|(_, i)| i.lost(now))
            .map(|(n, i)| (n, i.name.clone()))
            .collect();
        let lost: Vec<(usize, &str)> = lost.iter().map(|(n, s)| (*n, s.as_str())).collect();
        let distrusted: Vec<(usize, &str)> = self
            .tracker
            .distrusted(now)
            .into_iter()
            .filter_map(|src| {
                self.inputs.get(usize::from(src.0)).map(|i| (usize::from(src.0), i.name.as_str()))
            })
            .collect();
        let situation = Situation {
            world,
            plan: self.steering.in_force(now),
            feed: self.feed,
            steering: self.steering_planner,
            utc,
            inputs_lost: &lost,
            inputs_distrusted: &distrusted,
            // Own ship's: from HDG, RMC or the configuration.
            variation: world.own.variation.fresh(),
            recording_down: self.recording_down,
        };
        let sentences = self.orders.cycle(&situation);
        let changes = self.orders.alarms_mut().take_changes();
        for c in &changes {
            let what = if c.raised { "RAISED" } else { "CLEARED" };
            tracing::info!(alarm = c.alarm, "ALARM {:03} {what}: {}", c.alarm, c.text);
        }
        let mut out = Vec::with_capacity(sentences.len());
        for s in &sentences {
            match nmea::encode(s, &self.talker) {
                Ok(line) => out.push(Outgoing { key: crate::orders::key(s), line }),
                Err(e) => {
                    self.stats.encode_errors += 1;
                    tracing::error!("not sent: {e}");
                }
            }
        }
        if self.signalk {
            for (key, delta) in crate::orders::signalk::deltas(&situation, &self.orders, &changes) {
                out.push(Outgoing { key, line: delta + "\n" });
            }
        }
        out
    }

    /// Active alarm numbers.
    pub fn active_alarms(&self) -> Vec<u16> {
        self.orders.alarms().active()
    }

    /// The reference course a plan starting now would return to.
    pub fn reference(&self, world: &World) -> Option<f64> {
        world.own.valid().map(|o| self.steering.reference(o.heading, world.now))
    }
}
