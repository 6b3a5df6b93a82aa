//! The daemon: one loop over a closed `Event` enum, in the style of
//! rust-analyzer's main loop and mini-redis's server. The only place that
//! spawns tasks, reads the clock, handles signals (through the `shutdown`
//! future it is given) and talks to systemd.
//!
//! Each event is handled quickly and the loop goes back to waiting; nothing
//! in it blocks. Inputs are tasks that send [`InputEvent`]s; outputs are
//! tasks fed through sampled mailboxes; the planner runs on a blocking
//! thread (`spawn_blocking`) with a deadline; the recording is written by
//! a thread of its own from an unbounded channel. Every `cycle_s` a tick
//! takes one snapshot of the state, hands its problem to the planner, and
//! sends the cycle's sentences when the plan is back or the deadline has
//! passed, whichever comes first. The planner is handed the budget as its
//! deadline, so an anytime planner answers in time with its best plan so
//! far. A plan still late is counted, its cycle goes out with the plan in
//! force, and it is put in force for the cycles after.
//!
//! Shutdown: the future passed to [`run`] (SIGTERM/SIGINT from `main`, a
//! channel in tests). The loop then stops, tells systemd STOPPING, and the
//! tasks end as the `JoinSet` holding them is dropped; the recorder drains
//! its channel and flushes.

pub mod gateway;
pub mod log_formats;
pub mod margins;
pub mod replay;
pub mod steering;
pub mod systemd;

use crate::config::Config;
use crate::io::{self, InputEvent, record::Recorder, sink::Mailbox};
use crate::plan::{Plan, Planner};
use crate::state::World;
use gateway::Gateway;
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::task::{JoinError, JoinHandle, JoinSet};
use tokio::time::Instant;

/// A planner that can be moved to the planning thread and back.
pub type BoxPlanner = Box<dyn Planner + Send>;

/// The share of `planner_budget_s` an anytime planner searches for before
/// it answers with its best plan so far: the rest leaves room for the solve
/// under way to stop and the plan to be flown and measured within budget.
const ANYTIME_SHARE: f64 = 0.8;

/// Why the daemon could not start.
#[derive(Debug, thiserror::Error)]
pub enum DaemonError {
    #[error("recording to {path}: {error}")]
    Record { path: String, error: std::io::Error },
    #[error("{0}")]
    Usage(String),
}

/// The clock speeds (times the wall clock) a daemon, a replay or the
/// simulator runs at. Above 1000 a 1 s cycle is shorter than the 1 ms the
/// runtime's timer resolves; below 0.01 one cycle is minutes of wall time.
pub const CLOCK_SPEEDS: std::ops::RangeInclusive<f64> = 0.01..=1000.0;

/// `x` as a clock speed for `flag` (`--speed`), or the error that says
/// what is allowed.
pub fn clock_speed(flag: &str, x: f64) -> Result<f64, String> {
    if CLOCK_SPEEDS.contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "{flag} must be a number in [{}, {}], found {x}",
            CLOCK_SPEEDS.start(),
            CLOCK_SPEEDS.end()
        ))
    }
}

/// The longest run of the simulator or the demo, simulated seconds (a
/// year: longer is a mistake, not a voyage).
pub const MAX_RUN_S: f64 = 366.0 * 86_400.0;

/// The planner the configuration names, with its settings (`[pmp]`,
/// `[dp]`), and whether it steers (orders the rudder) or only monitors.
/// Both steering planners run alike: on the planning thread within
/// `planner_budget_s`, their plans checked and put in force by the same
/// gateway.
pub fn planner_for(cfg: &Config) -> Result<(BoxPlanner, bool), DaemonError> {
    let planner = crate::plan::planner(cfg.planner, cfg.pmp.clone(), cfg.dp.clone());
    Ok((planner, cfg.planner.steers()))
}

/// Input events handled per wake-up of the loop before it looks at the
/// cycle tick again: at most this many datagrams or reads (each up to a few
/// hundred lines) stand between a tick and its cycle.
pub const INPUT_BATCH: usize = 64;

/// A cycle handled this long after its time counts as late (logged and
/// counted): half a cycle of the default 1 s.
pub const LATE_CYCLE_S: f64 = 0.5;

/// Seconds between the counters in the log while running, by default
/// (`[log] counters_every_s`): once a minute shows a rate without filling
/// the journal.
pub const COUNTERS_EVERY_S: u64 = 60;

