//! What the closed-loop tests share: the scenarios, the offline plan, one
//! closed loop with the maximum-principle planner in the daemon, and the
//! verdicts measured on the simulated world.

#![allow(dead_code)]

pub mod gear;

use pontus::config::Config;
use pontus::geo::Vec2;
use pontus::model::{Target, closest_on_ray, closest_on_segment};
use pontus::plan::Method;
use pontus::plan::{Plan, Planner, Problem};
use pontus::scenario::Scenario;
use pontus::sim::SimOptions;
use pontus::sim::outcome::Outcome;
use pontus::sim::run::closed_loop::{self, ClosedLoop, LoopOutcome};
use std::sync::{Mutex, MutexGuard};

/// The shipped configuration's gateway reading one stdin input that may
/// send every input sentence (the simulator's lines fed by hand), up at 0.
pub fn stdin_gateway() -> pontus::daemon::gateway::Gateway {
    use pontus::config::{ChecksumPolicy, InputConfig, InputKind, RotUnit, default_input_sentences};
    let mut config = Config::default_config().unwrap();
    config.inputs = vec![InputConfig {
        name: "sim".into(),
        kind: InputKind::Stdin,
        checksum: ChecksumPolicy::Required,
        rot_unit: RotUnit::DegPerMin,
        silence_s: 30.0,
        sentences: default_input_sentences(),
    }];
    let mut gw = pontus::daemon::gateway::Gateway::new(&config, pontus::orders::Feed::Live, false);
    gw.input_up(0, 0.0);
    gw
}

/// The shipped configuration with the robust margin off: the loops that
/// compare the daemon with the plan made on the exact picture plan as that
/// plan does (tests/closed_loop_tracker.rs runs the margin).
pub fn exact_config() -> Config {
    let mut c = Config::default_config().unwrap();
    c.robust.enabled = false;
    c
}

/// A steering gear that follows its order at once (no rate limit).
pub const FAST_GEAR: f64 = f64::INFINITY;

/// Closed loops run on wall-clock pace: one at a time, so that they do not
/// starve each other of the machine's two cores.
pub fn one_at_a_time() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

pub fn scenario(name: &str) -> Scenario {
    let p = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(std::path::Path::new(&p)).unwrap()
}

/// The maximum-principle plan for the scenario, made before the run.
pub fn offline_plan(s: &Scenario) -> Plan {
    pontus::plan::pmp::Pmp::default().plan(&Problem::from_scenario(s))
}

/// The closed loop on `s` with `pmp` in the daemon (default configuration
/// otherwise) at `speed` times real time for `duration` simulated seconds.
pub fn pmp_loop(s: &Scenario, sim: SimOptions, speed: f64, duration: f64) -> LoopOutcome {
    pmp_loop_silent_after(s, sim, speed, duration, 30.0)
}

/// [`pmp_loop`] with the serial input counted lost after `silence_s`
/// simulated seconds without a line.
pub fn pmp_loop_silent_after(
    s: &Scenario,
    sim: SimOptions,
    speed: f64,
    duration: f64,
    silence_s: f64,
) -> LoopOutcome {
    pmp_loop_with(s, sim, speed, duration, silence_s, exact_config())
}

/// [`pmp_loop_silent_after`] with the daemon's configuration given.
pub fn pmp_loop_with(
    s: &Scenario,
    sim: SimOptions,
    speed: f64,
    duration: f64,
    silence_s: f64,
    mut config: Config,
) -> LoopOutcome {
    config.planner = Method::Pmp;
    // The paper's problem, as the offline plan the loops are measured
    // against: no COLREGs duties.
    config.colregs = None;
    let (planner, steering) = pontus::daemon::planner_for(&config).unwrap();
    let mut setup = ClosedLoop::new(s.clone(), config, planner, steering);
    setup.sim = sim;
    setup.speed = speed;
    setup.duration = duration;
    setup.silence_s = silence_s;
    closed_loop::run(setup, &mut |_, _| {}).unwrap()
}

