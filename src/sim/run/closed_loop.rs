//! The closed loop on one machine: the daemon and the simulator together,
//! at accelerated time. Sensor lines go into the daemon through a
//! pseudo-terminal pair made here (the daemon opens the slave by its path,
//! as it would a serial port), the daemon's orders and alarms come back over
//! UDP on loopback, and both run on the same clock `speed` times faster than
//! the wall clock (`daemon::run_accelerated`, `run_live`). Part of the
//! simulator's I/O (`sim::run`): it owns a thread, a runtime, sockets and a
//! pty; everything it decides is in the pure core.

use super::{Endpoints, LiveOptions, RunStats, UdpOrders, master_ends, run_live};
use crate::config::{ChecksumPolicy, Config, InputConfig, InputKind, OutputConfig, OutputKind, RotUnit};
use crate::daemon::{self, BoxPlanner, DaemonError, gateway};
use crate::scenario::Scenario;
use crate::sim::bridge::Bridge;
use crate::sim::{SimOptions, Simulation};
use std::io;
use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// A closed-loop run: the scenario, the daemon's configuration (its inputs
/// and outputs are replaced by the loop's pty and UDP socket) and planner,
/// and the pace.
pub struct ClosedLoop {
    pub scenario: Scenario,
    pub sim: SimOptions,
    pub config: Config,
    pub planner: BoxPlanner,
    /// The planner orders the rudder (else the daemon only monitors).
    pub steering: bool,
    /// Simulated (and daemon) seconds per wall-clock second.
    pub speed: f64,
    /// Seconds of simulated time.
    pub duration: f64,
    /// The input's `silence_s` in simulated seconds: after this long
    /// without a line the daemon counts its serial input lost and reopens it.
    pub silence_s: f64,
    /// Set it (from `on_tick`, say) to end the run early.
    pub stop: Arc<AtomicBool>,
}

impl ClosedLoop {
    /// The loop for `scenario` with `config`'s settings, the simulator's
    /// defaults, 10 times real time, 30 minutes, the input silent after
    /// 30 s (long, so that a busy machine's pause never reads as a lost
    /// line: at 20 times real time a 5 s silence is a quarter of a second).
    pub fn new(scenario: Scenario, config: Config, planner: BoxPlanner, steering: bool) -> ClosedLoop {
        ClosedLoop {
            scenario,
            sim: SimOptions::default(),
            config,
            planner,
            steering,
            speed: 10.0,
            duration: 1800.0,
            silence_s: 30.0,
            stop: Arc::new(AtomicBool::new(false)),
        }
    }
}

/// What a closed-loop run leaves: the world as it ended, what the bridge
/// heard, and both sides' counts.
pub struct LoopOutcome {
    pub sim: Simulation,
    pub bridge: Bridge,
    pub stats: RunStats,
    pub daemon: gateway::Stats,
}

#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error("{what}")]
    Io {
        what: &'static str,
        #[source]
        source: io::Error,
    },
    #[error(transparent)]
    Daemon(#[from] DaemonError),
    #[error("the daemon thread panicked")]
    DaemonPanicked,
    #[error("the daemon sent nothing within 20 s of starting")]
    NotReady,
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    #[error("{0}")]
    Usage(String),
}

fn io_err(what: &'static str) -> impl FnOnce(io::Error) -> LoopError {
    move |source| LoopError::Io { what, source }
}

