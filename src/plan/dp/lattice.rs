//! The Bellman lattice: stages along the original course, nodes across it.
//!
//! Coordinates here are the *lattice frame*: `north` is the along-track
//! distance from own ship's start on the original course psi0, `east` the
//! cross-track offset to starboard (a rotation of the local plane, so the
//! domains keep their shape with the target's course taken relative to
//! psi0). Stage i lies at along-track `i * ds`; node k of a stage at offset
//! `k * dy`. A state is (stage, node, incoming slope m): the last edge came
//! from node k - m of the previous stage, so the state knows the heading the
//! ship arrives with, and a transition to slope m' is allowed only if the
//! ship can turn from one to the other within half a stage on either side
//! of the node (the reachable heading change of [`super::turn`], from the
//! Nomoto model at full rudder). The first edge leaves the start with the
//! ship's real turn: full rudder at once, aimed so the straight leg after
//! the turn runs through the node.
//!
//! Time is path length over the planning speed. Since a node's time depends
//! on the path that reached it, the recursion runs forward on the cost to
//! come (path loss is the time spent, so the cheapest label is also the
//! earliest): every label carries its exact time, every edge is tested
//! against every near target's domain at those times (the exact closest
//! approach of a straight relative motion, [`crate::model::Oriented`]),
//! and so is the chord across every rounded corner. The optimal path is
//! then read backward from the best terminal state: on psi0 (and on the
//! track in return-to-route) with the straight continuation at V0 clear of
//! every domain forever. Knows nothing of rudder schedules or plan files.

use super::turn::{Corner, SHAPE_POINTS, TurnTable};
use crate::geo::{Vec2, cpa};
use crate::model::{Oriented, Shape, closest_on_segment};
use crate::plan::Problem;
use crate::plan::TerminalMode;

/// Where along its last edge (as a fraction of a stage before the terminal
/// node) a plan at a reduced speed may end, earliest first.
const TERMINAL_BACKS: [f64; 5] = [0.5, 0.375, 0.25, 0.125, 0.0];
/// Gauge slack for a target that starts exactly at its required distance.
const EPS: f64 = 1e-9;
/// Shortfalls are compared in steps of this many metres, so that among
/// plans with the same shortfall the path loss decides.
const SHORTFALL_STEP: f64 = 0.1;

/// A target seen from the lattice frame.
#[derive(Debug, Clone, Copy)]
struct Tgt {
    p0: Vec2,
    v: Vec2,
    shape: Oriented,
    /// Radius for a circle domain (the fast path), 0 otherwise.
    circle: f64,
    /// Metres per unit of gauge, for shortfalls.
    nominal: f64,
    /// Distance from the target beyond which the gauge is surely above the
    /// largest requirement of a run (the domain's reach, scaled), and its square.
    reach: f64,
    reach2: f64,
}

/// What one run demands of each target: the gauge to keep (required
/// distance, buffer and any relaxation), and whether falling short is
/// allowed at a price (soft) or forbidden (hard).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub rho: Vec<f64>,
    pub soft: Vec<bool>,
    /// A relaxed gauge allowed on edges that start before `until` (the
    /// escape from a target that no plan keeps at its distance).
    pub relaxed: Vec<f64>,
    pub until: Vec<f64>,
}

impl Limits {
    fn at(&self, j: usize, t: f64) -> f64 {
        if t < self.until[j] { self.relaxed[j] } else { self.rho[j] }
    }

    /// Target `j` (domain size `nominal`, m) met at gauge `g` on an edge
    /// starting at `t`: None if it is hard and its gauge is not kept, else
    /// the shortfall in metres (0 when kept).
    #[inline]
    fn shortfall(&self, j: usize, t: f64, g: f64, nominal: f64) -> Option<f64> {
        let rho = self.at(j, t);
        if g < rho - EPS { self.soft[j].then_some((rho - g) * nominal) } else { Some(0.0) }
    }
}

/// The fixed part of a plan: the problem in the lattice frame at one
/// planning speed.
pub struct Setup<'a> {
    pub problem: &'a Problem,
    pub table: &'a TurnTable,
    /// Speed held during the plan, m/s.
    pub speed: f64,
    /// V0, m/s: path loss is measured against it and the ship resumes it.
    pub v0: f64,
    /// Stage length ds, metres.
    pub ds: f64,
    /// Largest heading off psi0 on any edge, radians.
    pub max_heading: f64,
    /// Largest cross-track offset of a node, metres.
    pub half_width: f64,
    /// Heading change reachable at an interior node, radians.
    pub max_turn: f64,
    targets: Vec<Tgt>,
    bounding: f64,
    /// The caller's deadline, polled once a stage of the recursion: once it
    /// passes, [`Setup::solve`] finds no path.
    pub deadline: crate::plan::Deadline<'a>,
}

/// The node and slope ranges of one stage of a grid (slope ignored at stage
/// 1, whose only edge comes from the start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub k_lo: i32,
    pub k_hi: i32,
    pub m_lo: i32,
    pub m_hi: i32,
}

/// A lattice: stage spacing `ds` (from the setup), node spacing `dy`, and
/// for stage i the ranges `stages[i - 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub dy: f64,
    pub stages: Vec<Range>,
}

