//! `sim::run` on real loopback I/O, without the daemon: sensor lines out over
//! UDP and a pseudo-terminal, rudder orders back over UDP and the same pty,
//! at accelerated time. The test itself plays the steering daemon.

use pontus::nmea::{self, DecodeOptions, Framer, FramerOptions, Htc, Ror, Sentence, Talker};
use pontus::scenario::Scenario;
use pontus::sim::bridge::Bridge;
use pontus::sim::run::{Endpoints, LiveOptions, UdpOrders, UdpSink, master_ends, run_live};
use pontus::sim::{SimOptions, Simulation};
use pontus::units::Degrees;
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::net::UdpSocket;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn j2() -> Scenario {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
    Scenario::load(std::path::Path::new(p)).unwrap()
}

#[test]
fn udp_sensors_out_and_rudder_orders_in() {
    let daemon = UdpSocket::bind("127.0.0.1:0").unwrap();
    daemon.set_read_timeout(Some(Duration::from_millis(50))).unwrap();
    let orders = UdpOrders::bind("127.0.0.1:0".parse().unwrap()).unwrap();
    let orders_addr = orders.local_addr().unwrap();
    let mut ends = Endpoints::default();
    ends.sinks.push(Box::new(UdpSink::new(daemon.local_addr().unwrap()).unwrap()));
    ends.orders.push(Box::new(orders));
    // 20 s of simulated time at 40 times real time: half a second.
    let options = LiveOptions { speed: 40.0, duration: 20.0, tag_blocks: false };
    let sim_thread = std::thread::spawn(move || {
        let mut sim = Simulation::new(&j2(), SimOptions::default());
        let stop = AtomicBool::new(false);
        let mut bridge = Bridge::default();
        let stats = run_live(&mut sim, &mut ends, &options, &stop, &mut bridge, &mut |_, _| {}).unwrap();
        (sim, stats)
    });
    let order = nmea::encode(
        &Sentence::Htc(Htc::rudder_order(Degrees(10.0), Degrees(35.0))),
        &Talker::new("II").unwrap(),
    )
    .unwrap();
    let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut buf = [0u8; 2048];
    let mut sent = false;
    loop {
        // Read until the simulator has finished and nothing more comes.
        let n = match daemon.recv(&mut buf) {
            Ok(n) => n,
            Err(_) if sim_thread.is_finished() => break,
            Err(_) => continue,
        };
        let line = std::str::from_utf8(&buf[..n]).unwrap();
        assert!(line.ends_with("\r\n") && line.starts_with('$'), "{line:?}");
        let s = nmea::decode_line(line, &FramerOptions::default(), &DecodeOptions::default())
            .unwrap_or_else(|e| panic!("{line}: {e}"));
        *counts.entry(s.id().to_string()).or_insert(0) += 1;
        if !sent && s.id() == "HDT" {
            sender.send_to(order.as_bytes(), orders_addr).unwrap();
            sent = true;
        }
    }
    let (sim, stats) = sim_thread.join().unwrap();
    assert_eq!(stats.orders_applied, 1, "{stats:?}");
    assert!((sim.rudder_order() - Degrees(10.0).radians()).abs() < 1e-9);
    // The rudder got there at 2.5 deg/s and the ship is turning to starboard.
    assert!((sim.rudder() - Degrees(10.0).radians()).abs() < 1e-9 && sim.own().r > 0.0);
    // t = 0 .. 20 s: 21 fixes, 201 headings, 7 sweeps of 2 targets.
    let want: BTreeMap<String, usize> = [("GGA", 21), ("HDT", 201), ("ROT", 201), ("VHW", 21), ("TTM", 14)]
        .map(|(k, v)| (k.to_string(), v))
        .into();
    assert_eq!(counts, want);
    assert_eq!((stats.lines_sent, stats.lines_dropped), (458, 0));
}

#[test]
fn pty_sensors_out_and_rudder_orders_back_on_the_same_line() {
    let (master, mut slave) = serialport::TTYPort::pair().unwrap();
    serialport::SerialPort::set_timeout(&mut slave, Duration::from_millis(50)).unwrap();
    let (writer, reader) = master_ends(master).unwrap();
    let mut ends = Endpoints::default();
    ends.sinks.push(Box::new(writer));
    ends.orders.push(Box::new(reader));
    let options = LiveOptions { speed: 40.0, duration: 10.0, tag_blocks: true };
    let sim_thread = std::thread::spawn(move || {
        let mut sim = Simulation::new(&j2(), SimOptions::default());
        let stop = AtomicBool::new(false);
        let mut bridge = Bridge::default();
        let stats = run_live(&mut sim, &mut ends, &options, &stop, &mut bridge, &mut |_, _| {}).unwrap();
        // The master goes back with the result: closing it would hang up the
        // line and discard what the test has not read yet.
        (sim, stats, ends)
    });
    let mut framer = Framer::new(FramerOptions::default());
    let mut ids: BTreeMap<String, usize> = BTreeMap::new();
    let mut buf = [0u8; 4096];
    let mut ordered = false;
    loop {
        let n = match slave.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(_) if sim_thread.is_finished() => break,
            Err(_) => continue,
        };
        for f in framer.push(&buf[..n]) {
            let f = f.unwrap();
            assert!(f.tag().and_then(|t| t.time()).is_some(), "--tag-blocks: {}", f.raw());
            let s = nmea::decode(&f, &DecodeOptions::default()).unwrap();
            *ids.entry(s.id().to_string()).or_insert(0) += 1;
        }
        if !ordered {
            let ror = nmea::encode(&Sentence::Ror(Ror::single(Degrees(-5.0))), &Talker::new("II").unwrap());
            slave.write_all(ror.unwrap().as_bytes()).unwrap();
            ordered = true;
        }
    }
    let (sim, stats, _ends) = sim_thread.join().unwrap();
    assert_eq!(stats.orders_applied, 1, "{stats:?}");
    assert!((sim.rudder_order() - Degrees(-5.0).radians()).abs() < 1e-9);
    assert_eq!(ids.get("HDT"), Some(&101));
    assert_eq!(ids.get("TTM"), Some(&8));
}
