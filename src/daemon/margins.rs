//! Each planned target's robust margin from the live picture: its source
//! (AIS or the radar's tracker), its track's age, the age of its last
//! report, its range, speed and TCPA, through [`crate::plan::robust::margin`]
//! (the formula docs/PROBLEM.md states). Pure: the snapshot carries the ages.

use crate::config::RobustConfig;
use crate::plan::robust::{self, Source, Track};
use crate::state::TargetView;

/// What `robust` reads of target `t`.
pub fn track_of(t: &TargetView) -> Track {
    Track {
        source: if t.from_ais { Source::Ais } else { Source::Radar },
        age: t.tracked,
        report_age: t.age,
        range: t.range(),
        speed: t.vel.map_or(f64::NAN, |v| v.norm()),
        // Without own motion there is no TCPA: the velocity error counts
        // for the whole commit time.
        tcpa: t.cpa.map_or(f64::INFINITY, |c| c.tcpa),
    }
}

/// Target `t`'s margin beyond Ds, metres: 0 with the robust mode off; at
/// most the configured cap, which a target of non-finite figures gets.
pub fn margin_of(t: &TargetView, cfg: &RobustConfig) -> f64 {
    if !cfg.enabled {
        return 0.0;
    }
    let m = robust::margin(&track_of(t));
    if m.is_finite() { m.clamp(0.0, cfg.max_margin_m) } else { cfg.max_margin_m }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::{Cpa, Vec2};
    use crate::state::{SourceId, TargetKey, Tracking};
    use crate::units::Knots;

    /// A target 4 nm off at 12 kn, CPA 6 min ahead, tracked `tracked` s.
    fn view(from_ais: bool, tracked: f64) -> TargetView {
        TargetView {
            key: TargetKey { source: SourceId(0), number: 1 },
            id: 1,
            name: None,
            tracking: Tracking::Tracked,
            rel: Vec2::new(0.0, 4.0 * 1852.0),
            vel: Some(Vec2::velocity(Knots(12.0).mps(), std::f64::consts::PI)),
            age: 0.0,
            tracked,
            from_ais,
            cpa: Some(Cpa { distance: 500.0, tcpa: 360.0 }),
            radar: None,
            ais: None,
        }
    }

    #[test]
    fn a_young_radar_track_is_given_more_than_a_mature_one_and_than_ais() {
        let cfg = RobustConfig::default();
        let young = margin_of(&view(false, 20.0), &cfg);
        let mature = margin_of(&view(false, 600.0), &cfg);
        let ais = margin_of(&view(true, 20.0), &cfg);
        assert!(young > mature + 100.0, "young {young:.0} m, mature {mature:.0} m");
        assert!(mature > 3.0 * ais, "mature radar {mature:.0} m, AIS {ais:.0} m");
        // Exactly the formula's, below the cap.
        assert_eq!(mature, robust::margin(&track_of(&view(false, 600.0))));
        assert!(young < cfg.max_margin_m);
        // The source, ages, range, speed and TCPA are the view's.
        let t = track_of(&TargetView { age: 4.0, ..view(true, 90.0) });
        assert_eq!((t.source, t.age, t.report_age, t.tcpa), (Source::Ais, 90.0, 4.0, 360.0));
        assert!((t.range - 4.0 * 1852.0).abs() < 1e-9 && (t.speed - Knots(12.0).mps()).abs() < 1e-12);
    }

    /// From the sentences to the problem: a radar target reported every
    /// few seconds is given its margin in the daemon's problem, the margin
    /// shrinking as the track matures (its age kept across reports); with
    /// `[robust]` off the problem carries none and asks Ds.
    #[test]
    fn the_daemon_s_problem_carries_each_target_s_margin_as_its_track_matures() {
        use crate::config::Config;
        use crate::daemon::steering::{PlanSettings, Steering};
        use crate::nmea::tests_support::line;
        use crate::state::tests::sentence;
        let config = Config::from_toml("").unwrap();
        let mut tracker = crate::state::Tracker::new(config.freshness, config.gga);
        // Own ship north at 10 kn; target 3 dead ahead, 12 kn south.
        let report = |t: &mut crate::state::Tracker, at: f64, range_nm: f64| {
            for body in [
                "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,",
                "HEHDT,0.0,T",
                "TIROT,0.0,A",
                "VWVHW,,T,,M,10.0,N,18.5,K",
                &format!("RATTM,03,{range_nm:.3},0.0,T,12.00,180.0,T,,,N,,T,,,A"),
            ] {
                t.apply(&line(&sentence(body)), SourceId(0), at);
            }
        };
        let on = Steering::new(PlanSettings::from_config(&config));
        let margins_at = |t: &mut crate::state::Tracker, at: f64| {
            report(t, at, 4.0);
            let world = t.snapshot(at);
            let p = on.problem(&world).expect("own ship is valid");
            assert_eq!(p.margins.len(), 1);
            assert_eq!(p.margins[0], margin_of(&world.targets[0], &config.robust));
            assert!((p.required(0) - (1.0 + p.margins[0] / 1852.0)).abs() < 1e-12);
            (p.margins[0], world.targets[0].tracked)
        };
        let (young, age) = margins_at(&mut tracker, 0.0);
        assert_eq!(age, 0.0);
        for at in (5..200).step_by(5) {
            margins_at(&mut tracker, f64::from(at));
        }
        let (mature, age) = margins_at(&mut tracker, 200.0);
        assert_eq!(age, 200.0);
        assert!(young > mature + 100.0, "young {young:.0} m, mature {mature:.0} m");
        let off_config = Config::from_toml("[robust]\nenabled = false\n").unwrap();
        let off = Steering::new(PlanSettings::from_config(&off_config));
        let p = off.problem(&tracker.snapshot(200.0)).expect("own ship is valid");
        assert!(p.margins.is_empty());
        assert_eq!(p.required(0), 1.0);
    }

    #[test]
    fn off_gives_none_and_the_cap_holds_for_any_figures() {
        let off = RobustConfig { enabled: false, ..RobustConfig::default() };
        assert_eq!(margin_of(&view(false, 20.0), &off), 0.0);
        let cap = RobustConfig { max_margin_m: 100.0, ..RobustConfig::default() };
        assert_eq!(margin_of(&view(false, 20.0), &cap), 100.0);
        let unknown = TargetView { vel: None, cpa: None, ..view(false, 20.0) };
        assert_eq!(margin_of(&unknown, &RobustConfig::default()), RobustConfig::default().max_margin_m);
        let far = TargetView { rel: Vec2::new(0.0, f64::INFINITY), ..view(false, 20.0) };
        assert_eq!(margin_of(&far, &RobustConfig::default()), RobustConfig::default().max_margin_m);
    }
}
