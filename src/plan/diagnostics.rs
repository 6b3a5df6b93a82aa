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
    /// dp's, as keys and values.
    Dp(Map<String, Value>),
    /// The penalty-function planner's, typed.
    Penalty(super::penalty::Report),
}

impl Diagnostics {
    /// The figures as the plan's JSON carries them: an object, keys as
    /// the planner names them, non-finite numbers null.
    pub fn json(&self) -> Map<String, Value> {
        match self {
            Diagnostics::None => Map::new(),
            Diagnostics::Pmp(d) => match serde_json::to_value(d) {
                Ok(Value::Object(map)) => map,
                _ => Map::new(),
            },
            Diagnostics::Dp(map) => map.clone(),
            Diagnostics::Penalty(r) => match serde_json::to_value(r) {
                Ok(Value::Object(map)) => map,
                _ => Map::new(),
            },
        }
    }

    /// Adds `key` to dp's figures (no figures yet: dp's, with it). The
    /// maximum principle's are typed and take no keys.
    pub fn insert(&mut self, key: &str, value: Value) {
        match self {
            Diagnostics::Dp(map) => {
                map.insert(key.into(), value);
            }
            Diagnostics::None => *self = Diagnostics::Dp(Map::from_iter([(key.to_string(), value)])),
            Diagnostics::Pmp(_) | Diagnostics::Penalty(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// dp's keys come out as they went in; no figures are an empty object.
    #[test]
    fn the_figures_are_json_only_when_asked() {
        let mut map = Map::new();
        map.insert("reason".into(), Value::from("own ship has no way on"));
        assert_eq!(Diagnostics::Dp(map.clone()).json(), map);
        assert!(Diagnostics::None.json().is_empty());
    }
}
