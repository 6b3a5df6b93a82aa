//! The plan's diagnostics, typed: its layout, how the search found it, and
//! the maximum principle's conditions checked on it ([`costate::report`]).
//! Carried typed in the plan ([`crate::plan::diagnostics::Diagnostics`]);
//! JSON only where the plan leaves pontus.

use super::costate::{self, Conditions};
use super::manoeuvre;
use super::search::Search;
use super::shooting::Outcome;
use super::touch::Part;
use crate::plan::Problem;
use serde::Serialize;

/// How the plan chosen came about.
pub(super) struct Shape {
    /// Last cycle's plan, refined or continued.
    pub(super) warm_used: bool,
    /// Found in the situation's mirror image and reflected back.
    pub(super) mirror_image: bool,
    /// Every phase ran (the deadline did not pass).
    pub(super) complete: bool,
    /// Its largest shortfall as its rows fly, normalised.
    pub(super) planned_worst: f64,
}

/// A plan's diagnostics (keys as in the plan's JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostics {
    pub layout: LayoutReport,
    /// Solves (Newton runs) the search took, and their iterations.
    pub solves: usize,
    pub iterations: usize,
    /// The plan is last cycle's, refined or continued.
    pub warm_start: bool,
    /// The plan was found in the situation's mirror image.
    pub mirror_image: bool,
    /// Present (true) where the caller's deadline cut the search short.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut_short_by_deadline: Option<bool>,
    /// The plan's solve stopped at a KKT point, and why it stopped.
    pub converged: bool,
    pub stop: &'static str,
    pub stationarity_residual: f64,
    /// Largest shortfall below Dreq as the plan's rows fly, metres.
    pub planned_worst_shortfall_m: f64,
    /// The touches whose multipliers shape the plan.
    pub constraining_targets: Vec<Constraining>,
    /// The maximum principle's conditions, checked on the plan.
    #[serde(flatten)]
    pub conditions: Conditions,
}

/// The plan's arc structure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayoutReport {
    pub initial_hold: bool,
    pub legs: usize,
    pub boundary_arcs: Vec<RideReport>,
}

/// A boundary arc of the layout: the target whose domain it rides, after
/// how many legs, how far off and how long.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideReport {
    pub target: u32,
    pub legs_before: usize,
    pub distance_m: f64,
    pub duration_s: f64,
}

/// A touch with its multiplier: which target, on the manoeuvre or its
/// straight continuation, when.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraining {
    pub target: u32,
    pub part: &'static str,
    pub t_s: f64,
    pub multiplier: f64,
}

impl Diagnostics {
    /// The diagnostics of `best`, found by `search` as `shape` says.
    pub(super) fn of(problem: &Problem, search: &Search, best: &Outcome, shape: &Shape) -> Diagnostics {
        let radius = problem.domain.nominal_radius();
        let rides = best.layout.rides.iter().enumerate();
        let boundary_arcs = rides
            .map(|(i, r)| RideReport {
                target: problem.targets[r.target].id,
                legs_before: r.legs_before,
                distance_m: r.rho * radius,
                duration_s: best.z[best.layout.ride_index(i)] * manoeuvre::HOLD_UNIT,
            })
            .collect();
        let constraining_targets = (best.multipliers.iter())
            .map(|(t, nu)| Constraining {
                target: problem.targets[t.target].id,
                part: match t.part {
                    Part::Manoeuvre => "manoeuvre",
                    Part::Continuation => "continuation",
                },
                t_s: t.t,
                multiplier: *nu,
            })
            .collect();
        Diagnostics {
            layout: LayoutReport {
                initial_hold: best.layout.initial_hold,
                legs: best.layout.legs,
                boundary_arcs,
            },
            solves: search.solves,
            iterations: search.iterations,
            warm_start: shape.warm_used,
            mirror_image: shape.mirror_image,
            cut_short_by_deadline: (!shape.complete).then_some(true),
            converged: best.converged,
            stop: best.stop.name(),
            stationarity_residual: best.stationarity,
            planned_worst_shortfall_m: shape.planned_worst.max(0.0) * radius,
            constraining_targets,
            conditions: costate::report(problem, best),
        }
    }
}
