//! The farthest off own ship can pass one target through a rate-limited
//! steering gear: an independent direct optimiser, to judge a loop against
//! what the ship can do rather than what an instant rudder could.
//!
//! The rudder is ordered in pieces of [`PIECE_S`] from the first order on
//! (amidships before it, as the ship starts), the gear follows each order
//! at its rate (`sim::RudderServo`, the simulator's own), the model is
//! flown by RK4 in steps of [`STEP_S`], and the closest approach over the
//! horizon is maximised: a soft minimum of the distances at every step,
//! sharpened stage by stage, climbed by its gradient (by differences) in
//! the orders, each `max sin w` so that no order passes the limit. It
//! shares nothing with the planners but the ship model.

use pontus::geo::Vec2;
use pontus::model::{ShipParams, ShipState, Target, rk4_step};
use pontus::plan::Problem;
use pontus::sim::RudderServo;

/// Seconds each rudder order is held.
pub const PIECE_S: f64 = 1.0;
/// Steps of the model and the gear, seconds (the simulator's tick).
const STEP_S: f64 = 0.1;
/// Widths of the soft minimum, metres, stage by stage: wide enough at
/// first to see every near approach, the last far below a metre.
const WIDTHS_M: [f64; 4] = [5.0, 1.0, 0.2, 0.05];
/// Ascent steps per stage at most.
const STEPS_PER_STAGE: usize = 300;

/// The closest own ship comes to `tg` over `horizon_s` with the orders
/// `w` (each `max sin w`, from `first_order_s`), metres, at every step.
fn distances(p: &Problem, tg: &Target, rate: f64, first_order_s: f64, w: &[f64], horizon_s: f64) -> Vec<f64> {
    let ship: &ShipParams = &p.ship;
    let mut x = ShipState { pos: Vec2::ZERO, ..p.start };
    let mut servo = RudderServo::new(ship.max_rudder, rate);
    let n = (horizon_s / STEP_S).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push((x.pos - tg.at(0.0)).norm());
    for i in 0..n {
        let t = i as f64 * STEP_S;
        if t + 1e-9 >= first_order_s {
            let k = ((t - first_order_s + 1e-9) / PIECE_S) as usize;
            servo.set_order(w.get(k).map_or(0.0, |w| ship.max_rudder * w.sin()));
        }
        x = rk4_step(ship, &x, p.speed, servo.advance(STEP_S), STEP_S);
        out.push((x.pos - tg.at(t + STEP_S)).norm());
    }
    out
}

fn soft_min(d: &[f64], width: f64) -> f64 {
    let m = d.iter().copied().fold(f64::INFINITY, f64::min);
    m - width * d.iter().map(|x| (-(x - m) / width).exp()).sum::<f64>().ln()
}

/// The farthest off own ship can pass target `id` of `p` within
/// `horizon_s`, metres, her rudder ordered from `first_order_s` through a
/// gear turning at `rate` rad/s (infinite: at once); the best of the
/// climbs from each of `starts` (one order a piece, radians; amidships
/// after the last).
pub fn farthest_passing(
    p: &Problem,
    id: u32,
    rate: f64,
    first_order_s: f64,
    horizon_s: f64,
    starts: &[Vec<f64>],
) -> f64 {
    let Some(tg) = p.targets.iter().find(|t| t.id == id) else { return f64::INFINITY };
    let max = p.ship.max_rudder;
    let closest = |w: &[f64]| {
        distances(p, tg, rate, first_order_s, w, horizon_s).into_iter().fold(f64::INFINITY, f64::min)
    };
    let mut best = f64::NEG_INFINITY;
    for start in starts {
        let mut w: Vec<f64> = start.iter().map(|d| (d / max).clamp(-0.999, 0.999).asin()).collect();
        for width in WIDTHS_M {
            let f = |w: &[f64]| soft_min(&distances(p, tg, rate, first_order_s, w, horizon_s), width);
            let mut step = 0.2;
            for _ in 0..STEPS_PER_STAGE {
                let f0 = f(&w);
                let g: Vec<f64> = (0..w.len())
                    .map(|k| {
                        let mut v = w.clone();
                        v[k] += 1e-5;
                        (f(&v) - f0) / 1e-5
                    })
                    .collect();
                let norm = g.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm < 1e-12 {
                    break;
                }
                // Backtracking along the gradient; a step that climbs grows.
                while step >= 1e-8 {
                    let v: Vec<f64> = w.iter().zip(&g).map(|(a, b)| a + step * b / norm).collect();
                    if f(&v) > f0 {
                        w = v;
                        step *= 1.5;
                        break;
                    }
                    step *= 0.5;
                }
                if step < 1e-8 {
                    break;
                }
            }
        }
        best = best.max(closest(&w));
    }
    best
}

/// The rudder of `plan` as one order a piece for `pieces` pieces (the row
/// a quarter into each piece): a start for [`farthest_passing`].
pub fn orders_of(plan: &pontus::plan::Plan, pieces: usize) -> Vec<f64> {
    (0..pieces).map(|k| pontus::orders::rudder_at(plan, (k as f64 + 0.25) * PIECE_S)).collect()
}
