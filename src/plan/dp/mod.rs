//! The Bellman dynamic-programming planner `dp` (the paper's comparison
//! method, Figure 6), on the problem of PROBLEM.md.
//!
//! Three steps, each in its own file:
//!
//! - [`turn`]: what the ship can turn, from the Nomoto model at full rudder;
//! - [`lattice`]: the lattice in space and time and Bellman's recursion on
//!   it, coarse first and then refined in a corridor around the best path
//!   (iterative dynamic programming), the path loss as the criterion;
//! - [`fly`]: the lattice path flown as bang-bang turns through the model.
//!
//! This file is the driver: the speed-change branch of the paper's
//! algorithm (slower only when no course alteration at V0 keeps every
//! distance), PROBLEM.md's best effort when nothing is feasible (the
//! shortfall that no plan avoids is found first and allowed only to the
//! targets that suffer it, the others keep their Dreq; path loss second),
//! and a retry with a wider buffer when the flown path cuts a corner closer
//! than the lattice's edges. Every figure of the plan is measured by
//! [`crate::plan::finish`] on the flown rows, never taken from the lattice.
//! Knows no files, no clock (the caller times it).

pub mod fly;
pub mod lattice;
pub mod report;
pub mod turn;

use super::diagnostics::Diagnostics;
use super::flown::FEASIBILITY_TOLERANCE;
use super::{Deadline, Method, Plan, Planner, Problem, ROW_STEP_S, finish};
use crate::model::RudderArc;
use crate::units::NauticalMiles;
use lattice::{Limits, Path, Setup, Stats};
use report::{PathReport, Report, Rounded, SearchReport, Unavoidable};
use turn::TurnTable;

/// The lattice's resolution and the driver's choices. Read from a
/// configuration's `[dp]` table, the keys left out take the defaults.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Stage length along the original course, metres (at least
    /// `min_stage_s` of travel at V0).
    pub stage_m: f64,
    /// The shortest stage in seconds at V0: every corner must fit within
    /// half a stage on either side, so short stages forbid the large turns
    /// a real ship makes at once (see BENCHMARKS.md, refinement study).
    pub min_stage_s: f64,
    /// Node spacing across it on the coarse lattice, metres.
    pub lateral_m: f64,
    /// Refinements in a corridor around the best path.
    pub refinements: usize,
    /// Each refinement divides the node spacing by this.
    pub refine_factor: usize,
    /// Half-width of the corridor, in the previous lattice's node spacings.
    pub corridor: f64,
    /// Largest heading off the original course on any edge, degrees.
    pub max_heading_deg: f64,
    /// Largest cross-track offset of a node, metres.
    pub half_width_m: f64,
    /// Farthest stage along the original course, metres.
    pub max_along_m: f64,
    /// Extra distance the lattice keeps from every domain, metres.
    pub buffer_m: f64,
    /// Speeds tried, as fractions of V0, when no plan at V0 is feasible.
    pub speed_fractions: Vec<f64>,
    /// Pull the lattice path straight where single legs stay clear.
    pub shortcut: bool,
    /// Retries with a wider buffer when the flown path comes closer than
    /// the lattice's.
    pub retries: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            stage_m: NauticalMiles(0.2).metres(),
            min_stage_s: 36.0,
            lateral_m: NauticalMiles(0.05).metres(),
            refinements: 3,
            refine_factor: 3,
            corridor: 1.5,
            max_heading_deg: 70.0,
            half_width_m: NauticalMiles(4.0).metres(),
            max_along_m: NauticalMiles(30.0).metres(),
            buffer_m: 2.0,
            speed_fractions: vec![0.75, 0.5, 0.25],
            retries: 3,
            shortcut: true,
        }
    }
}

/// The planner. It keeps the turn table of the last ship it planned for.
#[derive(Debug, Clone, Default)]
pub struct Dp {
    pub config: Settings,
    table: Option<TurnTable>,
}

impl Dp {
    pub fn new(config: Settings) -> Dp {
        Dp { config, table: None }
    }
}

