//! Scenario files: the TOML of PROBLEM.md, read into a [`Scenario`] in SI
//! units and turned into the [`Problem`] every planner solves. Errors name
//! the key and the line (`toml_check`). The `[domain]` table's reader
//! (`read_domain`) serves the daemon's configuration too, so the table
//! means the same in both files. Knows nothing of planners.

use crate::geo::Vec2;
use crate::model::{Domain, Shape, ShipParams, ShipState, Target};
use crate::plan::{Problem, TerminalMode};
use crate::toml_check::{self, Checker, Num, plain};
use crate::units::{Degrees, Knots, NauticalMiles};
use serde::Deserialize;
use toml::Spanned;

/// A situation to plan in, SI inside. Positions are relative to own ship's
/// start, which is the origin of the local plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub safe_distance: f64,
    pub mode: TerminalMode,
    /// Own ship's speed through the water, m/s.
    pub own_speed: f64,
    /// Own ship's course (and initial heading), radians.
    pub own_course: f64,
    pub ship: ShipParams,
    /// The smooth domain the maximum principle plans around: the shape
    /// itself for circle and ellipse, its enclosing ellipse otherwise.
    pub domain: Domain,
    /// Every target's domain exactly (`[domain]`, a circle of Ds by default).
    pub shape: Shape,
    pub targets: Vec<Target>,
}

/// What was wrong with a scenario file.
pub type ScenarioError = toml_check::Error;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    safe_distance_nm: Spanned<f64>,
    mode: Option<Spanned<String>>,
    own_ship: RawOwnShip,
    domain: Option<Spanned<RawDomain>>,
    #[serde(default)]
    targets: Vec<RawTarget>,
}

