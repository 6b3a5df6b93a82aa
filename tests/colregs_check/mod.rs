//! An independent COLREGs rule checker: classifies each target from the
//! scenario file itself (its own TOML reading, its own bearings and CPA in
//! degrees and nautical miles) and judges a plan from the plan's CSV track
//! alone, as an outside reviewer would. It shares no code with the planner
//! or with `pontus::plan::colregs`: only the rules' numbers are the same.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::fmt::Write;

/// Rule 13(b): "more than 22.5 degrees abaft her beam", from the bow, deg.
pub const ABAFT_DEG: f64 = 112.5;
/// Rule 14: the target within this of ahead and the courses within this of
/// reciprocal, deg (the cone `pontus::plan::colregs` states and cites).
pub const HEAD_ON_DEG: f64 = 6.0;
/// A risk of collision looks this far ahead, minutes.
pub const HORIZON_MIN: f64 = 30.0;
/// Rule 8(b): the least alteration readily apparent, deg.
pub const MIN_ALTERATION_DEG: f64 = 30.0;
/// What is short of Rule 8's figure by no more than this still counts,
/// deg: the plan's heading column is printed to 1e-4 deg, the turn's end
/// settles within a fraction of a degree.
pub const ALTERATION_SLACK_DEG: f64 = 0.5;
/// A heading this far off the original course is an alteration, deg: above
/// the settling wander of a held course, below any deliberate turn.
pub const ONSET_DEG: f64 = 1.0;
/// A speed this much changed (fraction) is a speed change for Rule 8 and
/// for the stand-on vessel's duty to keep her speed.
pub const SPEED_CHANGE: f64 = 0.25;
/// A speed change short of [`SPEED_CHANGE`] by no more than this fraction
/// still counts: the speed is read from the CSV's first step, its
/// positions rounded to the millimetre.
pub const SPEED_CHANGE_SLACK: f64 = 1e-3;
/// The stand-on vessel keeps course and speed until the target's CPA on
/// the courses held is this near, minutes: the checker's reading of Rule
/// 17(a)(ii) ("as soon as it becomes apparent" the give-way vessel is not
/// acting): a give-way vessel acting with ample time (Rule 16) has turned
/// well before 12 min from the CPA (4.8 nm at a 24 kn closing speed).
pub const STAND_ON_HOLD_MIN: f64 = 12.0;
/// Feasibility tolerance, fraction of Ds (PROBLEM.md).
pub const TOLERANCE: f64 = 0.005;
/// How long the straight continuation after tf is followed, seconds.
const CONTINUATION_S: f64 = 4.0 * 3600.0;

const NM: f64 = 1852.0;
const KN: f64 = 1852.0 / 3600.0;

/// A ship on a straight course: metres east and north, course deg, speed m/s.
#[derive(Debug, Clone, Copy)]
pub struct Ship {
    pub east: f64,
    pub north: f64,
    pub course_deg: f64,
    pub speed: f64,
}

impl Ship {
    fn vel(&self) -> (f64, f64) {
        let c = self.course_deg.to_radians();
        (self.speed * c.sin(), self.speed * c.cos())
    }
    fn at(&self, t: f64) -> (f64, f64) {
        let (ve, vn) = self.vel();
        (self.east + ve * t, self.north + vn * t)
    }
}

/// A scenario as the checker reads it.
pub struct Situation {
    pub name: String,
    pub ds: f64,
    pub own: Ship,
    pub targets: Vec<(u32, Ship)>,
}

/// Reads a scenario file (PROBLEM.md's TOML) with the `toml` crate alone.
pub fn load(path: &std::path::Path) -> Situation {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let table: toml::Table = toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v = toml::Value::Table(table);
    let num = |t: &toml::Value, k: &str| -> f64 {
        match &t[k] {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => panic!("{}: {k} = {other:?}", path.display()),
        }
    };
    let ship = |t: &toml::Value| Ship {
        east: num(t, "east_nm") * NM,
        north: num(t, "north_nm") * NM,
        course_deg: num(t, "course_deg"),
        speed: num(t, "speed_kn") * KN,
    };
    let targets = v
        .get("targets")
        .and_then(|t| t.as_array())
        .map(|a| a.iter().map(|t| (t["id"].as_integer().expect("id") as u32, ship(t))).collect())
        .unwrap_or_default();
    Situation {
        name: v["name"].as_str().expect("name").to_string(),
        ds: num(&v, "safe_distance_nm") * NM,
        own: ship(&v["own_ship"]),
        targets,
    }
}

/// Signed difference a - b in degrees, in (-180, 180].
fn diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

/// True bearing from (e0, n0) to (e1, n1), degrees in [0, 360).
fn bearing(e0: f64, n0: f64, e1: f64, n1: f64) -> f64 {
    (e1 - e0).atan2(n1 - n0).to_degrees().rem_euclid(360.0)
}

