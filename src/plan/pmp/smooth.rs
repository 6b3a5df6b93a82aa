//! A lattice path smoothed: where dp's path falls short and the shooting
//! from its legs stalls short too, the path is first pulled clear of the
//! domains on a simpler model, and the track of that is read as legs.
//!
//! The shooting from a lattice path's legs minimises the largest shortfall
//! first: where several targets' domains press the legs from both sides,
//! that stalls at a point where each leg moved clears one target only by
//! pressing another, several targets each a little short. A penalty on every stretch's closest
//! approach, summed, moves the whole path at once, as a direct method does:
//! here on the kinematics alone, own ship at a constant speed holding one
//! heading each 20 s piece (no rudder, no rate), every target moving
//! straight; the gradient in closed form (each piece's heading moves every
//! later position), minimised by L-BFGS under penalties raised stage by
//! stage. The shooting then solves the real problem from its legs
//! ([`super::lattice::track_legs_of`]).

use super::manoeuvre::domain_map;
use super::numeric::dot;
use crate::geo::Vec2;
use crate::model::{Sample, ShipState};
use crate::plan::TerminalMode;
use crate::plan::{Deadline, Problem};
use crate::units::wrap_pi;

/// Seconds each heading is held.
const PIECE_S: f64 = 20.0;
/// On-course pieces added after the path's end: room to come back later.
const EXTRA_S: f64 = 600.0;
/// Asked beyond each required distance, normalised (7 m at Ds = 1 nm):
/// what the legs' solve then gives back.
const MARGIN: f64 = 0.004;
/// The penalty's weights per unit of normalised shortfall squared, metres
/// of path: a stage each, from the lightest.
const STAGES: [f64; 2] = [1e4, 1e6];
/// L-BFGS steps of one stage at most, and the pairs it remembers.
const MAX_STEPS: usize = 300;
const MEMORY: usize = 8;
/// The minimiser stops after this many steps in a row that each gain
/// under [`CALM_GAIN`] of the objective: it has settled.
const CALM_STEPS: usize = 3;
const CALM_GAIN: f64 = 1e-7;
/// The first step's length along the gradient, rad (a hundredth: small
/// against any heading the domains ask).
const FIRST_STEP_RAD: f64 = 0.01;
/// A gradient norm or a curvature `s'y` under this is flat: no step is
/// scaled or pair kept by it.
const FLAT: f64 = 1e-12;
/// The line search's sufficient decrease (Armijo's constant, the usual
/// 1e-4) and its halvings before it gives up.
const ARMIJO: f64 = 1e-4;
const LINE_SEARCH_HALVINGS: usize = 30;

/// One target's domain as a linear map from own ship's position relative
/// to it (m) to the domain's unit coordinates: `n = offset + east e + north
/// n` (a circle's or an ellipse's; the smooth domain of the problem).
#[derive(Debug, Clone, Copy)]
struct Gauge {
    offset: Vec2,
    east: Vec2,
    north: Vec2,
}

impl Gauge {
    /// Target `j`'s, as the shooting maps it ([`domain_map`]).
    fn of(problem: &Problem, j: usize) -> Gauge {
        let (offset, east, north) = domain_map(problem, j);
        Gauge { offset, east, north }
    }

    fn at(&self, rel: Vec2) -> Vec2 {
        self.offset + self.east * rel.east + self.north * rel.north
    }

    fn linear(&self, rel: Vec2) -> Vec2 {
        self.east * rel.east + self.north * rel.north
    }

    /// The gradient in the position of `g . n`, `g` in unit coordinates.
    fn back(&self, g: Vec2) -> Vec2 {
        Vec2::new(self.east.dot(g), self.north.dot(g))
    }
}

/// The penalised path-loss problem over the pieces' headings (rad off the
/// course).
struct Pieces<'a> {
    problem: &'a Problem,
    /// Own ship's distance run in one piece, m.
    step: f64,
    gauges: Vec<Gauge>,
    /// Each target's required distance and the margin, normalised.
    asked: Vec<f64>,
    weight: f64,
}

