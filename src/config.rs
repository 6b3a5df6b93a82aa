//! The daemon's configuration: `pontus.toml` read into a validated
//! [`Config`] in SI units.
//!
//! Parsing is in two steps, as ripgrep does with its flags: serde reads the
//! text into `Raw*` structs that keep every value's place in the file, then
//! [`Config::from_toml`] checks each value and converts it with the shared
//! [`toml_check`] checker. Unknown keys and bad values are errors that name
//! the key and its line. The planners' tables (`[pmp]`, `[dp]`) are read
//! straight into each planner's settings type, whose defaults they keep.
//! Knows nothing of sockets or devices: an address here is only text that
//! parsed.

use crate::model::{Shape, ShipParams};
use crate::plan::{Method, TerminalMode, dp, pmp};
use crate::scenario::{RawDomain, read_domain};
use crate::toml_check::{self, Checker, Num};
use crate::units::{DegPerMin, Degrees, Knots, NauticalMiles};
use serde::Deserialize;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use toml::Spanned;

mod robust;
pub use robust::RobustConfig;

/// The most inputs a configuration may list: each gets an alarm number of
/// its own (020 + its index, up to 099).
pub const MAX_INPUTS: usize = 80;

/// The TCP server output's port by default: not Signal K's NMEA server
/// (10110), its Signal K TCP (8375) or HTTP (3000), nor pypilot's 20220
/// (docs/outputs.md has the table).
pub const DEFAULT_TCP_SERVER_PORT: u16 = 10121;

/// The configuration shipped as `config/pontus.toml`: the defaults, used by
/// `pontus demo` and as the base of `pontus replay` without `--config`.
pub const DEFAULT_TOML: &str = include_str!("../config/pontus.toml");

/// How the daemon steers a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SteerBy {
    /// The heading to steer (HTC mode H): the leg the plan is on, or the
    /// heading its current turn ends on; the ship's autopilot turns at the
    /// pace its steering gear allows (see `orders`).
    Heading,
    /// The plan's rudder (HTC mode R and ROR): only for a steering gear that
    /// follows its order at once, as the planner's model assumes.
    Rudder,
}

impl SteerBy {
    pub fn as_str(self) -> &'static str {
        match self {
            SteerBy::Heading => "heading",
            SteerBy::Rudder => "rudder",
        }
    }
}

/// How an input's checksums are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChecksumPolicy {
    /// A sentence without `*hh` is rejected (the default).
    Required,
    /// A sentence without `*hh` is accepted; a wrong one is still rejected.
    Optional,
}

/// The unit an input's ROT sentences are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotUnit {
    /// Degrees per minute, as NMEA 0183 defines ROT.
    DegPerMin,
    /// Degrees per second, as some sources (pypilot) send.
    DegPerSec,
}

/// Where an input's bytes come from.
#[derive(Debug, Clone, PartialEq)]
pub enum InputKind {
    /// A serial device, opened exclusively.
    Serial { path: PathBuf, baud: u32 },
    /// UDP datagrams received on `bind`, from anyone or from `allow` only.
    /// The port is shared with other listeners on the host (SO_REUSEADDR,
    /// SO_REUSEPORT); a multicast `bind` joins its group on `interface`
    /// (an address of the interface; None: the kernel's choice).
    Udp { bind: SocketAddr, allow: Vec<Peer>, interface: Option<IpAddr> },
    /// A TCP client to `host:port` (kplex, Signal K, OpenCPN serve 10110).
    Tcp { connect: String },
    /// The process's standard input.
    Stdin,
    /// A gpsd at `host:port`, asked to relay the raw NMEA it reads
    /// (`?WATCH={"enable":true,"nmea":true}`).
    Gpsd { connect: String },
    /// A TCP server on `listen` that senders (kplex, Signal K, OpenCPN)
    /// connect to, from anyone or from `allow` only.
    TcpServer { listen: SocketAddr, allow: Vec<Peer> },
}

/// A source address an input accepts: an IP address, and a port when
/// given (`127.0.0.1:10100`: only that socket on the host, not every
/// process on it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Peer {
    pub ip: IpAddr,
    pub port: Option<u16>,
}

impl Peer {
    /// Whether a datagram or connection from `from` is this peer's.
    pub fn admits(&self, from: SocketAddr) -> bool {
        let ip = match from.ip() {
            IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(IpAddr::V6(v6), IpAddr::V4),
            v4 => v4,
        };
        ip == self.ip && self.port.is_none_or(|p| p == from.port())
    }

    fn parse(s: &str) -> Option<Peer> {
        if let Ok(ip) = s.parse::<IpAddr>() {
            return Some(Peer { ip, port: None });
        }
        s.parse::<SocketAddr>().ok().map(|a| Peer { ip: a.ip(), port: Some(a.port()) })
    }
}

impl std::fmt::Display for Peer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.port {
            Some(p) => write!(f, "{}", SocketAddr::new(self.ip, p)),
            None => write!(f, "{}", self.ip),
        }
    }
}

/// The sentence kinds an input may send when its `sentences` is left
/// out: every input sentence pontus reads except ACK and ACN, which acknowledge
/// alarms and is taken only from an input that names it.
pub fn default_input_sentences() -> Vec<String> {
    crate::nmea::SENTENCES
        .iter()
        .filter(|s| s.role == crate::nmea::Role::Input && s.id != "ACK" && s.id != "ACN")
        .map(|s| s.id.to_string())
        .collect()
}
/// gpsd's port, where a `gpsd` input connects unless told otherwise.
pub const GPSD_DEFAULT: &str = "127.0.0.1:2947";

/// One input.
#[derive(Debug, Clone, PartialEq)]
pub struct InputConfig {
    /// Names the input in logs, alarms and recordings (TAG block `s:`).
    pub name: String,
    pub kind: InputKind,
    pub checksum: ChecksumPolicy,
    pub rot_unit: RotUnit,
    /// Seconds without a line after which the input counts as lost (and a
    /// serial port or TCP connection is reopened).
    pub silence_s: f64,
    /// The sentence kinds taken from this input (`TTM`, `ACK`); any other
    /// is refused and counted.
    pub sentences: Vec<String>,
}

/// Where an output's sentences go.
#[derive(Debug, Clone, PartialEq)]
pub enum OutputKind {
    Serial {
        path: PathBuf,
        baud: u32,
    },
    /// UDP datagrams to `to`; `broadcast` allows a broadcast address.
    Udp {
        to: SocketAddr,
        broadcast: bool,
    },
    /// A TCP server that clients (OpenCPN) connect to, at most
    /// `max_clients` at once.
    Tcp {
        listen: SocketAddr,
        max_clients: usize,
    },
    /// A TCP client of `host:port` (pypilot's 20220, a Signal K server's
    /// 10110), reconnected with the backoff.
    TcpClient {
        connect: String,
    },
    Stdout,
}

/// What an output carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputFormat {
    /// NMEA 0183 sentences.
    #[default]
    Nmea0183,
    /// Signal K deltas (JSON), one a line, as a Signal K server takes them
    /// from a data provider.
    SignalK,
}

/// One output.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputConfig {
    pub name: String,
    pub kind: OutputKind,
    pub format: OutputFormat,
    /// The sentence kinds it carries (`HTC`, `APB`, ...); None: every kind.
    pub sentences: Option<Vec<String>>,
}

impl OutputConfig {
    /// Whether a line waiting under `key` (`ALR:107`, `SIGNALK`) goes to
    /// this output.
    pub fn carries(&self, key: &str) -> bool {
        let kind = key.split(':').next().unwrap_or(key);
        match self.format {
            OutputFormat::SignalK => kind == SIGNALK_KEY,
            OutputFormat::Nmea0183 => {
                kind != SIGNALK_KEY && self.sentences.as_ref().is_none_or(|l| l.iter().any(|s| s == kind))
            }
        }
    }
}

/// The key a Signal K delta waits under in a mailbox.
pub const SIGNALK_KEY: &str = "SIGNALK";

/// The TCP server's client limit by default (pypilot's server takes 10,
/// OpenCPN, a plotter and a logger rarely more).
pub const DEFAULT_MAX_CLIENTS: usize = 16;

/// `[alerts]`: how often alerts and the heartbeat repeat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlertsConfig {
    /// Seconds between repeats of an active alert (ALR, ALF) and of ALC.
    pub repeat_s: f64,
    /// Seconds between heartbeats (HBT).
    pub heartbeat_s: f64,
}

/// `[autopilot]`: the bearings of the track sentences.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AutopilotConfig {
    /// Magnetic variation, radians, east positive; None: unknown (HSC then
    /// carries only the true pair, APB true bearings).
    pub variation: Option<f64>,
    /// APB's bearings magnetic when the variation is known, for receivers
    /// that want them (pypilot steers by APB only with true ones:
    /// docs/outputs.md).
    pub magnetic: bool,
}

/// Freshness limits, seconds: older data is stale and not used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Freshness {
    pub position_s: f64,
    pub heading_s: f64,
    pub rate_s: f64,
    pub speed_s: f64,
    pub target_s: f64,
    /// How long a variation read from HDG or RMC serves.
    pub variation_s: f64,
}

/// Which GGA fix qualities besides 1-5 count as a valid position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GgaPolicy {
    /// Quality 6, dead reckoning.
    pub allow_dead_reckoning: bool,
    /// Quality 7, manual input.
    pub allow_manual: bool,
    /// Quality 8, simulator.
    pub allow_simulator: bool,
}

/// What own ship and its targets can physically do (`[limits]`), SI: a
/// report beyond these is not believed (`state::plausibility`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlausibleLimits {
    /// Own ship's greatest rate of turn, rad/s.
    pub max_rate_of_turn: f64,
    /// Own ship's greatest speed through the water, m/s.
    pub max_speed: f64,
    /// A target's greatest speed over the water, m/s.
    pub target_max_speed: f64,
    /// The radar's greatest range, metres.
    pub radar_max_range: f64,
}