/// A target's encounter as the checker sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Class {
    HeadOn,
    GiveWay,
    StandOn,
    Overtaking,
    Overtaken,
}

impl Class {
    /// The rule whose duty the checker judges for this class.
    pub fn rule(self) -> &'static str {
        match self {
            Class::HeadOn => "R14",
            Class::GiveWay => "R15",
            Class::StandOn | Class::Overtaken => "R17",
            Class::Overtaking => "R13",
        }
    }
    /// Whether own ship must act (and Rule 8 judges the size).
    pub fn gives_way(self) -> bool {
        matches!(self, Class::HeadOn | Class::GiveWay | Class::Overtaking)
    }
}

/// CPA distance (m) and TCPA (s) of target `t` against own ship `o`.
fn cpa(o: &Ship, t: &Ship) -> (f64, f64) {
    let (pe, pn) = (t.east - o.east, t.north - o.north);
    let ((oe, on), (te, tn)) = (o.vel(), t.vel());
    let (we, wn) = (te - oe, tn - on);
    let w2 = we * we + wn * wn;
    let tc = if w2 > 0.0 { -(pe * we + pn * wn) / w2 } else { 0.0 };
    (((pe + we * tc).powi(2) + (pn + wn * tc).powi(2)).sqrt(), tc)
}

/// The class of each target with a risk of collision at the start.
pub fn classify(s: &Situation) -> Vec<(u32, Class)> {
    let o = &s.own;
    let mut out = Vec::new();
    for (id, t) in &s.targets {
        let (d, tc) = cpa(o, t);
        if !(d < s.ds && tc > 0.0 && tc <= HORIZON_MIN * 60.0) {
            continue;
        }
        // Where each sees the other, off its own bow.
        let rel = diff(bearing(o.east, o.north, t.east, t.north), o.course_deg);
        let seen_from_target = diff(bearing(t.east, t.north, o.east, o.north), t.course_deg);
        let reciprocal_off = diff(t.course_deg, o.course_deg + 180.0).abs();
        let class = if seen_from_target.abs() > ABAFT_DEG && rel.abs() < ABAFT_DEG {
            Class::Overtaking
        } else if rel.abs() > ABAFT_DEG {
            Class::Overtaken
        } else if rel.abs() <= HEAD_ON_DEG && reciprocal_off <= HEAD_ON_DEG {
            Class::HeadOn
        } else if rel >= 0.0 {
            Class::GiveWay
        } else {
            Class::StandOn
        };
        out.push((*id, class));
    }
    out
}

/// Whether holding course and speed from the start until `until_s`
/// (seconds) would bring any target within its Dreq (min(Ds, its distance
/// at the start)) by more than PROBLEM.md's tolerance of 0.5 % of Ds, on
/// the courses held. Rules 17(a)(ii) and 17(b) keep the stand-on vessel's
/// course "while that is safe", and Rule 2(b) holds no vessel into a
/// danger: where holding that long is not safe, acting sooner keeps the
/// rule.
pub fn hold_breaks_dreq(s: &Situation, until_s: f64) -> bool {
    let gap = |t: f64, g: &Ship| {
        let (o, p) = (s.own.at(t), g.at(t));
        (o.0 - p.0).hypot(o.1 - p.1)
    };
    let dreq: Vec<f64> = s.targets.iter().map(|(_, g)| s.ds.min(gap(0.0, g))).collect();
    let mut t = 0.0;
    while t <= until_s {
        if s.targets.iter().zip(&dreq).any(|((_, g), d)| gap(t, g) < d - TOLERANCE * s.ds) {
            return true;
        }
        t += 1.0;
    }
    false
}

/// When the stand-on vessel may act for `target` by the checker's reading
/// of Rule 17(a)(ii): [`STAND_ON_HOLD_MIN`] before its CPA on the courses
/// held, seconds from the start.
pub fn may_act_at(s: &Situation, target: &Ship) -> f64 {
    cpa(&s.own, target).1 - STAND_ON_HOLD_MIN * 60.0
}

/// The targets inside Ds at the start, each closing: such a target asks
/// own ship to come no closer from the first second, whichever rule
/// another target carries.
pub fn closing_inside_ds(s: &Situation) -> Vec<u32> {
    s.targets
        .iter()
        .filter(|(_, t)| {
            let (pe, pn) = (t.east - s.own.east, t.north - s.own.north);
            let ((oe, on), (te, tn)) = (s.own.vel(), t.vel());
            pe.hypot(pn) < s.ds && pe * (te - oe) + pn * (tn - on) < 0.0
        })
        .map(|(id, _)| *id)
        .collect()
}

/// A plan's track as the CSV gives it: t, east, north, heading (deg).
pub struct Track {
    pub rows: Vec<[f64; 4]>,
}