/// `[domain]`: the shape of every target's forbidden region (model::domain).
/// The daemon's configuration reads the same table ([`read_domain`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDomain {
    kind: Spanned<String>,
    along_nm: Option<Spanned<Num>>,
    across_nm: Option<Spanned<Num>>,
    ahead_nm: Option<Spanned<Num>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOwnShip {
    east_nm: Spanned<f64>,
    north_nm: Spanned<f64>,
    speed_kn: Spanned<f64>,
    course_deg: Spanned<f64>,
    nomoto: Option<RawNomoto>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNomoto {
    time_constant_s: Option<Spanned<f64>>,
    gain_per_s: Option<Spanned<f64>>,
    nonlinearity_s: Option<Spanned<f64>>,
    max_rudder_deg: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    id: Spanned<i64>,
    east_nm: Spanned<f64>,
    north_nm: Spanned<f64>,
    speed_kn: Spanned<f64>,
    course_deg: Spanned<f64>,
}

/// Reads a `[domain]` table of the TOML `text`: `circle` takes its radius
/// `safe_distance` from the key `radius_key`; the other shapes need
/// `along_nm` and `across_nm` (half-lengths along and across the target's
/// course) and may shift their centre `ahead_nm` along it, as long as the
/// target stays inside. Errors name `domain.KEY` and its line in `text`.
pub(crate) fn read_domain(
    text: &str,
    d: &Spanned<RawDomain>,
    safe_distance: f64,
    radius_key: &str,
) -> Result<Shape, ScenarioError> {
    let c = Checker { text };
    let raw = d.get_ref();
    let kind = raw.kind.get_ref().as_str();
    if kind == "circle" {
        for (key, v) in
            [("along_nm", &raw.along_nm), ("across_nm", &raw.across_nm), ("ahead_nm", &raw.ahead_nm)]
        {
            if let Some(v) = v {
                return c.err(
                    &format!("domain.{key}"),
                    v.span(),
                    format!("a circle takes its radius from {radius_key} and has no other size"),
                );
            }
        }
        return Ok(Shape::Circle { radius: safe_distance });
    }
    if !matches!(kind, "ellipse" | "hexagon" | "parabola") {
        return c.err(
            "domain.kind",
            raw.kind.span(),
            format!("must be \"circle\", \"ellipse\", \"hexagon\" or \"parabola\", found {kind:?}"),
        );
    }
    let size = |key: &str, v: &Option<Spanned<Num>>| match v {
        None => c.err(&format!("domain.{key}"), d.span(), format!("a {kind} domain needs `{key}`")),
        Some(v) => c.range(&format!("domain.{key}"), &plain(v), 1e-3, 20.0, "must lie in [0.001, 20] nm"),
    };
    let along = NauticalMiles(size("along_nm", &raw.along_nm)?).metres();
    let across = NauticalMiles(size("across_nm", &raw.across_nm)?).metres();
    let ahead = match &raw.ahead_nm {
        None => 0.0,
        Some(v) => {
            let a = NauticalMiles(c.finite("domain.ahead_nm", &plain(v))?).metres();
            if a.abs() >= along {
                return c.err(
                    "domain.ahead_nm",
                    v.span(),
                    format!(
                        "the target must lie inside its domain: |ahead_nm| must be less than along_nm, found {}",
                        v.get_ref().0
                    ),
                );
            }
            a
        }
    };
    Ok(match kind {
        "ellipse" => Shape::Ellipse { along, across, ahead },
        "hexagon" => Shape::Hexagon { along, across, ahead },
        _ => Shape::Parabola { along, across, ahead },
    })
}

impl Scenario {
    /// This situation with `n` targets: its own cut to `n`, or repeated
    /// beyond their number, each round 700 m further east and 500 m further
    /// south, numbered 1 to `n`. j = 34's grown this way is the boxed-in
    /// family of the growth benches and the closed-loop tests.
    pub fn with_targets(&self, n: usize) -> Scenario {
        let own = &self.targets;
        let targets = if own.is_empty() {
            Vec::new()
        } else {
            (0..n)
                .map(|i| {
                    let t = own[i % own.len()];
                    let k = (i / own.len()) as f64;
                    Target { id: i as u32 + 1, pos: t.pos + Vec2::new(700.0 * k, -500.0 * k), ..t }
                })
                .collect()
        };
        Scenario { targets, ..self.clone() }
    }

    /// Reads a scenario from the text of a TOML file.
    pub fn from_toml(text: &str) -> Result<Scenario, ScenarioError> {
        let raw: RawScenario = toml_check::parse(text)?;
        let c = Checker { text };
        let safe_nm =
            c.range("safe_distance_nm", &raw.safe_distance_nm, 1e-3, 20.0, "must lie in [0.001, 20] nm")?;
        let mode = match &raw.mode {
            None => TerminalMode::ReturnToCourse,
            Some(m) => match TerminalMode::parse(m.get_ref()) {
                Some(mode) => mode,
                None => {
                    return c.err(
                        "mode",
                        m.span(),
                        format!(
                            "must be \"return-to-course\" or \"return-to-route\", found {:?}",
                            m.get_ref()
                        ),
                    );
                }
            },
        };
        let o = &raw.own_ship;
        let own_e = c.range("own_ship.east_nm", &o.east_nm, -1e4, 1e4, "must lie within 10000 nm")?;
        let own_n = c.range("own_ship.north_nm", &o.north_nm, -1e4, 1e4, "must lie within 10000 nm")?;
        let speed_kn =
            c.range("own_ship.speed_kn", &o.speed_kn, 0.5, 60.0, "own speed must lie in [0.5, 60] kn")?;
        let course_deg = c.course("own_ship.course_deg", &o.course_deg)?;
        let d = ShipParams::DEFAULT;
        let ship = match &o.nomoto {
            None => d,
            Some(n) => {
                let get = |key: &str, v: &Option<Spanned<f64>>, default: f64, lo: f64, hi: f64| match v {
                    None => Ok(default),
                    Some(v) => c.range(key, v, lo, hi, &format!("must lie in [{lo}, {hi}]")),
                };
                let t =
                    get("own_ship.nomoto.time_constant_s", &n.time_constant_s, d.time_constant, 0.1, 1000.0)?;
                let k = get("own_ship.nomoto.gain_per_s", &n.gain_per_s, d.gain, 1e-4, 10.0)?;
                let a = get("own_ship.nomoto.nonlinearity_s", &n.nonlinearity_s, d.nonlinearity, 0.0, 1e4)?;
                let m = get(
                    "own_ship.nomoto.max_rudder_deg",
                    &n.max_rudder_deg,
                    d.max_rudder.to_degrees(),
                    1.0,
                    90.0,
                )?;
                ShipParams::new(t, k, a, Degrees(m).radians()).map_err(|e| ScenarioError::Value {
                    key: "own_ship.nomoto".into(),
                    line: 0,
                    message: e.to_string(),
                })?
            }
        };
        let origin = Vec2::new(NauticalMiles(own_e).metres(), NauticalMiles(own_n).metres());
        let mut targets = Vec::with_capacity(raw.targets.len());
        for (i, t) in raw.targets.iter().enumerate() {
            let key = |k: &str| format!("targets[{i}].{k}");
            let id = *t.id.get_ref();
            if !(0..=u32::MAX as i64).contains(&id) {
                return c.err(
                    &key("id"),
                    t.id.span(),
                    format!("must be a whole number of 0 or more, found {id}"),
                );
            }
            if targets.iter().any(|x: &Target| x.id == id as u32) {
                return c.err(&key("id"), t.id.span(), format!("target id {id} is given twice"));
            }
            let e = c.range(&key("east_nm"), &t.east_nm, -1e4, 1e4, "must lie within 10000 nm")?;
            let n = c.range(&key("north_nm"), &t.north_nm, -1e4, 1e4, "must lie within 10000 nm")?;
            let v = c.range(&key("speed_kn"), &t.speed_kn, 0.0, 100.0, "must lie in [0, 100] kn")?;
            let cog = c.course(&key("course_deg"), &t.course_deg)?;
            let pos = Vec2::new(NauticalMiles(e).metres(), NauticalMiles(n).metres()) - origin;
            targets.push(Target::new(id as u32, pos, Knots(v).mps(), Degrees(cog).radians()));
        }
        let safe_distance = NauticalMiles(safe_nm).metres();
        let shape = match &raw.domain {
            None => Shape::Circle { radius: safe_distance },
            Some(d) => read_domain(text, d, safe_distance, "safe_distance_nm")?,
        };
        Ok(Scenario {
            name: raw.name,
            safe_distance,
            mode,
            own_speed: Knots(speed_kn).mps(),
            own_course: Degrees(course_deg).radians(),
            ship,
            domain: shape.envelope(),
            shape,
            targets,
        })
    }

    /// Reads a scenario file; the error names the file.
    pub fn load(path: &std::path::Path) -> Result<Scenario, ScenarioError> {
        toml_check::load(path, Scenario::from_toml)
    }

    /// The shipped scenario `fixtures/scenarios/NAME.toml`, for the unit
    /// tests (it panics, naming the file, where that does not load).
    #[cfg(test)]
    pub fn shipped(name: &str) -> Scenario {
        let path = format!("{}/fixtures/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        Scenario::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{e}"))
    }
}

