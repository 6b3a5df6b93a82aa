//! The `pontus` command: parses the command line and dispatches. No logic.

use anyhow::{Context, Result};
use clap::{CommandFactory, Parser, Subcommand};
use pontus::plan::Method;
use std::path::PathBuf;

mod commands;

/// The one definition of the command line: parsing, `--help`, the shell
/// completions and the man page are all made from it.
#[derive(Parser)]
#[command(
    name = "pontus",
    version,
    about = "Safe-trajectory gateway: NMEA 0183 in, rudder order and advisories out",
    long_about = "Safe-trajectory gateway: NMEA 0183 in (own ship and radar targets), a \
                  Pontryagin maximum-principle planner, rudder or heading orders and \
                  collision advisories out. `pontus run` is the daemon; the other commands \
                  plan, compare, replay and simulate offline."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plans a safe manoeuvre for a scenario file and writes the plan files.
    Plan {
        /// The scenario file (TOML: own ship, targets, safe distance).
        scenario: PathBuf,
        /// The planner.
        #[arg(long, value_enum, default_value_t = Method::Pmp)]
        method: Method,
        /// Writes the plan's rows (one a second) as CSV to FILE.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Writes the plan as JSON to FILE (default: stdout).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Draws the plan as SVG to FILE (like the paper's Figures 3-5).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// The maximum-principle planner's most legs (more follow a moving
        /// domain closer, at more planning time; the tail leg may add one).
        #[arg(long, value_name = "N", default_value_t = default_legs(), value_parser = legs_parser())]
        max_legs: u8,
        #[command(flatten)]
        colregs: ColregsArgs,
    },
    /// Runs several planners on a scenario: one table, one plot (Figure 6).
    Compare {
        /// The scenario file (TOML: own ship, targets, safe distance).
        scenario: PathBuf,
        /// The planners, comma-separated.
        #[arg(long, value_enum, value_delimiter = ',', default_value = "pmp,dp")]
        methods: Vec<Method>,
        /// Draws every plan as SVG to FILE.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// The maximum-principle planner's most legs (the tail leg may add
        /// one).
        #[arg(long, value_name = "N", default_value_t = default_legs(), value_parser = legs_parser())]
        max_legs: u8,
        #[command(flatten)]
        colregs: ColregsArgs,
    },
    /// Plans on noisy ARPA pictures (IMO accuracy) and flies each plan against the true targets.
    Sensitivity(pontus::sim::sensitivity::SensitivityArgs),
    /// Plays a scenario as live NMEA, own ship steered by the rudder orders it receives.
    Sim(pontus::sim::run::SimArgs),
    /// Runs the gateway daemon (systemd: Type=notify).
    Run {
        /// The configuration file.
        #[arg(long, value_name = "FILE", default_value = "/etc/pontus/pontus.toml")]
        config: PathBuf,
        /// The daemon's clock runs this many times faster than the wall
        /// clock: only beside `pontus sim --speed` with the same value.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
    },
    /// Checks a configuration file; the error names the key and its line.
    CheckConfig {
        /// The configuration file.
        file: PathBuf,
    },
    /// Feeds a recorded log through the pipeline; sentences out on stdout.
    Replay {
        /// The recorded NMEA log (with or without TAG blocks).
        log: PathBuf,
        /// Configuration (default: the shipped config/pontus.toml).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Times the recorded pace.
        #[arg(long, conflicts_with = "fast")]
        speed: Option<f64>,
        /// As fast as it computes.
        #[arg(long)]
        fast: bool,
        /// Send rudder orders (a replay sends none by default).
        #[arg(long)]
        allow_orders: bool,
    },
    /// The closed loop on the paper's j = 2 at accelerated time: pontus steers the simulated ship.
    Demo(pontus::sim::run::closed_loop::DemoArgs),
    /// Writes the shell completion script for SHELL to stdout.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Writes the man page (roff) to stdout, e.g. `pontus man > pontus.1`.
    Man,
}

/// `--max-legs`: the planner's own default and limit.
fn default_legs() -> u8 {
    pontus::plan::pmp::Settings::default().max_legs as u8
}
fn legs_parser() -> clap::builder::RangedI64ValueParser<u8> {
    clap::value_parser!(u8).range(1..=pontus::plan::pmp::MAX_LEGS as i64)
}

/// The planner `method` on the command line (offline: the planning margin
/// is the plan file's 2 m, not the daemon's).
fn planner(method: Method, max_legs: u8) -> Box<dyn pontus::plan::Planner + Send> {
    use pontus::plan::{dp, pmp};
    let pmp = pmp::Settings { max_legs: max_legs.into(), ..pmp::Settings::default() };
    pontus::plan::planner(method, pmp, dp::Settings::default())
}

