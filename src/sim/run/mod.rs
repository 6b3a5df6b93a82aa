//! `pontus sim`: the simulator on the wire. The only module of `sim/` that
//! touches sockets, ptys, files and the clock (this file, and the closed
//! loop with the daemon in `closed_loop`); all it does is carry lines
//! between the pure core and the outside at the pace asked for.
//!
//! Every tick (0.1 s of simulated time) it takes the rudder orders that
//! have arrived, writes the sensor lines due, steps the world, and sleeps
//! until the wall clock catches up with simulated time divided by `speed`
//! (no sleep at all when `speed` is infinite). A sink nobody reads never
//! stalls it: a line that cannot be written within a short timeout is
//! dropped, as a real serial line drops what no one listens to.

pub mod closed_loop;
pub mod fault;
pub mod lockstep;

use super::bridge::Bridge;
use super::outcome::Outcome;
use super::record::{TICK_S, lines_due};
use super::simulation::Simulation;
use crate::nmea::{self, DecodeOptions, Framer, FramerOptions};
use std::io::{self, Write};
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Where sensor lines go.
pub trait LineSink: Send {
    /// Sends one CRLF-terminated line. A line that cannot go out now is
    /// dropped (Ok(false)); an error ends the run.
    fn send(&mut self, line: &str) -> io::Result<bool>;
}

/// Where rudder orders come from: bytes that have arrived, without waiting.
pub trait OrderSource: Send {
    fn poll(&mut self, buf: &mut Vec<u8>) -> io::Result<()>;
}

/// One UDP datagram per line, to `to`.
pub struct UdpSink {
    socket: UdpSocket,
    to: SocketAddr,
}

impl UdpSink {
    pub fn new(to: SocketAddr) -> io::Result<UdpSink> {
        let bind: SocketAddr = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }
            .parse()
            .map_err(|_| io::Error::other("bad bind address"))?;
        let socket = UdpSocket::bind(bind)?;
        if to.ip().is_multicast() || to.ip().to_string().ends_with(".255") {
            socket.set_broadcast(true)?;
        }
        Ok(UdpSink { socket, to })
    }
}

impl LineSink for UdpSink {
    fn send(&mut self, line: &str) -> io::Result<bool> {
        match self.socket.send_to(line.as_bytes(), self.to) {
            Ok(_) => Ok(true),
            // Nobody listening yet (ICMP port unreachable) is not an error.
            Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => Ok(false),
            Err(e) => Err(e),
        }
    }
}

/// Any writer: stdout, a file, a pty master. A write that times out or
/// would block drops the line.
pub struct WriteSink<W: Write>(pub W);

impl<W: Write + Send> LineSink for WriteSink<W> {
    fn send(&mut self, line: &str) -> io::Result<bool> {
        match self.0.write_all(line.as_bytes()) {
            Ok(()) => Ok(true),
            Err(e) if matches!(e.kind(), io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock) => Ok(false),
            Err(e) => Err(e),
        }
    }
}

/// Rudder orders arriving as UDP datagrams on a bound socket.
pub struct UdpOrders(UdpSocket);

impl UdpOrders {
    pub fn bind(addr: SocketAddr) -> io::Result<UdpOrders> {
        let s = UdpSocket::bind(addr)?;
        s.set_nonblocking(true)?;
        Ok(UdpOrders(s))
    }
    /// Takes a socket already bound (a test that picked a free port).
    pub fn from_socket(s: UdpSocket) -> io::Result<UdpOrders> {
        s.set_nonblocking(true)?;
        Ok(UdpOrders(s))
    }
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.0.local_addr()
    }
}

impl OrderSource for UdpOrders {
    fn poll(&mut self, buf: &mut Vec<u8>) -> io::Result<()> {
        let mut d = [0u8; 2048];
        loop {
            match self.0.recv_from(&mut d) {
                Ok((n, _)) => buf.extend_from_slice(&d[..n]),
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => return Ok(()),
                // An earlier datagram of ours bounced (ICMP); nothing to read.
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => return Ok(()),
                Err(e) => return Err(e),
            }
        }
    }
}

/// Orders read from a pty master (what the daemon writes to the slave).
pub struct PtyOrders(serialport::TTYPort);

impl OrderSource for PtyOrders {
    fn poll(&mut self, buf: &mut Vec<u8>) -> io::Result<()> {
        let mut d = [0u8; 2048];
        loop {
            match io::Read::read(&mut self.0, &mut d) {
                Ok(0) => return Ok(()),
                Ok(n) => buf.extend_from_slice(&d[..n]),
                Err(e) if matches!(e.kind(), io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock) => {
                    return Ok(());
                }
                // EIO: no one has the slave open; no orders then.
                Err(e) if e.raw_os_error() == Some(5) => return Ok(()),
                Err(e) => return Err(e),
            }
        }
    }
}