/// One searched and flown candidate.
struct Candidate {
    plan: Plan,
    path: Path,
}

/// How a plan ranks among candidates: its largest shortfall below any
/// target's requirement (0 within the tolerance `tol`), then path loss.
fn rank(plan: &Plan, tol: f64) -> (f64, f64) {
    let s = (-plan.smallest_margin()).max(0.0);
    (if s <= tol { 0.0 } else { s }, plan.path_loss)
}

/// Slack on an allowed shortfall, metres: shortfalls within half a metre of
/// the least unavoidable one count as equal, so path loss decides between
/// them (on j = 34 this half metre buys 13 % of path loss; BENCHMARKS.md).
const ALLOW_SLACK: f64 = 0.5;

/// The requirements of a search: every target kept `buffer` metres outside
/// its required distance, except those allowed a shortfall (`allow`, metres,
/// the shortfall they cannot escape), which must fall no further short.
fn limits_for(setup: &Setup, buffer: f64, allow: &[(f64, f64)]) -> Limits {
    let mut lim = setup.limits(buffer);
    let nominal = setup.problem.shape.nominal_radius();
    for (j, &(a, until)) in allow.iter().enumerate() {
        if a > 0.0 {
            lim.relaxed[j] = setup.problem.required(j) - (a + ALLOW_SLACK) / nominal;
            lim.until[j] = until;
        }
    }
    lim
}

impl Dp {
    /// The coarse search and its refinements under `lim`.
    fn search(&self, setup: &Setup, lim: &Limits, stats: &mut Stats) -> Option<Path> {
        let c = &self.config;
        let stages = (c.max_along_m / setup.ds).ceil().max(2.0) as usize;
        let grid = setup.uniform_grid(c.lateral_m, stages);
        let mut path = setup.solve(&grid, lim, stats)?;
        let mut dy = c.lateral_m;
        for _ in 0..c.refinements {
            let g = setup.corridor(&path, dy, c.refine_factor, c.corridor, 3);
            if let Some(p) = setup.solve(&g, lim, stats)
                && (p.shortfall, p.cost) <= (path.shortfall, path.cost)
            {
                path = p;
            }
            dy /= c.refine_factor.max(1) as f64;
        }
        if c.shortcut
            && let Some(p) = setup.shortcut(&path, lim)
        {
            path = p;
        }
        Some(path)
    }

    /// Searches, flies the path, and widens the buffer while the flown path
    /// comes closer to a domain than the lattice allowed (its rounded
    /// corners cut inside the lattice's edges).
    fn search_and_fly(
        &self,
        setup: &Setup,
        allow: &[(f64, f64)],
        soft: bool,
        stats: &mut Stats,
        diag: &Report,
    ) -> Option<Candidate> {
        let problem = setup.problem;
        let tol = FEASIBILITY_TOLERANCE * problem.safe_distance;
        let mut buffer = self.config.buffer_m;
        let mut best: Option<Candidate> = None;
        for attempt in 0..=self.config.retries {
            let mut lim = limits_for(setup, buffer, allow);
            if soft {
                lim.soft = vec![true; problem.targets.len()];
            }
            let Some(path) = self.search(setup, &lim, stats) else { break };
            let (rows, _) = fly::schedule(setup, &path);
            let arcs: Vec<RudderArc> =
                rows.iter().map(|&d| RudderArc { duration: ROW_STEP_S, rudder: d }).collect();
            let mut d = diag.clone();
            d.path = Some(PathReport {
                lattice_path_loss_m: Rounded(path.cost),
                lattice_shortfall_m: Rounded(path.shortfall),
                buffer_m: Rounded(buffer),
                attempts: attempt + 1,
            });
            let plan = finish(problem, Method::Dp, setup.speed, &arcs, Diagnostics::Dp(Box::new(d)));
            // How much closer the flown path comes than the lattice allowed.
            let allowed_short = if soft { path.shortfall } else { 0.0 };
            let excess = plan
                .passings
                .iter()
                .zip(allow)
                .map(|(p, a)| -p.margin - a.0.max(allowed_short) - tol)
                .fold(f64::NEG_INFINITY, f64::max);
            let cand = Candidate { plan, path };
            if best.as_ref().is_none_or(|b| rank(&cand.plan, tol) < rank(&b.plan, tol)) {
                best = Some(cand);
            }
            if excess <= 0.0 {
                break;
            }
            // Widen the buffer by what the flown path lost, and a little more.
            buffer += excess + tol + 2.0;
        }
        best
    }