/// The counters' line: received, rejected and refused by reason, dropped
/// (by the kernel and the recording), late cycles.
pub fn counters_line(s: &gateway::Stats) -> String {
    let by = |m: &std::collections::HashMap<&'static str, u64>| {
        let mut v: Vec<(&&str, &u64)> = m.iter().collect();
        v.sort();
        let parts: Vec<String> = v.iter().map(|(k, n)| format!("{k}: {n}")).collect();
        if parts.is_empty() { "none".to_string() } else { parts.join(", ") }
    };
    format!(
        "received {} lines ({} sentences); rejected {}; refused {}; not believed or not used {}; \
         dropped {} by the kernel, {} by the recording; {} cycles, {} late (worst {:.3} s), {} overruns",
        s.lines,
        s.sentences,
        s.rejects,
        by(&s.refused),
        by(&s.ignored),
        s.kernel_drops,
        s.record_drops,
        s.cycles,
        s.late_cycles,
        s.max_late_s,
        s.overruns
    )
}

/// Everything the loop reacts to.
enum Event {
    Input(Option<InputEvent>),
    /// A cycle is due (at the instant given).
    Tick(Instant),
    /// Time to log the counters.
    Counters,
    /// SIGHUP: reopen the recording.
    Reopen,
    /// The planner is back (or its thread failed).
    PlanDone(Result<Solved, JoinError>),
    /// The planner's budget for the pending cycle has passed.
    Deadline,
    Watchdog,
    Shutdown,
}

/// A planner's result and the planner itself, back from its thread.
struct Solved {
    planner: BoxPlanner,
    /// None if the planner panicked.
    plan: Option<Plan>,
    t0: f64,
    reference: f64,
}

/// A cycle waiting for its plan.
struct Pending {
    world: World,
    deadline: Instant,
}

/// What the recorder thread is told.
enum Record {
    Line(String),
    Flush,
    /// Close and reopen the file (SIGHUP, after logrotate moved it).
    Reopen,
}

/// The daemon's clock: seconds since start for the state (monotonic, so a
/// clock step does not age the data), and UTC for the sentences. `scale`
/// is 1 except beside the simulator (`run_accelerated`), where the daemon
/// runs on the simulator's faster clock.
struct Clock {
    start: Instant,
    scale: f64,
    utc0: f64,
}

impl Clock {
    fn new(scale: f64) -> Clock {
        let utc0 = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        Clock { start: Instant::now(), scale, utc0 }
    }
    fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64() * self.scale
    }
    fn utc(&self) -> f64 {
        self.utc0 + self.now()
    }
    /// A span of the daemon's seconds on the wall clock.
    fn wall(&self, seconds: f64) -> Duration {
        Duration::from_secs_f64(seconds / self.scale)
    }
}

/// One input event into the gateway; the lines to record go to `rec`.
fn handle_input(
    gw: &mut Gateway,
    ev: InputEvent,
    now: f64,
    utc: f64,
    rec: Option<&std::sync::mpsc::Sender<Record>>,
) {
    let lines = match ev {
        InputEvent::Up { input } => return gw.input_up(input, now),
        InputEvent::Down { input, why } => return gw.input_down(input, &why),
        InputEvent::Ended { input } => return gw.input_ended(input),
        InputEvent::Bytes { input, bytes } => gw.bytes(input, &bytes, now, utc),
        InputEvent::Datagram { input, from, bytes, kernel_drops } => {
            if let Some(n) = kernel_drops {
                gw.kernel_drops(input, n);
            }
            gw.bytes_from(input, from, &bytes, now, utc)
        }
    };
    if let Some(rec) = rec {
        for l in lines {
            let _ = rec.send(Record::Line(l));
        }
    }
}

/// The recorder thread's health, read by the loop every cycle.
#[derive(Debug, Default)]
struct RecordHealth {
    down: std::sync::atomic::AtomicBool,
    dropped: std::sync::atomic::AtomicU64,
}

/// How often the recorder thread retries a recording that is down while
/// no line arrives.
const RECORD_RETRY_TICK: Duration = Duration::from_millis(500);

type RecorderThread = (std::sync::mpsc::Sender<Record>, std::thread::JoinHandle<()>, Arc<RecordHealth>);

/// Starts the recorder thread; None without `[record]`. The first open
/// must succeed (a recording asked for and impossible is a configuration
/// error); after that the recorder holds lines and retries whatever fails.
fn start_recorder(config: &Config) -> Result<Option<RecorderThread>, DaemonError> {
    use std::sync::atomic::Ordering;
    let Some(rc) = &config.record else { return Ok(None) };
    let mut rec = Recorder::open(rc)
        .map_err(|error| DaemonError::Record { path: rc.path.display().to_string(), error })?;
    let (tx, rx) = std::sync::mpsc::channel::<Record>();
    let health = Arc::new(RecordHealth::default());
    let h = health.clone();
    let handle = std::thread::spawn(move || {
        loop {
            let now = std::time::Instant::now();
            match rx.recv_timeout(RECORD_RETRY_TICK) {
                Ok(Record::Line(l)) => rec.append(&l, now),
                Ok(Record::Flush) => rec.flush(now),
                Ok(Record::Reopen) => rec.reopen(now),
                // Nothing new: a recording that is down retries on its own.
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => rec.flush(now),
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            }
            h.down.store(rec.down().is_some(), Ordering::Relaxed);
            h.dropped.store(rec.dropped(), Ordering::Relaxed);
        }
        rec.flush(std::time::Instant::now());
        if let Some(e) = rec.down() {
            tracing::error!(held = rec.held(), "recording down at shutdown, held lines lost: {e}");
        }
    });
    Ok(Some((tx, handle, health)))
}