/// A pseudo-terminal whose slave is reached through a symlink, as
/// `pontus sim --pty LINK` makes it. The link is removed on drop.
pub struct PtyLink {
    link: PathBuf,
    /// Held open so the master never sees a hang-up between openers.
    _slave: serialport::TTYPort,
}

impl PtyLink {
    /// Makes a pty pair and links `link` to its slave; returns the master
    /// (for writing sensor lines) and an order reader on the same master.
    pub fn create(link: &Path) -> io::Result<(PtyLink, WriteSink<serialport::TTYPort>, PtyOrders)> {
        let (master, slave) = serialport::TTYPort::pair().map_err(io::Error::other)?;
        let (writer, reader) = master_ends(master)?;
        let name = serialport::SerialPort::name(&slave)
            .ok_or_else(|| io::Error::other("the pty slave has no name"))?;
        if link.symlink_metadata().is_ok() {
            std::fs::remove_file(link)?;
        }
        std::os::unix::fs::symlink(&name, link)?;
        Ok((PtyLink { link: link.to_path_buf(), _slave: slave }, writer, reader))
    }
}

impl Drop for PtyLink {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.link);
    }
}

/// The sensor writer and the order reader of a pty master (one made by a
/// test with `TTYPort::pair()`, or by [`PtyLink`]).
pub fn master_ends(master: serialport::TTYPort) -> io::Result<(WriteSink<serialport::TTYPort>, PtyOrders)> {
    use serialport::SerialPort;
    let mut reader = master.try_clone_native().map_err(io::Error::other)?;
    let mut writer = master;
    // A reader that does not wait, and a writer that waits a little only
    // (an unread pty fills after about 20 KB).
    reader.set_timeout(Duration::ZERO).map_err(io::Error::other)?;
    writer.set_timeout(Duration::from_millis(20)).map_err(io::Error::other)?;
    Ok((WriteSink(writer), PtyOrders(reader)))
}

/// How a live run goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveOptions {
    /// Simulated seconds per wall-clock second; infinite: as fast as it goes.
    pub speed: f64,
    /// Seconds of simulated time to run.
    pub duration: f64,
    /// Put a TAG block with the simulated time in front of every line sent
    /// (the recording always has them).
    pub tag_blocks: bool,
}

/// What a live run counted.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunStats {
    pub lines_sent: u64,
    /// Lines a sink could not take (nobody reading).
    pub lines_dropped: u64,
    pub orders_applied: u64,
    /// Sentences received that were not rudder orders, or not decodable.
    pub orders_refused: u64,
    /// The last refusal, for the log.
    pub last_refusal: Option<String>,
    /// Whether the run was stopped before its duration.
    pub stopped: bool,
}

/// The I/O of a live run.
#[derive(Default)]
pub struct Endpoints {
    pub sinks: Vec<Box<dyn LineSink>>,
    pub orders: Vec<Box<dyn OrderSource>>,
    /// Every line sent, with its TAG-block time (the `--record` file).
    pub record: Option<Box<dyn Write + Send>>,
}

