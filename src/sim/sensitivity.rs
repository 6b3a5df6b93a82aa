//! `pontus sensitivity`: how safe a plan made from an ARPA's picture is
//! when the picture is wrong by as much as the IMO standard allows.
//!
//! Each run draws the tracker's errors ([`super::tracker`]) with its own
//! seed, plans on that noisy picture with the offline planner, and flies
//! the plan's rows against the TRUE targets ([`crate::plan::flown::passings`],
//! the measure every plan's figures come from). A margin added to Ds for
//! the planning only shows what a fixed margin buys, and what path loss it
//! costs; the robust arm plans each picture with every target's own
//! margin from [`crate::plan::robust`], as the daemon does. Pure apart
//! from [`run`]'s file writing.

use super::tracker::TrackerNoise;
use crate::model::{Domain, Shape};
use crate::plan::{Method, Planner, Problem, flown};
use std::fmt::Write;
use std::path::PathBuf;

/// One noisy run: what the plan made from the noisy picture does among the
/// true targets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// The run's seed.
    pub seed: u64,
    /// The smallest distance to any true target, metres.
    pub closest: f64,
    /// The largest shortfall below a true target's Dreq, metres (negative:
    /// every Dreq kept with room).
    pub shortfall: f64,
    /// The plan's path loss, metres.
    pub path_loss: f64,
    /// Whether the planner thought its plan feasible on the noisy picture.
    pub planned_feasible: bool,
}

/// The runs of one margin.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// The margin added to Ds for planning, metres (0 for the robust arm).
    pub margin: f64,
    /// Planned with each target's robust margin ([`robust_margins`]).
    pub robust: bool,
    pub runs: Vec<Run>,
}

/// How an arm's pictures are planned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Planning {
    /// Ds (and the domain) grown by this many metres for every target.
    Fixed(f64),
    /// Each target's robust margin ([`robust_margins`]).
    Robust,
}

/// The robust margin of each target of `picture` as the daemon gives a
/// radar track three minutes old or more (the noise model draws the
/// standard's steady-state figures) whose report is fresh: its range,
/// speed and TCPA as the picture shows them, at most the daemon's default
/// cap.
pub fn robust_margins(picture: &Problem) -> Vec<f64> {
    use crate::plan::robust::{self, Source, Track};
    let own = crate::geo::Vec2::velocity(picture.speed, picture.start.psi);
    let cap = crate::config::RobustConfig::default().max_margin_m;
    picture
        .targets
        .iter()
        .map(|tg| {
            let rel = tg.pos - picture.start.pos;
            let track = Track {
                source: Source::Radar,
                age: robust::STEADY_S,
                report_age: 0.0,
                range: rel.norm(),
                speed: tg.vel.norm(),
                tcpa: crate::geo::cpa(rel, tg.vel - own).tcpa,
            };
            let m = robust::margin(&track);
            if m.is_finite() { m.min(cap) } else { cap }
        })
        .collect()
}

/// The problem planned on: `problem` with its targets as `noise` sees them
/// and Ds (and the domain) grown by `margin` metres.
pub fn noisy_problem(problem: &Problem, noise: &TrackerNoise, margin: f64) -> Result<Problem, String> {
    let grow = |r: f64| r + margin;
    let (domain, shape) = match (problem.domain, problem.shape) {
        (Domain::Circle { radius }, Shape::Circle { .. }) => {
            (Domain::Circle { radius: grow(radius) }, Shape::Circle { radius: grow(radius) })
        }
        (d, s) if margin == 0.0 => (d, s),
        (_, s) => {
            return Err(format!("a planning margin needs a circular domain, the scenario's is {}", s.kind()));
        }
    };
    Ok(Problem {
        targets: noise.picture(problem.start.pos, &problem.targets),
        safe_distance: grow(problem.safe_distance),
        domain,
        shape,
        remembered: Vec::new(),
        margins: Vec::new(),
        ..problem.clone()
    })
}

