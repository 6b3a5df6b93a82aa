//! Untrusted input in the closed loop (lock step, `sim::run::lockstep`): a
//! forger on the same host sends, once a second, a TTM with status L for
//! every target and an HDT 60 deg off own heading into the daemon's input.
//! From a port the input's allow-list does not name, every datagram is
//! refused and counted, and j = 2 keeps every target at Ds as without it.
//! From the simulator's own address (the allow-list cannot help), the
//! plausibility gates refuse the heading and soon distrust the input, with
//! its alarm raised; the lost reports alone would have been believed,
//! which is why an input that takes datagrams needs an allow-list of
//! source ports.

mod common;
mod loop_support;

use loop_support as closed;
use pontus::config::Config;
use pontus::nmea::checksum;
use pontus::plan::Method;
use pontus::sim::SimOptions;
use pontus::sim::run::lockstep::{self, Forgery, Lockstep, SIM_PEER};
use std::net::SocketAddr;

fn line(body: &str) -> String {
    format!("${body}*{:02X}\r\n", checksum(body.as_bytes()))
}

/// Every target lost and (with `heading`) the heading 60 deg off, from
/// `from`, once a second.
fn forgery(from: SocketAddr, targets: Vec<u32>, heading: bool) -> Forgery {
    Forgery {
        from,
        every_s: 1.0,
        lines: Box::new(move |sim| {
            let mut v: Vec<String> = targets
                .iter()
                .map(|n| line(&format!("RATTM,{n:02},1.000,0.0,T,0.0,0.0,T,,,N,,L,,,A")))
                .collect();
            let off = pontus::units::wrap_course(sim.own().psi + 60f64.to_radians()).to_degrees();
            if heading {
                v.push(line(&format!("HEHDT,{off:.1},T")));
            }
            v
        }),
    }
}

fn run(from: SocketAddr, heading: bool) -> pontus::sim::run::closed_loop::LoopOutcome {
    let s = closed::scenario("lisowski2024-j2");
    let mut config = Config::default_config().unwrap();
    config.planner = Method::Pmp;
    let (planner, steering) = pontus::daemon::planner_for(&config).unwrap();
    let mut setup = Lockstep::new(s.clone(), config, planner, steering);
    setup.sim = SimOptions::default();
    setup.duration = 600.0;
    setup.forgery = Some(forgery(from, s.targets.iter().map(|t| t.id).collect(), heading));
    lockstep::run(setup, &mut |_, _| true).unwrap()
}

#[test]
fn a_forger_on_another_port_is_refused_and_every_target_stays_at_ds() {
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let forger: SocketAddr = "127.0.0.1:40000".parse().unwrap();
    let out = run(forger, true);
    let o = closed::verdict(&s, &out, &plan, 0.02);
    closed::assert_back_on_course(&o, 60.0);
    let refused = out.daemon.refused.get("source address not allowed").copied().unwrap_or(0);
    assert!((595..=601).contains(&refused), "refused {refused}: {:?}", out.daemon);
    assert_eq!(out.daemon.ignored.get("heading jump"), None, "{:?}", out.daemon.ignored);
    eprintln!("forged from {forger}: {o:?}\nrefused {refused}");
}

#[test]
fn a_forged_heading_from_the_allowed_address_is_not_believed() {
    let out = run(SIM_PEER, true);
    // A heading 60 deg off is a jump no rate of turn explains: refused.
    // Five in ten seconds and the input is distrusted: its input alarm is
    // raised and nothing it sends is believed (the forger has made the
    // daemon blind, and the bridge is told so) until it has been clean
    // for ten seconds, which a forger once a second never lets it be.
    let jumps = out.daemon.ignored.get("heading jump").copied().unwrap_or(0);
    let distrusted = out.daemon.ignored.get("input distrusted").copied().unwrap_or(0);
    assert!(jumps >= pontus::state::plausibility::DISTRUST_FAILURES as u64, "{:?}", out.daemon.ignored);
    assert!(distrusted > 1000, "{:?}", out.daemon.ignored);
    let alarm = out.bridge.alarm_log.iter().find(|c| c.number == pontus::orders::ALARM_INPUT && c.active);
    assert!(
        alarm.is_some_and(|c| c.text.contains("IMPLAUSIBLE") && c.t < 10.0),
        "{:?}",
        out.bridge.alarm_log
    );
    assert_eq!(out.daemon.refused.get("source address not allowed"), None);
}