/// A rate of turn reported beyond the configured ship's steady rate at full
/// rudder times this is not believed by default: the Nomoto gain is an
/// estimate, and a turn at speed overshoots its steady rate for a while.
pub const RATE_OF_TURN_MARGIN: f64 = 1.5;
/// Own ship's speed limit by default, knots: beyond every merchant ship
/// and most fast ferries.
pub const DEFAULT_MAX_SPEED_KN: f64 = 40.0;
/// A target's speed limit by default, knots: the fastest high-speed craft
/// a radar tracks at sea.
pub const DEFAULT_TARGET_MAX_SPEED_KN: f64 = 70.0;
/// The radar's range limit by default, nm: the largest range scale of
/// marine radars.
pub const DEFAULT_RADAR_MAX_RANGE_NM: f64 = 96.0;

/// The recording of every input line.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordConfig {
    /// The file written to; rotated copies get `.1`, `.2`, ... appended.
    pub path: PathBuf,
    /// Size at which the file is rotated, bytes.
    pub max_bytes: u64,
    /// Rotated files kept besides the current one.
    pub keep: u32,
}

/// The validated configuration, SI inside.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Seconds between planning cycles.
    pub cycle_s: f64,
    /// The planner run every cycle; `Method::Hold` only monitors.
    pub planner: Method,
    /// How a manoeuvre is steered: by heading (the default) or by rudder.
    pub steer: SteerBy,
    /// Seconds a planner may take before its cycle goes out without its plan.
    pub planner_budget_s: f64,
    /// The maximum-principle planner's settings (`[pmp]`).
    pub pmp: pmp::Settings,
    /// The dynamic-programming planner's settings (`[dp]`).
    pub dp: dp::Settings,
    /// Seconds the last valid plan stays in force without a new one.
    pub plan_valid_s: f64,
    /// The talker of every sentence sent (two characters).
    pub talker: String,
    /// Ds, metres.
    pub safe_distance: f64,
    /// Every target's domain (`[domain]`, as in a scenario file): a circle
    /// of Ds by default.
    pub domain: Shape,
    /// A target whose TCPA lies within this many seconds is alarmed on.
    pub horizon_s: f64,
    pub mode: TerminalMode,
    /// The reference course, radians; `None`: the heading when a manoeuvre
    /// starts.
    pub course: Option<f64>,
    pub ship: ShipParams,
    pub freshness: Freshness,
    pub gga: GgaPolicy,
    pub limits: PlausibleLimits,
    /// Which own-ship sensors are believed, in which order (`[sensors]`).
    pub sensors: crate::state::Sensors,
    pub ais: AisConfig,
    pub fusion: FusionConfig,
    pub inputs: Vec<InputConfig>,
    pub outputs: Vec<OutputConfig>,
    pub alerts: AlertsConfig,
    pub autopilot: AutopilotConfig,
    pub record: Option<RecordConfig>,
    /// Lines per second when a replayed log carries no time at all.
    pub replay_line_rate: f64,
    /// `[log]`: what the daemon logs while running.
    pub log: LogConfig,
    /// `[colregs]`: the duties every plan is held to; None: off.
    pub colregs: Option<crate::plan::colregs::Settings>,
    /// `[robust]`: each target's Dreq grown by its robust margin.
    pub robust: RobustConfig,
}

/// `[log]`: what the daemon logs while running.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogConfig {
    /// Wall-clock seconds between the counters' lines (received, rejected
    /// and dropped lines, late cycles).
    pub counters_every_s: f64,
}

/// What was wrong with a configuration.
pub type ConfigError = toml_check::Error;

type S<T> = Spanned<T>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    cycle_s: Option<S<Num>>,
    planner: Option<S<String>>,
    steer: Option<S<String>>,
    planner_budget_s: Option<S<Num>>,
    plan_valid_s: Option<S<Num>>,
    talker: Option<S<String>>,
    #[serde(default)]
    safety: RawSafety,
    /// The scenario file's `[domain]` table, read by the scenario's reader.
    domain: Option<S<RawDomain>>,
    #[serde(default)]
    own_ship: RawOwnShip,
    #[serde(default)]
    freshness: RawFreshness,
    #[serde(default)]
    gga: RawGga,
    #[serde(default)]
    limits: RawLimits,
    #[serde(default)]
    sensors: RawSensors,
    #[serde(default)]
    ais: RawAis,
    #[serde(default)]
    fusion: RawFusion,
    #[serde(default)]
    input: Vec<RawPort>,
    #[serde(default)]
    output: Vec<RawPort>,
    record: Option<RawRecord>,
    #[serde(default)]
    replay: RawReplay,
    /// Read straight into the planner's settings, checked after.
    pmp: Option<S<pmp::Settings>>,
    dp: Option<S<dp::Settings>>,
    #[serde(default)]
    alerts: RawAlerts,
    #[serde(default)]
    autopilot: RawAutopilot,
    #[serde(default)]
    log: RawLog,
    #[serde(default)]
    colregs: RawColregs,
    #[serde(default)]
    robust: robust::RawRobust,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawColregs {
    enabled: Option<bool>,
    min_alteration_deg: Option<S<Num>>,
    restricted_visibility: Option<bool>,
}

