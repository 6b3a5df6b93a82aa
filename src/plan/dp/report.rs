//! dp's diagnostics, typed: the lattice it searched, the speed and buffer of
//! the plan, and the search's counters. Carried typed in the plan
//! ([`crate::plan::diagnostics::Diagnostics`]); JSON only where the plan
//! leaves pontus (keys as in the plan's JSON, figures rounded there).

use super::Settings;
use super::lattice::Stats;
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;

/// A figure rounded to `P` decimal places when written.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rounded<const P: i32>(pub f64);

impl<const P: i32> Serialize for Rounded<P> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let k = 10f64.powi(P);
        s.serialize_f64((self.0 * k).round() / k)
    }
}

/// A plan's dp figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub lattice: LatticeReport,
    /// Why the plan is what it is, where that is not a search's result.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The speed of the plan as a fraction of V0, and the largest turn of
    /// a corner at it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_turn_deg: Option<Rounded<3>>,
    /// Per target id, the shortfall its first stage cannot avoid.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub unavoidable_shortfall_m: BTreeMap<String, Unavoidable>,
    /// The lattice path's own figures, the buffer it kept and the searches
    /// it took to keep the flown path outside every domain.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<SearchReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lattice_nodes: Option<usize>,
    /// Present (true) where the caller's deadline cut the search short
    /// ([`super::Dp::plan_by`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut_short_by_deadline: Option<bool>,
}

/// The lattice dp searched.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LatticeReport {
    pub stage_m: Rounded<3>,
    pub lateral_m: Rounded<3>,
    pub refinements: usize,
    pub refine_factor: usize,
    pub finest_lateral_m: Rounded<3>,
    pub max_heading_deg: f64,
}

/// A shortfall a target imposes whatever the plan, and until when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Unavoidable {
    pub metres: Rounded<3>,
    /// None: to the end.
    pub until_s: Option<Rounded<1>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathReport {
    pub lattice_path_loss_m: Rounded<3>,
    pub lattice_shortfall_m: Rounded<3>,
    pub buffer_m: Rounded<3>,
    pub attempts: usize,
}

/// The search's counters and the speeds it tried.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchReport {
    pub stages: usize,
    pub states: usize,
    pub transitions: usize,
    pub edge_tests: usize,
    pub speeds_tried: Vec<f64>,
}

impl SearchReport {
    pub fn new(stats: &Stats, speeds_tried: Vec<f64>) -> SearchReport {
        SearchReport {
            stages: stats.stages,
            states: stats.states,
            transitions: stats.transitions,
            edge_tests: stats.edge_tests,
            speeds_tried,
        }
    }
}

impl Report {
    /// The figures of the lattice `c` (stage already at its least length).
    pub fn of(c: &Settings) -> Report {
        Report {
            lattice: LatticeReport {
                stage_m: Rounded(c.stage_m),
                lateral_m: Rounded(c.lateral_m),
                refinements: c.refinements,
                refine_factor: c.refine_factor,
                finest_lateral_m: Rounded(
                    c.lateral_m / (c.refine_factor.max(1) as f64).powi(c.refinements as i32),
                ),
                max_heading_deg: c.max_heading_deg,
            },
            reason: None,
            speed_fraction: None,
            max_turn_deg: None,
            unavoidable_shortfall_m: BTreeMap::new(),
            path: None,
            search: None,
            lattice_nodes: None,
            cut_short_by_deadline: None,
        }
    }

    pub fn with_reason(mut self, reason: impl Into<String>) -> Report {
        self.reason = Some(reason.into());
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys and rounding the plan's JSON carries; absent figures are
    /// no key at all.
    #[test]
    fn writes_the_keys_the_plan_json_carries() {
        let mut r = Report::of(&Settings::default()).with_reason("no target threatens");
        let j = serde_json::to_value(&r).unwrap_or_default();
        assert_eq!(j["lattice"]["lateral_m"], serde_json::json!(92.6));
        assert_eq!(j["lattice"]["finest_lateral_m"], serde_json::json!(3.43));
        assert_eq!(j["reason"], serde_json::json!("no target threatens"));
        assert!(j.get("search").is_none() && j.get("buffer_m").is_none());
        r.path = Some(PathReport {
            lattice_path_loss_m: Rounded(12.34567),
            lattice_shortfall_m: Rounded(0.0),
            buffer_m: Rounded(2.0),
            attempts: 1,
        });
        r.unavoidable_shortfall_m.insert("3".into(), Unavoidable { metres: Rounded(1.23456), until_s: None });
        let j = serde_json::to_value(&r).unwrap_or_default();
        assert_eq!(j["lattice_path_loss_m"], serde_json::json!(12.346));
        assert_eq!(j["unavoidable_shortfall_m"]["3"], serde_json::json!({"metres": 1.235, "until_s": null}));
    }
}
