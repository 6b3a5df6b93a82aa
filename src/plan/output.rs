//! Plan files exactly as docs/PROBLEM.md gives them: the CSV of rows and the JSON
//! of figures. People's units (degrees, knots) appear only here.

use super::Plan;
use crate::units::{DegPerSec, Degrees, Knots};
use serde_json::{Map, Value, json};
use std::fmt::Write;

/// The CSV header of PROBLEM.md.
pub const CSV_HEADER: &str = "t_s,east_m,north_m,heading_deg,rate_deg_s,rudder_deg";

/// The plan's rows as CSV, positions relative to own ship's start.
pub fn csv(plan: &Plan) -> String {
    let mut out = String::with_capacity(64 * (plan.rows.len() + 1));
    out.push_str(CSV_HEADER);
    out.push('\n');
    let origin = plan.rows.first().map(|s| s.state.pos).unwrap_or_default();
    for s in &plan.rows {
        let p = s.state.pos - origin;
        // Writing into a String cannot fail.
        let _ = writeln!(
            out,
            "{:.1},{:.3},{:.3},{:.4},{:.5},{:.5}",
            s.t,
            p.east,
            p.north,
            Degrees::course_from_radians(s.state.psi).0,
            DegPerSec::from_rad_per_s(s.state.r).0,
            Degrees::from_radians(s.rudder).0,
        );
    }
    out
}

/// The plan's figures as the JSON of PROBLEM.md, with the planner's
/// diagnostics beside the required keys.
pub fn json(plan: &Plan) -> Value {
    let min_distance: Map<String, Value> =
        plan.passings.iter().map(|p| (p.target_id.to_string(), json!(round(p.min_distance, 3)))).collect();
    let required: Map<String, Value> =
        plan.passings.iter().map(|p| (p.target_id.to_string(), json!(round(p.required, 3)))).collect();
    let closest_at: Map<String, Value> =
        plan.passings.iter().map(|p| (p.target_id.to_string(), json!(round(p.at, 1)))).collect();
    let margin = plan.smallest_margin();
    let mut out = json!({
        "method": plan.method.as_str(),
        "feasible": plan.feasible,
        "speed_kn": round(Knots::from_mps(plan.speed).0, 4),
        "path_loss_m": round(plan.path_loss, 3),
        "final_deviation_m": round(plan.final_deviation, 3),
        "return_time_s": round(plan.return_time, 3),
        "solve_ms": round(plan.solve_ms, 3),
        "min_distance_m": min_distance,
        "required_distance_m": required,
        "closest_approach_at_s": closest_at,
        "smallest_margin_m": if margin.is_finite() { json!(round(margin, 3)) } else { Value::Null },
        "diagnostics": Value::Object(plan.diagnostics.json()),
    });
    // Only a plan held to the rules has the key: one without is as
    // PROBLEM.md gives it.
    if !plan.colregs.is_empty() {
        out["colregs"] = colregs(plan);
    }
    out
}

/// Each target with a duty: its encounter class, the rule, whether the
/// plan complies and each breach with the rule it breaks.
fn colregs(plan: &Plan) -> Value {
    let per: Map<String, Value> = plan
        .colregs
        .iter()
        .map(|c| {
            let breaches: Vec<Value> =
                c.breaches.iter().map(|b| json!({ "rule": b.rule(c.rule), "what": b.as_str() })).collect();
            let v = json!({
                "class": c.encounter.as_str(),
                "rule": c.rule.as_str(),
                "complies": c.complies(),
                "breaches": breaches,
            });
            (c.target_id.to_string(), v)
        })
        .collect();
    Value::Object(per)
}

fn round(x: f64, places: i32) -> f64 {
    let k = 10f64.powi(places);
    (x * k).round() / k
}