/// Runs the loop; `on_tick` sees the world and the bridge after every tick
/// of the simulator (a live view).
pub fn run(
    setup: ClosedLoop,
    on_tick: &mut dyn FnMut(&mut Simulation, &Bridge),
) -> Result<LoopOutcome, LoopError> {
    let ClosedLoop {
        scenario,
        sim: sim_options,
        mut config,
        planner,
        steering,
        speed,
        duration,
        silence_s,
        stop,
    } = setup;
    let speed = daemon::clock_speed("the loop's speed", speed).map_err(LoopError::Usage)?;
    let (master, slave) = serialport::TTYPort::pair().map_err(|e| io_err("making a pty pair")(e.into()))?;
    let path = serialport::SerialPort::name(&slave)
        .ok_or_else(|| io_err("naming the pty")(io::Error::other("the pty slave has no name")))?;
    let orders = UdpSocket::bind("127.0.0.1:0").map_err(io_err("binding the orders socket"))?;
    let orders_addr = orders.local_addr().map_err(io_err("binding the orders socket"))?;
    config.inputs = vec![InputConfig {
        name: "sim".into(),
        kind: InputKind::Serial { path: path.into(), baud: 115_200 },
        checksum: ChecksumPolicy::Required,
        rot_unit: RotUnit::DegPerMin,
        silence_s: (silence_s / speed).max(0.05),
        sentences: crate::config::default_input_sentences(),
    }];
    config.outputs = vec![OutputConfig {
        name: "sim".into(),
        kind: OutputKind::Udp { to: orders_addr, broadcast: false },
        format: Default::default(),
        sentences: None,
    }];
    config.record = None;

    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let daemon = std::thread::spawn(move || -> Result<gateway::Stats, LoopError> {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .map_err(io_err("starting the daemon's runtime"))?;
        let shutdown = async {
            let _ = stop_rx.await;
        };
        Ok(rt.block_on(daemon::run_accelerated(config, planner, steering, shutdown, speed))?)
    });
    let finish = |daemon: std::thread::JoinHandle<Result<gateway::Stats, LoopError>>,
                  stop_tx: tokio::sync::oneshot::Sender<()>| {
        let _ = stop_tx.send(());
        daemon.join().map_err(|_| LoopError::DaemonPanicked)?
    };

    // The daemon is up once it sends its first cycle's sentences.
    orders.set_read_timeout(Some(Duration::from_secs(20))).map_err(io_err("waiting for the daemon"))?;
    let mut first = [0u8; 2048];
    if orders.recv(&mut first).is_err() {
        let r = finish(daemon, stop_tx);
        r?;
        return Err(LoopError::NotReady);
    }

    let mut sim = Simulation::new(&scenario, sim_options);
    let (writer, _pty_orders) = master_ends(master).map_err(io_err("opening the pty master"))?;
    let mut ends = Endpoints::default();
    ends.sinks.push(Box::new(writer));
    ends.orders.push(Box::new(UdpOrders::from_socket(orders).map_err(io_err("the orders socket"))?));
    let options = LiveOptions { speed, duration, tag_blocks: false };
    let mut bridge = Bridge::default();
    let live = run_live(&mut sim, &mut ends, &options, &stop, &mut bridge, on_tick);
    let stats = finish(daemon, stop_tx);
    // The slave stays open until the daemon has let go of the line.
    drop(slave);
    let stats_live = live.map_err(io_err("the simulator's I/O"))?;
    Ok(LoopOutcome { sim, bridge, stats: stats_live, daemon: stats? })
}

/// The scenario `pontus demo` steers through by default: the paper's j = 2
/// (Table 1).
pub const DEMO_SCENARIO: &str = include_str!("../../../fixtures/scenarios/lisowski2024-j2.toml");

/// `pontus demo`'s default pace: j = 2 is over in about 8 simulated
/// minutes, under half a minute of wall clock.
pub const DEMO_SPEED: f64 = 20.0;

/// How long own ship must stay steady on its course, with no target left
/// that would pass inside Ds, before the demo ends, simulated seconds.
pub const DEMO_SETTLE_S: f64 = 60.0;

/// `pontus demo`'s command line.
#[derive(Debug, Clone, clap::Args)]
pub struct DemoArgs {
    /// Simulated seconds per wall-clock second.
    #[arg(long, default_value_t = DEMO_SPEED)]
    pub speed: f64,
    /// Where the SVG of the realised track beside the offline plan goes
    /// (default: pontus-demo.svg in the temporary directory).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<std::path::PathBuf>,
    /// Another scenario file (default: the paper's j = 2, built in).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// The longest run, simulated seconds; it ends sooner once every target
    /// is clear and own ship has been steady on its course for a minute.
    #[arg(long, value_name = "S", default_value_t = 1800.0)]
    pub duration: f64,
}

impl Default for DemoArgs {
    fn default() -> Self {
        DemoArgs { speed: DEMO_SPEED, svg: None, scenario: None, duration: 1800.0 }
    }
}

/// How `pontus demo` runs the closed loop.
pub struct Demo {
    pub scenario: Scenario,
    /// The daemon's configuration (the embedded default, normally).
    pub config: Config,
    /// The simulator's options (the steering gear, noise, events).
    pub sim: SimOptions,
    pub planner: BoxPlanner,
    pub steering: bool,
    /// The plan made offline for the same scenario, drawn beside the track.
    pub offline: Option<crate::plan::Plan>,
    pub speed: f64,
    /// The longest run, simulated seconds.
    pub duration: f64,
    /// End the run once no target would pass inside Ds on the present
    /// heading and own ship has been steady on its original course (1 deg,
    /// 0.05 deg/s) for this many simulated seconds; None: run the duration.
    pub settle_s: Option<f64>,
    /// Where the SVG of the run goes, if anywhere.
    pub svg: Option<std::path::PathBuf>,
    /// The view is a terminal: one line rewritten in place, every second.
    /// Otherwise a line every `log_every_s` simulated seconds.
    pub tty: bool,
    pub log_every_s: f64,
}