/// `runs` noisy runs on `problem`, run `i` seeded `seed + i`, each planned
/// by a fresh planner from `make` (as `pontus plan` plans: no warm start
/// from another run's picture) with Ds grown by `margin`, and flown
/// against the truth.
pub fn sample(
    problem: &Problem,
    make: &dyn Fn() -> Box<dyn Planner + Send>,
    noise: TrackerNoise,
    runs: usize,
    margin: f64,
) -> Result<Arm, String> {
    sample_as(problem, make, noise, runs, Planning::Fixed(margin))
}

/// [`sample`] with each picture planned as `planning` says.
pub fn sample_as(
    problem: &Problem,
    make: &dyn Fn() -> Box<dyn Planner + Send>,
    noise: TrackerNoise,
    runs: usize,
    planning: Planning,
) -> Result<Arm, String> {
    let margin = match planning {
        Planning::Fixed(m) => m,
        Planning::Robust => 0.0,
    };
    let mut out = Vec::with_capacity(runs);
    for i in 0..runs as u64 {
        let n = TrackerNoise { seed: noise.seed.wrapping_add(i), ..noise };
        let mut picture = noisy_problem(problem, &n, margin)?;
        if planning == Planning::Robust {
            picture.margins = robust_margins(&picture);
        }
        let plan = make().plan(&picture);
        let truth = flown::passings(problem, &plan.rows);
        let closest = truth.iter().map(|p| p.min_distance).fold(f64::INFINITY, f64::min);
        let shortfall = truth.iter().map(|p| p.required - p.min_distance).fold(f64::NEG_INFINITY, f64::max);
        out.push(Run {
            seed: n.seed,
            closest,
            shortfall,
            path_loss: plan.path_loss,
            planned_feasible: plan.feasible,
        });
    }
    Ok(Arm { margin, robust: planning == Planning::Robust, runs: out })
}

/// The `q`-th fraction quantile of `xs` by nearest rank (NaN when empty).
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let rank = (q.clamp(0.0, 1.0) * v.len() as f64).ceil().max(1.0) as usize;
    v[rank - 1]
}

/// The figures of one arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub margin: f64,
    pub robust: bool,
    pub runs: usize,
    /// Closest approach: least, 5th, 50th and 95th percentiles, metres.
    pub closest: [f64; 4],
    /// The fraction of runs that came inside some true target's Dreq by
    /// more than PROBLEM.md's tolerance (0.5 % of Ds).
    pub inside: f64,
    /// The largest shortfall of any run, metres.
    pub worst_shortfall: f64,
    /// Mean path loss, metres.
    pub path_loss: f64,
}

impl Arm {
    pub fn summary(&self, safe_distance: f64) -> Summary {
        let c: Vec<f64> = self.runs.iter().map(|r| r.closest).collect();
        let n = self.runs.len().max(1) as f64;
        let tol = flown::FEASIBILITY_TOLERANCE * safe_distance;
        Summary {
            margin: self.margin,
            robust: self.robust,
            runs: self.runs.len(),
            closest: [quantile(&c, 0.0), quantile(&c, 0.05), quantile(&c, 0.5), quantile(&c, 0.95)],
            inside: self.runs.iter().filter(|r| r.shortfall > tol).count() as f64 / n,
            worst_shortfall: self.runs.iter().map(|r| r.shortfall).fold(f64::NEG_INFINITY, f64::max),
            path_loss: self.runs.iter().map(|r| r.path_loss).sum::<f64>() / n,
        }
    }
}