/// A node of a path, in the lattice frame, with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    pub pos: Vec2,
    pub t: f64,
}

/// The best lattice path of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Nodes from the start (stage 0) to the terminal node.
    pub nodes: Vec<Node>,
    /// Heading of the first edge relative to psi0 (after the first turn).
    pub first_heading: f64,
    /// Path loss of the lattice path, metres.
    pub cost: f64,
    /// Largest shortfall below a soft target's requirement, metres.
    pub shortfall: f64,
    /// Index in `nodes` of the last node where the heading changes: from
    /// it on the path runs straight on psi0.
    pub last_corner: usize,
}

/// Counters of one run, for the plan's diagnostics and the benches.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    pub stages: usize,
    pub states: usize,
    pub transitions: usize,
    pub edge_tests: usize,
}

/// A straight edge, or the first edge: the turn from the start then a
/// straight leg, as timed points.
struct FirstEdge {
    heading: f64,
    /// Straight run after the turn to the node, metres.
    rest: f64,
    /// Points with their times, start first, the node last.
    points: [(Vec2, f64); SHAPE_POINTS + 1],
}

/// One stage's labels, indexed by (node, slope). Stage 1 (`first`) has one
/// label a node: its only edge comes from the start, its slope is its node.
struct Stage {
    s: f64,
    range: Range,
    first: bool,
    nm: usize,
    cost: Vec<f64>,
    short: Vec<f64>,
    pred: Vec<i32>,
}

impl Stage {
    fn new(s: f64, range: Range, first: bool) -> Stage {
        let nk = (range.k_hi - range.k_lo + 1).max(0) as usize;
        let nm = if first { 1 } else { (range.m_hi - range.m_lo + 1).max(0) as usize };
        let n = nk * nm;
        // An unset label is worse than any: infinite shortfall and cost.
        let inf = vec![f64::INFINITY; n];
        Stage { s, range, first, nm, cost: inf.clone(), short: inf, pred: vec![0; n] }
    }
    fn index(&self, k: i32, m: i32) -> Option<usize> {
        let r = &self.range;
        if k < r.k_lo || k > r.k_hi {
            return None;
        }
        let mi = if self.first { 0 } else { m - r.m_lo };
        if mi < 0 || mi as usize >= self.nm {
            return None;
        }
        Some((k - r.k_lo) as usize * self.nm + mi as usize)
    }
    fn slope_of(&self, idx: usize) -> i32 {
        if self.first { self.k_of(idx) } else { self.range.m_lo + (idx % self.nm) as i32 }
    }
    fn k_of(&self, idx: usize) -> i32 {
        self.range.k_lo + (idx / self.nm) as i32
    }
}

/// The slopes of a grid with what every edge and corner between two of
/// them needs, computed once per run.
struct Slopes {
    m_min: i32,
    n: usize,
    heading: Vec<f64>,
    unit: Vec<Vec2>,
    len: Vec<f64>,
    /// Corner from slope a to slope b at `a * n + b`: None if the ship
    /// cannot turn it within the stage, filled on first use.
    corner: Vec<Option<Option<Corner>>>,
}

impl Slopes {
    fn new(grid: &Grid, ds: f64) -> Slopes {
        let m_min = grid.stages.iter().map(|r| r.m_lo).min().unwrap_or(0).min(0);
        let m_max = grid.stages.iter().map(|r| r.m_hi).max().unwrap_or(0).max(0);
        let n = (m_max - m_min + 1) as usize;
        let heading: Vec<f64> = (0..n).map(|i| ((m_min + i as i32) as f64 * grid.dy).atan2(ds)).collect();
        Slopes {
            m_min,
            n,
            unit: heading.iter().map(|&h| Vec2::from_heading(h)).collect(),
            len: (0..n).map(|i| ds.hypot((m_min + i as i32) as f64 * grid.dy)).collect(),
            heading,
            corner: vec![None; n * n],
        }
    }
    fn at(&self, m: i32) -> usize {
        (m - self.m_min) as usize
    }
    fn corner(&mut self, table: &TurnTable, max_turn: f64, a: usize, b: usize) -> Option<Corner> {
        let slot = &mut self.corner[a * self.n + b];
        if let Some(c) = slot {
            return *c;
        }
        let turn = self.heading[b] - self.heading[a];
        let c = if turn.abs() > max_turn { None } else { table.corner(turn) };
        *slot = Some(c);
        c
    }
}

/// Lexicographic order of labels: shortfall first, path loss second.
fn better(short: f64, cost: f64, than_short: f64, than_cost: f64) -> bool {
    short < than_short || (short == than_short && cost < than_cost)
}

/// States expanded between two polls of the caller's deadline within a
/// stage: among a hundred targets a stage expands thousands of states in
/// tens of milliseconds, and a poll every 64 keeps them well under a
/// millisecond apart for next to nothing.
const DEADLINE_STATES: usize = 64;

fn quantise(shortfall: f64) -> f64 {
    if shortfall <= 0.0 { 0.0 } else { (shortfall / SHORTFALL_STEP).ceil() * SHORTFALL_STEP }
}

