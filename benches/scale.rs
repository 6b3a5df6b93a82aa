//! How the maximum-principle planner scales with the number of targets: a
//! randomised, seeded family from 1 to 100 targets, crowded (targets within
//! 6 nm, most of them closing on own ship's track) and sparse (within
//! 20 nm, a few closing), planned cold, replanned warm one cycle later as
//! the daemon does, and cold within a 0.25 s deadline. Each situation's
//! figures (path loss, largest shortfall, with and without the deadline)
//! are printed once beside criterion's timings; `scripts/scale-fit.py`
//! fits the growth exponent to the medians. `pmp_deadline`: #37's anytime
//! family, 1 to 40 targets at both densities and j = 34, each within the
//! 0.25 s deadline, its path loss against the plan without one.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use pontus::geo::Vec2;
use pontus::model::{ShipState, Target};
use pontus::plan::pmp::Pmp;
use pontus::plan::{Deadline, Plan, Planner, Problem};
use pontus::scenario::Scenario;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The family's sizes: roughly evenly spaced in log(n), for the fit.
const SIZES: [usize; 6] = [1, 3, 10, 20, 40, 100];
/// The anytime family's sizes: 1 to 40 targets (#37's), denser than
/// [`SIZES`] where most situations take the whole search.
const DEADLINE_SIZES: [usize; 9] = [1, 2, 5, 10, 15, 20, 25, 30, 40];
/// How much more path a plan within the deadline may lose than the same
/// planner's without one, as a fraction (#37's 5 %).
const DEADLINE_PATH_SLACK: f64 = 0.05;
/// The deadline of the anytime bench, seconds: the 0.25 s.
const DEADLINE_S: f64 = 0.25;
/// The cycle a warm replan follows its cold plan by, seconds (the
/// daemon's default cycle).
const CYCLE_S: f64 = 1.0;
/// Seed of the family: one situation per size and density.
const SEED: u64 = 37;

/// A target density: the radius the targets lie within, nm, and the share
/// of them aimed to meet own ship's track.
#[derive(Clone, Copy)]
struct Density {
    name: &'static str,
    radius_nm: f64,
    closing: f64,
}

/// Crowded: a harbour approach or a traffic separation scheme's crossing.
const CROWDED: Density = Density { name: "crowded", radius_nm: 6.0, closing: 0.6 };
/// Sparse: open sea, most ships far and passing clear.
const SPARSE: Density = Density { name: "sparse", radius_nm: 20.0, closing: 0.2 };

/// A small deterministic generator (xorshift64*): the family is the same
/// on every machine and run.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407) | 1)
    }
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(2685821657736338717) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// `n` targets at `density` around own ship (13 kn, course 000, the
/// paper's Ds): those closing are aimed at the point own ship reaches in
/// 12 to 40 minutes; the rest cross the disc at random. No target starts
/// inside 1.5 nm.
fn situation(n: usize, density: Density) -> Problem {
    let mut s = Scenario::from_toml(
        "name = \"scale\"\nsafe_distance_nm = 1.0\n[own_ship]\neast_nm = 0.0\nnorth_nm = 0.0\nspeed_kn = 13.0\ncourse_deg = 0.0\n",
    )
    .expect("the scale family's own ship parses");
    let mut rng = Rng::new(SEED ^ (n as u64) << 8 ^ density.radius_nm as u64);
    let (nm, kn) = (pontus::units::METRES_PER_NM, pontus::units::METRES_PER_NM / 3600.0);
    for id in 1..=n as u32 {
        let (pos, speed, course);
        if rng.unit() < density.closing {
            let t_meet = rng.range(12.0, 40.0) * 60.0;
            let meet = Vec2::new(0.0, s.own_speed * t_meet);
            speed = rng.range(4.0, 22.0) * kn;
            let bearing = rng.range(0.0, std::f64::consts::TAU);
            let dist = (speed * t_meet).min(density.radius_nm * nm);
            pos = meet + Vec2::new(dist * bearing.sin(), dist * bearing.cos());
            course = bearing + std::f64::consts::PI;
        } else {
            let (r, b) = (rng.range(1.5, density.radius_nm) * nm, rng.range(0.0, std::f64::consts::TAU));
            pos = Vec2::new(r * b.sin(), r * b.cos());
            speed = rng.range(0.0, 18.0) * kn;
            course = rng.range(0.0, std::f64::consts::TAU);
        }
        let pos = if pos.norm() < 1.5 * nm { pos * (1.5 * nm / pos.norm().max(1.0)) } else { pos };
        s.targets.push(Target::new(id, pos, speed, course));
    }
    Problem::from_scenario(&s)
}

/// The problem one cycle (`dt` seconds) later along `plan`: own ship at
/// its planned state, every target moved on, positions relative to own.
fn one_cycle_later(p: &Problem, plan: &Plan, dt: f64) -> Problem {
    let i = ((dt / pontus::plan::ROW_STEP_S) as usize).min(plan.rows.len().saturating_sub(1));
    let s = plan.rows.get(i).map_or(p.start, |r| r.state);
    let mut q = p.clone();
    q.start = ShipState { pos: Vec2::ZERO, psi: s.psi, r: s.r };
    q.time = p.time + dt;
    q.targets = p.targets.iter().map(|t| Target { pos: t.at(dt) - (s.pos - p.start.pos), ..*t }).collect();
    q
}

