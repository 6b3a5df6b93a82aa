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
//!
//! This file holds the frame, the targets and the edge tests; `forward` runs
//! the recursion, `pull` pulls its path straight and replays it.

use super::turn::{SHAPE_POINTS, TurnTable};
use crate::geo::{Vec2, cpa};
use crate::model::{Oriented, Shape, closest_on_segment};
use crate::plan::Problem;

mod forward;
mod pull;

/// Gauge slack for a target that starts exactly at its required distance.
const EPS: f64 = 1e-9;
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
}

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