/// Runs `sim` live for `options.duration` seconds of simulated time, or
/// until `stop` is set. Everything the daemon sends is heard by `bridge`
/// (orders also steer the ship). `on_tick` sees the world and the bridge
/// after every tick (a live view, a test's script). The world is left as the run ended, for
/// [`Outcome::of`].
pub fn run_live(
    sim: &mut Simulation,
    ends: &mut Endpoints,
    options: &LiveOptions,
    stop: &AtomicBool,
    bridge: &mut Bridge,
    on_tick: &mut dyn FnMut(&mut Simulation, &Bridge),
) -> io::Result<RunStats> {
    let mut stats = RunStats::default();
    let mut framer = Framer::new(FramerOptions::default());
    let ticks = if options.duration.is_finite() && options.duration > 0.0 {
        (options.duration / TICK_S).round() as u64
    } else {
        0
    };
    let paced = options.speed.is_finite() && options.speed > 0.0;
    let start = Instant::now();
    let t0 = sim.time();
    let mut buf = Vec::new();
    for k in 0..=ticks {
        if k > 0 {
            sim.step(TICK_S);
        }
        buf.clear();
        for src in &mut ends.orders {
            src.poll(&mut buf)?;
        }
        hear_orders(&mut framer, &buf, sim, bridge, &mut stats);
        let tagged = lines_due(sim, true).map_err(io::Error::other)?;
        if !tagged.is_empty() {
            let plain = if options.tag_blocks { None } else { Some(without_tag_blocks(&tagged)) };
            let lines: &[String] = plain.as_deref().unwrap_or(&tagged);
            for line in lines {
                for sink in &mut ends.sinks {
                    if sink.send(line)? {
                        stats.lines_sent += 1;
                    } else {
                        stats.lines_dropped += 1;
                    }
                }
            }
            if let Some(r) = &mut ends.record {
                for line in &tagged {
                    r.write_all(line.as_bytes())?;
                }
                // Paced, a run may be cut short by a signal: keep the file whole.
                if paced {
                    r.flush()?;
                }
            }
        }
        on_tick(sim, bridge);
        if stop.load(Ordering::Relaxed) {
            stats.stopped = true;
            break;
        }
        if paced && k < ticks {
            let due = start + Duration::from_secs_f64((sim.time() + TICK_S - t0) / options.speed);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }
    if let Some(r) = &mut ends.record {
        r.flush()?;
    }
    Ok(stats)
}

/// What the daemon sent, as the bridge hears it: rudder orders (HTC, ROR)
/// steer the ship, everything else (ALR, TXT, HSC, PPNT) is only heard, and
/// what does not decode is counted refused.
pub(crate) fn hear_orders(
    framer: &mut Framer,
    bytes: &[u8],
    sim: &mut Simulation,
    bridge: &mut Bridge,
    stats: &mut RunStats,
) {
    if bytes.is_empty() {
        return;
    }
    let decode = DecodeOptions::default();
    for frame in framer.push(bytes) {
        let Ok(frame) = frame else {
            stats.orders_refused += 1;
            continue;
        };
        match nmea::decode(&frame, &decode) {
            Ok(s @ (nmea::Sentence::Htc(_) | nmea::Sentence::Ror(_))) => {
                bridge.hear(sim.time(), &s);
                match sim.apply_order(&s) {
                    Ok(_) => stats.orders_applied += 1,
                    Err(e) => {
                        stats.orders_refused += 1;
                        stats.last_refusal = Some(e.to_string());
                    }
                }
            }
            Ok(s) => bridge.hear(sim.time(), &s),
            Err(e) => {
                stats.orders_refused += 1;
                stats.last_refusal = Some(e.to_string());
            }
        }
    }
}

/// The same lines without their TAG blocks (everything up to the `$`).
fn without_tag_blocks(tagged: &[String]) -> Vec<String> {
    tagged.iter().map(|l| l.find('$').map_or_else(|| l.clone(), |i| l[i..].to_string())).collect()
}

/// Below half a metre prints as 0, not -0.
fn tidy(x: f64) -> f64 {
    if x.abs() < 0.5 { 0.0 } else { x }
}

/// The end of a run in words, for the terminal.
pub fn summary(sim: &Simulation, stats: &RunStats) -> String {
    let o = Outcome::of(sim);
    let mut s = format!(
        "simulated {:.0} s: {} lines sent ({} dropped), {} orders applied ({} refused)\n\
         path loss {:.0} m, final deviation {:.0} m, heading off course {:.1} deg, largest alteration {:.1} deg\n",
        o.duration,
        stats.lines_sent,
        stats.lines_dropped,
        stats.orders_applied,
        stats.orders_refused,
        tidy(o.path_loss),
        tidy(o.final_deviation),
        o.final_heading_error.to_degrees(),
        o.largest_alteration.to_degrees(),
    );
    for p in &o.passings {
        let ahead = if p.ahead < p.min_distance {
            format!(", {:.3} nm still ahead", crate::units::NauticalMiles::from_metres(p.ahead).0)
        } else {
            String::new()
        };
        s.push_str(&format!(
            "target {:>3}: closest {:.3} nm at {:.0} s{ahead}\n",
            p.target_id,
            crate::units::NauticalMiles::from_metres(p.min_distance).0,
            p.at
        ));
    }
    s
}

/// `pontus sim`'s command line.
#[derive(Debug, Clone, clap::Args)]
pub struct SimArgs {
    /// The scenario file (TOML of PROBLEM.md).
    pub scenario: PathBuf,
    /// Send sensor lines as UDP datagrams to ADDR (e.g. 127.0.0.1:10100).
    #[arg(long, value_name = "ADDR", conflicts_with = "pty")]
    pub udp: Option<SocketAddr>,
    /// Make a pseudo-terminal, link LINK to its device, write sensor lines
    /// to it and read rudder orders from it.
    #[arg(long, value_name = "LINK")]
    pub pty: Option<PathBuf>,
    /// Read orders (HTC in mode R or H, ROR) from UDP datagrams on ADDR.
    #[arg(long, value_name = "ADDR")]
    pub orders: Option<SocketAddr>,
    /// Simulated seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// As fast as it goes, no pacing (for recordings; not with --orders).
    #[arg(long, conflicts_with_all = ["speed", "orders"])]
    pub fast: bool,
    /// Seconds of simulated time to run.
    #[arg(long, default_value_t = 1800.0)]
    pub duration: f64,
    /// Write every sensor line, with a TAG-block time, to FILE.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Heading (HDT) and rate of turn (ROT) per second (default 10).
    #[arg(long, value_name = "HZ", default_value_t = 10.0)]
    pub heading_hz: f64,
    /// Own ship's start as LAT,LON in degrees (default 55.55,10.95, the Great Belt).
    #[arg(long, value_name = "LAT,LON")]
    pub origin: Option<String>,
    /// UTC of the start, Unix seconds (default 1710496800, 2024-03-15 10:00 UTC).
    #[arg(long, value_name = "S")]
    pub start_unix: Option<i64>,
    /// Add seeded sensor noise of ordinary bridge sensors.
    #[arg(long, value_name = "SEED")]
    pub noise: Option<u64>,
    /// Add the ARPA's tracking errors at the IMO figures (MSC.192(79)
    /// 5.25.4.7.1: a bias on each target's course and speed, noise on its
    /// range and bearing), seeded.
    #[arg(long, value_name = "SEED")]
    pub tracker_noise: Option<u64>,
    /// Rudder rate limit, degrees per second.
    #[arg(long, value_name = "DEG_S", default_value_t = 2.5)]
    pub rudder_rate: f64,
    /// TAG blocks with the simulated time on the lines sent, too.
    #[arg(long)]
    pub tag_blocks: bool,
    /// How the targets are sent: ARPA TTM, AIS (VDM types 1 and 5 at each
    /// ship's reporting interval, own ship as VDO), or both for the same ships.
    #[arg(long, value_enum, default_value_t = crate::sim::ais::TargetWire::Ttm)]
    pub targets: crate::sim::ais::TargetWire,
    /// The targets' AIS transponders: class A (types 1 and 5) or class B
    /// CS (types 18 and 24, every 30 s under way), with `--targets ais|both`.
    #[arg(long, value_enum, value_name = "CLASS", default_value_t = crate::sim::ais::AisUnit::A)]
    pub ais_class: crate::sim::ais::AisUnit,
    /// A scripted fault, repeatable, at T seconds of simulated time:
    /// `outage@T:SECONDS` (every sensor silent), `lost@T:ID` (the ARPA loses
    /// target ID), `reacquired@T:ID:NUMBER`, `manoeuvre@T:ID:COURSE_DEG:SPEED_KN`.
    #[arg(long = "fault", value_name = "KIND@T:ARGS", value_parser = fault::parse)]
    pub faults: Vec<super::simulation::Scheduled>,
    /// Own ship's sentences: a ship's bridge (GGA, HDT, ROT, VHW) or a
    /// yacht's instruments (RMC and a magnetic HDG, no ROT, no log).
    #[arg(long, value_enum, value_name = "FORM", default_value_t = OwnShipSentences::Bridge)]
    pub own_ship: OwnShipSentences,
    /// Magnetic variation the yacht's HDG and RMC carry, degrees east (west
    /// negative), with `--own-ship rmc-hdg`.
    #[arg(long, value_name = "DEG", default_value_t = 0.0, allow_negative_numbers = true)]
    pub variation: f64,
}

/// The forms of `--own-ship`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OwnShipSentences {
    /// GGA, HDT, ROT and VHW.
    Bridge,
    /// RMC and HDG (magnetic, with the variation), no ROT, no VHW.
    RmcHdg,
}