    fn table_for(&mut self, problem: &Problem) -> TurnTable {
        match &self.table {
            Some(t) if t.ship() == &problem.ship => t.clone(),
            _ => {
                let t = TurnTable::new(&problem.ship);
                self.table = Some(t.clone());
                t
            }
        }
    }
}

impl Planner for Dp {
    fn method(&self) -> Method {
        Method::Dp
    }

    fn plan(&mut self, problem: &Problem) -> Plan {
        self.plan_by(problem, Deadline::NONE)
    }
}

impl Dp {
    /// [`Planner::plan`], the lattice's recursion polling `deadline` once a
    /// stage: once it passes, no further path is searched, and the plan is
    /// the best found so far (the course held where none was), marked
    /// `cut_short_by_deadline`. The maximum-principle planner's lattice
    /// seed asks it so; the daemon's `dp` still plans to the end.
    pub fn plan_by(&mut self, problem: &Problem, deadline: Deadline<'_>) -> Plan {
        let mut plan = self.plan_searched(problem, deadline);
        if deadline.passed()
            && let Diagnostics::Dp(report) = &mut plan.diagnostics
        {
            report.cut_short_by_deadline = Some(true);
        }
        plan
    }

    fn plan_searched(&mut self, problem: &Problem, deadline: Deadline<'_>) -> Plan {
        let mut c = self.config.clone();
        c.stage_m = c.stage_m.max(c.min_stage_s * problem.speed);
        let table = self.table_for(problem);
        let diag = Report::of(&c);
        // No target threatens: the course held is the plan, or, for a ship
        // not steady on psi0 (the daemon replans mid-manoeuvre), the turn
        // straight back to it: holding another heading would never return.
        let back: Vec<RudderArc> = fly::back_to_course(&table, problem)
            .into_iter()
            .map(|d| RudderArc { duration: ROW_STEP_S, rudder: d })
            .collect();
        let held = if back.is_empty() { "the course held" } else { "back to the course at once" };
        let hold = |reason: String| {
            finish(
                problem,
                Method::Dp,
                problem.speed,
                &back,
                Diagnostics::Dp(Box::new(diag.clone().with_reason(reason))),
            )
        };
        let reason = if back.is_empty() {
            "no target threatens".to_string()
        } else {
            format!("no target threatens: {held}")
        };
        let threatened = hold(reason);
        if threatened.feasible {
            return threatened;
        }
        // A lattice needs way on the ship: without it, the course held.
        if !(problem.speed.is_finite() && problem.speed > 0.01) {
            return hold(format!("own ship has no way on: {held}"));
        }
        let max_heading = c.max_heading_deg.clamp(1.0, 89.0).to_radians();
        let mut stats = Stats::default();
        let tol = FEASIBILITY_TOLERANCE * problem.safe_distance;
        // Each speed with the shortfall its first stage cannot avoid.
        let fractions: Vec<f64> = std::iter::once(1.0)
            .chain(c.speed_fractions.iter().copied().filter(|f| *f > 0.0 && *f < 1.0))
            .collect();
        let mut options: Vec<(f64, Vec<(f64, f64)>)> = fractions
            .iter()
            .map(|&f| {
                let s =
                    Setup::new(problem, &table, f * problem.speed, c.stage_m, max_heading, c.half_width_m);
                let un = s.unavoidable(&s.limits(0.0), c.lateral_m);
                (f, un)
            })
            .collect();
        let worst = |u: &[(f64, f64)]| u.iter().map(|x| x.0).fold(0.0, f64::max);
        // The least shortfall any speed must suffer; the speeds that stay
        // within the tolerance of it are tried fastest first (the paper
        // slows down only when it must). Shortfalls closer than the
        // tolerance count as equal, so path loss decides between them.
        let least = options.iter().map(|o| worst(&o.1)).fold(f64::INFINITY, f64::min);
        options.retain(|o| worst(&o.1) <= least.max(0.0) + tol);
        options.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best: Option<Candidate> = None;
        let mut tried = Vec::new();
        for (f, un) in &options {
            if deadline.passed() {
                break;
            }
            let mut setup =
                Setup::new(problem, &table, f * problem.speed, c.stage_m, max_heading, c.half_width_m);
            setup.deadline = deadline;
            // Allow each target exactly the shortfall it cannot escape.
            let allow: Vec<(f64, f64)> = un
                .iter()
                .map(|&(u, until)| if u > tol { (u, until) } else { (0.0, f64::NEG_INFINITY) })
                .collect();
            let mut d = diag.clone();
            d.speed_fraction = Some(*f);
            d.max_turn_deg = Some(Rounded(setup.max_turn.to_degrees()));
            d.unavoidable_shortfall_m = problem
                .targets
                .iter()
                .zip(&allow)
                .filter(|(_, u)| u.0 > 0.0)
                .map(|(t, u)| {
                    let until_s = u.1.is_finite().then_some(Rounded(u.1));
                    (t.id.to_string(), Unavoidable { metres: Rounded(u.0), until_s })
                })
                .collect();
            tried.push(*f);
            let Some(cand) = self.search_and_fly(&setup, &allow, false, &mut stats, &d) else { continue };
            // Done at once when a course alteration alone does it, or when
            // nothing can be feasible (best effort, fastest first). When the
            // ship must slow down, every slower speed that may be feasible
            // is tried: a slower plan can lose less (the target passes sooner).
            let good = rank(&cand.plan, tol).0 <= least + tol;
            let done = good && (*f == 1.0 || least > tol);
            if best.as_ref().is_none_or(|b| rank(&cand.plan, tol) < rank(&b.plan, tol)) {
                best = Some(cand);
            }
            if done {
                break;
            }
        }
        if best.is_none() && !deadline.passed() {
            // Boxed in beyond the first stage: every target soft, the
            // largest shortfall first, path loss second.
            let mut setup =
                Setup::new(problem, &table, problem.speed, c.stage_m, max_heading, c.half_width_m);
            setup.deadline = deadline;
            let mut d = diag.clone().with_reason("no plan keeps every distance: largest shortfall minimised");
            d.speed_fraction = Some(1.0);
            let allow = vec![(0.0, f64::NEG_INFINITY); problem.targets.len()];
            best = self.search_and_fly(&setup, &allow, true, &mut stats, &d);
            // Then only the targets that fell short may, by no more than the
            // largest shortfall; all others keep their Dreq.
            if let Some(b) = &best {
                let worst = (-b.plan.smallest_margin()).max(0.0);
                let allow: Vec<(f64, f64)> = b
                    .plan
                    .passings
                    .iter()
                    .map(|p| if p.margin < -tol { (worst, f64::INFINITY) } else { (0.0, f64::NEG_INFINITY) })
                    .collect();
                if let Some(hard) = self.search_and_fly(&setup, &allow, false, &mut stats, &d)
                    && rank(&hard.plan, tol).0 <= rank(&b.plan, tol).0 + tol
                    && hard.plan.passings.iter().zip(&allow).all(|(p, a)| a.0 > 0.0 || p.margin >= -tol)
                {
                    best = Some(hard);
                }
            }
        }
        let search = SearchReport::new(&stats, tried);
        match best {
            Some(mut b) => {
                if let Diagnostics::Dp(d) = &mut b.plan.diagnostics {
                    d.search = Some(search);
                    d.lattice_nodes = Some(b.path.nodes.len());
                }
                b.plan
            }
            None => {
                let mut plan = hold(format!("the lattice found no path: {held}"));
                if let Diagnostics::Dp(d) = &mut plan.diagnostics {
                    d.search = Some(search);
                }
                plan
            }
        }
    }
}