/// The report's table: one line an arm, the exact plan's figures first.
pub fn table(name: &str, safe_distance: f64, exact: (f64, f64), arms: &[Arm]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{name}: Ds {safe_distance:.0} m; the plan on the true picture: closest {:.1} m, path loss {:.1} m",
        exact.0, exact.1
    );
    let _ = writeln!(
        s,
        "margin_m  runs  closest_min_m  p5_m  p50_m  p95_m  inside_dreq  worst_shortfall_m  path_loss_mean_m  path_loss_cost_m"
    );
    for a in arms {
        let m = a.summary(safe_distance);
        let _ = writeln!(
            s,
            "{:>8}  {:>4}  {:>13.1}  {:>4.0}  {:>5.0}  {:>5.0}  {:>10.1}%  {:>17.1}  {:>16.1}  {:>16.1}",
            if m.robust { "robust".to_string() } else { format!("{:.0}", m.margin) },
            m.runs,
            m.closest[0],
            m.closest[1],
            m.closest[2],
            m.closest[3],
            100.0 * m.inside,
            m.worst_shortfall,
            m.path_loss,
            m.path_loss - exact.1
        );
    }
    s
}

/// `pontus sensitivity`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct SensitivityArgs {
    /// The scenario file (TOML: own ship, targets, safe distance).
    pub scenario: PathBuf,
    /// Noisy pictures to plan on (each arm).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub runs: u32,
    /// The first run's seed; run i uses SEED + i.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also plan every picture with Ds grown by this many metres, to
    /// compare with no margin.
    #[arg(long, value_name = "M")]
    pub margin_m: Option<f64>,
    /// Also plan every picture with each target's robust margin (as the
    /// daemon gives a steady radar track; docs/PROBLEM.md), to compare
    /// with no margin.
    #[arg(long)]
    pub robust: bool,
    /// Draw the closest approaches' histogram as SVG.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// The planner.
    #[arg(long, value_enum, default_value_t = Method::Pmp)]
    pub method: Method,
}