impl Track {
    pub fn parse(csv: &str) -> Track {
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("t_s,east_m,north_m,heading_deg,rate_deg_s,rudder_deg"));
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|x| x.trim().parse().expect("a number")).collect();
                [v[0], v[1], v[2], v[3]]
            })
            .collect();
        Track { rows }
    }

    /// The speed flown, from the first step.
    fn speed(&self) -> Option<f64> {
        let (a, b) = (self.rows.first()?, self.rows.get(1)?);
        Some(((b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt() / (b[0] - a[0]))
    }

    /// Own ship's position at `t`: along the rows, then straight on at the
    /// scenario's course and speed.
    fn at(&self, own: &Ship, t: f64) -> (f64, f64) {
        let last = self.rows[self.rows.len() - 1];
        if t >= last[0] {
            let c = own.course_deg.to_radians();
            let dt = t - last[0];
            return (last[1] + own.speed * dt * c.sin(), last[2] + own.speed * dt * c.cos());
        }
        let i = self.rows.partition_point(|r| r[0] <= t).saturating_sub(1);
        let (a, b) = (self.rows[i], self.rows[(i + 1).min(self.rows.len() - 1)]);
        let f = if b[0] > a[0] { (t - a[0]) / (b[0] - a[0]) } else { 0.0 };
        (a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]))
    }
}

/// How a plan alters course, read from its track.
#[derive(Debug, Clone, Copy)]
pub struct Alteration {
    /// When the heading first leaves the course by [`ONSET_DEG`], s.
    pub onset: Option<f64>,
    /// Its side, positive to starboard: the side of the first departure
    /// readily apparent (Rule 8(b): [`MIN_ALTERATION_DEG`], less the
    /// slack), or of the onset where none is. A small turn one way before
    /// a large one the other is not what another vessel sees as the
    /// alteration (Rule 8(b): no succession of small alterations).
    pub first_side: f64,
    /// The largest departure from the course, deg.
    pub largest_deg: f64,
    /// The speed flown as a fraction of the scenario's.
    pub speed_ratio: f64,
}

pub fn alteration(s: &Situation, track: &Track) -> Alteration {
    let psi0 = s.own.course_deg;
    let mut onset = None;
    let (mut first_side, mut largest) = (0.0, 0.0f64);
    let mut apparent_side = None;
    for r in &track.rows {
        let d = diff(r[3], psi0);
        if onset.is_none() && d.abs() > ONSET_DEG {
            onset = Some(r[0]);
            first_side = d.signum();
        }
        if apparent_side.is_none() && d.abs() >= MIN_ALTERATION_DEG - ALTERATION_SLACK_DEG {
            apparent_side = Some(d.signum());
        }
        largest = largest.max(d.abs());
    }
    let first_side = apparent_side.unwrap_or(first_side);
    let speed_ratio = track.speed().map_or(1.0, |v| v / s.own.speed);
    Alteration { onset, first_side, largest_deg: largest, speed_ratio }
}

/// Whether own ship crosses the target's track ahead of it: her first
/// passage through the line the target steers along, compared with where
/// the target is then. `None` when she never crosses it.
pub fn crosses_ahead(s: &Situation, track: &Track, target: &Ship) -> Option<bool> {
    let c = target.course_deg.to_radians();
    let (ue, un) = (c.sin(), c.cos());
    let side = |p: (f64, f64)| (p.0 - target.east) * un - (p.1 - target.north) * ue;
    let along = |p: (f64, f64)| (p.0 - target.east) * ue + (p.1 - target.north) * un;
    let end = track.rows[track.rows.len() - 1][0] + CONTINUATION_S;
    let step = 1.0;
    let mut t = 0.0;
    let mut prev = track.at(&s.own, 0.0);
    while t < end {
        let next = track.at(&s.own, t + step);
        let (a, b) = (side(prev), side(next));
        if a == 0.0 || a.signum() != b.signum() {
            let f = if a == b { 0.0 } else { a / (a - b) };
            let tc = t + f * step;
            let p = (prev.0 + f * (next.0 - prev.0), prev.1 + f * (next.1 - prev.1));
            // Ahead: the target has not yet reached the crossing point.
            return Some(along(p) > target.speed * tc);
        }
        prev = next;
        t += step;
    }
    None
}

/// The smallest distance from own ship along the track (and on) to a target.
pub fn closest(s: &Situation, track: &Track, target: &Ship) -> f64 {
    let end = track.rows[track.rows.len() - 1][0] + CONTINUATION_S;
    let mut best = f64::INFINITY;
    let mut t = 0.0;
    while t <= end {
        let (o, g) = (track.at(&s.own, t), target.at(t));
        best = best.min(((o.0 - g.0).powi(2) + (o.1 - g.1).powi(2)).sqrt());
        t += 0.25;
    }
    best
}

