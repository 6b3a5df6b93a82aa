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