/// Rule 8's least alteration a configuration may ask, degrees: below 5 an
/// alteration is not apparent at all; above 90 a give-way plan has no room.
pub const MIN_ALTERATION_RANGE_DEG: (f64, f64) = (5.0, 90.0);

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawAlerts {
    repeat_s: Option<S<Num>>,
    heartbeat_s: Option<S<Num>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawAutopilot {
    variation_deg: Option<S<Num>>,
    bearings: Option<S<String>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawSafety {
    safe_distance_nm: Option<S<Num>>,
    horizon_min: Option<S<Num>>,
    mode: Option<S<String>>,
    course_deg: Option<S<Num>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawOwnShip {
    time_constant_s: Option<S<Num>>,
    gain_per_s: Option<S<Num>>,
    nonlinearity_s: Option<S<Num>>,
    max_rudder_deg: Option<S<Num>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawFreshness {
    position_s: Option<S<Num>>,
    heading_s: Option<S<Num>>,
    rate_s: Option<S<Num>>,
    speed_s: Option<S<Num>>,
    target_s: Option<S<Num>>,
    variation_s: Option<S<Num>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawGga {
    allow_dead_reckoning: Option<bool>,
    allow_manual: Option<bool>,
    allow_simulator: Option<bool>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    max_rate_of_turn_deg_min: Option<S<Num>>,
    max_speed_kn: Option<S<Num>>,
    target_max_speed_kn: Option<S<Num>>,
    radar_max_range_nm: Option<S<Num>>,
}

/// An `[[input]]` or `[[output]]` table: one flat struct, so that every
/// key keeps its span (serde's tagged enums lose it) and a key that does
/// not belong to the kind can be named.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPort {
    name: S<String>,
    kind: S<String>,
    path: Option<S<String>>,
    baud: Option<S<i64>>,
    bind: Option<S<String>>,
    allow: Option<S<Vec<String>>>,
    connect: Option<S<String>>,
    to: Option<S<String>>,
    broadcast: Option<S<bool>>,
    listen: Option<S<String>>,
    interface: Option<S<String>>,
    max_clients: Option<S<i64>>,
    format: Option<S<String>>,
    sentences: Option<S<Vec<String>>>,
    checksum: Option<S<String>>,
    rot_unit: Option<S<String>>,
    silence_s: Option<S<Num>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRecord {
    enabled: Option<bool>,
    path: Option<S<String>>,
    max_bytes: Option<S<i64>>,
    keep: Option<S<i64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawReplay {
    line_rate: Option<S<Num>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawLog {
    counters_every_s: Option<S<Num>>,
}

impl Checker<'_> {
    fn socket_addr(&self, key: &str, v: &S<String>) -> Result<SocketAddr, ConfigError> {
        v.get_ref().parse().or_else(|_| {
            self.err(
                key,
                v.span(),
                format!("must be an address and port such as \"127.0.0.1:10110\", found {:?}", v.get_ref()),
            )
        })
    }
}

/// Every name of every value of `T` (its aliases too), for
/// [`Checker::choice`]: the command line's names, from the one definition.
fn names_of<T: clap::ValueEnum + Copy>() -> Vec<(String, T)> {
    T::value_variants()
        .iter()
        .filter_map(|v| Some((v.to_possible_value()?, *v)))
        .flat_map(|(p, v)| p.get_name_and_aliases().map(|n| (n.to_string(), v)).collect::<Vec<_>>())
        .collect()
}

/// The most lattice nodes across the course (`2 half_width_m / lateral_m`)
/// a `[dp]` table may ask for: three times the default 160. A stage's work
/// grows with the square of it, so no setting makes a solve take more than
/// some 30 times the default's.
const DP_MAX_NODES_ACROSS: f64 = 480.0;
/// The most stages along the course (`max_along_m / stage_m`): three times
/// the default 150.
const DP_MAX_STAGES: f64 = 450.0;

/// The most speeds a planner may try.
const MAX_SPEEDS: usize = 8;

impl Checker<'_> {
    /// `[pmp]`, read by serde into the planner's settings: each value
    /// checked against its range, the error on the key's line.
    fn pmp(&self, t: &S<pmp::Settings>) -> Result<pmp::Settings, ConfigError> {
        let s = t.get_ref();
        let bad = |key: &str, message: String| self.error_in(t.span(), "pmp", key, message);
        let whole = |key: &str, x: usize, lo: usize, hi: usize| {
            if (lo..=hi).contains(&x) {
                Ok(())
            } else {
                Err(bad(key, format!("must be a whole number in [{lo}, {hi}], found {x}")))
            }
        };
        whole("max_legs", s.max_legs, 1, pmp::MAX_LEGS)?;
        whole("max_legs_while_short", s.max_legs_while_short, s.max_legs, pmp::MAX_LEGS)?;
        whole("max_iterations", s.max_iterations, 1, 1000)?;
        whole("starts_per_side", s.starts_per_side, 1, 16)?;
        whole("samples", s.samples, 0, 10_000)?;
        whole("max_boundary_arcs", s.max_boundary_arcs, 0, pmp::manoeuvre::MAX_RIDES)?;
        if !(s.margin_m.is_finite() && (0.0..=185.2).contains(&s.margin_m)) {
            return Err(bad("margin_m", format!("must be a number in [0, 185.2], found {}", s.margin_m)));
        }
        self.fractions(t.span(), "pmp", "speed_factors", &s.speed_factors)?;
        Ok(s.clone())
    }

    /// `[dp]`, as [`Checker::pmp`] reads `[pmp]`.
    fn dp(&self, t: &S<dp::Settings>) -> Result<dp::Settings, ConfigError> {
        let s = t.get_ref();
        let bad = |key: &str, message: String| self.error_in(t.span(), "dp", key, message);
        let within = |key: &str, x: f64, lo: f64, hi: f64| {
            if x.is_finite() && x >= lo && x <= hi {
                Ok(())
            } else {
                Err(bad(key, format!("must be a number in [{lo}, {hi}], found {x}")))
            }
        };
        within("stage_m", s.stage_m, 10.0, 18_520.0)?;
        within("min_stage_s", s.min_stage_s, 1.0, 600.0)?;
        within("lateral_m", s.lateral_m, 1.0, 1852.0)?;
        within("corridor", s.corridor, 0.5, 100.0)?;
        within("max_heading_deg", s.max_heading_deg, 5.0, 90.0)?;
        within("half_width_m", s.half_width_m, 100.0, 185_200.0)?;
        within("max_along_m", s.max_along_m, 1852.0, 370_400.0)?;
        within("buffer_m", s.buffer_m, 0.0, 185.2)?;
        for (key, x, lo, hi) in [
            ("refinements", s.refinements, 0, 6),
            ("refine_factor", s.refine_factor, 1, 10),
            ("retries", s.retries, 0, 10),
        ] {
            if !(lo..=hi).contains(&x) {
                return Err(bad(key, format!("must be a whole number in [{lo}, {hi}], found {x}")));
            }
        }
        if 2.0 * s.half_width_m / s.lateral_m > DP_MAX_NODES_ACROSS {
            return Err(bad(
                "lateral_m",
                format!(
                    "gives more than {DP_MAX_NODES_ACROSS} nodes across 2 half_width_m = {} m",
                    2.0 * s.half_width_m
                ),
            ));
        }
        if s.max_along_m / s.stage_m > DP_MAX_STAGES {
            return Err(bad(
                "stage_m",
                format!("gives more than {DP_MAX_STAGES} stages along max_along_m = {} m", s.max_along_m),
            ));
        }
        self.fractions(t.span(), "dp", "speed_fractions", &s.speed_fractions)?;
        Ok(s.clone())
    }

    /// A list of at most [`MAX_SPEEDS`] fractions of V0 in (0, 1].
    fn fractions(
        &self,
        table: std::ops::Range<usize>,
        prefix: &str,
        key: &str,
        v: &[f64],
    ) -> Result<(), ConfigError> {
        if v.len() > MAX_SPEEDS {
            return self.err_in(
                table,
                prefix,
                key,
                format!("must list at most {MAX_SPEEDS} speeds, found {}", v.len()),
            );
        }
        match v.iter().find(|f| !(f.is_finite() && **f > 0.0 && **f <= 1.0)) {
            Some(f) => {
                self.err_in(table, prefix, key, format!("must list fractions of V0 in (0, 1], found {f}"))
            }
            None => Ok(()),
        }
    }
}

/// Every key an input or output table may hold, by kind: anything else is
/// named in the error.
fn keys_of(direction: &str, kind: &str) -> Option<&'static [&'static str]> {
    const COMMON_IN: [&str; 6] = ["name", "kind", "checksum", "rot_unit", "silence_s", "sentences"];
    match (direction, kind) {
        ("input", "serial") => {
            Some(&["name", "kind", "checksum", "rot_unit", "silence_s", "sentences", "path", "baud"])
        }
        ("input", "udp") => Some(&[
            "name",
            "kind",
            "checksum",
            "rot_unit",
            "silence_s",
            "sentences",
            "bind",
            "allow",
            "interface",
        ]),
        ("input", "tcp") => {
            Some(&["name", "kind", "checksum", "rot_unit", "silence_s", "sentences", "connect"])
        }
        ("input", "stdin") => Some(&COMMON_IN),
        ("input", "gpsd") => {
            Some(&["name", "kind", "checksum", "rot_unit", "silence_s", "sentences", "connect"])
        }
        ("input", "tcp-server") => {
            Some(&["name", "kind", "checksum", "rot_unit", "silence_s", "sentences", "listen", "allow"])
        }
        ("output", "serial") => Some(&["name", "kind", "format", "sentences", "path", "baud"]),
        ("output", "udp") => Some(&["name", "kind", "format", "sentences", "to", "broadcast"]),
        ("output", "tcp") => Some(&["name", "kind", "format", "sentences", "listen", "max_clients"]),
        ("output", "tcp-client") => Some(&["name", "kind", "format", "sentences", "connect"]),
        ("output", "stdout") => Some(&["name", "kind", "format", "sentences"]),
        _ => None,
    }
}

impl RawPort {
    /// The keys present, with the start of their spans.
    fn present(&self) -> Vec<(&'static str, usize)> {
        let mut v = Vec::new();
        let mut add = |k: &'static str, s: Option<std::ops::Range<usize>>| {
            if let Some(s) = s {
                v.push((k, s.start));
            }
        };
        add("path", self.path.as_ref().map(|x| x.span()));
        add("baud", self.baud.as_ref().map(|x| x.span()));
        add("bind", self.bind.as_ref().map(|x| x.span()));
        add("allow", self.allow.as_ref().map(|x| x.span()));
        add("connect", self.connect.as_ref().map(|x| x.span()));
        add("to", self.to.as_ref().map(|x| x.span()));
        add("broadcast", self.broadcast.as_ref().map(|x| x.span()));
        add("listen", self.listen.as_ref().map(|x| x.span()));
        add("interface", self.interface.as_ref().map(|x| x.span()));
        add("max_clients", self.max_clients.as_ref().map(|x| x.span()));
        add("format", self.format.as_ref().map(|x| x.span()));
        add("checksum", self.checksum.as_ref().map(|x| x.span()));
        add("rot_unit", self.rot_unit.as_ref().map(|x| x.span()));
        add("silence_s", self.silence_s.as_ref().map(|x| x.span()));
        add("sentences", self.sentences.as_ref().map(|x| x.span()));
        v
    }
}

/// A name fit for a TAG block source (`s:`) and a log line.
fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 15
        && s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_' || b == b'.')
}

impl Config {
    /// Reads and checks a configuration from the text of a TOML file.
    pub fn from_toml(text: &str) -> Result<Config, ConfigError> {
        let raw: RawConfig = toml_check::parse(text)?;
        let c = Checker { text };
        let cycle_s = c.num("cycle_s", &raw.cycle_s, 1.0, 0.01, 60.0)?;
        let planner = c.choice(
            "planner",
            &raw.planner,
            Method::Hold,
            &names_of::<Method>().iter().map(|(n, m)| (n.as_str(), *m)).collect::<Vec<_>>(),
        )?;
        let steer = c.choice(
            "steer",
            &raw.steer,
            SteerBy::Heading,
            &[("heading", SteerBy::Heading), ("rudder", SteerBy::Rudder)],
        )?;
        let planner_budget_s = c.num("planner_budget_s", &raw.planner_budget_s, 0.8, 0.001, 600.0)?;
        let pmp = match &raw.pmp {
            None => pmp::Settings::daemon(),
            Some(t) => c.pmp(t)?,
        };
        let dp = match &raw.dp {
            None => dp::Settings::default(),
            Some(t) => c.dp(t)?,
        };
        let plan_valid_s = c.num("plan_valid_s", &raw.plan_valid_s, 10.0, 0.0, 3600.0)?;
        let talker = match &raw.talker {
            None => "II".to_string(),
            Some(t) => {
                let s = t.get_ref();
                if s.len() == 2 && s.bytes().all(|b| b.is_ascii_uppercase() || b.is_ascii_digit()) {
                    s.clone()
                } else {
                    return c.err(
                        "talker",
                        t.span(),
                        format!("must be two upper-case letters or digits, found {s:?}"),
                    );
                }
            }
        };

        let s = &raw.safety;
        let safe_nm = c.num("safety.safe_distance_nm", &s.safe_distance_nm, 1.0, 0.001, 20.0)?;
        let horizon_min = c.num("safety.horizon_min", &s.horizon_min, 20.0, 0.1, 600.0)?;
        let mode = c.choice(
            "safety.mode",
            &s.mode,
            TerminalMode::ReturnToCourse,
            &TerminalMode::ALL.map(|m| (m.as_str(), m)),
        )?;
        let course = match &s.course_deg {
            None => None,
            Some(v) if (0.0..360.0).contains(&v.get_ref().0) => Some(Degrees(v.get_ref().0).radians()),
            Some(v) => {
                return c.err(
                    "safety.course_deg",
                    v.span(),
                    format!("a course in degrees must lie in [0, 360), found {}", v.get_ref().0),
                );
            }
        };

        let safe_distance = NauticalMiles(safe_nm).metres();
        let domain = match &raw.domain {
            None => Shape::Circle { radius: safe_distance },
            Some(d) => read_domain(text, d, safe_distance, "safety.safe_distance_nm")?,
        };

        let o = &raw.own_ship;
        let d = ShipParams::DEFAULT;
        let ship = ShipParams::new(
            c.num("own_ship.time_constant_s", &o.time_constant_s, d.time_constant, 0.1, 1000.0)?,
            c.num("own_ship.gain_per_s", &o.gain_per_s, d.gain, 1e-4, 10.0)?,
            c.num("own_ship.nonlinearity_s", &o.nonlinearity_s, d.nonlinearity, 0.0, 1e4)?,
            Degrees(c.num(
                "own_ship.max_rudder_deg",
                &o.max_rudder_deg,
                d.max_rudder.to_degrees(),
                1.0,
                90.0,
            )?)
            .radians(),
        )
        .map_err(|e| ConfigError::Value {
            key: "own_ship".into(),
            line: 0,
            message: e.to_string(),
        })?;

        let f = &raw.freshness;
        let freshness = Freshness {
            position_s: c.num("freshness.position_s", &f.position_s, 5.0, 0.1, 3600.0)?,
            heading_s: c.num("freshness.heading_s", &f.heading_s, 2.0, 0.1, 3600.0)?,
            rate_s: c.num("freshness.rate_s", &f.rate_s, 2.0, 0.1, 3600.0)?,
            speed_s: c.num("freshness.speed_s", &f.speed_s, 10.0, 0.1, 3600.0)?,
            target_s: c.num("freshness.target_s", &f.target_s, 30.0, 0.1, 3600.0)?,
            variation_s: c.num(
                "freshness.variation_s",
                &f.variation_s,
                crate::state::sensors::VARIATION_MAX_AGE_S,
                1.0,
                7.0 * 86400.0,
            )?,
        };
        let gga = GgaPolicy {
            allow_dead_reckoning: raw.gga.allow_dead_reckoning.unwrap_or(false),
            allow_manual: raw.gga.allow_manual.unwrap_or(false),
            allow_simulator: raw.gga.allow_simulator.unwrap_or(false),
        };

        let l = &raw.limits;
        let ship_rate =
            DegPerMin::from_rad_per_s(ship.steady_rate(ship.max_rudder).abs() * RATE_OF_TURN_MARGIN);
        let limits = PlausibleLimits {
            max_rate_of_turn: DegPerMin(c.num(
                "limits.max_rate_of_turn_deg_min",
                &l.max_rate_of_turn_deg_min,
                ship_rate.0,
                1.0,
                3600.0,
            )?)
            .rad_per_s(),
            max_speed: Knots(c.num(
                "limits.max_speed_kn",
                &l.max_speed_kn,
                DEFAULT_MAX_SPEED_KN,
                0.1,
                100.0,
            )?)
            .mps(),
            target_max_speed: Knots(c.num(
                "limits.target_max_speed_kn",
                &l.target_max_speed_kn,
                DEFAULT_TARGET_MAX_SPEED_KN,
                0.1,
                200.0,
            )?)
            .mps(),
            radar_max_range: NauticalMiles(c.num(
                "limits.radar_max_range_nm",
                &l.radar_max_range_nm,
                DEFAULT_RADAR_MAX_RANGE_NM,
                0.1,
                1000.0,
            )?)
            .metres(),
        };
        let mut sensors = c.sensors(&raw.sensors)?;
        let ais = c.ais(&raw.ais)?;
        let fusion = c.fusion(&raw.fusion)?;

        if raw.input.len() > MAX_INPUTS {
            return Err(ConfigError::Value {
                key: "input".into(),
                line: 0,
                message: format!(
                    "at most {MAX_INPUTS} inputs (each has an alarm number), found {}",
                    raw.input.len()
                ),
            });
        }
        let mut names: Vec<String> = Vec::new();
        let mut inputs = Vec::with_capacity(raw.input.len());
        for (i, p) in raw.input.iter().enumerate() {
            inputs.push(c.input(i, p, &mut names)?);
        }
        let mut outputs = Vec::with_capacity(raw.output.len());
        names.clear();
        for (i, p) in raw.output.iter().enumerate() {
            outputs.push(c.output(i, p, &mut names)?);
        }

        let record = match &raw.record {
            None => None,
            Some(r) => {
                let path = match &r.path {
                    Some(p) if !p.get_ref().is_empty() => PathBuf::from(p.get_ref()),
                    Some(p) => return c.err("record.path", p.span(), "must not be empty".into()),
                    None => PathBuf::from("/var/lib/pontus/record/pontus.nmea"),
                };
                let max_bytes = c.int("record.max_bytes", &r.max_bytes, 16 << 20, 4096, 1 << 40)? as u64;
                let keep = c.int("record.keep", &r.keep, 8, 0, 10_000)? as u32;
                r.enabled.unwrap_or(false).then_some(RecordConfig { path, max_bytes, keep })
            }
        };
        let replay_line_rate = c.num("replay.line_rate", &raw.replay.line_rate, 10.0, 0.001, 1e6)?;
        // Once a minute by default; down to a tenth of a second for tests
        // and a bench, up to a day.
        let log = LogConfig {
            counters_every_s: c.num(
                "log.counters_every_s",
                &raw.log.counters_every_s,
                crate::daemon::COUNTERS_EVERY_S as f64,
                0.1,
                86_400.0,
            )?,
        };
        let colregs = {
            let r = &raw.colregs;
            let (lo, hi) = MIN_ALTERATION_RANGE_DEG;
            let default_deg = crate::plan::colregs::MIN_ALTERATION.to_degrees();
            let min_deg = c.num("colregs.min_alteration_deg", &r.min_alteration_deg, default_deg, lo, hi)?;
            r.enabled.unwrap_or(true).then(|| crate::plan::colregs::Settings {
                safe_distance,
                min_alteration: Degrees(min_deg).radians(),
                restricted_visibility: r.restricted_visibility.unwrap_or(false),
                ..crate::plan::colregs::Settings::default()
            })
        };
        let alerts = AlertsConfig {
            repeat_s: c.num("alerts.repeat_s", &raw.alerts.repeat_s, 30.0, 1.0, 3600.0)?,
            heartbeat_s: c.num("alerts.heartbeat_s", &raw.alerts.heartbeat_s, 30.0, 1.0, 3600.0)?,
        };
        let autopilot = AutopilotConfig {
            variation: match &raw.autopilot.variation_deg {
                None => None,
                Some(_) => Some(
                    Degrees(c.num(
                        "autopilot.variation_deg",
                        &raw.autopilot.variation_deg,
                        0.0,
                        -90.0,
                        90.0,
                    )?)
                    .radians(),
                ),
            },
            magnetic: c.choice(
                "autopilot.bearings",
                &raw.autopilot.bearings,
                false,
                &[("true", false), ("magnetic", true)],
            )?,
        };
        // One variation for headings and outputs: the autopilot's value is
        // the state's fallback when `[sensors]` names none.
        sensors.variation = sensors.variation.or(autopilot.variation);

        Ok(Config {
            colregs,
            cycle_s,
            planner,
            steer,
            planner_budget_s,
            pmp,
            dp,
            plan_valid_s,
            talker,
            safe_distance,
            domain,
            horizon_s: horizon_min * 60.0,
            mode,
            course,
            ship,
            freshness,
            gga,
            limits,
            sensors,
            ais,
            fusion,
            inputs,
            outputs,
            alerts,
            autopilot,
            record,
            replay_line_rate,
            log,
            robust: robust::check(&c, &raw.robust)?,
        })
    }

    /// Reads a configuration file; the error names the file.
    pub fn load(path: &std::path::Path) -> Result<Config, ConfigError> {
        toml_check::load(path, Config::from_toml)
    }

    /// What `check-config` and the daemon warn of: an input that takes
    /// datagrams from other hosts without an allow-list, and a TCP server
    /// reachable from other hosts.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        for (i, input) in self.inputs.iter().enumerate() {
            if let InputKind::Udp { bind, allow, .. } | InputKind::TcpServer { listen: bind, allow } =
                &input.kind
                && !bind.ip().is_loopback()
                && allow.is_empty()
            {
                w.push(format!(
                    "input[{i}] ({}): binds {bind}, reachable from other hosts, without an allow-list: anyone who can reach it can steer the ship (set `allow`)",
                    input.name
                ));
            }
        }
        for (i, output) in self.outputs.iter().enumerate() {
            if let OutputKind::Tcp { listen, .. } = &output.kind
                && !listen.ip().is_loopback()
            {
                w.push(format!(
                    "output[{i}] ({}): a TCP server on {listen}, reachable from other hosts: anyone there reads the orders and alarms",
                    output.name
                ));
            }
        }
        w
    }

    /// An error unless the configuration lists an input: a daemon without
    /// one would run blind, and an empty or mistyped file is the usual cause.
    pub fn require_inputs(&self) -> Result<(), ConfigError> {
        if self.inputs.is_empty() {
            return Err(ConfigError::Value {
                key: "input".into(),
                line: 0,
                message: "no [[input]] table: the daemon needs at least one input".into(),
            });
        }
        Ok(())
    }

    /// The `[limits]` of an empty configuration (the default ship's).
    pub fn default_limits() -> PlausibleLimits {
        let ship = ShipParams::DEFAULT;
        PlausibleLimits {
            max_rate_of_turn: ship.steady_rate(ship.max_rudder).abs() * RATE_OF_TURN_MARGIN,
            max_speed: Knots(DEFAULT_MAX_SPEED_KN).mps(),
            target_max_speed: Knots(DEFAULT_TARGET_MAX_SPEED_KN).mps(),
            radar_max_range: NauticalMiles(DEFAULT_RADAR_MAX_RANGE_NM).metres(),
        }
    }

    /// The shipped defaults (`config/pontus.toml`).
    pub fn default_config() -> Result<Config, ConfigError> {
        Config::from_toml(DEFAULT_TOML)
    }
}