/// One check of one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check {
    pub rule: &'static str,
    pub what: &'static str,
    pub ok: bool,
}

/// The verdict on one target.
#[derive(Debug, Clone)]
pub struct Verdict {
    pub id: u32,
    pub class: Class,
    pub checks: Vec<Check>,
}

impl Verdict {
    pub fn complies(&self) -> bool {
        self.checks.iter().all(|c| c.ok)
    }
}

/// Judges a plan's track against the duty of every target with a class.
/// Where duties meet a danger or each other (docs/colregs.md, "Where
/// duties meet"):
/// - a crossing give-way vessel keeps out of the way by a first alteration
///   to starboard, or by slowing by [`SPEED_CHANGE`] with no alteration
///   (Rules 8(b), 8(e), 16); a head-on vessel only by altering to
///   starboard (Rule 14(a));
/// - the stand-on vessel keeps course and speed until she may act, unless
///   she must keep out of the way of another target (give-way, head-on or
///   overtaking: Rule 17 is of a pair of vessels) or holding that long is
///   not safe ([`hold_breaks_dreq`]); either way, not to port for a
///   crossing vessel on her port side (Rule 17(c)).
pub fn judge(s: &Situation, track: &Track) -> Vec<Verdict> {
    let alt = alteration(s, track);
    let altered = alt.onset.is_some();
    let change = alt.speed_ratio - 1.0;
    let speed_changed = change.abs() >= SPEED_CHANGE - SPEED_CHANGE_SLACK;
    let slowed = change <= -(SPEED_CHANGE - SPEED_CHANGE_SLACK);
    let rule8 = alt.largest_deg >= MIN_ALTERATION_DEG - ALTERATION_SLACK_DEG || speed_changed;
    let classes = classify(s);
    let keeps_out = classes.iter().any(|(_, c)| c.gives_way());
    let mut out = Vec::new();
    for &(id, class) in &classes {
        let tg = s.targets.iter().find(|(i, _)| *i == id).map(|(_, t)| *t).expect("a classified target");
        let mut checks = Vec::new();
        let mut check = |rule, what, ok| checks.push(Check { rule, what, ok });
        let to_starboard = altered && alt.first_side > 0.0;
        match class {
            Class::HeadOn => check("R14", "first alteration to starboard", to_starboard),
            Class::GiveWay => {
                check(
                    "R15",
                    "first alteration to starboard, or slows and does not alter",
                    to_starboard || (slowed && !altered),
                );
                check("R15", "passes astern", crosses_ahead(s, track, &tg) != Some(true));
            }
            Class::Overtaking => {
                let dreq = s.ds.min((tg.east - s.own.east).hypot(tg.north - s.own.north));
                check("R13", "keeps clear", closest(s, track, &tg) >= dreq * (1.0 - TOLERANCE));
            }
            Class::StandOn | Class::Overtaken => {
                let may_act = may_act_at(s, &tg);
                let held = alt.onset.is_none_or(|t| t >= may_act) && !speed_changed;
                let must_act = keeps_out || hold_breaks_dreq(s, may_act);
                check("R17", "keeps course and speed while safe", held || must_act);
                if class == Class::StandOn {
                    check(
                        "R17",
                        "not to port for a vessel on the port side",
                        !altered || alt.first_side > 0.0,
                    );
                }
            }
        }
        if class.gives_way() {
            check("R8", "alteration readily apparent", rule8);
        }
        out.push(Verdict { id, class, checks });
    }
    out
}

/// Compliance counted per rule over many verdicts: (complied, carried).
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub per_rule: BTreeMap<&'static str, (usize, usize)>,
    pub targets: (usize, usize),
}

impl Tally {
    pub fn add(&mut self, verdicts: &[Verdict]) {
        for v in verdicts {
            let mut rules: BTreeMap<&'static str, bool> = BTreeMap::new();
            for c in &v.checks {
                let e = rules.entry(c.rule).or_insert(true);
                *e &= c.ok;
            }
            for (rule, ok) in rules {
                let e = self.per_rule.entry(rule).or_default();
                e.0 += ok as usize;
                e.1 += 1;
            }
            self.targets.0 += v.complies() as usize;
            self.targets.1 += 1;
        }
    }

    pub fn report(&self) -> String {
        let mut s = String::new();
        let frac = |(a, b): (usize, usize)| if b == 0 { 0.0 } else { 100.0 * a as f64 / b as f64 };
        for (rule, n) in &self.per_rule {
            let _ = writeln!(s, "{rule}: {}/{} complied ({:.0} %)", n.0, n.1, frac(*n));
        }
        let _ = writeln!(
            s,
            "targets with a rule: {}/{} complied with every check ({:.0} %)",
            self.targets.0,
            self.targets.1,
            frac(self.targets)
        );
        s
    }
}
