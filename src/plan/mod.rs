//! Planners: pure functions from a [`Problem`] to a [`Plan`]. No I/O, no
//! NMEA, no clock (the caller times a solve and writes `solve_ms`).
//!
//! Every planner returns its rudder schedule to [`finish`], which flies it
//! through the one model at the plan-file step and measures the figures
//! (path loss, deviation, every closest approach) on that flown path, so
//! what a plan reports is true of the rows it hands out.

pub mod colregs;
pub mod compare;
pub mod deadline;
pub mod diagnostics;
pub mod dp;
pub mod flown;
pub mod output;
pub mod penalty;
pub mod problem;
pub mod robust;

pub use deadline::Deadline;
pub use flown::{ROW_STEP_S, finish};
pub use problem::{Problem, TerminalMode};

use crate::model::Sample;

/// Which planner: the one choice the command line (`--method`), the
/// configuration (`planner`), a plan and the PPNT sentence all name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Method {
    /// The maximum-principle planner.
    Pmp,
    /// Bellman dynamic programming on a lattice.
    Dp,
    /// The maximum principle with a penalty function for the distances.
    Penalty,
    /// No planner: the course held, CPA alarms and advisories only (the
    /// daemon's CPA monitor; `monitor` names it too).
    #[value(alias = "monitor")]
    Hold,
}

impl Method {
    /// Every method, in the order help lists them.
    pub const ALL: [Method; 4] = [Method::Pmp, Method::Dp, Method::Penalty, Method::Hold];

    pub fn as_str(self) -> &'static str {
        match self {
            Method::Pmp => "pmp",
            Method::Dp => "dp",
            Method::Penalty => "penalty",
            Method::Hold => "hold",
        }
    }

    /// The method called `name` (`pmp`, `dp`, `penalty`, `hold` or `monitor`).
    pub fn from_name(name: &str) -> Option<Method> {
        <Method as clap::ValueEnum>::from_str(name, false).ok()
    }

    /// Whether its plans order the rudder (the hold planner only advises).
    pub fn steers(self) -> bool {
        self != Method::Hold
    }
}

/// The planner of `method` with its settings: the one place a planner is
/// made, for the command line and the daemon alike.
pub fn planner(method: Method, pmp: pmp::Settings, dp: dp::Settings) -> Box<dyn Planner + Send> {
    match method {
        Method::Pmp => Box::new(pmp::Pmp::new(pmp)),
        // Kept across calls (the daemon's cycles), its turn table is built
        // once per ship.
        Method::Dp => Box::new(dp::Dp::new(dp)),
        Method::Penalty => Box::new(penalty::Penalty::default()),
        Method::Hold => Box::new(HoldCourse),
    }
}

/// The closest approach to one target along the flown plan and its
/// straight continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passing {
    pub target_id: u32,
    /// Smallest distance, metres.
    pub min_distance: f64,
    /// When it occurs, seconds from the plan's start (may lie after tf).
    pub at: f64,
    /// The distance this target must be kept at, metres (Dreq of PROBLEM.md,
    /// in the domain's own measure for a non-circular domain).
    pub required: f64,
    /// Smallest clearance to the domain, metres: positive outside it, the
    /// shortfall below `required` when negative.
    pub margin: f64,
}

impl Passing {
    /// What the plan keeps of the distance asked, metres: `required`, or
    /// less where it falls short.
    pub fn kept(&self) -> f64 {
        self.required + self.margin.min(0.0)
    }
}

/// A planned manoeuvre, flown through the model and measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub method: Method,
    /// Every target kept at its required distance (0.5 % of Ds tolerance).
    pub feasible: bool,
    /// Speed held from t = 0 to tf, m/s.
    pub speed: f64,
    /// Rows from t = 0 to tf at [`ROW_STEP_S`]; each row's rudder is held to
    /// the next row.
    pub rows: Vec<Sample>,
    /// tf, seconds.
    pub return_time: f64,
    /// J of PROBLEM.md, metres.
    pub path_loss: f64,
    /// Cross-track offset at tf, positive to starboard, metres.
    pub final_deviation: f64,
    pub passings: Vec<Passing>,
    /// Planner-specific figures (iterations, residuals, Hamiltonian, ...).
    pub diagnostics: diagnostics::Diagnostics,
    /// Wall time of the solve, milliseconds, written by the caller.
    pub solve_ms: f64,
    /// Each target with a COLREGs duty and how the plan stands to it (empty
    /// where the problem carries no rules).
    pub colregs: Vec<colregs::judge::Compliance>,
}

impl Plan {
    /// The rudder ordered now (the plan's control at t = 0), radians.
    pub fn rudder_now(&self) -> f64 {
        self.rows.first().map_or(0.0, |s| s.rudder)
    }
    /// The smallest margin to any target's domain, metres (infinite with no
    /// targets).
    pub fn smallest_margin(&self) -> f64 {
        self.passings.iter().map(|p| p.margin).fold(f64::INFINITY, f64::min)
    }
    /// Whether the plan alters course at all.
    pub fn is_manoeuvre(&self) -> bool {
        self.rows.iter().any(|s| s.rudder != 0.0)
    }
}

/// A planner: one problem in, its best plan out, never nothing.
pub trait Planner {
    fn method(&self) -> Method;
    /// Plans for `problem`. A planner may keep state between calls (a warm
    /// start from the previous cycle); it must still answer any problem.
    fn plan(&mut self, problem: &Problem) -> Plan;
    /// Plans for `problem` by `deadline`: once it passes, the best plan
    /// found so far (an anytime planner's); a planner that cannot stop
    /// early plans as [`Planner::plan`] does.
    fn plan_within(&mut self, problem: &Problem, deadline: Deadline<'_>) -> Plan {
        let _ = deadline;
        self.plan(problem)
    }
}

/// The planner that never manoeuvres: the course held, measured like any
/// plan. The daemon's CPA monitor runs this until a real planner is chosen.
#[derive(Debug, Default, Clone, Copy)]
pub struct HoldCourse;

impl Planner for HoldCourse {
    fn method(&self) -> Method {
        Method::Hold
    }
    fn plan(&mut self, problem: &Problem) -> Plan {
        finish(problem, Method::Hold, problem.speed, &[], Default::default())
    }
}
pub mod pmp;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_method_is_named_as_it_prints_and_makes_its_planner() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.as_str()), Some(m));
            assert_eq!(planner(m, pmp::Settings::default(), dp::Settings::default()).method(), m);
        }
        assert_eq!(Method::from_name("monitor"), Some(Method::Hold));
        assert_eq!(Method::from_name("pnp"), None);
        assert_eq!(Method::from_name("PMP"), None);
    }
}
