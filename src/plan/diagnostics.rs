//! A planner's figures on its plan, typed as the planner found them, and
//! turned into JSON only where a plan leaves pontus (its JSON file, a
//! log): the solver builds no JSON.

use serde_json::{Map, Value};

/// The figures a plan carries beside its rows (iterations, residuals,
/// Hamiltonian, ...), by planner.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Diagnostics {
    /// None (a hold, or no plan).
    #[default]
    None,
    /// The maximum-principle planner's, typed.
    Pmp(Box<super::pmp::report::Diagnostics>),
    /// dp's, typed.
    Dp(Box<super::dp::report::Report>),
    /// The penalty-function planner's, typed.
    Penalty(super::penalty::Report),
}

impl Diagnostics {
    /// The figures as the plan's JSON carries them: an object, keys as
    /// the planner names them, non-finite numbers null.
    pub fn json(&self) -> Map<String, Value> {
        match self {
            Diagnostics::None => Map::new(),
            Diagnostics::Pmp(d) => object(d.as_ref()),
            Diagnostics::Dp(r) => object(r.as_ref()),
            Diagnostics::Penalty(r) => object(r),
        }
    }
}

/// A report as a JSON object (a struct always serialises to one).
fn object<T: serde::Serialize>(r: &T) -> Map<String, Value> {
    match serde_json::to_value(r) {
        Ok(Value::Object(map)) => map,
        _ => Map::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planner's report comes out as its keys; no figures are an empty
    /// object.
    #[test]
    fn the_figures_are_json_only_when_asked() {
        let r =
            super::super::dp::report::Report::of(&Default::default()).with_reason("own ship has no way on");
        let map = Diagnostics::Dp(Box::new(r)).json();
        assert_eq!(map.get("reason"), Some(&Value::from("own ship has no way on")));
        assert!(map.contains_key("lattice"));
        assert!(Diagnostics::None.json().is_empty());
    }
}