/// Runs `pontus sensitivity` and returns its report.
pub fn run(args: &SensitivityArgs) -> Result<String, String> {
    let method = args.method;
    if !method.steers() {
        return Err(format!("--method must be a planner that steers, found {}", method.as_str()));
    }
    let margins: Vec<f64> = match args.margin_m {
        None => vec![0.0],
        Some(m) if m.is_finite() && (0.0..=10_000.0).contains(&m) => vec![0.0, m],
        Some(m) => return Err(format!("--margin-m must lie in [0, 10000] metres, found {m}")),
    };
    let s = crate::scenario::Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let problem = Problem::from_scenario(&s);
    let make = || crate::plan::planner(method, Default::default(), Default::default());
    let exact = make().plan(&problem);
    let exact_closest = exact.passings.iter().map(|p| p.min_distance).fold(f64::INFINITY, f64::min);
    let noise = TrackerNoise::imo(args.seed);
    let mut arms = Vec::new();
    for m in margins {
        arms.push(sample(&problem, &make, noise, args.runs as usize, m)?);
    }
    if args.robust {
        arms.push(sample_as(&problem, &make, noise, args.runs as usize, Planning::Robust)?);
    }
    let mut report = format!(
        "tracker errors at MSC.192(79) 5.25.4.7.1 (95 %: bearing 2 deg, range 50 m or 1 %, course 5 deg, speed 0.5 kn or 1 %), seeds {}..{}\n",
        args.seed,
        args.seed.wrapping_add(u64::from(args.runs) - 1)
    );
    report += &table(&s.name, problem.safe_distance, (exact_closest, exact.path_loss), &arms);
    if let Some(path) = &args.svg {
        let series: Vec<(String, Vec<f64>)> = arms
            .iter()
            .map(|a| {
                let label =
                    if a.robust { "robust margin".to_string() } else { format!("margin {:.0} m", a.margin) };
                (label, a.runs.iter().map(|r| r.closest).collect())
            })
            .collect();
        let refs: Vec<(&str, &[f64])> = series.iter().map(|(l, v)| (l.as_str(), v.as_slice())).collect();
        let title = format!("{}: closest approach over {} noisy pictures", s.name, args.runs);
        let picture = crate::plot::histogram(
            &title,
            "closest approach to any true target (m)",
            &refs,
            problem.safe_distance,
        );
        std::fs::write(path, picture).map_err(|e| format!("writing {}: {e}", path.display()))?;
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Vec2;
    use crate::model::Target;
    use crate::sim::tracker::ArpaAccuracy;

    #[test]
    fn quantiles_by_nearest_rank() {
        let xs = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(quantile(&xs, 0.0), 1.0);
        assert_eq!(quantile(&xs, 0.5), 3.0);
        assert_eq!(quantile(&xs, 0.95), 5.0);
        assert_eq!(quantile(&xs, 0.2), 1.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    fn crossing() -> Problem {
        // A target crossing from starboard to meet own ship in 15 min.
        let v = 6.0;
        let meet = Vec2::new(0.0, 10.0 * 900.0);
        let tg = Target::new(
            1,
            meet - Vec2::velocity(v, 1.5 * std::f64::consts::PI) * 900.0,
            v,
            1.5 * std::f64::consts::PI,
        );
        Problem::north_at_10(vec![tg], 1852.0)
    }

    #[test]
    fn without_errors_every_run_is_the_exact_plan() {
        let p = crossing();
        let make = || crate::plan::planner(Method::Pmp, Default::default(), Default::default());
        let exact = make().plan(&p);
        let none = ArpaAccuracy {
            bearing: 0.0,
            range: 0.0,
            range_fraction: 0.0,
            course: 0.0,
            speed: 0.0,
            speed_fraction: 0.0,
        };
        let noise = TrackerNoise { seed: 3, accuracy: none };
        let arm = sample(&p, &make, noise, 2, 0.0).expect("samples");
        // (The picture is rebuilt from range and bearing: equal to the
        // truth within rounding, so the plan to within centimetres.)
        for r in &arm.runs {
            assert!((r.closest - exact.passings[0].min_distance).abs() < 0.05, "{r:?} against {exact:?}");
            assert!((r.path_loss - exact.path_loss).abs() < 0.05);
        }
        assert_eq!(arm.summary(1852.0).inside, 0.0);
    }

    /// Each target's margin is the formula's for a steady radar track at
    /// its range, speed and TCPA in the picture; past its CPA only the
    /// position error is left.
    #[test]
    fn the_robust_arm_gives_each_target_its_own_margin() {
        use crate::plan::robust::{self, Source, Track};
        let mut p = crossing();
        let behind = Target::new(2, Vec2::new(0.0, -3000.0), 5.0, std::f64::consts::PI);
        p.targets.push(behind);
        let m = robust_margins(&p);
        let range = p.targets[0].pos.norm();
        let ahead =
            Track { source: Source::Radar, age: 600.0, report_age: 0.0, range, speed: 6.0, tcpa: 900.0 };
        assert!((m[0] - robust::margin(&ahead)).abs() < 1e-6, "{m:?}");
        let past = Track { range: 3000.0, speed: 5.0, tcpa: 0.0, ..ahead };
        assert!((m[1] - robust::margin(&past)).abs() < 1e-6, "{m:?}");
        assert!(m[0] > m[1]);
    }

    #[test]
    fn a_margin_grows_ds_and_the_domain_and_needs_a_circle() {
        let p = crossing();
        let q = noisy_problem(&p, &TrackerNoise::imo(1), 150.0).expect("a circle grows");
        assert_eq!(q.safe_distance, 1852.0 + 150.0);
        assert_eq!(q.shape, Shape::Circle { radius: 2002.0 });
        assert_ne!(q.targets, p.targets);
        let hexagon = Problem { shape: Shape::Hexagon { along: 2000.0, across: 1000.0, ahead: 0.0 }, ..p };
        assert!(noisy_problem(&hexagon, &TrackerNoise::imo(1), 150.0).is_err());
        assert!(noisy_problem(&hexagon, &TrackerNoise::imo(1), 0.0).is_ok());
    }
}