/// Every target passed at its required distance `min(Ds, d(0))` (or, where
/// the offline plan cannot keep that, at the plan's own distance), within
/// `tolerance` of it, over the run and its straight continuation; and the
/// daemon never found own ship not answering the helm.
pub fn verdict(s: &Scenario, out: &LoopOutcome, plan: &Plan, tolerance: f64) -> Outcome {
    let o = Outcome::of(&out.sim);
    let mut bad = Vec::new();
    for (p, tg) in o.passings.iter().zip(&s.targets) {
        let dreq = s.safe_distance.min(tg.pos.norm());
        let planned = plan.passings.iter().find(|q| q.target_id == tg.id).map_or(dreq, |q| q.min_distance);
        let required = if plan.feasible { dreq } else { dreq.min(planned) };
        if p.closest() < (1.0 - tolerance) * required {
            bad.push(format!(
                "target {} passed at {:.0} m (at {:.0} s; {:.0} m ahead), required {:.0} m",
                p.target_id, p.min_distance, p.at, p.ahead, required
            ));
        }
    }
    // A ship that follows its orders answers the helm throughout.
    if let Some(c) = out.bridge.alarm_log.iter().find(|c| c.number == pontus::orders::ALARM_HELM) {
        bad.push(format!("not answering the helm at {:.0} s: {}", c.t, c.text));
    }
    assert!(
        bad.is_empty(),
        "{}\nrun: {:?}\ndaemon: {:?}\nalarms: {:?}",
        bad.join("\n"),
        out.stats,
        out.daemon,
        out.bridge.alarm_log.iter().map(|c| (c.t.round(), c.number, c.active)).collect::<Vec<_>>()
    );
    o
}

/// Back on the original course: heading within 1 deg of it at the end, and
/// for `settled_s` before it. (Not the plan's terminal rate of 0.05 deg/s:
/// the daemon trims small heading errors with short full-rudder turns, so
/// the rate at the last instant may be larger while the heading holds.)
pub fn assert_back_on_course(o: &Outcome, settled_s: f64) {
    assert!(o.on_course(), "not back on course at the end: {o:?}");
    let since = o.back_on_course_at.unwrap_or(0.0);
    assert!(
        since <= o.duration - settled_s,
        "back on course only at {since:.0} s of {:.0}: {o:?}",
        o.duration
    );
}

/// The realised path loss within `fraction` of the plan's.
pub fn assert_path_loss_near(o: &Outcome, plan: &Plan, fraction: f64) {
    let d = (o.path_loss - plan.path_loss).abs();
    assert!(
        d <= fraction * plan.path_loss,
        "realised path loss {:.0} m, offline plan {:.0} m ({:+.1} %)",
        o.path_loss,
        plan.path_loss,
        100.0 * (o.path_loss - plan.path_loss) / plan.path_loss
    );
}

/// How close `plan` (flown from t = 0) would pass target `id` if that
/// target altered to `course` and `speed` at `at` seconds, metres.
pub fn plan_against_manoeuvre(s: &Scenario, plan: &Plan, id: u32, at: f64, course: f64, speed: f64) -> f64 {
    let Some(t) = s.targets.iter().find(|t| t.id == id) else { return f64::INFINITY };
    let moved = Target::new(id, t.at(at), speed, course);
    let rel = |t_s: f64, own: Vec2| own - moved.at(t_s - at);
    let mut best = f64::INFINITY;
    for w in plan.rows.windows(2).filter(|w| w[1].t >= at) {
        let t0 = w[0].t.max(at);
        let own0 = w[0].state.pos + (w[1].state.pos - w[0].state.pos) * ((t0 - w[0].t) / (w[1].t - w[0].t));
        best =
            best.min(closest_on_segment(t0, rel(t0, own0), w[1].t, rel(w[1].t, w[1].state.pos)).distance());
    }
    if let Some(last) = plan.rows.last() {
        let v = Vec2::velocity(s.own_speed, s.own_course);
        best = best.min(closest_on_ray(last.t, rel(last.t, last.state.pos), v - moved.vel).distance());
    }
    best
}

/// The lock-step closed loop on `s` (`sim::run::lockstep`) with `pmp` in
/// the daemon and `config` otherwise, for `duration` simulated seconds,
/// the daemon's sentences `latency_s` late (beyond the tick).
pub fn pmp_lockstep(
    s: &Scenario,
    sim: SimOptions,
    duration: f64,
    latency_s: f64,
    config: Config,
) -> LoopOutcome {
    pmp_lockstep_phased(s, sim, duration, latency_s, config.cycle_s, config)
}

