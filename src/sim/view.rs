//! The live view of a closed-loop run, one status line for the terminal:
//! time, own position, heading, rudder and rudder order (and the heading
//! the autopilot steers, when ordered one), the nearest target's distance,
//! CPA and TCPA, and the daemon's active alarms. Pure: a string from the
//! world and what the bridge heard (`pontus demo` prints it).

use super::bridge::Bridge;
use super::simulation::Simulation;
use crate::geo::{LatLon, Vec2, cpa};
use crate::units::{Degrees, NauticalMiles};

/// `55°33.123'N 010°57.000'E`
pub fn position(p: LatLon) -> String {
    let dm = |v: f64, pos: char, neg: char, w: usize| {
        let a = v.abs();
        let d = a.trunc();
        let mut m = (a - d) * 60.0;
        let mut d = d as u32;
        // 59.9996' rounds to 60.000': carry it into the degrees.
        if m >= 59.9995 {
            m = 0.0;
            d += 1;
        }
        format!("{d:0w$}°{m:06.3}'{}", if v < 0.0 { neg } else { pos })
    };
    format!("{} {}", dm(p.lat_deg, 'N', 'S', 2), dm(p.lon_deg, 'E', 'W', 3))
}

/// A rudder angle as the helm reads it: `S12.0`, `P03.5`, `  0.0`.
pub fn rudder(r: f64) -> String {
    let d = Degrees::from_radians(r).0;
    if d.abs() < 0.05 {
        "  0.0".into()
    } else {
        format!("{}{:04.1}", if d > 0.0 { 'S' } else { 'P' }, d.abs())
    }
}

/// The status line of the present moment.
pub fn status_line(sim: &Simulation, bridge: &Bridge) -> String {
    let t = sim.time().max(0.0) as u64;
    let own = sim.own();
    let own_vel = Vec2::velocity(sim.own_speed(), own.psi);
    let nearest = sim
        .target_positions()
        .into_iter()
        .zip(sim.target_velocities())
        .map(|((id, p), v)| (id, p - own.pos, v))
        .min_by(|a, b| a.1.norm().total_cmp(&b.1.norm()));
    let target = match nearest {
        Some((id, rel, v)) => {
            let c = cpa(rel, v - own_vel);
            let tcpa = if c.tcpa >= 0.0 { format!("{:5.1} min", c.tcpa / 60.0) } else { "  past   ".into() };
            format!(
                "TGT {id:>2} {:5.2} nm CPA {:4.2} nm TCPA {tcpa}",
                NauticalMiles::from_metres(rel.norm()).0,
                NauticalMiles::from_metres(c.distance).0
            )
        }
        None => "no targets".into(),
    };
    let alarms: Vec<String> = bridge.active_alarms().map(|(n, a)| format!("{n:03} {}", a.text)).collect();
    // Ordered a heading (HTC mode H): the rudder order is the autopilot's.
    let steer = sim
        .heading_order()
        .map_or(String::new(), |h| format!(" (AP {:05.1})", super::wire::wire_course(h).0));
    format!(
        "{:02}:{:02}:{:02} {} HDG {:05.1} RUD {} ORD {}{steer} | {} | {}",
        t / 3600,
        t / 60 % 60,
        t % 60,
        position(sim.own_position()),
        super::wire::wire_course(own.psi).0,
        rudder(sim.rudder()),
        rudder(sim.rudder_order()),
        target,
        if alarms.is_empty() { "no alarms".to_string() } else { alarms.join("; ") },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::sim::SimOptions;

    #[test]
    fn the_first_line_of_j2() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
        let s = Scenario::load(std::path::Path::new(path)).unwrap();
        let mut sim = Simulation::new(&s, SimOptions::default());
        sim.command_rudder(Degrees(-20.0).radians());
        sim.step(2.0);
        let line = status_line(&sim, &Bridge::default());
        assert!(line.starts_with("00:00:02 55°33.011'N 010°57.000'E HDG 000.0"), "{line}");
        assert!(line.contains("RUD P05.0 ORD P20.0"), "{line}");
        assert!(line.contains("| TGT  2  3.67 nm CPA ") && line.ends_with("| no alarms"), "{line}");
        sim.command_heading(Degrees(315.0).radians(), f64::NAN);
        let line = status_line(&sim, &Bridge::default());
        assert!(line.contains(" ORD P31.3 (AP 315.0) | TGT"), "{line}");
        assert_eq!(position(LatLon { lat_deg: -0.99999999, lon_deg: -179.5 }), "01°00.000'S 179°30.000'W");
    }
}
