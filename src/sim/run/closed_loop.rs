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
}

impl ClosedLoop {
    /// The loop for `scenario` with `config`'s settings, the simulator's
    /// defaults, 10 times real time, 30 minutes, silence after 5 s.
    pub fn new(scenario: Scenario, config: Config, planner: BoxPlanner, steering: bool) -> ClosedLoop {
        ClosedLoop {
            scenario,
            sim: SimOptions::default(),
            config,
            planner,
            steering,
            speed: 10.0,
            duration: 1800.0,
            silence_s: 5.0,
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
    let ClosedLoop { scenario, sim: sim_options, mut config, planner, steering, speed, duration, silence_s } =
        setup;
    let speed = if speed.is_finite() && speed > 0.0 { speed } else { 1.0 };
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
    }];
    config.outputs = vec![OutputConfig {
        name: "sim".into(),
        kind: OutputKind::Udp { to: orders_addr, broadcast: false },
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
    let stop = AtomicBool::new(false);
    let mut bridge = Bridge::default();
    let live = run_live(&mut sim, &mut ends, &options, &stop, &mut bridge, on_tick);
    let stats = finish(daemon, stop_tx);
    // The slave stays open until the daemon has let go of the line.
    drop(slave);
    let stats_live = live.map_err(io_err("the simulator's I/O"))?;
    Ok(LoopOutcome { sim, bridge, stats: stats_live, daemon: stats? })
}