impl Checker<'_> {
    /// The checks every input and output share: name and kind, and that
    /// every key present belongs to the kind.
    fn port_kind<'p>(
        &self,
        dir: &str,
        i: usize,
        p: &'p RawPort,
        names: &mut Vec<String>,
    ) -> Result<&'p str, ConfigError> {
        let name = p.name.get_ref();
        if !valid_name(name) {
            return self.err(
                &format!("{dir}[{i}].name"),
                p.name.span(),
                format!("must be 1 to 15 letters, digits, '-', '_' or '.', found {name:?}"),
            );
        }
        if names.contains(name) {
            return self.err(&format!("{dir}[{i}].name"), p.name.span(), format!("{name:?} is used twice"));
        }
        names.push(name.clone());
        let kind = p.kind.get_ref().as_str();
        let Some(allowed) = keys_of(dir, kind) else {
            let kinds = if dir == "input" {
                "\"serial\", \"udp\", \"tcp\", \"tcp-server\", \"gpsd\", \"stdin\""
            } else {
                "\"serial\", \"udp\", \"tcp\", \"tcp-client\", \"stdout\""
            };
            return self.err(
                &format!("{dir}[{i}].kind"),
                p.kind.span(),
                format!("must be one of {kinds}, found {kind:?}"),
            );
        };
        for (key, at) in p.present() {
            if !allowed.contains(&key) {
                return self.err(
                    &format!("{dir}[{i}].{key}"),
                    at..at,
                    format!("is not an option of a {kind} {dir} (its options: {})", allowed.join(", ")),
                );
            }
        }
        Ok(kind)
    }

    fn required<'p, T>(&self, key: &str, v: &'p Option<S<T>>, p: &RawPort) -> Result<&'p S<T>, ConfigError> {
        match v {
            Some(v) => Ok(v),
            None => self.err(key, p.kind.span(), format!("is required for a {} port", p.kind.get_ref())),
        }
    }

    fn path(&self, key: &str, v: &S<String>) -> Result<PathBuf, ConfigError> {
        if v.get_ref().is_empty() {
            return self.err(key, v.span(), "must not be empty".into());
        }
        Ok(PathBuf::from(v.get_ref()))
    }

    fn host_port(&self, key: &str, c: &S<String>) -> Result<String, ConfigError> {
        let ok = c
            .get_ref()
            .rsplit_once(':')
            .is_some_and(|(h, port)| !h.is_empty() && port.parse::<u16>().is_ok());
        if !ok {
            return self.err(key, c.span(), format!("must be host:port, found {:?}", c.get_ref()));
        }
        Ok(c.get_ref().clone())
    }

    /// The allow-list of a UDP input or a TCP server input: addresses, or
    /// addresses and ports.
    fn allow_list(&self, key: &str, a: &Option<S<Vec<String>>>) -> Result<Vec<Peer>, ConfigError> {
        let mut allow = Vec::new();
        if let Some(a) = a {
            for s in a.get_ref() {
                match Peer::parse(s) {
                    Some(peer) => allow.push(peer),
                    None => {
                        return self.err(
                            key,
                            a.span(),
                            format!(
                                "must list IP addresses such as \"127.0.0.1\" or addresses and ports such as \"127.0.0.1:10100\", found {s:?}"
                            ),
                        );
                    }
                }
            }
        }
        Ok(allow)
    }

    fn input(&self, i: usize, p: &RawPort, names: &mut Vec<String>) -> Result<InputConfig, ConfigError> {
        let kind = self.port_kind("input", i, p, names)?;
        let key = |k: &str| format!("input[{i}].{k}");
        let kind = match kind {
            "serial" => InputKind::Serial {
                path: self.path(&key("path"), self.required(&key("path"), &p.path, p)?)?,
                baud: self.int(&key("baud"), &p.baud, 4800, 50, 4_000_000)? as u32,
            },
            "udp" => {
                // A bare port binds the loopback address: nothing from other
                // hosts arrives unless the configuration says so.
                let b = self.required(&key("bind"), &p.bind, p)?;
                let bind = match b.get_ref().parse::<u16>() {
                    Ok(port) => SocketAddr::from(([127, 0, 0, 1], port)),
                    Err(_) => self.socket_addr(&key("bind"), b)?,
                };
                let allow = self.allow_list(&key("allow"), &p.allow)?;
                let interface = match &p.interface {
                    None => None,
                    Some(a) => match a.get_ref().parse::<IpAddr>() {
                        Ok(ip) if bind.ip().is_multicast() => Some(ip),
                        Ok(_) => {
                            return self.err(
                                &key("interface"),
                                a.span(),
                                format!("only serves a multicast bind address, and {bind} is not one"),
                            );
                        }
                        Err(_) => {
                            return self.err(
                                &key("interface"),
                                a.span(),
                                format!("must be the IP address of an interface, found {:?}", a.get_ref()),
                            );
                        }
                    },
                };
                InputKind::Udp { bind, allow, interface }
            }
            "tcp" => {
                let c = self.required(&key("connect"), &p.connect, p)?;
                InputKind::Tcp { connect: self.host_port(&key("connect"), c)? }
            }
            "gpsd" => InputKind::Gpsd {
                connect: match &p.connect {
                    Some(c) => self.host_port(&key("connect"), c)?,
                    None => GPSD_DEFAULT.to_string(),
                },
            },
            "tcp-server" => InputKind::TcpServer {
                listen: self.socket_addr(&key("listen"), self.required(&key("listen"), &p.listen, p)?)?,
                allow: self.allow_list(&key("allow"), &p.allow)?,
            },
            _ => InputKind::Stdin,
        };
        Ok(InputConfig {
            name: p.name.get_ref().clone(),
            kind,
            checksum: self.choice(
                &key("checksum"),
                &p.checksum,
                ChecksumPolicy::Required,
                &[("required", ChecksumPolicy::Required), ("optional", ChecksumPolicy::Optional)],
            )?,
            rot_unit: self.choice(
                &key("rot_unit"),
                &p.rot_unit,
                RotUnit::DegPerMin,
                &[("deg/min", RotUnit::DegPerMin), ("deg/s", RotUnit::DegPerSec)],
            )?,
            silence_s: self.num(&key("silence_s"), &p.silence_s, 10.0, 0.1, 86_400.0)?,
            sentences: self.sentences(&key("sentences"), &p.sentences)?,
        })
    }

    /// An input's sentence kinds: each one pontus reads, upper case.
    fn sentences(&self, key: &str, v: &Option<S<Vec<String>>>) -> Result<Vec<String>, ConfigError> {
        let Some(v) = v else { return Ok(default_input_sentences()) };
        let mut out = Vec::new();
        for id in v.get_ref() {
            match crate::nmea::spec(id) {
                Some(spec) if spec.role == crate::nmea::Role::Input => out.push(id.clone()),
                _ => {
                    let known: Vec<&str> = crate::nmea::SENTENCES
                        .iter()
                        .filter(|s| s.role == crate::nmea::Role::Input)
                        .map(|s| s.id)
                        .collect();
                    return self.err(
                        key,
                        v.span(),
                        format!("must list sentences pontus reads ({}), found {id:?}", known.join(", ")),
                    );
                }
            }
        }
        Ok(out)
    }

    fn output(&self, i: usize, p: &RawPort, names: &mut Vec<String>) -> Result<OutputConfig, ConfigError> {
        let kind = self.port_kind("output", i, p, names)?;
        let key = |k: &str| format!("output[{i}].{k}");
        let kind = match kind {
            "serial" => OutputKind::Serial {
                path: self.path(&key("path"), self.required(&key("path"), &p.path, p)?)?,
                baud: self.int(&key("baud"), &p.baud, 4800, 50, 4_000_000)? as u32,
            },
            "udp" => {
                let to = match &p.to {
                    Some(t) => self.socket_addr(&key("to"), t)?,
                    None => SocketAddr::from(([127, 0, 0, 1], 10110)),
                };
                let broadcast = p.broadcast.as_ref().is_some_and(|b| *b.get_ref());
                if let (SocketAddr::V4(a), false) = (to, broadcast)
                    && (a.ip().is_broadcast() || a.ip().octets()[3] == 255)
                {
                    let span = p.to.as_ref().map_or(p.kind.span(), |t| t.span());
                    return self.err(
                        &key("to"),
                        span,
                        format!("{to} looks like a broadcast address: set broadcast = true"),
                    );
                }
                OutputKind::Udp { to, broadcast }
            }
            "tcp" => OutputKind::Tcp {
                listen: match &p.listen {
                    Some(l) => self.socket_addr(&key("listen"), l)?,
                    None => SocketAddr::from(([127, 0, 0, 1], DEFAULT_TCP_SERVER_PORT)),
                },
                max_clients: self.int(
                    &key("max_clients"),
                    &p.max_clients,
                    DEFAULT_MAX_CLIENTS as i64,
                    1,
                    1024,
                )? as usize,
            },
            "tcp-client" => OutputKind::TcpClient {
                connect: self.host_port(&key("connect"), self.required(&key("connect"), &p.connect, p)?)?,
            },
            _ => OutputKind::Stdout,
        };
        let format = self.choice(
            &key("format"),
            &p.format,
            OutputFormat::Nmea0183,
            &[("nmea0183", OutputFormat::Nmea0183), ("signalk", OutputFormat::SignalK)],
        )?;
        let sentences = match &p.sentences {
            None => None,
            Some(l) => {
                if format == OutputFormat::SignalK {
                    return self.err(
                        &key("sentences"),
                        l.span(),
                        "is for an NMEA 0183 output, not signalk".into(),
                    );
                }
                // Every sentence of the table (HTD goes out beside HTC,
                // though the table files it as read).
                let known: Vec<&str> = crate::nmea::supported().collect();
                for k in l.get_ref() {
                    if !known.contains(&k.as_str()) {
                        return self.err(
                            &key("sentences"),
                            l.span(),
                            format!("{k:?} is not a sentence pontus knows (one of {})", known.join(", ")),
                        );
                    }
                }
                Some(l.get_ref().clone())
            }
        };
        Ok(OutputConfig { name: p.name.get_ref().clone(), kind, format, sentences })
    }
}