/// [`pmp_lockstep`] with the daemon's first cycle at `first_cycle_s`.
pub fn pmp_lockstep_phased(
    s: &Scenario,
    sim: SimOptions,
    duration: f64,
    latency_s: f64,
    first_cycle_s: f64,
    mut config: Config,
) -> LoopOutcome {
    config.planner = Method::Pmp;
    lockstep(s, sim, duration, latency_s, first_cycle_s, config)
}

/// The lock-step closed loop on `s` with the planner `config` names, on
/// the paper's problem (no COLREGs duties: the loops are measured against
/// the offline plan PROBLEM.md asks); [`lockstep_as_configured`] keeps them.
pub fn lockstep(
    s: &Scenario,
    sim: SimOptions,
    duration: f64,
    latency_s: f64,
    first_cycle_s: f64,
    mut config: Config,
) -> LoopOutcome {
    config.colregs = None;
    lockstep_as_configured(s, sim, duration, latency_s, first_cycle_s, config)
}

/// [`lockstep`] with the configuration's COLREGs duties as they are.
pub fn lockstep_as_configured(
    s: &Scenario,
    sim: SimOptions,
    duration: f64,
    latency_s: f64,
    first_cycle_s: f64,
    config: Config,
) -> LoopOutcome {
    let (planner, steering) = pontus::daemon::planner_for(&config).unwrap();
    assert!(steering, "{:?} steers", config.planner);
    let mut setup = pontus::sim::run::lockstep::Lockstep::new(s.clone(), config, planner, steering);
    setup.sim = sim;
    setup.duration = duration;
    setup.latency_s = latency_s;
    setup.first_cycle_s = first_cycle_s;
    pontus::sim::run::lockstep::run(setup, &mut |_, _| true).unwrap()
}

/// A planner that hands each cycle's problem and plan to `watch`: in lock
/// step the planner runs in line, so the watch sees every plan the daemon
/// acted on.
pub struct Watched<F> {
    pub inner: pontus::daemon::BoxPlanner,
    pub watch: F,
}

impl<F: FnMut(&Problem, &Plan) + Send> Planner for Watched<F> {
    fn method(&self) -> pontus::plan::Method {
        self.inner.method()
    }
    fn plan(&mut self, problem: &Problem) -> Plan {
        let plan = self.inner.plan(problem);
        (self.watch)(problem, &plan);
        plan
    }
}

/// [`pmp_lockstep`] with every cycle's problem and plan shown to `watch`.
pub fn pmp_lockstep_watched(
    s: &Scenario,
    duration: f64,
    mut config: Config,
    watch: impl FnMut(&Problem, &Plan) + Send + 'static,
) -> LoopOutcome {
    config.planner = Method::Pmp;
    config.colregs = None;
    let (inner, steering) = pontus::daemon::planner_for(&config).unwrap();
    let planner = Box::new(Watched { inner, watch });
    let mut setup = pontus::sim::run::lockstep::Lockstep::new(s.clone(), config, planner, steering);
    setup.duration = duration;
    pontus::sim::run::lockstep::run(setup, &mut |_, _| true).unwrap()
}

/// The boxed-in family: j = 34's targets repeated beyond 34 with small
/// offsets, cut to `n` (as the benchmarks' `crowd`).
pub fn crowd(n: usize) -> Scenario {
    let mut s = scenario("lisowski2024-j34").with_targets(n);
    s.name = format!("j = 34's targets repeated to {n}");
    s
}

/// A planner whose every cycle's deadline passes after `polls` checks
/// (`plan::deadline::AfterPolls`): the daemon's budget cut at a fixed point
/// of the search, the same on any machine, so that a lock-step loop shows
/// what a live loop whose budget runs out there does.
pub struct CutAfterPolls {
    pub inner: pontus::daemon::BoxPlanner,
    pub polls: usize,
    /// Cycles whose deadline passed before the search ended.
    pub cut: std::sync::Arc<std::sync::atomic::AtomicUsize>,
}

impl Planner for CutAfterPolls {
    fn method(&self) -> Method {
        self.inner.method()
    }
    fn plan(&mut self, problem: &Problem) -> Plan {
        let left = pontus::plan::deadline::AfterPolls::new(self.polls);
        let check = || left.passed();
        let plan = self.inner.plan_within(problem, pontus::plan::Deadline::new(&check));
        if left.ran_out() {
            self.cut.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        plan
    }
}