impl Pieces<'_> {
    /// Penalty on the shortfall of `n`, the closest point of an approach
    /// (unit coordinates), and its gradient in `n`.
    fn penalty(&self, j: usize, c: Vec2) -> Option<(f64, Vec2)> {
        let d = c.norm();
        let short = self.asked[j] - d;
        (short > 0.0 && d > 0.0).then(|| (self.weight * short * short, c * (-2.0 * self.weight * short / d)))
    }

    /// Objective (path loss, m, and the penalty) and its gradient.
    fn eval(&self, headings: &[f64], grad: &mut [f64]) -> f64 {
        let p = self.problem;
        let k = headings.len();
        let mut pos = Vec::with_capacity(k + 1);
        let mut x = p.start.pos;
        pos.push(x);
        // Path loss up to a constant: the distance run less the progress
        // along the course, the time being fixed.
        let mut f = 0.0;
        for &h in headings {
            x += Vec2::from_heading(p.course + h) * self.step;
            pos.push(x);
            f += self.step * (1.0 - h.cos());
        }
        let mut at_pos = vec![Vec2::ZERO; k + 1];
        let on_course = Vec2::velocity(p.speed, p.course);
        for (j, (tg, gauge)) in p.targets.iter().zip(&self.gauges).enumerate() {
            let mut n0 = gauge.at(pos[0] - tg.at(0.0));
            for i in 0..k {
                let n1 = gauge.at(pos[i + 1] - tg.at((i + 1) as f64 * PIECE_S));
                let d = n1 - n0;
                let s = if d.norm2() > 0.0 { (-n0.dot(d) / d.norm2()).clamp(0.0, 1.0) } else { 0.0 };
                // At the closest point the gradient is the distance's at fixed s.
                if let Some((pen, g)) = self.penalty(j, n0 + d * s) {
                    f += pen;
                    let g = gauge.back(g);
                    at_pos[i] += g * (1.0 - s);
                    at_pos[i + 1] += g * s;
                }
                n0 = n1;
            }
            // The straight continuation on the course at V0.
            let w = gauge.linear(on_course - tg.vel);
            let s = if w.norm2() > 0.0 { (-n0.dot(w) / w.norm2()).max(0.0) } else { 0.0 };
            if let Some((pen, g)) = self.penalty(j, n0 + w * s) {
                f += pen;
                at_pos[k] += gauge.back(g);
            }
        }
        if p.mode == TerminalMode::ReturnToRoute {
            // Back on the route line at the end.
            let u = p.course_dir();
            let across = Vec2::new(u.north, -u.east);
            let off = (pos[k] - p.start.pos).dot(across) / p.safe_distance;
            f += self.weight * off * off;
            at_pos[k] += across * (2.0 * self.weight * off / p.safe_distance);
        }
        // Each heading moves every later position.
        let mut later = Vec2::ZERO;
        for m in (0..k).rev() {
            later += at_pos[m + 1];
            let h = headings[m];
            let turned = Vec2::from_heading(p.course + h + std::f64::consts::FRAC_PI_2);
            grad[m] = self.step * (h.sin() + turned.dot(later));
        }
        f
    }
}

/// L-BFGS with a backtracking (Armijo) line search, from `x`, until a few
/// steps in a row gain next to nothing or no step gains; or until
/// `deadline` passes (polled once a step): then true.
fn minimise(pieces: &Pieces, x: &mut [f64], deadline: Deadline<'_>) -> bool {
    let n = x.len();
    let mut g = vec![0.0; n];
    let mut f = pieces.eval(x, &mut g);
    let mut pairs: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)> = Default::default();
    let (mut trial, mut g_trial) = (vec![0.0; n], vec![0.0; n]);
    let mut calm = 0;
    for _ in 0..MAX_STEPS {
        if calm >= CALM_STEPS {
            return false;
        }
        if deadline.passed() {
            return true;
        }
        // The two-loop recursion: d = H g.
        let mut d = g.clone();
        let mut alphas = Vec::with_capacity(pairs.len());
        for (s, y, rho) in pairs.iter().rev() {
            let a = rho * dot(s, &d);
            d.iter_mut().zip(y).for_each(|(di, yi)| *di -= a * yi);
            alphas.push(a);
        }
        let scale = match pairs.back() {
            Some((s, y, _)) => dot(s, y) / dot(y, y),
            // The first step: a hundredth of a radian along the gradient.
            None => FIRST_STEP_RAD / dot(&g, &g).sqrt().max(FLAT),
        };
        d.iter_mut().for_each(|di| *di *= scale);
        for ((s, y, rho), a) in pairs.iter().zip(alphas.iter().rev()) {
            let b = rho * dot(y, &d);
            d.iter_mut().zip(s).for_each(|(di, si)| *di += si * (a - b));
        }
        let slope = -dot(&d, &g);
        if slope.is_nan() || slope >= 0.0 {
            if pairs.is_empty() {
                return false;
            }
            pairs.clear();
            continue;
        }
        let mut t = 1.0;
        let mut stepped = false;
        for _ in 0..LINE_SEARCH_HALVINGS {
            trial.iter_mut().zip(x.iter().zip(&d)).for_each(|(ti, (xi, di))| *ti = xi - t * di);
            let f_trial = pieces.eval(&trial, &mut g_trial);
            if f_trial <= f + ARMIJO * t * slope {
                let s: Vec<f64> = trial.iter().zip(x.iter()).map(|(a, b)| a - b).collect();
                let y: Vec<f64> = g_trial.iter().zip(&g).map(|(a, b)| a - b).collect();
                let sy = dot(&s, &y);
                if sy > FLAT {
                    pairs.push_back((s, y, 1.0 / sy));
                    if pairs.len() > MEMORY {
                        pairs.pop_front();
                    }
                }
                calm = if f - f_trial < CALM_GAIN * f.abs().max(1.0) { calm + 1 } else { 0 };
                x.copy_from_slice(&trial);
                g.copy_from_slice(&g_trial);
                f = f_trial;
                stepped = true;
                break;
            }
            t *= 0.5;
        }
        if !stepped {
            return false;
        }
    }
    false
}