/// The control: the same lost reports from the allowed address are
/// believed, and the ship, steered around targets that keep vanishing,
/// passes one inside Ds. What keeps Ds above is the refusal.
#[test]
fn lost_reports_from_the_allowed_address_would_steer_the_ship_inside_ds() {
    let s = closed::scenario("lisowski2024-j2");
    let out = run(SIM_PEER, false);
    let o = pontus::sim::outcome::Outcome::of(&out.sim);
    let closest = o.passings.iter().map(|p| p.closest()).fold(f64::INFINITY, f64::min);
    assert!(closest < 0.95 * s.safe_distance, "closest {closest:.0} m");
    eprintln!("lost reports believed: closest {closest:.0} m");
}

/// Own ship from a yacht's RMC and HDG (no ROT: the rate is derived) and
/// one AIS target closing head-on, through the gateway the daemon runs,
/// with the pmp planner: the heading order of the cycle at `t = 1`, and
/// what was not believed, by reason. `forged`: each input's implausible
/// lines, sent last before that cycle.
fn yacht_order(forged: &[(usize, String)]) -> (String, std::collections::HashMap<&'static str, u64>) {
    use pontus::daemon::gateway::Gateway;
    let toml = "planner = \"pmp\"\n\
        [[input]]\nname = \"nav\"\nkind = \"udp\"\nbind = \"127.0.0.1:10110\"\n\
        [[input]]\nname = \"ais\"\nkind = \"udp\"\nbind = \"127.0.0.1:10111\"\n";
    let config = Config::from_toml(toml).unwrap();
    let (mut planner, steering) = pontus::daemon::planner_for(&config).unwrap();
    let mut gw = Gateway::new(&config, pontus::orders::Feed::Live, steering);
    let rmc = line("GPRMC,120000.00,A,5430.0000,N,01840.0000,E,10.0,0.0,150324,3.0,W,A");
    // 3 nm north of own ship, 10 kn on 180.
    let target = ais_line(230_123_456, 54.5 + 3.0 / 60.0, 18.0 + 40.0 / 60.0, 10.0, 180.0);
    for now in [0.0, 0.5, 1.0] {
        gw.line(0, rmc.as_bytes(), now);
        gw.line(0, line("HCHDG,3.0,,,,").as_bytes(), now);
        gw.line(1, target.as_bytes(), now);
    }
    for (input, l) in forged {
        gw.line(*input, l.as_bytes(), 1.0);
    }
    let world = gw.snapshot(1.0);
    let problem = gw.problem(&world).expect("own ship valid");
    gw.plan_done(planner.plan(&problem), 1.0, problem.course, true);
    let htc = gw.outputs(&world, 1.0, 0.0).into_iter().map(|o| o.line).find(|l| l.contains("HTC,"));
    (htc.expect("a heading order"), gw.stats().ignored.clone())
}

/// One AIS class A position report as a VDM line.
fn ais_line(mmsi: u32, lat: f64, lon: f64, kn: f64, cog: f64) -> String {
    use pontus::nmea::ais::{AisMessage, ClassAPosition};
    use pontus::units::{Degrees, Knots};
    let mut p = ClassAPosition::under_way(mmsi, Degrees(lat), Degrees(lon), Knots(kn), Degrees(cog));
    p.motion.second = 0;
    let m = AisMessage::ClassA(p);
    let (payload, fill_bits) = m.encode().unwrap().to_armour();
    let v = pontus::nmea::Vdm {
        fragments: 1,
        fragment: 1,
        sequence: None,
        channel: Some(b'A'),
        payload,
        fill_bits,
    };
    pontus::nmea::encode(&pontus::nmea::Sentence::Vdm(v), &pontus::nmea::Talker::new("AI").unwrap()).unwrap()
}

/// RMC's 500 kn, an RMC 5 nm off, an HDG 60 deg off and an AIS target 20
/// nm from where it was a second ago are each rejected by its reason, and
/// the heading order is the one made without them.
#[test]
fn implausible_rmc_hdg_and_ais_do_not_move_the_heading_order() {
    let (clean, none) = yacht_order(&[]);
    assert!(none.keys().all(|k| !k.contains("implausible") && !k.contains("jump")), "{none:?}");
    let forged = [
        (0, line("GPRMC,120001.00,A,5430.0000,N,01840.0000,E,500.0,0.0,150324,3.0,W,A")),
        (0, line("GPRMC,120001.00,A,5435.0000,N,01840.0000,E,10.0,0.0,150324,3.0,W,A")),
        (0, line("HCHDG,63.0,,,,")),
        (1, ais_line(230_123_456, 54.5 + 23.0 / 60.0, 18.0 + 40.0 / 60.0, 10.0, 180.0)),
    ];
    let (order, ignored) = yacht_order(&forged);
    assert_eq!(order, clean, "the heading order moved");
    for (why, n) in
        [("implausible own speed", 1), ("position jump", 1), ("heading jump", 1), ("target jump", 1)]
    {
        assert_eq!(ignored.get(why), Some(&n), "{why}: {ignored:?}");
    }
    eprintln!("order {order}");
}