/// Why `pontus sim` could not run.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    #[error("{0}")]
    Usage(String),
    #[error("{what}")]
    Io {
        what: String,
        #[source]
        source: io::Error,
    },
}

fn io_err(what: impl Into<String>) -> impl FnOnce(io::Error) -> SimError {
    let what = what.into();
    move |source| SimError::Io { what, source }
}

impl SimArgs {
    /// The simulation's options from the command line.
    pub fn sim_options(&self) -> Result<super::SimOptions, SimError> {
        let mut o = super::SimOptions::default();
        if let Some(s) = &self.origin {
            let bad = || SimError::Usage(format!("--origin must be LAT,LON in degrees, found {s:?}"));
            let (lat, lon) = s.split_once(',').ok_or_else(bad)?;
            let lat: f64 = lat.trim().parse().map_err(|_| bad())?;
            let lon: f64 = lon.trim().parse().map_err(|_| bad())?;
            if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 85.0 && lon.abs() <= 180.0) {
                return Err(bad());
            }
            o.origin = crate::geo::LatLon { lat_deg: lat, lon_deg: lon };
        }
        if let Some(t) = self.start_unix {
            // 1970 to 2100: the times a TAG block and a GGA can carry.
            if !(0..=4_102_444_800).contains(&t) {
                return Err(SimError::Usage(format!(
                    "--start-unix must be Unix seconds in [0, 4102444800], found {t}"
                )));
            }
            o.start_unix = t as f64;
        }
        if !(self.heading_hz.is_finite() && (0.1..=100.0).contains(&self.heading_hz)) {
            return Err(SimError::Usage(format!(
                "--heading-hz must lie in [0.1, 100], found {}",
                self.heading_hz
            )));
        }
        o.rates = o.rates.with_heading_hz(self.heading_hz);
        o.targets = self.targets;
        o.ais_class = self.ais_class;
        // Up to 1000 deg/s: a gear that follows its order within a tick.
        if !(self.rudder_rate > 0.0 && self.rudder_rate <= 1000.0) {
            return Err(SimError::Usage(format!(
                "--rudder-rate must be above 0 and at most 1000, found {}",
                self.rudder_rate
            )));
        }
        o.rudder_rate_limit = self.rudder_rate.to_radians();
        o.noise = self.noise.map(super::SensorNoise::typical);
        o.tracker = self.tracker_noise.map(super::tracker::TrackerNoise::imo);
        o.events = self.faults.clone();
        if !(self.variation.is_finite() && self.variation.abs() <= 180.0) {
            return Err(SimError::Usage(format!(
                "--variation must lie in [-180, 180], found {}",
                self.variation
            )));
        }
        o.own_ship_form = match self.own_ship {
            OwnShipSentences::Bridge => super::OwnShipForm::Bridge,
            OwnShipSentences::RmcHdg => super::OwnShipForm::RmcHdg { variation: self.variation.to_radians() },
        };
        Ok(o)
    }
}