/// `pontus demo` from its command line: the scenario (j = 2 unless given),
/// the daemon's default configuration with the maximum-principle planner
/// steering, the simulator's default steering gear, the offline plan (held
/// to the configuration's COLREGs) for the SVG; the view goes to `view` (`tty`: a terminal).
pub fn demo_command(args: &DemoArgs, view: &mut dyn io::Write, tty: bool) -> Result<LoopOutcome, LoopError> {
    daemon::clock_speed("--speed", args.speed).map_err(LoopError::Usage)?;
    if !(args.duration > 0.0 && args.duration <= daemon::MAX_RUN_S) {
        return Err(LoopError::Usage(format!(
            "--duration must be a number of seconds in (0, {}], found {}",
            daemon::MAX_RUN_S,
            args.duration
        )));
    }
    let scenario = match &args.scenario {
        Some(p) => Scenario::load(p)?,
        None => Scenario::from_toml(DEMO_SCENARIO)?,
    };
    let mut config = Config::default_config().map_err(|e| LoopError::Usage(e.to_string()))?;
    config.planner = crate::plan::Method::Pmp;
    let (planner, steering) = daemon::planner_for(&config)?;
    // Drawn beside the track: the plan of the exact picture, held to the
    // rules the daemon steers by.
    let mut problem = crate::plan::Problem::from_scenario(&scenario);
    problem.rules = config.colregs.map(|c| crate::plan::colregs::rules::Rules::of_problem(&problem, c));
    let offline = crate::plan::Planner::plan(&mut crate::plan::pmp::Pmp::default(), &problem);
    let svg = args.svg.clone().unwrap_or_else(|| std::env::temp_dir().join("pontus-demo.svg"));
    let d = Demo {
        scenario,
        config,
        sim: SimOptions::default(),
        planner,
        steering,
        offline: Some(offline),
        speed: args.speed,
        duration: args.duration,
        settle_s: Some(DEMO_SETTLE_S),
        svg: Some(svg),
        tty,
        log_every_s: 10.0,
    };
    demo(d, view)
}

/// No target would pass inside `safe_distance` if own ship held its heading
/// from here, and none is inside it now.
fn clear_of_targets(sim: &Simulation, safe_distance: f64) -> bool {
    let own = sim.own();
    let own_vel = crate::geo::Vec2::velocity(sim.own_speed(), own.psi);
    sim.target_positions().into_iter().zip(sim.target_velocities()).all(|((_, p), v)| {
        let rel = p - own.pos;
        let c = crate::geo::cpa(rel, v - own_vel);
        rel.norm() >= safe_distance && (c.tcpa <= 0.0 || c.distance >= safe_distance)
    })
}

/// Steady on the original course: the terminal tolerance of PROBLEM.md.
fn steady_on_course(sim: &Simulation) -> bool {
    use crate::plan::problem::{ON_COURSE_HEADING_DEG, ON_COURSE_RATE_DEG_S};
    let own = sim.own();
    crate::units::wrap_pi(own.psi - sim.initial_course()).abs() <= ON_COURSE_HEADING_DEG.to_radians()
        && own.r.abs() <= ON_COURSE_RATE_DEG_S.to_radians()
}

/// `pontus demo`: the closed loop with a live view written to `view`, the
/// summary at the end, and the SVG of the realised track beside the
/// offline plan.
pub fn demo(d: Demo, view: &mut dyn io::Write) -> Result<LoopOutcome, LoopError> {
    let safe_distance = d.scenario.safe_distance;
    let name = d.scenario.name.clone();
    let mut setup = ClosedLoop::new(d.scenario, d.config, d.planner, d.steering);
    setup.sim = d.sim;
    setup.speed = d.speed;
    setup.duration = d.duration;
    let stop = setup.stop.clone();
    let every = if d.tty { 1.0 } else { d.log_every_s.max(1.0) };
    let mut next = 0.0;
    let mut failed = None;
    let mut settled_since: Option<f64> = None;
    let out = run(setup, &mut |sim, bridge| {
        if let Some(settle) = d.settle_s {
            let settled = clear_of_targets(sim, safe_distance) && steady_on_course(sim);
            settled_since = if settled { settled_since.or(Some(sim.time())) } else { None };
            if settled_since.is_some_and(|t0| sim.time() - t0 >= settle) {
                stop.store(true, std::sync::atomic::Ordering::Relaxed);
            }
        }
        if sim.time() + 1e-9 < next || failed.is_some() {
            return;
        }
        next = (sim.time() / every).floor() * every + every;
        let line = crate::sim::view::status_line(sim, bridge);
        let r = if d.tty { write!(view, "\r{line}\x1b[K") } else { writeln!(view, "{line}") };
        if let Err(e) = r.and_then(|_| view.flush()) {
            failed = Some(e);
        }
    })?;
    if let Some(e) = failed {
        return Err(io_err("writing the view")(e));
    }
    let w =
        |view: &mut dyn io::Write, s: &str| view.write_all(s.as_bytes()).map_err(io_err("writing the view"));
    if d.tty {
        w(view, "\n")?;
    }
    w(view, &super::summary(&out.sim, &out.stats))?;
    if let Some(p) = &d.offline {
        w(view, &format!("offline plan ({}): path loss {:.0} m\n", p.method.as_str(), p.path_loss))?;
    }
    if let Some(path) = &d.svg {
        let svg = crate::sim::svg::encounter(&name, &out.sim, d.offline.as_ref(), safe_distance);
        std::fs::write(path, svg).map_err(io_err("writing the SVG"))?;
        w(view, &format!("track and plan drawn in {}\n", path.display()))?;
    }
    Ok(out)
}
