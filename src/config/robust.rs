//! `[robust]`: whether the daemon grows each target's Dreq by its robust
//! margin ([`crate::plan::robust`]), and the most that margin may be.

use super::{ConfigError, S};
use crate::toml_check::{Checker, Num};
use crate::units::NauticalMiles;
use serde::Deserialize;

/// The largest robust margin by default, nautical miles: about the margin
/// of a radar track a minute old, 12 nm off (an ARPA's usual acquisition
/// range) at 12 kn, so the cap binds only on a picture farther, faster or
/// younger than any the standard's figures are given for.
pub const MAX_MARGIN_NM: f64 = 0.5;

/// `[robust]`, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustConfig {
    /// Each target's Dreq is `min(Ds + m, d(0))` with its margin m
    /// (docs/PROBLEM.md); off: `min(Ds, d(0))`.
    pub enabled: bool,
    /// The most m may be, metres (also what a target of non-finite
    /// figures is given).
    pub max_margin_m: f64,
}

impl Default for RobustConfig {
    fn default() -> Self {
        RobustConfig { enabled: true, max_margin_m: NauticalMiles(MAX_MARGIN_NM).metres() }
    }
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRobust {
    enabled: Option<bool>,
    max_margin_nm: Option<S<Num>>,
}

pub(super) fn check(c: &Checker, r: &RawRobust) -> Result<RobustConfig, ConfigError> {
    let d = RobustConfig::default();
    let max_nm = c.num("robust.max_margin_nm", &r.max_margin_nm, MAX_MARGIN_NM, 0.0, 5.0)?;
    Ok(RobustConfig { enabled: r.enabled.unwrap_or(d.enabled), max_margin_m: NauticalMiles(max_nm).metres() })
}

#[cfg(test)]
mod tests {
    use super::super::Config;
    use super::*;

    #[test]
    fn on_by_default_and_read_from_its_table() {
        let empty = Config::from_toml("").unwrap();
        assert_eq!(empty.robust, RobustConfig::default());
        assert!(empty.robust.enabled);
        assert_eq!(empty.robust.max_margin_m, 926.0);
        let c = Config::from_toml("[robust]\nenabled = false\nmax_margin_nm = 0.25\n").unwrap();
        assert_eq!(c.robust, RobustConfig { enabled: false, max_margin_m: 463.0 });
        assert_eq!(Config::from_toml("[robust]\nmax_margin_nm = 0\n").unwrap().robust.max_margin_m, 0.0);
    }

    #[test]
    fn errors_name_the_key_and_its_line() {
        for (text, key, line) in [
            ("[robust]\nmax_margin_nm = 6.0\n", "robust.max_margin_nm", 2),
            ("[robust]\n\nmax_margin_nm = -0.1\n", "robust.max_margin_nm", 3),
            ("[robust]\nmax_margin_nm = \"0.5\"\n", "max_margin_nm", 2),
            ("[robust]\nenabled = \"yes\"\n", "enabled", 2),
            ("[robust]\nmargin_nm = 0.5\n", "margin_nm", 2),
        ] {
            let e = Config::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(key), "{text:?}: {e}");
            assert!(e.contains(&format!("line {line}")), "{text:?}: {e}");
        }
    }
}