/// The `[sensors]` table, read into [`crate::state::Sensors`].
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawSensors {
    heading_sources: Option<S<Vec<String>>>,
    speed_sources: Option<S<Vec<String>>>,
    variation_deg: Option<S<Num>>,
    variation_sources: Option<S<Vec<String>>>,
    derive_rate: Option<bool>,
    rate_time_constant_s: Option<S<Num>>,
}

impl Checker<'_> {
    /// A list of source names, each one of `all`, none twice, at least one.
    fn sources<T: Copy + PartialEq>(
        &self,
        key: &str,
        v: &Option<S<Vec<String>>>,
        all: &[T],
        name: fn(T) -> &'static str,
    ) -> Result<Vec<T>, ConfigError> {
        let Some(v) = v else { return Ok(all.to_vec()) };
        let names: Vec<String> = all.iter().map(|k| format!("{:?}", name(*k))).collect();
        let mut out = Vec::new();
        for s in v.get_ref() {
            let Some(k) = all.iter().copied().find(|k| name(*k) == s) else {
                return self.err(key, v.span(), format!("must list {}, found {s:?}", names.join(", ")));
            };
            if out.contains(&k) {
                return self.err(key, v.span(), format!("lists {s:?} twice"));
            }
            out.push(k);
        }
        if out.is_empty() {
            return self.err(key, v.span(), format!("must list at least one of {}", names.join(", ")));
        }
        Ok(out)
    }

    fn sensors(&self, r: &RawSensors) -> Result<crate::state::Sensors, ConfigError> {
        use crate::state::sensors::{DERIVED_RATE_TIME_CONSTANT_S, VariationSource};
        use crate::state::{HeadingSource, SpeedSource};
        Ok(crate::state::Sensors {
            heading_sources: self.sources(
                "sensors.heading_sources",
                &r.heading_sources,
                &HeadingSource::ALL,
                HeadingSource::as_str,
            )?,
            speed_sources: self.sources(
                "sensors.speed_sources",
                &r.speed_sources,
                &SpeedSource::ALL,
                SpeedSource::as_str,
            )?,
            variation: match &r.variation_deg {
                None => None,
                v => Some(Degrees(self.num("sensors.variation_deg", v, 0.0, -180.0, 180.0)?).radians()),
            },
            variation_sources: self.sources(
                "sensors.variation_sources",
                &r.variation_sources,
                &VariationSource::ALL,
                VariationSource::as_str,
            )?,
            derive_rate: r.derive_rate.unwrap_or(true),
            rate_time_constant_s: self.num(
                "sensors.rate_time_constant_s",
                &r.rate_time_constant_s,
                DERIVED_RATE_TIME_CONSTANT_S,
                0.1,
                60.0,
            )?,
        })
    }
}