impl<'a> Setup<'a> {
    pub fn new(
        problem: &'a Problem,
        table: &'a TurnTable,
        speed: f64,
        ds: f64,
        max_heading: f64,
        half_width: f64,
    ) -> Setup<'a> {
        let psi0 = problem.course;
        let u0 = problem.course_dir();
        let n0 = Vec2::new(psi0.cos(), -psi0.sin());
        let to_lattice = |w: Vec2| Vec2::new(w.dot(n0), w.dot(u0));
        let domain = problem.shape;
        let circle = if let Shape::Circle { radius } = domain { radius } else { 0.0 };
        let targets = problem
            .targets
            .iter()
            .map(|t| Tgt {
                p0: to_lattice(t.pos - problem.start.pos),
                v: to_lattice(t.vel),
                shape: domain.oriented(t.course - psi0),
                circle,
                nominal: domain.nominal_radius(),
                reach: 0.0,
                reach2: 0.0,
            })
            .collect();
        // The turn limit of an interior node: the corner must start and end
        // within half a stage of it (unit-speed distances are seconds).
        let half_s = 0.5 * ds / speed;
        let max_turn = table.max_change(half_s, half_s);
        Setup {
            problem,
            table,
            speed,
            v0: problem.speed,
            ds,
            max_heading,
            half_width,
            max_turn,
            targets,
            bounding: domain.bounding_radius(),
            deadline: crate::plan::Deadline::NONE,
        }
    }

    /// A lattice position in the local plane.
    pub fn to_world(&self, p: Vec2) -> Vec2 {
        let psi0 = self.problem.course;
        let u0 = self.problem.course_dir();
        let n0 = Vec2::new(psi0.cos(), -psi0.sin());
        self.problem.start.pos + u0 * p.north + n0 * p.east
    }

    /// The hard requirements of the problem plus `buffer` metres, as far as
    /// each target's distance at the start leaves room for it (a target at
    /// or inside its required distance gets none: it must only come no
    /// closer).
    pub fn limits(&self, buffer: f64) -> Limits {
        let n = self.targets.len();
        let rho = (0..n)
            .map(|j| {
                let t = &self.targets[j];
                let req = self.problem.required(j);
                let room = (t.shape.gauge(-t.p0) - req).max(0.0);
                req + (buffer / t.nominal).min(room)
            })
            .collect();
        Limits { rho, soft: vec![false; n], relaxed: vec![0.0; n], until: vec![f64::NEG_INFINITY; n] }
    }

    fn with_reach(&self, lim: &Limits) -> Vec<Tgt> {
        let mut t = self.targets.clone();
        for (j, tg) in t.iter_mut().enumerate() {
            tg.reach = self.bounding * lim.rho[j].max(1.0) + 1.0;
            tg.reach2 = tg.reach * tg.reach;
        }
        t
    }

    /// The coarse grid: every node within the half-width, every slope within
    /// the largest heading, `stages` stages.
    pub fn uniform_grid(&self, dy: f64, stages: usize) -> Grid {
        let kmax = (self.half_width / dy).floor() as i32;
        let mmax = ((self.max_heading.tan() * self.ds / dy).floor() as i32).max(1);
        let r = Range { k_lo: -kmax, k_hi: kmax, m_lo: -mmax, m_hi: mmax };
        Grid { dy, stages: vec![r; stages] }
    }

    /// A finer grid in a corridor around `path`: node spacing `dy / factor`,
    /// nodes within `width` coarse steps of the path and slopes within one
    /// coarse slope step of the path's, plus `extra` stages past its end.
    pub fn corridor(&self, path: &Path, dy: f64, factor: usize, width: f64, extra: usize) -> Grid {
        let f = factor.max(1) as f64;
        let fine = dy / f;
        let kmax = (self.half_width / fine).floor() as i32;
        let mmax = ((self.max_heading.tan() * self.ds / fine).floor() as i32).max(1);
        let w = (width * f).ceil() as i32;
        let sw = f.ceil() as i32;
        let last = path.nodes.len() - 1;
        let stages = (1..=last + extra)
            .map(|i| {
                let y = path.nodes[i.min(last)].pos.east;
                let slope = if i <= last { (y - path.nodes[i - 1].pos.east) / fine } else { 0.0 };
                let kc = (y / fine).round() as i32;
                let mc = slope.round() as i32;
                Range {
                    k_lo: (kc - w).max(-kmax),
                    k_hi: (kc + w).min(kmax),
                    m_lo: (mc - sw).max(-mmax),
                    m_hi: (mc + sw).min(mmax),
                }
            })
            .collect();
        Grid { dy: fine, stages }
    }

    /// The shortfall of a straight relative motion against the targets in
    /// `list`: None if a hard target's domain is entered, else the largest
    /// soft shortfall in metres (0 when clear).
    fn segment(
        &self,
        tg: &[Tgt],
        lim: &Limits,
        list: &[u32],
        from: (Vec2, f64),
        to: (Vec2, f64),
    ) -> Option<f64> {
        let ((a, ta), (b, tb)) = (from, to);
        let mut worst = 0.0f64;
        for &j in list {
            let j = j as usize;
            let t = &tg[j];
            let r0 = a - (t.p0 + t.v * ta);
            let r1 = b - (t.p0 + t.v * tb);
            let c = closest_on_segment(0.0, r0, 1.0, r1);
            let d2 = c.rel.norm2();
            if d2 > t.reach2 {
                continue;
            }
            let g = if t.circle > 0.0 { d2.sqrt() / t.circle } else { t.shape.min_on_segment(r0, r1).1 };
            worst = worst.max(lim.shortfall(j, ta, g, t.nominal)?);
        }
        Some(worst)
    }

    /// Like [`Setup::segment`] for the straight continuation: from `a` at
    /// `ta` on psi0 at V0 forever, against every target.
    fn ray(&self, tg: &[Tgt], lim: &Limits, a: Vec2, ta: f64) -> Option<f64> {
        let own_v = Vec2::new(0.0, self.v0);
        let mut worst = 0.0f64;
        for (j, t) in tg.iter().enumerate() {
            let r0 = a - (t.p0 + t.v * ta);
            let rv = own_v - t.v;
            let g = if t.circle > 0.0 {
                // The closest approach from now on of a straight relative motion.
                let c = cpa(-r0, -rv);
                if c.tcpa > 0.0 { c.distance } else { r0.norm() }
            } else {
                if r0.norm() > t.reach && rv.dot(r0) >= 0.0 {
                    continue;
                }
                t.shape.min_on_ray(r0, rv).1
            };
            let g = if t.circle > 0.0 { g / t.circle } else { g };
            worst = worst.max(lim.shortfall(j, ta, g, t.nominal)?);
        }
        Some(worst)
    }

    /// The first edge to a node of stage 1: full rudder at once, the turn
    /// aimed so its straight leg runs through the node, which the turn must
    /// have ended before (the straight run left bounds the next corner).
    fn first_edge(&self, node: Vec2) -> Option<FirstEdge> {
        let v = self.speed;
        // The exit line misses the node by this signed distance for a turn c.
        let miss = |c: f64| -> Option<f64> {
            let e = self.table.lookup(c)?;
            let q = e.turn.disp * v;
            Some((node - q).cross(Vec2::from_heading(c)))
        };
        let straight = node.east.abs() < 1e-9;
        let c = if straight {
            0.0
        } else {
            // The miss is positive for c = 0 when the node lies to starboard;
            // bisect between no turn and the largest heading allowed.
            let hi = self.max_heading.min(self.table.max_tabled()) * node.east.signum();
            let (m0, m1) = (miss(0.0)?, miss(hi)?);
            if m0.signum() == m1.signum() {
                return None;
            }
            let (mut a, mut b) = (0.0, hi);
            for _ in 0..50 {
                let mid = 0.5 * (a + b);
                if miss(mid)?.signum() == m0.signum() {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            0.5 * (a + b)
        };
        let e = self.table.lookup(c)?;
        let q = e.turn.disp * v;
        let rest = (node - q).dot(Vec2::from_heading(c));
        if rest < 0.0 || c.abs() > self.max_heading {
            return None;
        }
        let dur = e.turn.duration();
        let mut points = [(Vec2::ZERO, 0.0); SHAPE_POINTS + 1];
        for (i, p) in e.shape.iter().enumerate() {
            points[i] = (*p * v, dur * i as f64 / (SHAPE_POINTS - 1) as f64);
        }
        points[SHAPE_POINTS] = (node, dur + rest / v);
        Some(FirstEdge { heading: c, rest, points })
    }

    fn first_edge_short(&self, tg: &[Tgt], lim: &Limits, list: &[u32], fe: &FirstEdge) -> Option<f64> {
        let mut worst = 0.0f64;
        for w in fe.points.windows(2) {
            worst = worst.max(self.segment(tg, lim, list, (w[0].0, w[0].1), (w[1].0, w[1].1))?);
        }
        Some(worst)
    }

    /// The smallest shortfall each target must suffer whatever the plan, as
    /// far as the first stage shows (every path starts with one of its
    /// edges), measured against `lim` with all soft: metres per target, and
    /// how long the escape that suffers least takes to regain the full
    /// requirement, continued straight on (twice that, and a stage more, is
    /// the time the shortfall is allowed; infinite if it never does).
    pub fn unavoidable(&self, lim: &Limits, dy: f64) -> Vec<(f64, f64)> {
        let n = self.targets.len();
        let soft = Limits { soft: vec![true; n], ..lim.clone() };
        let tg = self.with_reach(&soft);
        let kmax = (self.half_width / dy).floor() as i32;
        let edges: Vec<FirstEdge> =
            (-kmax..=kmax).filter_map(|k| self.first_edge(Vec2::new(k as f64 * dy, self.ds))).collect();
        (0..n)
            .map(|j| {
                let list = [j as u32];
                let mut best = (f64::INFINITY, None);
                for fe in &edges {
                    let s = self.first_edge_short(&tg, &soft, &list, fe).unwrap_or(f64::INFINITY);
                    if s < best.0 {
                        best = (s, Some(fe));
                    }
                }
                match best {
                    (s, Some(fe)) if s > 0.0 => {
                        (s, 2.0 * self.regain(&tg[j], lim.rho[j], fe) + self.ds / self.speed)
                    }
                    _ => (0.0, f64::NEG_INFINITY),
                }
            })
            .collect()
    }

    /// When own ship, leaving on `fe` and then straight on, is first back
    /// at gauge `rho` from target `t` (sampled each second for an hour).
    fn regain(&self, t: &Tgt, rho: f64, fe: &FirstEdge) -> f64 {
        let (end, t_end) = fe.points[SHAPE_POINTS];
        let u = Vec2::from_heading(fe.heading) * self.speed;
        (0..3600)
            .map(|i| t_end + i as f64)
            .find(|&ti| t.shape.gauge(end + u * (ti - t_end) - (t.p0 + t.v * ti)) >= rho)
            .unwrap_or(f64::INFINITY)
    }

    /// The targets whose domains may matter to the edges leaving stage `i`
    /// (along-track `s`) for labels timed within [t_lo, t_hi]: each with the
    /// band of node offsets near it.
    fn near_stage(&self, tg: &[Tgt], s: f64, t_lo: f64, t_hi: f64, reach_y: f64) -> Vec<(u32, f64, f64)> {
        let back = 0.5 * self.ds;
        let (a_lo, a_hi) = (s - back, s + self.ds + back);
        let edge_time = self.ds / (self.max_heading.cos() * self.speed) + back / self.speed;
        let (t0, t1) = (t_lo - back / self.speed, t_hi + edge_time);
        let mut out = Vec::new();
        for (j, t) in tg.iter().enumerate() {
            let (p, q) = (t.p0 + t.v * t0, t.p0 + t.v * t1);
            let r = t.reach;
            if p.north.max(q.north) + r < a_lo || p.north.min(q.north) - r > a_hi {
                continue;
            }
            out.push((j as u32, p.east.min(q.east) - r - reach_y, p.east.max(q.east) + r + reach_y));
        }
        out
    }

    /// Runs the forward recursion on `grid` under `lim`; returns the best
    /// path to a terminal state, if any.
    pub fn solve(&self, grid: &Grid, lim: &Limits, stats: &mut Stats) -> Option<Path> {
        if self.deadline.passed() {
            return None;
        }
        let first_range = *grid.stages.first()?;
        let tg = self.with_reach(lim);
        let (stage1, firsts) = self.first_stage(&tg, lim, first_range, grid.dy, stats);
        let mut run = Run {
            setup: self,
            tg,
            lim,
            grid,
            firsts,
            slopes: Slopes::new(grid, self.ds),
            best: None,
            list: Vec::new(),
        };
        let mut stages = vec![stage1];
        for i in 1..=grid.stages.len() {
            if self.deadline.passed() {
                return None;
            }
            stats.stages = i;
            let cur = &stages[i - 1];
            if i >= 2 {
                run.terminals(cur, i);
            }
            // Stop when no label of this stage can beat the best terminal.
            let Some(times) = run.live_times(cur) else { break };
            if i == grid.stages.len() {
                break;
            }
            let next = run.expand(cur, i, times, stats)?;
            stages.push(next);
        }
        run.read_back(&stages)
    }

    /// Stage 1: one label a node, reached from the start by the ship's real
    /// first turn; with each node's first edge (None where it has none).
    fn first_stage(
        &self,
        tg: &[Tgt],
        lim: &Limits,
        range: Range,
        dy: f64,
        stats: &mut Stats,
    ) -> (Stage, Vec<Option<FirstEdge>>) {
        let mut stage = Stage::new(self.ds, range, true);
        let mut firsts = Vec::new();
        let near = self.near_stage(tg, 0.0, 0.0, 0.0, self.ds * self.max_heading.tan());
        let list: Vec<u32> = near.iter().map(|n| n.0).collect();
        for k in range.k_lo..=range.k_hi {
            let fe = self.first_edge(Vec2::new(k as f64 * dy, self.ds));
            if let Some(f) = &fe {
                stats.edge_tests += 1;
                if let (Some(sh), Some(idx)) = (self.first_edge_short(tg, lim, &list, f), stage.index(k, k)) {
                    let t = f.points[SHAPE_POINTS].1;
                    stage.cost[idx] = self.v0 * t - self.ds;
                    stage.short[idx] = quantise(sh);
                }
            }
            firsts.push(fe);
        }
        (stage, firsts)
    }
}

/// The best terminal state found so far: its stage number, state index,
/// shortfall, cost, and the metres before the node where the plan ends.
#[derive(Debug, Clone, Copy)]
struct Terminal {
    stage: usize,
    idx: usize,
    short: f64,
    cost: f64,
    back: f64,
}

/// One forward recursion on a grid: what every stage's expansion reads,
/// and the best terminal so far.
struct Run<'s, 'a> {
    setup: &'s Setup<'a>,
    tg: Vec<Tgt>,
    lim: &'s Limits,
    grid: &'s Grid,
    firsts: Vec<Option<FirstEdge>>,
    slopes: Slopes,
    best: Option<Terminal>,
    /// The near targets of the node being expanded (reused buffer).
    list: Vec<u32>,
}

impl Run<'_, '_> {
    /// Whether a label of shortfall `short` and cost `cost` beats the best
    /// terminal (any does while there is none).
    fn beats_best(&self, short: f64, cost: f64) -> bool {
        self.best.is_none_or(|b| better(short, cost, b.short, b.cost))
    }

    /// Terminal states of stage `i`: on psi0 (incoming slope 0), on the
    /// track for return-to-route, and the continuation clear.
    fn terminals(&mut self, cur: &Stage, i: usize) {
        let su = self.setup;
        let (dy, v, v0, s) = (self.grid.dy, su.speed, su.v0, cur.s);
        let route = su.problem.mode == TerminalMode::ReturnToRoute;
        for idx in 0..cur.cost.len() {
            let (c, sh) = (cur.cost[idx], cur.short[idx]);
            if !c.is_finite() || cur.slope_of(idx) != 0 {
                continue;
            }
            let k = cur.k_of(idx);
            if (route && k != 0) || (!self.beats_best(sh, c) && v >= v0) {
                continue;
            }
            let t = (c + s) / v0;
            // At a reduced speed every straight stage costs path loss, so
            // the plan may end part-way along this last edge (from half-way,
            // where the turn onto psi0 is over): the earliest point from
            // which the continuation is clear.
            let backs: &[f64] = if v < v0 { &TERMINAL_BACKS } else { &[0.0] };
            for &back in backs {
                let b = back * su.ds;
                let cb = c - b * (v0 / v - 1.0);
                let Some(rs) = su.ray(&self.tg, self.lim, Vec2::new(k as f64 * dy, s - b), t - b / v) else {
                    continue;
                };
                let sh = sh.max(quantise(rs));
                if self.beats_best(sh, cb) {
                    self.best = Some(Terminal { stage: i, idx, short: sh, cost: cb, back: b });
                }
                break;
            }
        }
    }

    /// The earliest and latest times of the stage's labels that can still
    /// beat the best terminal; None if none can.
    fn live_times(&self, cur: &Stage) -> Option<(f64, f64)> {
        let v0 = self.setup.v0;
        let live = (0..cur.cost.len())
            .filter(|&idx| cur.cost[idx].is_finite() && self.beats_best(cur.short[idx], cur.cost[idx]));
        live.map(|idx| (cur.cost[idx] + cur.s) / v0).fold(None, |acc, t| match acc {
            None => Some((t, t)),
            Some((lo, hi)) => Some((f64::min(lo, t), f64::max(hi, t))),
        })
    }

    /// Stage `i + 1` from stage `i`'s live labels; None once the caller's
    /// deadline passes.
    fn expand(&mut self, cur: &Stage, i: usize, times: (f64, f64), stats: &mut Stats) -> Option<Stage> {
        let su = self.setup;
        let dy = self.grid.dy;
        let next_range = self.grid.stages[i];
        let mut next = Stage::new(cur.s + su.ds, next_range, false);
        let reach_y = next_range.m_lo.abs().max(next_range.m_hi.abs()) as f64 * dy + 0.5 * su.ds;
        let near = su.near_stage(&self.tg, cur.s, times.0, times.1, reach_y);
        let mut last_k = i32::MIN;
        for idx in 0..cur.cost.len() {
            let (c, sh) = (cur.cost[idx], cur.short[idx]);
            if !c.is_finite() || !self.beats_best(sh, c) {
                continue;
            }
            stats.states += 1;
            if stats.states.is_multiple_of(DEADLINE_STATES) && su.deadline.passed() {
                return None;
            }
            let k = cur.k_of(idx);
            let y = k as f64 * dy;
            if k != last_k {
                self.list.clear();
                self.list.extend(near.iter().filter(|n| n.1 <= y && y <= n.2).map(|n| n.0));
                last_k = k;
            }
            self.expand_state(cur, idx, i, &mut next, stats);
        }
        Some(next)
    }

    /// Every transition from state `idx` of stage `i` into `next`.
    fn expand_state(&mut self, cur: &Stage, idx: usize, i: usize, next: &mut Stage, stats: &mut Stats) {
        let su = self.setup;
        let (dy, v, v0, s) = (self.grid.dy, su.speed, su.v0, cur.s);
        let (c, sh) = (cur.cost[idx], cur.short[idx]);
        let (k, m) = (cur.k_of(idx), cur.slope_of(idx));
        // At node 1 the first turn has used part of the edge: the next
        // corner may only start in the straight run it left.
        let (th_in, u_in, max_turn1) = if i == 1 {
            let f = self.firsts[(k - self.grid.stages[0].k_lo) as usize].as_ref();
            let (h, rest) = f.map_or((0.0, 0.0), |f| (f.heading, f.rest));
            (h, Vec2::from_heading(h), su.table.max_change(rest.min(0.5 * su.ds) / v, 0.5 * su.ds / v))
        } else {
            let im = self.slopes.at(m);
            (self.slopes.heading[im], self.slopes.unit[im], su.max_turn)
        };
        let t = (c + s) / v0;
        let a = Vec2::new(k as f64 * dy, s);
        for m2 in next.range.m_lo..=next.range.m_hi {
            let k2 = k + m2;
            let Some(idx2) = next.index(k2, m2) else { continue };
            let im2 = self.slopes.at(m2);
            let th_out = self.slopes.heading[im2];
            if th_out.abs() > su.max_heading {
                continue;
            }
            let corner = if i == 1 {
                let turn = th_out - th_in;
                if turn.abs() > max_turn1 {
                    continue;
                }
                su.table.corner(turn)
            } else {
                match self.slopes.corner(su.table, su.max_turn, self.slopes.at(m), im2) {
                    Some(c) => Some(c),
                    None => continue,
                }
            };
            stats.transitions += 1;
            let len = self.slopes.len[im2];
            // The rounded corner is shorter than the lattice's two
            // half-edges: the flown ship is that much earlier.
            let saved = corner.map_or(0.0, |e| e.saved());
            let t_out = t + saved;
            let c2 = c + v0 * (saved + len / v) - su.ds;
            if !better(sh, c2, next.short[idx2], next.cost[idx2]) || !self.beats_best(sh, c2) {
                continue;
            }
            let mut sh2 = sh;
            if !self.list.is_empty() {
                stats.edge_tests += 1;
                let (tg, lim, list) = (&self.tg, self.lim, &self.list);
                let b = Vec2::new(k2 as f64 * dy, s + su.ds);
                let Some(es) = su.segment(tg, lim, list, (a, t_out), (b, t_out + len / v)) else {
                    continue;
                };
                sh2 = sh2.max(quantise(es));
                // The chord across the rounded corner at this node.
                if let Some(e) = corner
                    && e.cut * v > 0.5
                {
                    let t_p = t - e.before;
                    let p = a - u_in * (e.before * v);
                    let q = a + self.slopes.unit[im2] * (e.after * v);
                    let Some(cs) = su.segment(tg, lim, list, (p, t_p), (q, t_p + e.duration)) else {
                        continue;
                    };
                    sh2 = sh2.max(quantise(cs));
                }
                if !better(sh2, c2, next.short[idx2], next.cost[idx2]) {
                    continue;
                }
            }
            next.cost[idx2] = c2;
            next.short[idx2] = sh2;
            next.pred[idx2] = m;
        }
    }

    /// The best terminal's path, read backward through the stored
    /// decisions.
    fn read_back(&self, stages: &[Stage]) -> Option<Path> {
        let best = self.best?;
        let (dy, v, v0) = (self.grid.dy, self.setup.speed, self.setup.v0);
        let mut nodes = Vec::with_capacity(best.stage + 1);
        let (mut i, mut idx) = (best.stage, best.idx);
        let k_first = loop {
            let st = &stages[i - 1];
            let k = st.k_of(idx);
            nodes.push(Node { pos: Vec2::new(k as f64 * dy, st.s), t: (st.cost[idx] + st.s) / v0 });
            if i == 1 {
                break k;
            }
            let (m, pm) = (st.slope_of(idx), st.pred[idx]);
            idx = stages[i - 2].index(k - m, pm)?;
            i -= 1;
        };
        // The plan may end short of the terminal node (see `terminals`).
        nodes[0].pos.north -= best.back;
        nodes[0].t -= best.back / v;
        nodes.push(Node { pos: Vec2::ZERO, t: 0.0 });
        nodes.reverse();
        let first_heading = self
            .firsts
            .get((k_first - self.grid.stages[0].k_lo) as usize)
            .and_then(|f| f.as_ref())
            .map_or(0.0, |f| f.heading);
        Some(finish_path(nodes, first_heading, best.cost, best.short))
    }
}

/// Own ship at a node of a path being pulled straight: where it is, the
/// lattice time there (before the corner's saving), the heading it arrives
/// with, how much of the incoming leg is free for the next corner, and the
/// path loss so far.
#[derive(Debug, Clone, Copy)]
struct Walk {
    pos: Vec2,
    t: f64,
    heading: f64,
    free: f64,
    cost: f64,
}

impl Setup<'_> {
    /// From the start to `node` by a first edge.
    fn walk_first(&self, tg: &[Tgt], lim: &Limits, all: &[u32], node: Vec2) -> Option<Walk> {
        let fe = self.first_edge(node)?;
        if self.first_edge_short(tg, lim, all, &fe)? > 0.0 {
            return None;
        }
        let t = fe.points[SHAPE_POINTS].1;
        Some(Walk { pos: node, t, heading: fe.heading, free: fe.rest, cost: self.v0 * t - node.north })
    }

    /// From `w` on by a rounded corner and a straight edge to `node`, the
    /// corner's end taking at most half the edge.
    fn walk(&self, tg: &[Tgt], lim: &Limits, all: &[u32], w: &Walk, node: Vec2) -> Option<Walk> {
        let d = node - w.pos;
        let (len, h) = (d.norm(), d.east.atan2(d.north));
        if d.north <= 0.0 || h.abs() > self.max_heading {
            return None;
        }
        let v = self.speed;
        let turn = h - w.heading;
        let mut t_out = w.t;
        let mut free = len;
        if turn.abs() > 1e-12 {
            let e = self.table.corner(turn)?;
            if e.before * v > w.free || e.after * v > 0.5 * len {
                return None;
            }
            let t_p = w.t - e.before;
            if e.cut * v > 0.5 {
                let p = w.pos - Vec2::from_heading(w.heading) * (e.before * v);
                let q = w.pos + Vec2::from_heading(h) * (e.after * v);
                if self.segment(tg, lim, all, (p, t_p), (q, t_p + e.duration))? > 0.0 {
                    return None;
                }
            }
            t_out = w.t + e.saved();
            free = len - e.after * v;
        }
        let t_end = t_out + len / v;
        if self.segment(tg, lim, all, (w.pos, t_out), (node, t_end))? > 0.0 {
            return None;
        }
        let cost = w.cost + self.v0 * (t_end - w.t) - d.north;
        Some(Walk { pos: node, t: t_end, heading: h, free, cost })
    }

    /// Walks `path` edge by edge against every target (no culling) at the
    /// times its corners give: the path loss if every edge, corner and the
    /// continuation keep the hard requirements of `lim`, else None (the
    /// check that the recursion's culling of far targets lost nothing).
    pub fn replay(&self, path: &Path, lim: &Limits) -> Option<f64> {
        let tg = self.with_reach(lim);
        let all: Vec<u32> = (0..tg.len() as u32).collect();
        let mut w = self.walk_first(&tg, lim, &all, path.nodes.get(1)?.pos)?;
        for n in &path.nodes[2..] {
            w = self.walk(&tg, lim, &all, &w, n.pos)?;
        }
        (self.ray(&tg, lim, w.pos, w.t)? <= 0.0).then_some(w.cost)
    }

    /// Pulls a hard path straight: from each node, the farthest later node
    /// (up to the last corner) that a single straight edge reaches clear of
    /// every domain and within the turn limits, searched depth first so a
    /// pull that strands the path later gives way to a shorter one (the
    /// path's own edges come last, so the search ends, within its budget of
    /// edge walks, no worse than the path). Returns the pulled path if it is
    /// cheaper; every edge, corner and the continuation are checked at the
    /// new (earlier) times.
    pub fn shortcut(&self, path: &Path, lim: &Limits) -> Option<Path> {
        if lim.soft.iter().any(|&s| s) || path.nodes.len() < 3 {
            return None;
        }
        let tg = self.with_reach(lim);
        let all: Vec<u32> = (0..tg.len() as u32).collect();
        let pts: Vec<Vec2> = path.nodes.iter().map(|n| n.pos).collect();
        let lc = path.last_corner.max(1);
        let mut budget = PULL_BUDGET;
        let mut chain = Vec::new();
        let last = self.pull(&tg, lim, &all, &pts, lc, 0, None, &mut budget, &mut chain)?;
        let first_heading =
            chain.first().and_then(|&(n, _)| self.first_edge(pts[n])).map_or(0.0, |f| f.heading);
        let mut keep = vec![Node { pos: Vec2::ZERO, t: 0.0 }];
        keep.extend(chain.iter().map(|&(_, w)| Node { pos: w.pos, t: w.t }));
        keep.push(Node { pos: last.pos, t: last.t });
        let p = finish_path(keep, first_heading, last.cost, 0.0);
        (p.cost < path.cost - 1e-6).then_some(p)
    }

    /// One level of [`Setup::shortcut`]'s search, from node `cur` reached as
    /// `w` (None at the start): the chain of kept nodes after it and the
    /// walk to the terminal node.
    #[allow(clippy::too_many_arguments)]
    fn pull(
        &self,
        tg: &[Tgt],
        lim: &Limits,
        all: &[u32],
        pts: &[Vec2],
        lc: usize,
        cur: usize,
        w: Option<Walk>,
        budget: &mut usize,
        chain: &mut Vec<(usize, Walk)>,
    ) -> Option<Walk> {
        if cur == lc {
            // Back onto psi0 at the last corner, straight on to the terminal node.
            let last = self.walk(tg, lim, all, &w?, *pts.last()?)?;
            let clear =
                last.heading.abs() < 1e-12 && self.ray(tg, lim, last.pos, last.t).is_some_and(|r| r <= 0.0);
            return clear.then_some(last);
        }
        for nxt in (cur + 1..=lc).rev() {
            if *budget == 0 {
                return None;
            }
            *budget -= 1;
            let cand = match &w {
                None => self.walk_first(tg, lim, all, pts[nxt]),
                Some(w) => self.walk(tg, lim, all, w, pts[nxt]),
            };
            let Some(c) = cand else { continue };
            chain.push((nxt, c));
            if let Some(last) = self.pull(tg, lim, all, pts, lc, nxt, Some(c), budget, chain) {
                return Some(last);
            }
            chain.pop();
        }
        None
    }
}

/// Edge walks the pull-straight search may spend (each a few microseconds).
const PULL_BUDGET: usize = 4000;

/// A path with its last corner found.
fn finish_path(nodes: Vec<Node>, first_heading: f64, cost: f64, shortfall: f64) -> Path {
    let n = nodes.len();
    let mut last_corner = 0;
    for i in (1..n).rev() {
        if (nodes[i].pos.east - nodes[i - 1].pos.east).abs() > 1e-9 {
            last_corner = i;
            break;
        }
    }
    Path { nodes, first_heading, cost, shortfall, last_corner }
}
