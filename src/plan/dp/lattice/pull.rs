//! The lattice path pulled straight ([`Setup::shortcut`]) and walked edge
//! by edge against every target ([`Setup::replay`]): the checks and the
//! saving after the recursion, at the times the pulled path's corners give.

use super::{Limits, Node, Path, SHAPE_POINTS, Setup, Tgt, finish_path};
use crate::geo::Vec2;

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