/// AIS targets (`[ais]`): when a target is stale and when gone, in
/// multiples of the reporting interval its last report implies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AisConfig {
    /// Stale (shown, not planned against) after this many intervals.
    pub stale_after: f64,
    /// Gone after this many intervals.
    pub lost_after: f64,
    /// Own ship's MMSI: a VDM carrying it is not a target (it is also
    /// learnt from own ship's VDO).
    pub own_mmsi: Option<u32>,
}

impl Default for AisConfig {
    /// Three missed reports make a target stale (a class A ship at 12 kn:
    /// 30 s, as long as an ARPA target lives); six, gone.
    fn default() -> Self {
        AisConfig { stale_after: 3.0, lost_after: 6.0, own_mmsi: None }
    }
}

/// Which source gives a fused target its position and motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preferred {
    Ais,
    Radar,
}

/// Radar/AIS fusion (`[fusion]`): the gates a radar target and an AIS
/// target must pass, predicted to one instant, to be taken for one ship.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionConfig {
    /// Whether radar and AIS targets are fused at all.
    pub enabled: bool,
    /// Position gate, metres.
    pub distance_m: f64,
    /// Course gate, radians (applied when both move faster than
    /// `state::fusion::COURSE_GATE_MIN_SPEED_MPS`).
    pub course_rad: f64,
    /// Speed gate, m/s.
    pub speed_mps: f64,
    pub prefer: Preferred,
}

