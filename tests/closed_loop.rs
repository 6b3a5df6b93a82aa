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