/// `pontus sim`: plays the scenario, prints the summary to stderr.
pub fn main(args: SimArgs) -> Result<(), SimError> {
    if !(args.duration > 0.0 && args.duration <= crate::daemon::MAX_RUN_S) {
        return Err(SimError::Usage(format!(
            "--duration must be a number of seconds in (0, {}], found {}",
            crate::daemon::MAX_RUN_S,
            args.duration
        )));
    }
    if !args.fast {
        crate::daemon::clock_speed("--speed", args.speed).map_err(SimError::Usage)?;
    }
    let scenario = crate::scenario::Scenario::load(&args.scenario)?;
    let mut sim = Simulation::new(&scenario, args.sim_options()?);
    let mut ends = Endpoints::default();
    let mut _pty = None;
    if let Some(to) = args.udp {
        ends.sinks.push(Box::new(UdpSink::new(to).map_err(io_err(format!("UDP to {to}")))?));
    }
    if let Some(link) = &args.pty {
        let (pty, writer, reader) =
            PtyLink::create(link).map_err(io_err(format!("pty at {}", link.display())))?;
        eprintln!("pontus sim: sensors on {}", link.display());
        ends.sinks.push(Box::new(writer));
        ends.orders.push(Box::new(reader));
        _pty = Some(pty);
    }
    if let Some(addr) = args.orders {
        ends.orders.push(Box::new(UdpOrders::bind(addr).map_err(io_err(format!("orders on {addr}")))?));
    }
    if ends.sinks.is_empty() && args.record.is_none() {
        ends.sinks.push(Box::new(WriteSink(io::stdout())));
    }
    if let Some(path) = &args.record {
        let f = std::fs::File::create(path).map_err(io_err(format!("writing {}", path.display())))?;
        ends.record = Some(Box::new(io::BufWriter::new(f)));
    }
    let options = LiveOptions {
        speed: if args.fast { f64::INFINITY } else { args.speed },
        duration: args.duration,
        tag_blocks: args.tag_blocks,
    };
    let stop = AtomicBool::new(false);
    let mut bridge = Bridge::default();
    let stats = match run_live(&mut sim, &mut ends, &options, &stop, &mut bridge, &mut |_, _| {}) {
        Ok(s) => s,
        // The reader of stdout went away (`| head`): a normal end.
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(()),
        Err(e) => return Err(io_err("simulator")(e)),
    };
    eprint!("{}", summary(&sim, &stats));
    Ok(())
}
