//! The daemon and the simulator together (issue 5): sensors into the daemon
//! through a pseudo-terminal pair, orders and alarms back over UDP on
//! loopback, both on a clock faster than real time.

use pontus::config::Config;
use pontus::plan::HoldCourse;
use pontus::scenario::Scenario;
use pontus::sim::run::closed_loop::{self, ClosedLoop};

fn scenario(name: &str) -> Scenario {
    let p = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(std::path::Path::new(&p)).unwrap()
}

#[test]
fn the_monitor_sees_j2_through_the_pty_and_alarms_without_steering() {
    let config = Config::default_config().unwrap();
    let mut setup = ClosedLoop::new(scenario("lisowski2024-j2"), config, Box::new(HoldCourse), false);
    setup.speed = 20.0;
    setup.duration = 60.0;
    let out = closed_loop::run(setup, &mut |_, _| {}).unwrap();
    eprintln!("{:?}\n{:?}\n{:?}", out.stats, out.daemon, out.bridge.alarm_log);
    assert!(out.daemon.sentences > 1000, "{:?}", out.daemon);
    assert_eq!(out.daemon.rejects.total(), 0, "{:?}", out.daemon.rejects);
    assert!(out.bridge.orders.is_empty(), "a monitor orders no rudder");
    // Target 1 passes 0.44 nm ahead at 7.4 min: inside the 20 min horizon.
    let first = out.bridge.raised_between(0.0, 60.0).find(|c| c.text.contains('1'));
    assert!(first.is_some(), "{:?}", out.bridge.alarm_log);
}

#[test]
fn the_demo_shows_the_loop_and_draws_it() {
    let svg = std::env::temp_dir().join(format!("pontus-demo-{}.svg", std::process::id()));
    let demo = closed_loop::Demo {
        config: Config::default_config().unwrap(),
        planner: Box::new(HoldCourse),
        steering: false,
        offline: None,
        speed: 30.0,
        duration: 30.0,
        svg: Some(svg.clone()),
        tty: false,
        log_every_s: 10.0,
    };
    let mut view = Vec::new();
    let out = closed_loop::demo(demo, &mut view).unwrap();
    let text = String::from_utf8(view).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // A view line at 0, 10, 20 and 30 s, then the summary.
    assert!(lines[0].starts_with("00:00:00 55°33.000'N 010°57.000'E HDG 000.0"), "{text}");
    assert!(lines[3].starts_with("00:00:30 "), "{text}");
    assert!(lines[3].contains("101 TGT 1 CPA 0.44NM"), "{text}");
    assert!(text.contains("simulated 30 s") && text.contains("drawn in"), "{text}");
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.contains("Lisowski 2024, Table 1 (j = 2)"));
    assert_eq!(out.sim.track().len(), 31);
    let _ = std::fs::remove_file(&svg);
}