/// The COLREGs options of `plan` and `compare` (the daemon's `[colregs]`).
#[derive(clap::Args, Debug, Clone, Copy)]
struct ColregsArgs {
    /// Holds the plan to the COLREGs duties of each target (Rules 8,
    /// 13-17; the plan JSON says how it complies).
    #[arg(long)]
    colregs: bool,
    /// Rule 19, restricted visibility, instead of Rules 13-17 (implies
    /// --colregs).
    #[arg(long)]
    restricted_visibility: bool,
    /// Rule 8's least alteration of course, degrees (implies --colregs).
    #[arg(long, value_name = "DEG", value_parser = min_alteration_parser)]
    min_alteration_deg: Option<f64>,
}

/// Rule 8's least alteration in the range the configuration accepts.
fn min_alteration_parser(v: &str) -> Result<f64, String> {
    let (lo, hi) = pontus::config::MIN_ALTERATION_RANGE_DEG;
    match v.trim().parse::<f64>() {
        Ok(d) if d.is_finite() && (lo..=hi).contains(&d) => Ok(d),
        _ => Err(format!("`{v}` is not an alteration of {lo}-{hi} degrees")),
    }
}

/// `problem` held to the COLREGs as `args` ask (none: the paper's problem).
fn with_rules(problem: pontus::plan::Problem, args: ColregsArgs) -> pontus::plan::Problem {
    use pontus::plan::colregs::{Settings, rules::Rules};
    let on = args.colregs || args.restricted_visibility || args.min_alteration_deg.is_some();
    let defaults = Settings::default();
    let settings = Settings {
        restricted_visibility: args.restricted_visibility,
        min_alteration: args.min_alteration_deg.map_or(defaults.min_alteration, f64::to_radians),
        // An offline plan's speed is read by the watch officer: she may slow.
        slowing: true,
        ..defaults
    };
    let rules = on.then(|| Rules::of_problem(&problem, settings));
    pontus::plan::Problem { rules, ..problem }
}

fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pontus: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run { config, speed } => commands::run(&config, speed),
        Command::CheckConfig { file } => commands::check_config(&file),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "pontus", &mut std::io::stdout());
            Ok(())
        }
        Command::Man => clap_mangen::Man::new(Cli::command())
            .render(&mut std::io::stdout())
            .context("writing the man page"),
        Command::Replay { log, config, speed, fast, allow_orders } => {
            commands::replay(&log, config.as_deref(), speed, fast, allow_orders)
        }
        Command::Demo(args) => commands::demo(&args),
        Command::Sim(args) => Ok(pontus::sim::run::main(args)?),
        Command::Sensitivity(args) => {
            print!("{}", pontus::sim::sensitivity::run(&args).map_err(anyhow::Error::msg)?);
            Ok(())
        }
        Command::Plan { scenario, method, csv, json, svg, max_legs, colregs } => {
            let s = pontus::scenario::Scenario::load(&scenario)?;
            let problem = with_rules(pontus::plan::Problem::from_scenario(&s), colregs);
            let mut planner = planner(method, max_legs);
            let started = std::time::Instant::now();
            let mut plan = planner.plan(&problem);
            plan.solve_ms = started.elapsed().as_secs_f64() * 1e3;
            if let Some(p) = csv {
                std::fs::write(&p, pontus::plan::output::csv(&plan))
                    .with_context(|| format!("writing {}", p.display()))?;
            }
            if let Some(p) = svg {
                let picture = pontus::plot::svg(&problem, &[(&plan, "#1f4fbf", method.as_str())], &s.name);
                std::fs::write(&p, picture).with_context(|| format!("writing {}", p.display()))?;
            }
            let j = serde_json::to_string_pretty(&pontus::plan::output::json(&plan))?;
            match json {
                Some(p) => {
                    std::fs::write(&p, j + "\n").with_context(|| format!("writing {}", p.display()))?
                }
                None => println!("{j}"),
            }
            Ok(())
        }
        Command::Compare { scenario, methods, svg, max_legs, colregs } => {
            let s = pontus::scenario::Scenario::load(&scenario)?;
            let problem = with_rules(pontus::plan::Problem::from_scenario(&s), colregs);
            let mut plans = Vec::new();
            let bar = commands::progress(methods.len() as u64, "compare");
            for method in methods {
                bar.set_message(format!("compare: {}", method.as_str()));
                let mut p = planner(method, max_legs);
                let started = std::time::Instant::now();
                let mut plan = p.plan(&problem);
                plan.solve_ms = started.elapsed().as_secs_f64() * 1e3;
                plans.push((method.as_str(), plan));
                bar.inc(1);
            }
            bar.finish_and_clear();
            let rows: Vec<(&str, &pontus::plan::Plan)> = plans.iter().map(|(n, p)| (*n, p)).collect();
            print!("{}", pontus::plan::compare::table(&rows));
            if let Some(path) = svg {
                let drawn: Vec<_> =
                    rows.iter().map(|(n, p)| (*p, pontus::plan::compare::colour(p.method), *n)).collect();
                let picture = pontus::plot::svg(&problem, &drawn, &s.name);
                std::fs::write(&path, picture).with_context(|| format!("writing {}", path.display()))?;
            }
            Ok(())
        }
    }
}