impl Default for FusionConfig {
    /// 0.3 nm, 10 degrees and 2 kn: an ARPA's tracking error (IMO
    /// MSC.192(79): 50 m + 1 % of range, 0.5 kn / 3 deg after 3 minutes)
    /// at 12 nm, with room for AIS's own latency.
    fn default() -> Self {
        FusionConfig {
            enabled: true,
            distance_m: NauticalMiles(0.3).metres(),
            course_rad: 10f64.to_radians(),
            speed_mps: crate::units::Knots(2.0).mps(),
            prefer: Preferred::Ais,
        }
    }
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawAis {
    stale_after: Option<S<Num>>,
    lost_after: Option<S<Num>>,
    own_mmsi: Option<S<i64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawFusion {
    enabled: Option<bool>,
    gate_nm: Option<S<Num>>,
    gate_course_deg: Option<S<Num>>,
    gate_speed_kn: Option<S<Num>>,
    prefer: Option<S<String>>,
}

impl Checker<'_> {
    fn ais(&self, a: &RawAis) -> Result<AisConfig, ConfigError> {
        let d = AisConfig::default();
        let stale_after = self.num("ais.stale_after", &a.stale_after, d.stale_after, 1.0, 100.0)?;
        let lost_after = self.num("ais.lost_after", &a.lost_after, d.lost_after, 1.0, 1000.0)?;
        if lost_after < stale_after {
            return Err(ConfigError::Value {
                key: "ais.lost_after".into(),
                line: a.lost_after.as_ref().map_or(0, |v| toml_check::line_of(self.text, v.span().start)),
                message: format!("must not be below ais.stale_after ({stale_after}), found {lost_after}"),
            });
        }
        // MMSIs are 9 decimal digits, within the 30 bits AIS gives them.
        let own_mmsi = match &a.own_mmsi {
            None => None,
            Some(_) => Some(self.int("ais.own_mmsi", &a.own_mmsi, 0, 1, 999_999_999)? as u32),
        };
        Ok(AisConfig { stale_after, lost_after, own_mmsi })
    }

    fn fusion(&self, f: &RawFusion) -> Result<FusionConfig, ConfigError> {
        let d = FusionConfig::default();
        Ok(FusionConfig {
            enabled: f.enabled.unwrap_or(d.enabled),
            distance_m: NauticalMiles(self.num("fusion.gate_nm", &f.gate_nm, 0.3, 0.01, 5.0)?).metres(),
            course_rad: self
                .num("fusion.gate_course_deg", &f.gate_course_deg, 10.0, 0.5, 180.0)?
                .to_radians(),
            speed_mps: crate::units::Knots(self.num(
                "fusion.gate_speed_kn",
                &f.gate_speed_kn,
                2.0,
                0.1,
                50.0,
            )?)
            .mps(),
            prefer: self.choice(
                "fusion.prefer",
                &f.prefer,
                d.prefer,
                &[("ais", Preferred::Ais), ("radar", Preferred::Radar)],
            )?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_most_80_inputs() {
        let text =
            (0..81).map(|i| format!("[[input]]\nname = \"i{i}\"\nkind = \"stdin\"\n")).collect::<String>();
        assert_eq!(err(&text), "`input`: at most 80 inputs (each has an alarm number), found 81");
    }

    /// `[colregs]`: on by default with Rule 8's 30 deg; off, or its
    /// values, as set; a bad value named with its table and line.
    #[test]
    fn the_colregs_table_reads_and_names_its_errors() {
        let on = Config::from_toml("").unwrap().colregs.expect("on by default");
        assert!((on.min_alteration - 30f64.to_radians()).abs() < 1e-12);
        assert!(!on.restricted_visibility);
        assert_eq!(on.safe_distance, 1852.0);
        assert_eq!(Config::from_toml("[colregs]\nenabled = false\n").unwrap().colregs, None);
        let set = Config::from_toml(
            "[safety]\nsafe_distance_nm = 0.5\n[colregs]\nmin_alteration_deg = 45\nrestricted_visibility = true\n",
        )
        .unwrap()
        .colregs
        .unwrap();
        assert!((set.min_alteration - 45f64.to_radians()).abs() < 1e-12);
        assert!(set.restricted_visibility && set.safe_distance == 926.0);
        for (text, key) in [
            ("[colregs]\nmin_alteration_deg = 2.0\n", "colregs.min_alteration_deg"),
            ("[colregs]\nmin_alteration_deg = 120.0\n", "colregs.min_alteration_deg"),
            ("[colregs]\nenabled = \"yes\"\n", "enabled"),
            ("[colregs]\nrule_8 = 30.0\n", "rule_8"),
        ] {
            let e = err(text);
            assert!(e.contains(key) && e.contains("line 2"), "{text}: {e}");
        }
    }

    #[test]
    fn integers_serve_as_numbers() {
        assert_eq!(Config::from_toml("cycle_s = 2\n").unwrap().cycle_s, 2.0);
        assert_eq!(Config::from_toml("steer = \"rudder\"\n").unwrap().steer, SteerBy::Rudder);
        assert_eq!(Config::from_toml("planner = \"monitor\"\n").unwrap().planner, Method::Hold);
    }

    #[test]
    fn the_shipped_file_passes_and_holds_the_defaults() {
        let c = Config::default_config().unwrap();
        let empty = Config::from_toml("").unwrap();
        // Every default in the file is the default of the code.
        assert_eq!(c.cycle_s, empty.cycle_s);
        assert_eq!(c.planner, empty.planner);
        assert_eq!(c.planner, Method::Hold);
        assert_eq!(c.pmp, empty.pmp);
        assert_eq!(c.dp, empty.dp);
        assert_eq!(c.colregs, empty.colregs);
        assert!(c.colregs.is_some());
        assert_eq!(c.steer, empty.steer);
        assert_eq!(c.steer, SteerBy::Heading);
        assert_eq!(c.planner_budget_s, empty.planner_budget_s);
        assert_eq!(c.plan_valid_s, empty.plan_valid_s);
        assert_eq!(c.talker, empty.talker);
        assert_eq!(c.safe_distance, empty.safe_distance);
        assert_eq!(c.domain, empty.domain);
        assert_eq!(c.domain, Shape::Circle { radius: 1852.0 });
        assert_eq!(c.horizon_s, empty.horizon_s);
        assert_eq!(c.mode, empty.mode);
        assert_eq!(c.course, empty.course);
        assert_eq!(c.ship, empty.ship);
        assert_eq!(c.freshness, empty.freshness);
        assert_eq!(c.gga, empty.gga);
        assert_eq!(c.limits, empty.limits);
        assert_eq!(c.limits, Config::default_limits());
        assert_eq!(c.sensors, empty.sensors);
        assert_eq!(c.record, empty.record);
        assert_eq!(c.alerts, empty.alerts);
        assert_eq!(c.autopilot, empty.autopilot);
        assert_eq!(c.alerts.repeat_s, 30.0);
        assert_eq!(c.replay_line_rate, empty.replay_line_rate);
        assert_eq!(c.freshness.position_s, 5.0);
        assert_eq!(c.freshness.heading_s, 2.0);
        assert_eq!(c.freshness.target_s, 30.0);
        assert_eq!(c.talker, "II");
        assert!(!c.inputs.is_empty() && !c.outputs.is_empty());
    }

    fn err(text: &str) -> String {
        Config::from_toml(text).unwrap_err().to_string()
    }

    /// `[pmp]` and `[dp]` are read straight into the planners' settings: a
    /// key left out takes the daemon's default (the shipped file says the
    /// same), a key given is what the planner gets.
    #[test]
    fn planner_tables_fill_the_planners_settings() {
        let empty = Config::from_toml("").unwrap();
        assert_eq!(empty.pmp, pmp::Settings::daemon());
        assert_eq!(empty.dp, dp::Settings::default());
        assert_eq!((empty.pmp.margin_m, empty.pmp.tail_leg), (pmp::DAEMON_MARGIN_M, false));
        let c = Config::from_toml(
            "[pmp]\nmax_legs = 5\nboundary_arcs = false\nspeed_factors = [1.0, 0.5]\n\
             [dp]\nrefinements = 2\nshortcut = false\n",
        )
        .unwrap();
        let pmp = pmp::Settings {
            max_legs: 5,
            boundary_arcs: false,
            speed_factors: vec![1.0, 0.5],
            ..pmp::Settings::daemon()
        };
        assert_eq!(c.pmp, pmp);
        assert_eq!(c.dp, dp::Settings { refinements: 2, shortcut: false, ..dp::Settings::default() });
    }

    /// A bad value in `[pmp]` or `[dp]` is named with its table and the line
    /// its key is on.
    #[test]
    fn planner_table_errors_name_key_and_line() {
        for (text, key, line) in [
            ("cycle_s = 1\n[pmp]\nmax_legs = 8\n", "pmp.max_legs", 3),
            ("[pmp]\nmax_legs = 3\nmax_legs_while_short = 2\n", "pmp.max_legs_while_short", 3),
            ("[pmp]\n\nmargin_m = -1.0\n", "pmp.margin_m", 3),
            ("[pmp]\nmargin_m = 500.0\n", "pmp.margin_m", 2),
            ("[pmp]\nspeed_factors = [1.0, 0.0]\n", "pmp.speed_factors", 2),
            ("[pmp]\nmax_boundary_arcs = 3\n", "pmp.max_boundary_arcs", 2),
            ("[dp]\nlateral_m = 0.5\n", "dp.lateral_m", 2),
            ("[dp]\nlateral_m = 2.0\n", "dp.lateral_m", 2),
            ("[dp]\nstage_m = 10.0\n", "dp.stage_m", 2),
            ("[dp]\nretries = 11\n", "dp.retries", 2),
            ("[dp]\nspeed_fractions = [0.5, 1.5]\n", "dp.speed_fractions", 2),
        ] {
            match Config::from_toml(text) {
                Err(ConfigError::Value { key: k, line: l, .. }) => {
                    assert_eq!((k.as_str(), l), (key, line), "{text:?}")
                }
                other => panic!("{text:?}: {other:?}"),
            }
        }
        for (text, key, line) in [
            ("[pmp]\nmax_legs = 4\nmax_leg = 5\n", "pmp.max_leg", 3),
            ("[pmp]\nboundary_arcs = \"yes\"\n", "pmp.boundary_arcs", 2),
            ("[pmp]\nmax_legs = 2.5\n", "pmp.max_legs", 2),
            ("[dp]\n\nbuffer = 1.0\n", "dp.buffer", 3),
        ] {
            let e = err(text);
            assert!(e.contains(key) && e.contains(&format!("line {line}")), "{text:?}: {e}");
        }
    }

    #[test]
    fn unknown_keys_are_named() {
        for (text, key, line) in [
            ("cycle_z = 1.0\n", "cycle_z", 1),
            ("[freshness]\nposition_s = 1.0\nheadng_s = 2.0\n", "headng_s", 3),
            ("[[input]]\nname = \"a\"\nkind = \"udp\"\nbind = \"1\"\nbaud = 4800\n", "input[0].baud", 5),
            ("[[output]]\nname = \"a\"\nkind = \"stdout\"\nto = \"1.2.3.4:1\"\n", "output[0].to", 4),
            ("[[input]]\nname = \"a\"\nkind = \"stdin\"\nfoo = 1\n", "foo", 4),
        ] {
            let e = err(text);
            assert!(e.contains(key) && e.contains(&format!("line {line}")), "{text:?}: {e}");
        }
    }

    #[test]
    fn bad_values_are_named() {
        for (text, key) in [
            ("cycle_s = 0.0\n", "cycle_s"),
            ("planner = \"pnp\"\n", "planner"),
            ("steer = \"wheel\"\n", "steer"),
            ("talker = \"ii\"\n", "talker"),
            ("[safety]\ncourse_deg = 360.0\n", "safety.course_deg"),
            ("[safety]\nmode = \"route\"\n", "safety.mode"),
            ("[own_ship]\nmax_rudder_deg = 0.0\n", "own_ship.max_rudder_deg"),
            ("[[input]]\nname = \"a\"\nkind = \"serial\"\n", "input[0].path"),
            ("[[input]]\nname = \"a\"\nkind = \"udp\"\nbind = \"localhost\"\n", "input[0].bind"),
            ("[[input]]\nname = \"a\"\nkind = \"udp\"\nbind = \"1\"\nallow = [\"x\"]\n", "input[0].allow"),
            ("[[input]]\nname = \"a\"\nkind = \"udp\"\n", "input[0].bind"),
            ("[[input]]\nname = \"a\"\nkind = \"tcp\"\nconnect = \"host\"\n", "input[0].connect"),
            ("[[input]]\nname = \"a\"\nkind = \"usb\"\n", "input[0].kind"),
            ("[[input]]\nname = \"a b\"\nkind = \"stdin\"\n", "input[0].name"),
            ("[[input]]\nname = \"a\"\nkind = \"stdin\"\nrot_unit = \"rpm\"\n", "input[0].rot_unit"),
            (
                "[[input]]\nname = \"a\"\nkind = \"stdin\"\n[[input]]\nname = \"a\"\nkind = \"stdin\"\n",
                "input[1].name",
            ),
            ("[[output]]\nname = \"a\"\nkind = \"udp\"\nto = \"192.168.1.255:10110\"\n", "output[0].to"),
            ("[record]\nkeep = -1\n", "record.keep"),
            ("[limits]\nmax_speed_kn = 0\n", "limits.max_speed_kn"),
            ("[limits]\nmax_rate_of_turn_deg_min = -5\n", "limits.max_rate_of_turn_deg_min"),
            ("[limits]\ntarget_max_speed_kn = 1e9\n", "limits.target_max_speed_kn"),
            ("[limits]\nradar_max_range_nm = nan\n", "limits.radar_max_range_nm"),
            ("[limits]\nradar_range_nm = 12\n", "radar_range_nm"),
            ("cycle_s = \"fast\"\n", "cycle_s"),
            ("[freshness]\nrate_s = true\n", "freshness.rate_s"),
            ("[[input]]\nname = \"a\"\nkind = \"serial\"\npath = \"/dev/x\"\nbaud = 1.5\n", "input.baud"),
        ] {
            let e = err(text);
            assert!(e.contains(key), "{text:?}: {e}");
        }
    }

    #[test]
    fn domains_read_as_in_a_scenario() {
        let c = Config::from_toml("[safety]\nsafe_distance_nm = 0.5\n").unwrap();
        assert_eq!(c.domain, Shape::Circle { radius: 926.0 });
        let c = Config::from_toml("[domain]\nkind = \"circle\"\n").unwrap();
        assert_eq!(c.domain, Shape::Circle { radius: 1852.0 });
        // Whole numbers serve, as everywhere in the file.
        let c = Config::from_toml(
            "[domain]\nkind = \"ellipse\"\nalong_nm = 2\nacross_nm = 1.0\nahead_nm = 0.5\n",
        )
        .unwrap();
        assert_eq!(c.domain, Shape::Ellipse { along: 3704.0, across: 1852.0, ahead: 926.0 });
        let c = Config::from_toml("[domain]\nkind = \"hexagon\"\nalong_nm = 1.5\nacross_nm = 1.0\n").unwrap();
        assert_eq!(c.domain, Shape::Hexagon { along: 2778.0, across: 1852.0, ahead: 0.0 });
        let c = Config::from_toml("[domain]\nkind = \"parabola\"\nalong_nm = 1\nacross_nm = 1\n").unwrap();
        assert_eq!(c.domain, Shape::Parabola { along: 1852.0, across: 1852.0, ahead: 0.0 });
        // (text, key named, line named): the table starts on line 2.
        let head = "cycle_s = 1.0\n[domain]\n";
        for (rest, key, line) in [
            ("kind = \"square\"\n", "domain.kind", 3),
            ("kind = \"ellipse\"\nacross_nm = 1.0\n", "domain.along_nm", 2),
            ("kind = \"hexagon\"\nalong_nm = -1.0\nacross_nm = 1.0\n", "domain.along_nm", 4),
            ("kind = \"ellipse\"\nalong_nm = 1.0\nacross_nm = 1.0\nahead_nm = 1.0\n", "domain.ahead_nm", 6),
            ("kind = \"circle\"\nalong_nm = 1.0\n", "domain.along_nm", 4),
        ] {
            match Config::from_toml(&format!("{head}{rest}")) {
                Err(ConfigError::Value { key: k, line: l, .. }) => {
                    assert_eq!((k.as_str(), l), (key, line), "{rest}")
                }
                other => panic!("{rest}: {other:?}"),
            }
        }
        let e = err("[domain]\nkind = \"circle\"\nalong_nm = 1.0\n");
        assert!(e.contains("safety.safe_distance_nm"), "{e}");
        for (text, key, line) in [
            ("[domain]\nkind = \"ellipse\"\nalong_nm = 1.0\nacross_nm = 1.0\nsize = 2\n", "size", 5),
            ("[domain]\nkind = \"ellipse\"\nalong_nm = \"1\"\nacross_nm = 1.0\n", "domain.along_nm", 3),
        ] {
            let e = err(text);
            assert!(e.contains(key) && e.contains(&format!("line {line}")), "{text:?}: {e}");
        }
    }

    #[test]
    fn sensors_read_in_their_order() {
        use crate::state::{HeadingSource, SpeedSource};
        let c = Config::from_toml(
            "[sensors]\nheading_sources = [\"HDG\", \"HDT\"]\nspeed_sources = [\"RMC\"]\nvariation_deg = -3.5\n\
             derive_rate = false\nrate_time_constant_s = 1\n",
        )
        .unwrap();
        assert_eq!(c.sensors.heading_sources, [HeadingSource::Hdg, HeadingSource::Hdt]);
        assert_eq!(c.sensors.speed_sources, [SpeedSource::Rmc]);
        assert!((c.sensors.variation.unwrap() + 3.5f64.to_radians()).abs() < 1e-15);
        assert!(!c.sensors.derive_rate && c.sensors.rate_time_constant_s == 1.0);
        assert_eq!(Config::from_toml("").unwrap().sensors, crate::state::Sensors::default());
        for (text, key) in [
            ("[sensors]\nheading_sources = [\"GYRO\"]\n", "sensors.heading_sources"),
            ("[sensors]\nheading_sources = [\"HDT\", \"HDT\"]\n", "sensors.heading_sources"),
            ("[sensors]\nheading_sources = []\n", "sensors.heading_sources"),
            ("[sensors]\nspeed_sources = [\"GGA\"]\n", "sensors.speed_sources"),
            ("[sensors]\nvariation_deg = 190\n", "sensors.variation_deg"),
            ("[sensors]\nrate_time_constant_s = 0\n", "sensors.rate_time_constant_s"),
            ("[sensors]\nvariation = 1.0\n", "variation"),
        ] {
            let e = err(text);
            assert!(e.contains(key), "{text:?}: {e}");
        }
    }

    #[test]
    fn network_inputs_read_with_their_defaults() {
        let c = Config::from_toml(
            "[[input]]\nname = \"gpsd\"\nkind = \"gpsd\"\n\
             [[input]]\nname = \"gpsd2\"\nkind = \"gpsd\"\nconnect = \"boat.local:2947\"\n\
             [[input]]\nname = \"kplex\"\nkind = \"tcp-server\"\nlisten = \"127.0.0.1:10111\"\n\
             [[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"239.192.0.1:60001\"\ninterface = \"192.168.1.5\"\n",
        )
        .unwrap();
        assert_eq!(c.inputs[0].kind, InputKind::Gpsd { connect: GPSD_DEFAULT.into() });
        assert_eq!(c.inputs[1].kind, InputKind::Gpsd { connect: "boat.local:2947".into() });
        assert_eq!(
            c.inputs[2].kind,
            InputKind::TcpServer { listen: "127.0.0.1:10111".parse().unwrap(), allow: vec![] }
        );
        assert_eq!(
            c.inputs[3].kind,
            InputKind::Udp {
                bind: "239.192.0.1:60001".parse().unwrap(),
                allow: vec![],
                interface: Some("192.168.1.5".parse().unwrap())
            }
        );
        for (text, key) in [
            ("[[input]]\nname = \"a\"\nkind = \"gpsd\"\nconnect = \"nohost\"\n", "input[0].connect"),
            ("[[input]]\nname = \"a\"\nkind = \"gpsd\"\nlisten = \"127.0.0.1:1\"\n", "input[0].listen"),
            ("[[input]]\nname = \"a\"\nkind = \"tcp-server\"\n", "input[0].listen"),
            ("[[input]]\nname = \"a\"\nkind = \"tcp-server\"\nlisten = \"x\"\n", "input[0].listen"),
            (
                "[[input]]\nname = \"a\"\nkind = \"udp\"\nbind = \"1\"\ninterface = \"127.0.0.1\"\n",
                "input[0].interface",
            ),
            (
                "[[input]]\nname = \"a\"\nkind = \"udp\"\nbind = \"239.1.1.1:1\"\ninterface = \"lo\"\n",
                "input[0].interface",
            ),
        ] {
            let e = err(text);
            assert!(e.contains(key), "{text:?}: {e}");
        }
    }

    #[test]
    fn ports_read_with_their_defaults() {
        let c = Config::from_toml(
            "[[input]]\nname = \"gps\"\nkind = \"serial\"\npath = \"/dev/ttyUSB0\"\n\
             [[input]]\nname = \"pilot\"\nkind = \"udp\"\nbind = \"10110\"\nallow = [\"127.0.0.1\"]\nrot_unit = \"deg/s\"\n\
             [[output]]\nname = \"bcast\"\nkind = \"udp\"\nto = \"192.168.1.255:10110\"\nbroadcast = true\n\
             [record]\nenabled = true\npath = \"/tmp/x.nmea\"\n",
        )
        .unwrap();
        assert_eq!(c.inputs[0].kind, InputKind::Serial { path: "/dev/ttyUSB0".into(), baud: 4800 });
        assert_eq!(c.inputs[0].checksum, ChecksumPolicy::Required);
        assert_eq!(c.inputs[1].rot_unit, RotUnit::DegPerSec);
        assert_eq!(
            c.inputs[1].kind,
            InputKind::Udp {
                bind: "127.0.0.1:10110".parse().unwrap(),
                allow: vec![Peer { ip: "127.0.0.1".parse().unwrap(), port: None }],
                interface: None,
            }
        );
        assert!(matches!(c.outputs[0].kind, OutputKind::Udp { broadcast: true, .. }));
        assert_eq!(c.record.unwrap().max_bytes, 16 << 20);
    }

    /// Each output carries its own sentence kinds: an IEC heading
    /// controller's port never sees a yacht autopilot's APB, nor the other
    /// way round; Signal K deltas go only to a signalk output.
    #[test]
    fn outputs_carry_their_sentence_lists() {
        let c = Config::from_toml(
            "[[output]]\nname = \"iec\"\nkind = \"stdout\"\nsentences = [\"HTC\", \"HTD\"]\n\
             [[output]]\nname = \"yacht\"\nkind = \"tcp-client\"\nconnect = \"127.0.0.1:20220\"\nsentences = [\"APB\", \"RMB\", \"XTE\"]\n\
             [[output]]\nname = \"sk\"\nkind = \"udp\"\nto = \"127.0.0.1:10118\"\nformat = \"signalk\"\n\
             [[output]]\nname = \"all\"\nkind = \"tcp\"\nmax_clients = 2\n",
        )
        .unwrap();
        let [iec, yacht, sk, all] = &c.outputs[..] else { panic!("{:?}", c.outputs) };
        assert!(iec.carries("HTC") && iec.carries("HTD") && !iec.carries("APB") && !iec.carries("ALR:107"));
        assert!(yacht.carries("APB") && !yacht.carries("HTC") && !yacht.carries(SIGNALK_KEY));
        assert!(sk.carries("SIGNALK:7") && sk.carries(SIGNALK_KEY) && !sk.carries("HTC"));
        assert!(all.carries("ALF:10100:7:1") && !all.carries(SIGNALK_KEY));
        assert_eq!(yacht.kind, OutputKind::TcpClient { connect: "127.0.0.1:20220".into() });
        assert_eq!(
            all.kind,
            OutputKind::Tcp { listen: ([127, 0, 0, 1], DEFAULT_TCP_SERVER_PORT).into(), max_clients: 2 }
        );
        let shipped = Config::default_config().unwrap();
        let bridge = &shipped.outputs[0];
        assert!(["HTC", "HSC", "APB"].iter().all(|k| bridge.carries(k)));
        let e = err("[[output]]\nname = \"a\"\nkind = \"stdout\"\nsentences = [\"XXX\"]\n");
        assert!(
            e.contains("output[0].sentences") && e.contains("\"XXX\" is not a sentence pontus knows"),
            "{e}"
        );
        let e = err("[[output]]\nname = \"a\"\nkind = \"tcp-client\"\n");
        assert!(e.contains("output[0].connect"), "{e}");
        let e = err("[[output]]\nname = \"a\"\nkind = \"tcp\"\nmax_clients = 0\n");
        assert!(e.contains("output[0].max_clients"), "{e}");
        let e = err("[autopilot]\nbearings = \"grid\"\n");
        assert!(e.contains("autopilot.bearings"), "{e}");
    }
}