/// The path flown in `rows` (from t = 0) at `speed`, smoothed clear of
/// every domain (module docs): rows of the smoothed path, steady on each
/// piece's heading (rudder and rate zero), for
/// [`super::lattice::track_legs_of`]. None for a path of fewer than two
/// pieces, or where anything is not finite.
pub fn smoothed(problem: &Problem, rows: &[Sample], speed: f64) -> Option<Vec<Sample>> {
    smoothed_within(problem, rows, speed, Deadline::NONE)
}

/// [`smoothed`], its descent polling `deadline` once a step: None once it
/// has passed (a path half smoothed is not the smoothed path).
pub fn smoothed_within(
    problem: &Problem,
    rows: &[Sample],
    speed: f64,
    deadline: Deadline<'_>,
) -> Option<Vec<Sample>> {
    let step = match rows {
        [a, b, ..] => b.t - a.t,
        _ => return None,
    };
    if !(step > 0.0 && speed > 0.0 && speed.is_finite()) {
        return None;
    }
    let per = (PIECE_S / step).round().max(1.0) as usize;
    // Each piece's heading is the track's over it: a lattice's zigzag
    // averaged out.
    let mut headings: Vec<f64> = rows
        .iter()
        .step_by(per)
        .zip(rows.iter().skip(per).step_by(per))
        .map(|(a, b)| {
            let d = b.state.pos - a.state.pos;
            wrap_pi(d.east.atan2(d.north) - problem.course)
        })
        .collect();
    if headings.len() < 2 || headings.iter().any(|h| !h.is_finite()) {
        return None;
    }
    headings.extend(std::iter::repeat_n(0.0, (EXTRA_S / PIECE_S) as usize));
    let mut pieces = Pieces {
        problem,
        step: speed * PIECE_S,
        gauges: (0..problem.targets.len()).map(|j| Gauge::of(problem, j)).collect(),
        asked: (0..problem.targets.len()).map(|j| problem.required(j) + MARGIN).collect(),
        weight: 0.0,
    };
    for weight in STAGES {
        if deadline.passed() {
            return None;
        }
        pieces.weight = weight;
        if minimise(&pieces, &mut headings, deadline) {
            return None;
        }
    }
    if headings.iter().any(|h| !h.is_finite()) {
        return None;
    }
    let mut out = Vec::with_capacity(headings.len() + 1);
    let mut pos = problem.start.pos;
    for (i, &h) in headings.iter().enumerate() {
        let psi = wrap_pi(problem.course + h);
        out.push(Sample { t: i as f64 * PIECE_S, state: ShipState { pos, psi, r: 0.0 }, rudder: 0.0 });
        pos += Vec2::from_heading(psi) * pieces.step;
    }
    let end = ShipState { pos, psi: problem.course, r: 0.0 };
    out.push(Sample { t: headings.len() as f64 * PIECE_S, state: end, rudder: 0.0 });
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Target;

    /// A target stopped 3 km ahead, 60 m to starboard of the course (dead
    /// ahead, the gradient of a straight path through it is zero by
    /// symmetry), Ds = 1000 m.
    fn ahead() -> Problem {
        Problem::north_at_10(vec![Target::new(1, Vec2::new(60.0, 3000.0), 0.0, 0.0)], 1000.0)
    }

    fn straight(problem: &Problem, secs: f64) -> Vec<Sample> {
        (0..=(secs / 0.5) as usize)
            .map(|i| {
                let t = i as f64 * 0.5;
                let pos = Vec2::new(0.0, problem.speed * t);
                Sample { t, state: ShipState { pos, psi: 0.0, r: 0.0 }, rudder: 0.0 }
            })
            .collect()
    }

    /// The gradient in closed form is the objective's: against central
    /// differences, at headings where a target's domain and the route's
    /// penalty both bite.
    #[test]
    fn the_gradient_is_the_objectives() {
        let mut problem = ahead();
        problem.mode = TerminalMode::ReturnToRoute;
        let pieces = Pieces {
            problem: &problem,
            step: problem.speed * PIECE_S,
            gauges: vec![Gauge::of(&problem, 0)],
            asked: vec![1.0 + MARGIN],
            weight: 1e4,
        };
        let x: Vec<f64> = (0..30).map(|i| 0.3 * (i as f64 * 0.7).sin()).collect();
        let mut g = vec![0.0; x.len()];
        pieces.eval(&x, &mut g);
        assert!(g.iter().any(|v| v.abs() > 1.0), "the penalty bites: {g:?}");
        let mut scratch = vec![0.0; x.len()];
        for i in 0..x.len() {
            let h = 1e-6;
            let (mut up, mut down) = (x.clone(), x.clone());
            up[i] += h;
            down[i] -= h;
            let fd = (pieces.eval(&up, &mut scratch) - pieces.eval(&down, &mut scratch)) / (2.0 * h);
            assert!((fd - g[i]).abs() <= 1e-4 * (1.0 + fd.abs()), "piece {i}: {fd} against {}", g[i]);
        }
    }

    /// A straight path through a target's domain is pulled clear of it, to
    /// the side the target is not: every stretch of the smoothed path keeps
    /// the domain (less a metre of the margin), and it ends back on the
    /// course.
    #[test]
    fn a_path_through_a_domain_is_pulled_clear_of_it() {
        let problem = ahead();
        let rows = smoothed(&problem, &straight(&problem, 900.0), problem.speed).expect("smoothed");
        let target = problem.targets[0];
        for w in rows.windows(2) {
            let (a, b) = (w[0].state.pos - target.pos, w[1].state.pos - target.pos);
            let d = b - a;
            let s = (-a.dot(d) / d.norm2()).clamp(0.0, 1.0);
            let dist = (a + d * s).norm();
            assert!(dist >= 999.0, "at t = {}: {dist:.1} m", w[0].t);
        }
        let last = rows.last().expect("rows");
        assert_eq!(last.state.psi, 0.0);
        assert!(rows.iter().all(|r| r.rudder == 0.0 && r.state.r == 0.0));
        // Pulled round to port, not away: the largest heading off the
        // course is that of a path round the domain, short of a right angle.
        let widest = rows.iter().map(|r| wrap_pi(r.state.psi)).fold(0.0, f64::min);
        assert!(widest < -0.2 && widest > -1.2, "widest {widest:.2} rad");
        assert!(rows.iter().all(|r| r.state.pos.east <= 1e-9), "to port throughout");
    }

    /// The smoothing polls its deadline once a descent step: cut after a
    /// few polls it reads nothing (a path half smoothed is not kept), and
    /// with one that never passes it smooths as without one.
    #[test]
    fn a_smoothing_cut_short_by_its_deadline_gives_nothing() {
        let problem = ahead();
        let rows = straight(&problem, 900.0);
        let polls = crate::plan::deadline::AfterPolls::new(3);
        let check = || polls.passed();
        assert!(smoothed_within(&problem, &rows, problem.speed, Deadline::new(&check)).is_none());
        // (Three steps and the check that ended the descent, no more.)
        assert!(polls.ran_out() && polls.polls() <= 5, "{} polls", polls.polls());
        let never = || false;
        assert_eq!(
            smoothed_within(&problem, &rows, problem.speed, Deadline::new(&never)),
            smoothed(&problem, &rows, problem.speed)
        );
    }

    #[test]
    fn too_few_rows_or_no_speed_give_nothing() {
        let problem = ahead();
        let rows = straight(&problem, 10.0);
        assert!(smoothed(&problem, &rows, problem.speed).is_none());
        assert!(smoothed(&problem, &straight(&problem, 900.0), 0.0).is_none());
        assert!(smoothed(&problem, &straight(&problem, 900.0), f64::NAN).is_none());
    }
}
