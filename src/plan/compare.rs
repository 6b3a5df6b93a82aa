//! The side-by-side comparison of planners on one problem (`pontus
//! compare`): one table row per plan, and the colours the plot draws them
//! in (the paper's Figure 6: maximum principle black, dynamic programming
//! blue). Plain text; the caller runs and times the planners.

use super::{Method, Plan};
use crate::units::Knots;
use std::fmt::Write;

/// The stroke colour of a method's trajectory in plots.
pub fn colour(method: Method) -> &'static str {
    match method {
        Method::Pmp => "black",
        Method::Dp => "#1f4fbf",
        Method::Penalty => "#b8420f",
        Method::Hold => "#888888",
    }
}

/// The columns of [`table`].
pub const HEADER: [&str; 8] = [
    "method",
    "feasible",
    "speed_kn",
    "path_loss_m",
    "final_deviation_m",
    "return_time_s",
    "smallest_margin_m",
    "solve_ms",
];

/// One row a plan, columns aligned, figures as the plan files give them.
pub fn table(plans: &[(&str, &Plan)]) -> String {
    let rows: Vec<[String; 8]> = plans
        .iter()
        .map(|(label, p)| {
            let margin = p.smallest_margin();
            [
                label.to_string(),
                if p.feasible { "yes".into() } else { "NO".into() },
                format!("{:.1}", Knots::from_mps(p.speed).0),
                format!("{:.1}", p.path_loss),
                format!("{:.1}", p.final_deviation),
                format!("{:.1}", p.return_time),
                if margin.is_finite() { format!("{margin:.1}") } else { "-".into() },
                format!("{:.2}", p.solve_ms),
            ]
        })
        .collect();
    let width: Vec<usize> = (0..HEADER.len())
        .map(|c| rows.iter().map(|r| r[c].len()).chain([HEADER[c].len()]).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    let mut line = |cells: &[&str]| {
        for (c, cell) in cells.iter().enumerate() {
            // The label column left-aligned, figures right-aligned.
            let _ = if c == 0 {
                write!(out, "{cell:<w$}", w = width[c])
            } else {
                write!(out, "  {cell:>w$}", w = width[c])
            };
        }
        out.push('\n');
    };
    line(&HEADER);
    for r in &rows {
        line(&r.iter().map(String::as_str).collect::<Vec<_>>());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::dp::Dp;
    use crate::plan::{HoldCourse, Planner, Problem};
    use crate::scenario::Scenario;

    #[test]
    fn one_row_a_planner_in_the_papers_colours() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/scenarios/lisowski2024-j2.toml");
        let problem = Problem::from_scenario(&Scenario::load(std::path::Path::new(path)).unwrap());
        let (hold, dp) = (HoldCourse.plan(&problem), Dp::default().plan(&problem));
        let t = table(&[("hold", &hold), ("dp", &dp)]);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("method") && lines[0].ends_with("solve_ms"));
        let hold_row: Vec<&str> = lines[1].split_whitespace().collect();
        assert_eq!(hold_row[..4], ["hold", "NO", "20.0", "0.0"]);
        let dp_row: Vec<&str> = lines[2].split_whitespace().collect();
        assert_eq!((dp_row[0], dp_row[1]), ("dp", "yes"));
        assert_eq!(dp_row[3].parse::<f64>().unwrap(), (dp.path_loss * 10.0).round() / 10.0);
        // Every row as wide as the header.
        assert!(lines.iter().all(|l| l.len() == lines[0].len()), "{t}");
        assert_eq!((colour(Method::Pmp), colour(Method::Dp)), ("black", "#1f4fbf"));
    }
}