/// Runs the daemon for `config` with `planner` until `shutdown` completes.
/// `steering`: the planner orders the rudder (else it only monitors).
pub async fn run(
    config: Config,
    planner: BoxPlanner,
    steering: bool,
    shutdown: impl Future<Output = ()>,
) -> Result<gateway::Stats, DaemonError> {
    run_accelerated(config, planner, steering, shutdown, 1.0).await
}

/// [`run`] on a clock `scale` times faster than the wall clock, for closed
/// loops with the simulator at `pontus sim --speed scale`: the cycle, the
/// planner's budget, freshness and plan timing all follow the faster clock.
/// The inputs' `silence_s` and reconnect backoff stay wall-clock seconds.
/// A scale outside [`CLOCK_SPEEDS`] is refused.
pub async fn run_accelerated(
    config: Config,
    planner: BoxPlanner,
    steering: bool,
    shutdown: impl Future<Output = ()>,
    scale: f64,
) -> Result<gateway::Stats, DaemonError> {
    let scale = clock_speed("the clock speed", scale).map_err(DaemonError::Usage)?;
    let recorder = start_recorder(&config)?;
    let clock = Clock::new(scale);
    let mut gw = Gateway::new(&config, crate::orders::Feed::Live, steering);
    let mut tasks = JoinSet::new();

    let (tx, mut rx) = mpsc::channel::<InputEvent>(1024);
    for (i, input) in config.inputs.iter().enumerate() {
        tracing::info!(input = %input.name, kind = ?input.kind, "starting input");
        tasks.spawn(io::run_input(i, input.clone(), tx.clone()));
    }
    drop(tx);
    let mut inputs_alive = !config.inputs.is_empty();
    let mailboxes: Vec<(Arc<Mailbox>, crate::config::OutputConfig)> = config
        .outputs
        .iter()
        .map(|o| {
            tracing::info!(output = %o.name, kind = ?o.kind, "starting output");
            let mb = Arc::new(Mailbox::new());
            tasks.spawn(io::run_output(o.clone(), mb.clone()));
            (mb, o.clone())
        })
        .collect();

    let mut ticks = tokio::time::interval(clock.wall(config.cycle_s));
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let watchdog = systemd::watchdog_period();
    let mut dog = tokio::time::interval(watchdog.unwrap_or(Duration::from_secs(3600)));
    let counters_every = Duration::from_secs_f64(config.log.counters_every_s);
    let mut counters = tokio::time::interval_at(Instant::now() + counters_every, counters_every);
    // SIGHUP reopens the recording and changes nothing else.
    let mut hangup = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::hangup())
        .map_err(|e| tracing::warn!("no SIGHUP handler: {e}"))
        .ok();
    let budget = clock.wall(config.planner_budget_s);

    let mut planner: Option<BoxPlanner> = Some(planner);
    let mut running: Option<JoinHandle<Solved>> = None;
    let mut pending: Option<Pending> = None;
    let mut ready = false;
    let shutdown = shutdown;
    tokio::pin!(shutdown);

    // Nothing but READY reaches systemd before READY: the first cycle may
    // run before every input has been tried (the inputs report from their
    // own tasks), and systemd arms the watchdog only once start-up is done.
    let emit = |gw: &mut Gateway, world: &World, now: f64, ready: bool| {
        for o in gw.outputs(world, now, clock.utc()) {
            for (mb, cfg) in &mailboxes {
                // Each output carries only its sentence kinds (or deltas).
                if cfg.carries(&o.key) {
                    mb.put(&o.key, &o.line);
                }
            }
        }
        if let Some((rec, _, _)) = &recorder {
            let _ = rec.send(Record::Flush);
        }
        if !ready {
            return;
        }
        let alarms = gw.active_alarms();
        systemd::status(&format!(
            "{} targets, {} alarms active, {} cycles, {} overruns",
            world.targets.len(),
            alarms.len(),
            gw.stats().cycles,
            gw.stats().overruns
        ));
    };

    loop {
        if !ready && gw.all_tried() {
            ready = true;
            tracing::info!("inputs open: ready");
            systemd::ready("inputs open");
        }
        let event = tokio::select! {
            biased;
            _ = &mut shutdown => Event::Shutdown,
            r = async {
                match running.as_mut() {
                    Some(h) => h.await,
                    None => std::future::pending().await,
                }
            }, if running.is_some() => {
                Event::PlanDone(r)
            }
            _ = tokio::time::sleep_until(pending.as_ref().map_or_else(Instant::now, |p| p.deadline)),
                if pending.is_some() => Event::Deadline,
            // The tick and the watchdog before input: a flood of input
            // never delays a cycle by more than one batch.
            at = ticks.tick() => Event::Tick(at),
            _ = dog.tick(), if watchdog.is_some() => Event::Watchdog,
            _ = counters.tick() => Event::Counters,
            Some(()) = async {
                match hangup.as_mut() {
                    Some(h) => h.recv().await,
                    None => std::future::pending().await,
                }
            } => Event::Reopen,
            ev = rx.recv(), if inputs_alive => Event::Input(ev),
        };
        let now = clock.now();
        match event {
            Event::Shutdown => break,
            Event::Input(None) => inputs_alive = false,
            Event::Input(Some(first)) => {
                // This event and what else is queued, up to the batch.
                let mut batch = Some(first);
                let mut handled = 0;
                while let Some(ev) = batch.take() {
                    handle_input(&mut gw, ev, now, clock.utc(), recorder.as_ref().map(|(r, _, _)| r));
                    handled += 1;
                    if handled < INPUT_BATCH {
                        batch = rx.try_recv().ok();
                    }
                }
            }
            Event::Counters => tracing::info!("counters: {}", counters_line(gw.stats())),
            Event::Reopen => {
                tracing::info!("SIGHUP: reopening the recording (nothing else is reloaded)");
                if let Some((rec, _, _)) = &recorder {
                    let _ = rec.send(Record::Reopen);
                }
            }
            Event::Tick(at) => {
                let late = at.elapsed().as_secs_f64();
                gw.cycle_late(late, LATE_CYCLE_S);
                if let Some((_, _, h)) = &recorder {
                    use std::sync::atomic::Ordering;
                    gw.set_recording(h.down.load(Ordering::Relaxed), h.dropped.load(Ordering::Relaxed));
                }
                if watchdog.is_some() && ready {
                    systemd::watchdog();
                }
                // A cycle still waiting (budget longer than the cycle) goes
                // out now with the plan in force.
                if let Some(p) = pending.take() {
                    emit(&mut gw, &p.world, now, ready);
                }
                let world = gw.snapshot(now);
                match (planner.take(), gw.problem(&world)) {
                    (Some(mut pl), Some(problem)) => {
                        let reference = problem.course;
                        running = Some(tokio::task::spawn_blocking(move || {
                            let started = std::time::Instant::now();
                            let answer_by = started + budget.mul_f64(ANYTIME_SHARE);
                            let passed = move || std::time::Instant::now() >= answer_by;
                            let deadline = crate::plan::Deadline::new(&passed);
                            let plan = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                                pl.plan_within(&problem, deadline)
                            }))
                            .ok()
                            .map(|mut p| {
                                p.solve_ms = started.elapsed().as_secs_f64() * 1e3;
                                p
                            });
                            Solved { planner: pl, plan, t0: now, reference }
                        }));
                        pending = Some(Pending { world, deadline: Instant::now() + budget });
                    }
                    (pl, _) => {
                        planner = pl;
                        emit(&mut gw, &world, now, ready);
                    }
                }
            }
            Event::PlanDone(result) => {
                running = None;
                let on_time = pending.is_some();
                match result {
                    Ok(solved) => {
                        planner = Some(solved.planner);
                        match solved.plan {
                            Some(plan) => gw.plan_done(plan, solved.t0, solved.reference, on_time),
                            None => tracing::error!("planner panicked: no plan this cycle"),
                        }
                    }
                    Err(e) => tracing::error!("planner thread failed, planning stops: {e}"),
                }
                if let Some(p) = pending.take() {
                    emit(&mut gw, &p.world, now, ready);
                }
            }
            Event::Deadline => {
                if let Some(p) = pending.take() {
                    tracing::warn!("planner past its budget: this cycle goes out with the plan in force");
                    emit(&mut gw, &p.world, now, ready);
                }
            }
            Event::Watchdog if ready => systemd::watchdog(),
            Event::Watchdog => {}
        }
    }

    systemd::stopping();
    let st = gw.stats();
    tracing::info!(
        cycles = st.cycles,
        plans = st.plans,
        overruns = st.overruns,
        sentences = st.sentences,
        encode_errors = st.encode_errors,
        "stopping"
    );
    drop(tasks);
    if let Some((rec, handle, _)) = recorder {
        drop(rec);
        let _ = tokio::task::spawn_blocking(move || handle.join()).await;
    }
    Ok(gw.stats().clone())
}