/// Cold within [`DEADLINE_S`] of the call, the clock read by the caller's
/// check as the daemon's is.
fn within_deadline(p: &Problem) -> Plan {
    let answer_by = Instant::now() + Duration::from_secs_f64(DEADLINE_S);
    let passed = move || Instant::now() >= answer_by;
    Pmp::default().plan_within(p, Deadline::new(&passed))
}

/// A plan's largest shortfall below Dreq, metres (0 where every distance
/// is kept).
fn shortfall(plan: &Plan) -> f64 {
    plan.passings.iter().map(|q| -q.margin).fold(0.0, f64::max)
}

fn report(n: usize, density: Density, p: &Problem) {
    let started = Instant::now();
    let cold = Pmp::default().plan(p);
    let cold_s = started.elapsed().as_secs_f64();
    let cut = within_deadline(p);
    eprintln!(
        "scale {} n={n}: cold {:.3} s, path loss {:.0} m, short {:.1} m; within {DEADLINE_S} s: path loss {:.0} m ({:+.1} %), short {:.1} m",
        density.name,
        cold_s,
        cold.path_loss,
        shortfall(&cold),
        cut.path_loss,
        100.0 * (cut.path_loss / cold.path_loss.max(1.0) - 1.0),
        shortfall(&cut),
    );
}

fn scale(c: &mut Criterion) {
    let config = pontus::config::Config::default_config().expect("the shipped configuration");
    let daemon = config.pmp;
    for density in [SPARSE, CROWDED] {
        let mut g = c.benchmark_group(format!("pmp_scale_{}", density.name));
        g.sample_size(10);
        for n in SIZES {
            let p = situation(n, density);
            report(n, density, &p);
            g.bench_with_input(BenchmarkId::new("cold", n), &p, |b, p| {
                b.iter(|| Pmp::default().plan(black_box(p)))
            });
            g.bench_with_input(BenchmarkId::new("deadline", n), &p, |b, p| {
                b.iter(|| within_deadline(black_box(p)))
            });
            let mut warmed = Pmp::new(daemon.clone());
            let first = warmed.plan(&p);
            let next = one_cycle_later(&p, &first, CYCLE_S);
            g.bench_with_input(BenchmarkId::new("warm", n), &next, |b, next| {
                b.iter_batched(
                    || warmed.clone(),
                    |mut pmp| pmp.plan(black_box(next)),
                    criterion::BatchSize::SmallInput,
                )
            });
        }
        g.finish();
    }
}

/// One situation of the anytime family planned once without a deadline and
/// once within [`DEADLINE_S`]: its line of the report, and
/// whether the plan within the deadline keeps to #37's bar (no more short,
/// within [`DEADLINE_PATH_SLACK`] of the path loss).
fn deadline_report(name: &str, p: &Problem) -> bool {
    let started = Instant::now();
    let free = Pmp::default().plan(p);
    let free_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let cut = within_deadline(p);
    let cut_s = started.elapsed().as_secs_f64();
    let cut_short = cut.diagnostics.json().get("cut_short_by_deadline").is_some();
    let excess = cut.path_loss / free.path_loss.max(1.0) - 1.0;
    let tol = 0.005 * p.safe_distance;
    let keeps = shortfall(&cut) <= shortfall(&free) + tol && excess <= DEADLINE_PATH_SLACK;
    eprintln!(
        "deadline {name}: without {:.3} s, path loss {:.0} m, short {:.1} m; within {DEADLINE_S} s: {:.3} s{}, path loss {:.0} m ({:+.2} %), short {:.1} m{}",
        free_s,
        free.path_loss,
        shortfall(&free),
        cut_s,
        if cut_short { " (cut short)" } else { "" },
        cut.path_loss,
        100.0 * excess,
        shortfall(&cut),
        if keeps { "" } else { "  <-- beyond the bar" },
    );
    keeps
}

/// The anytime family: 1 to 40 targets at both densities and the paper's
/// j = 34, each planned within the 0.25 s deadline (criterion times that),
/// its path loss and shortfall against the same planner's without one
/// printed once.
fn anytime(c: &mut Criterion) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let path = format!("{dir}/fixtures/scenarios/lisowski2024-j34.toml");
    let text = std::fs::read_to_string(&path).expect("j = 34's scenario reads");
    let j34 = Problem::from_scenario(&Scenario::from_toml(&text).expect("j = 34's scenario parses"));
    let mut within = 0;
    let mut all = 0;
    let mut g = c.benchmark_group("pmp_deadline");
    g.sample_size(10);
    all += 1;
    within += deadline_report("j34", &j34) as usize;
    g.bench_function("j34", |b| b.iter(|| within_deadline(black_box(&j34))));
    for density in [SPARSE, CROWDED] {
        for n in DEADLINE_SIZES {
            let p = situation(n, density);
            all += 1;
            within += deadline_report(&format!("{} n={n}", density.name), &p) as usize;
            g.bench_with_input(BenchmarkId::new(density.name, n), &p, |b, p| {
                b.iter(|| within_deadline(black_box(p)))
            });
        }
    }
    g.finish();
    eprintln!("deadline: {within} of {all} situations within the bar");
}

criterion_group!(benches, scale, anytime);
criterion_main!(benches);
