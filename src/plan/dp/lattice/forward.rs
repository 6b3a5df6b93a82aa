//! The forward recursion: stage by stage from the start, every label the
//! cheapest way to its (node, slope) at its least shortfall, the best
//! terminal kept, and the path read back from it.

use super::{FirstEdge, Grid, Limits, Node, Path, Range, Setup, Stats, Tgt, finish_path};
use crate::geo::Vec2;
use crate::plan::TerminalMode;
use crate::plan::dp::turn::{Corner, SHAPE_POINTS, TurnTable};

/// Where along its last edge (as a fraction of a stage before the terminal
/// node) a plan at a reduced speed may end, earliest first.
const TERMINAL_BACKS: [f64; 5] = [0.5, 0.375, 0.25, 0.125, 0.0];
/// Shortfalls are compared in steps of this many metres, so that among
/// plans with the same shortfall the path loss decides.
const SHORTFALL_STEP: f64 = 0.1;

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

impl Setup<'_> {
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