impl Problem {
    /// The problem of a scenario file: own ship at the origin on its course.
    pub fn from_scenario(s: &Scenario) -> Problem {
        Problem {
            ship: s.ship,
            start: ShipState { pos: Vec2::ZERO, psi: s.own_course, r: 0.0 },
            speed: s.own_speed,
            course: s.own_course,
            mode: s.mode,
            safe_distance: s.safe_distance,
            domain: s.domain,
            shape: s.shape,
            targets: s.targets.clone(),
            remembered: Vec::new(),
            margins: Vec::new(),
            time: 0.0,
            rules: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cut to fewer targets, the first ones; grown, each round of the same
    /// targets 700 m east and 500 m south of the last, numbered on.
    #[test]
    fn a_situation_is_cut_or_grown_to_any_number_of_targets() {
        let s = Scenario::from_toml(crate::sim::run::closed_loop::DEMO_SCENARIO).unwrap();
        let n = s.targets.len();
        let cut = s.with_targets(1);
        assert_eq!(cut.targets, s.targets[..1].to_vec());
        let grown = s.with_targets(2 * n + 1);
        assert_eq!(grown.targets.len(), 2 * n + 1);
        let ids: Vec<u32> = grown.targets.iter().map(|t| t.id).collect();
        assert_eq!(ids, (1..=2 * n as u32 + 1).collect::<Vec<_>>());
        let (a, b) = (grown.targets[0], grown.targets[2 * n]);
        assert_eq!(b.pos - a.pos, Vec2::new(1400.0, -1000.0));
        assert_eq!((b.vel, grown.own_speed, &grown.name), (a.vel, s.own_speed, &s.name));
    }

    const J2: &str = r#"
name = "Lisowski 2024, Table 1 (j = 2)"
safe_distance_nm = 1.0

[own_ship]
east_nm = 0.0
north_nm = 0.0
speed_kn = 20.0
course_deg = 0.0

[[targets]]
id = 1
east_nm = -2.8
north_nm = 2.4
speed_kn = 20.0
course_deg = 95.0
"#;

    #[test]
    fn reads_the_example() {
        let s = Scenario::from_toml(J2).unwrap();
        assert_eq!(s.mode, TerminalMode::ReturnToCourse);
        assert_eq!(s.safe_distance, 1852.0);
        assert_eq!(s.targets.len(), 1);
        assert!((s.targets[0].pos.east + 2.8 * 1852.0).abs() < 1e-9);
        assert!((s.own_speed - 20.0 * 1852.0 / 3600.0).abs() < 1e-12);
        assert_eq!(s.ship, ShipParams::DEFAULT);
    }

    #[test]
    fn unknown_key_names_key_and_line() {
        let text = J2.replace("course_deg = 95.0", "course_deg = 95.0\nsped_kn = 3.0");
        let e = Scenario::from_toml(&text).unwrap_err().to_string();
        assert!(e.contains("sped_kn") && e.contains("line 17"), "{e}");
    }

    #[test]
    fn bad_values_name_key_and_line() {
        let e = Scenario::from_toml(&J2.replace("course_deg = 95.0", "course_deg = 400.0")).unwrap_err();
        assert_eq!(
            e,
            ScenarioError::Value {
                key: "targets[0].course_deg".into(),
                line: 16,
                message: "a course in degrees must lie in [0, 360), found 400".into()
            }
        );
        let e = Scenario::from_toml(
            &J2.replace("speed_kn = 20.0\ncourse_deg = 0.0", "speed_kn = -1.0\ncourse_deg = 0.0"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("own_ship.speed_kn") && e.contains("line 8"), "{e}");
        let e = Scenario::from_toml(&J2.replace("name = ", "nme = ")).unwrap_err().to_string();
        assert!(e.contains("nme"), "{e}");
        let e = Scenario::from_toml(&J2.replace("safe_distance_nm = 1.0\n", "")).unwrap_err().to_string();
        assert!(e.contains("safe_distance_nm"), "{e}");
        let dup = format!(
            "{J2}\n[[targets]]\nid = 1\neast_nm = 0.0\nnorth_nm = 1.0\nspeed_kn = 1.0\ncourse_deg = 0.0\n"
        );
        let e = Scenario::from_toml(&dup).unwrap_err().to_string();
        assert!(e.contains("given twice"), "{e}");
    }

    #[test]
    fn domains_are_read_and_checked() {
        let with =
            |table: &str| Scenario::from_toml(&J2.replace("[[targets]]", &format!("{table}\n[[targets]]")));
        let s = Scenario::from_toml(J2).unwrap();
        assert_eq!(
            (s.domain, s.shape),
            (Domain::Circle { radius: 1852.0 }, Shape::Circle { radius: 1852.0 })
        );
        assert_eq!(with("[domain]\nkind = \"circle\"").unwrap().shape, Shape::Circle { radius: 1852.0 });
        let d =
            with("[domain]\nkind = \"ellipse\"\nalong_nm = 2.0\nacross_nm = 1.0\nahead_nm = 0.5").unwrap();
        assert_eq!(d.shape, Shape::Ellipse { along: 3704.0, across: 1852.0, ahead: 926.0 });
        assert_eq!(d.domain, Domain::Ellipse { along: 3704.0, across: 1852.0, ahead: 926.0 });
        // Hexagon and parabola: exact shapes, and their smooth envelopes for
        // the maximum principle.
        let d = with("[domain]\nkind = \"parabola\"\nalong_nm = 1.0\nacross_nm = 1.0").unwrap();
        assert_eq!(d.shape, Shape::Parabola { along: 1852.0, across: 1852.0, ahead: 0.0 });
        assert_eq!(d.domain, d.shape.envelope());
        // Whole numbers serve as numbers (the daemon's configuration reads this table too).
        let d = with("[domain]\nkind = \"ellipse\"\nalong_nm = 2\nacross_nm = 1").unwrap();
        assert_eq!(d.shape, Shape::Ellipse { along: 3704.0, across: 1852.0, ahead: 0.0 });
        let d = with("[domain]\nkind = \"hexagon\"\nalong_nm = 1.5\nacross_nm = 1.0").unwrap();
        assert_eq!(d.shape, Shape::Hexagon { along: 2778.0, across: 1852.0, ahead: 0.0 });
        assert!(matches!(d.domain, Domain::Ellipse { .. }));
        // (table, key named, line named): the table starts on line 11.
        let cases = [
            ("[domain]\nkind = \"square\"", "domain.kind", 12),
            ("[domain]\nkind = \"ellipse\"\nacross_nm = 1.0", "domain.along_nm", 11),
            ("[domain]\nkind = \"hexagon\"\nalong_nm = -1.0\nacross_nm = 1.0", "domain.along_nm", 13),
            (
                "[domain]\nkind = \"ellipse\"\nalong_nm = 1.0\nacross_nm = 1.0\nahead_nm = 1.0",
                "domain.ahead_nm",
                15,
            ),
            ("[domain]\nkind = \"circle\"\nalong_nm = 1.0", "domain.along_nm", 13),
        ];
        for (table, key, line) in cases {
            match with(table) {
                Err(ScenarioError::Value { key: k, line: l, .. }) => {
                    assert_eq!((k.as_str(), l), (key, line), "{table}")
                }
                other => panic!("{table}: {other:?}"),
            }
        }
        let e = with("[domain]\nkind = \"ellipse\"\nalong_nm = 1.0\nacross_nm = 1.0\nsize = 2").unwrap_err();
        assert!(e.to_string().contains("size") && e.to_string().contains("line 15"), "{e}");
    }

    #[test]
    fn no_targets_is_a_valid_situation() {
        let text = J2.split("[[targets]]").next().unwrap();
        assert!(Scenario::from_toml(text).unwrap().targets.is_empty());
    }
}
