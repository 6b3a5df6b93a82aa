//! The closed loop on one simulated clock with the targets as AIS sends
//! them: type 1 positions at each ship's reporting interval (6 s at 14-23
//! kn, 10 s slower), type 5 static data in two fragments, own ship's VDO;
//! and as AIS and ARPA TTM for the same ships, which the daemon must fuse
//! into one target each. Either way it must steer the paper's j = 2 as it
//! does from TTM alone.

mod common;
mod loop_support;

use loop_support as closed;
use pontus::sim::ais::{AisUnit, TARGET_MMSI_BASE, TargetWire};
use pontus::sim::record::{TICK_S, lines_due};
use pontus::sim::{SimOptions, Simulation};

fn run_j2(targets: TargetWire) {
    run_j2_with(SimOptions { targets, ..SimOptions::default() });
}

fn run_j2_with(sim: SimOptions) {
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let (targets, class) = (sim.targets, sim.ais_class);
    let out = closed::pmp_lockstep(&s, sim, 600.0, 0.0, closed::exact_config());
    let o = closed::verdict(&s, &out, &plan, 0.02);
    eprintln!(
        "j2, targets as {targets:?} class {class:?}: {o:?}\noffline plan: path loss {:.0} m",
        plan.path_loss
    );
    closed::assert_back_on_course(&o, 60.0);
    closed::assert_path_loss_near(&o, &plan, 0.15);
    assert!(out.stats.orders_applied > 500 && out.stats.orders_refused == 0, "{:?}", out.stats);
    assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
}

/// j = 2 from AIS alone: every target passed at Ds (2 % for sensor
/// timing), back on course, path loss within 15 % of the offline plan's.
#[test]
fn j2_from_ais_alone_keeps_ds_and_returns_to_course() {
    run_j2(TargetWire::Ais);
}

/// j = 2 from class B CS transponders alone (types 18 and 24, a position
/// every 30 s): the same verdicts, the targets dead-reckoned between
/// reports.
#[test]
fn j2_from_class_b_ais_keeps_ds_and_returns_to_course() {
    run_j2_with(SimOptions { targets: TargetWire::Ais, ais_class: AisUnit::B, ..SimOptions::default() });
}

/// j = 2 from AIS and TTM for the same ships: the same verdicts.
#[test]
fn j2_from_ais_and_ttm_keeps_ds_and_returns_to_course() {
    run_j2(TargetWire::Both);
}

/// The daemon's picture of j = 2 sent both ways, every 10 s for five
/// minutes: one target per ship, each the radar's number with the ship's
/// MMSI and name, never a second target for the same ship; own ship's VDO
/// no target at all; and the AIS messages all joined, none lost.
#[test]
fn ais_and_ttm_of_one_ship_are_one_target() {
    let s = closed::scenario("lisowski2024-j2");
    let mut gw = closed::stdin_gateway();
    let mut sim = Simulation::new(&s, SimOptions { targets: TargetWire::Both, ..SimOptions::default() });
    let n = s.targets.len();
    let mut checked = 0;
    for k in 0..3000 {
        if k > 0 {
            sim.step(TICK_S);
        }
        let now = sim.time();
        let lines = lines_due(&mut sim, false).unwrap();
        gw.bytes(0, lines.concat().as_bytes(), now, sim.unix_time());
        if k % 100 != 99 {
            continue;
        }
        let w = gw.snapshot(now);
        assert_eq!(w.targets.len(), n, "at {now} s: {:?}", w.targets);
        let mut ids: Vec<u32> = Vec::new();
        for t in &w.targets {
            let radar = t.radar.expect("fused with its radar target");
            let ais = t.ais.as_ref().expect("fused with its AIS target");
            assert_eq!(ais.mmsi, TARGET_MMSI_BASE + u32::from(radar.number), "{t:?}");
            assert!(t.is_planned(), "{t:?}");
            assert_eq!(
                t.label(),
                format!("TGT {} / MMSI {} \"TARGET {}\"", radar.number, ais.mmsi, radar.number)
            );
            ids.push(t.id);
        }
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), n);
        checked += 1;
    }
    assert_eq!(checked, 30);
    let f = gw.ais_fragments();
    assert!(f.joined >= n as u64 && f.lost == 0 && f.timed_out == 0, "{f:?}");
    assert_eq!(gw.stats().ignored.get("own ship's AIS"), Some(&50));
}
