//! The problem every planner solves (PROBLEM.md) and its vocabulary, built
//! from a scenario file (`scenario`) or from the daemon's snapshot of the
//! live state. Planners take everything they know of a situation from here.

use crate::geo::Vec2;
use crate::model::{Domain, Shape, ShipParams, ShipState, Target};

/// Own ship is back on course while her heading is within this of psi0,
/// degrees (PROBLEM.md's return-to-course tolerance at tf).
pub const ON_COURSE_HEADING_DEG: f64 = 1.0;
/// ... and she is steady below this turn rate, deg/s (PROBLEM.md's r = 0 at
/// tf): back on course only once she no longer swings past it.
pub const ON_COURSE_RATE_DEG_S: f64 = 0.05;

/// How a manoeuvre ends (PROBLEM.md, "Two terminal modes").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TerminalMode {
    /// Back on the original course, rudder amidships.
    #[default]
    ReturnToCourse,
    /// Back on the original course and on the original track line.
    ReturnToRoute,
}

impl TerminalMode {
    /// Every mode, in the order files and help list them.
    pub const ALL: [TerminalMode; 2] = [TerminalMode::ReturnToCourse, TerminalMode::ReturnToRoute];

    /// The mode's name in scenario and configuration files.
    pub fn as_str(self) -> &'static str {
        match self {
            TerminalMode::ReturnToCourse => "return-to-course",
            TerminalMode::ReturnToRoute => "return-to-route",
        }
    }

    /// The mode called `s` in a file.
    pub fn parse(s: &str) -> Option<TerminalMode> {
        TerminalMode::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub ship: ShipParams,
    /// Own ship at t = 0 (position normally the origin).
    pub start: ShipState,
    /// V0, m/s: the scenario's speed, the one path loss is measured against.
    pub speed: f64,
    /// psi0, radians: the course to return to.
    pub course: f64,
    pub mode: TerminalMode,
    /// Ds, metres.
    pub safe_distance: f64,
    /// The smooth domain (circle or ellipse) a smooth planner plans around:
    /// `shape` itself, or its enclosing ellipse for hexagon and parabola.
    pub domain: Domain,
    /// Every target's domain exactly: what the plan's checks measure.
    pub shape: Shape,
    pub targets: Vec<Target>,
    /// Dreq remembered from the start of the manoeuvre in force, per target
    /// (normalised, as [`Problem::required`]): set by the daemon, so that a
    /// replan halfway through asks what the manoeuvre set out to keep, not
    /// whatever is left at the replan's own start (re-measured each cycle,
    /// each cycle's small slip would lower the bar for good). Empty, or None
    /// for a target, means measured at t = 0.
    pub remembered: Vec<Option<f64>>,
    /// The robust margin m_j of each target, metres beyond the domain
    /// (PROBLEM.md, "Keeping Ds under tracking errors"): target `j`'s
    /// domain is grown by the factor `1 + m_j / R`, R the domain's nominal
    /// radius (Ds for a circle), so that its Dreq is `min(Ds + m_j, d(0))`.
    /// Set by the daemon from [`crate::plan::robust::margin`]. Empty, or
    /// missing for a target, means none.
    pub margins: Vec<f64>,
    /// The clock at t = 0, seconds (the daemon's snapshot time; 0 for a
    /// scenario): how far a warm start's plan has run since it was made.
    pub time: f64,
    /// The COLREGs duties a plan is held to, per target (None: no rules,
    /// the plan PROBLEM.md asks).
    pub rules: Option<crate::plan::colregs::rules::Rules>,
}

impl Problem {
    /// The relative position own minus target `j` in the domain's unit
    /// coordinates, for own ship at `own` at time `t`.
    pub fn normalised(&self, j: usize, own: Vec2, t: f64) -> Vec2 {
        let tg = &self.targets[j];
        self.domain.normalise(own - tg.at(t), tg.course)
    }

    /// The required normalised clearance of target `j`: its grown
    /// domain's boundary ([`Problem::asked`]: 1 without a margin), or less
    /// for a target already inside it at t = 0, which must then come no
    /// closer (`Dreq = min(Ds + m_j, d(0))`). Measured by the exact shape
    /// (for circle and ellipse the same as `normalised`); or the one
    /// remembered for it, where that is less.
    pub fn required(&self, j: usize) -> f64 {
        match self.remembered.get(j) {
            Some(Some(r)) => r.min(self.asked(j)),
            _ => self.start_clearance(j).min(self.asked(j)),
        }
    }

    /// The normalised clearance asked of target `j` wherever it starts:
    /// 1 plus its robust margin in units of the domain's nominal radius.
    /// The one place the margin enters: every planner and every check
    /// measures against [`Problem::required`], which is capped here.
    pub fn asked(&self, j: usize) -> f64 {
        match self.margins.get(j) {
            Some(&m) if m > 0.0 => 1.0 + m / self.shape.nominal_radius(),
            _ => 1.0,
        }
    }

    /// Target `j`'s normalised distance at t = 0, by the exact shape.
    pub fn start_clearance(&self, j: usize) -> f64 {
        let tg = &self.targets[j];
        let rel = self.start.pos - tg.pos;
        match self.shape {
            // The common case, without the shape's frame.
            crate::model::Shape::Circle { radius } => rel.norm() / radius,
            shape => shape.gauge(rel, tg.course),
        }
    }

    /// The same problem with target `j` alone.
    pub fn only(&self, j: usize) -> Problem {
        Problem {
            targets: vec![self.targets[j]],
            remembered: vec![self.remembered.get(j).copied().flatten()],
            rules: self.rules.as_ref().map(|r| r.only(j)),
            margins: self.margins.get(j).map_or_else(Vec::new, |m| vec![*m]),
            ..self.clone()
        }
    }

    /// The same problem with its targets in `order` (the k-th is target
    /// `order[k]` of this one), each with its remembered Dreq, margin and
    /// duty.
    pub fn permuted(&self, order: &[usize]) -> Problem {
        let each = |v: &[Option<f64>]| {
            if v.is_empty() {
                Vec::new()
            } else {
                order.iter().map(|&j| v.get(j).copied().flatten()).collect()
            }
        };
        Problem {
            targets: order.iter().map(|&j| self.targets[j]).collect(),
            remembered: each(&self.remembered),
            margins: if self.margins.is_empty() {
                Vec::new()
            } else {
                order.iter().map(|&j| self.margins.get(j).copied().unwrap_or(0.0)).collect()
            },
            rules: self.rules.as_ref().map(|r| crate::plan::colregs::rules::Rules {
                settings: r.settings,
                duties: order.iter().map(|&j| r.duties.get(j).copied().flatten()).collect(),
            }),
            ..self.clone()
        }
    }

    /// The same situation `t` seconds on: own ship in `own` (in this
    /// problem's frame, not moved to the origin), every target moved on,
    /// each asked the normalised distance in `required` (what it is asked
    /// now, not what is left of it then). Path loss and cross track are
    /// then measured from `own`: the path loss of a plan from there adds to
    /// that of the plan up to `t`; the cross track does not (the original
    /// track runs through this problem's start).
    pub fn later(&self, t: f64, own: ShipState, required: &[f64]) -> Problem {
        Problem {
            start: own,
            targets: self.targets.iter().map(|tg| Target { pos: tg.at(t), ..*tg }).collect(),
            remembered: required.iter().map(|r| Some(*r)).collect(),
            time: self.time + t,
            ..self.clone()
        }
    }

    /// The same situation mirrored about the original track (the line
    /// through the start at psi0): every target's position, velocity and
    /// course reflected, own ship's heading and rate too. A plan of the
    /// mirror image, reflected back ([`Problem::reflect`],
    /// [`Problem::reflect_heading`]), is a plan of this problem.
    pub fn mirrored(&self) -> Problem {
        let targets = self
            .targets
            .iter()
            .map(|t| Target {
                pos: self.reflect(t.pos),
                vel: self.reflect_vector(t.vel),
                course: self.reflect_heading(t.course),
                ..*t
            })
            .collect();
        let start = ShipState { psi: self.reflect_heading(self.start.psi), r: -self.start.r, ..self.start };
        // (Each duty's side is own ship's: the mirror image has none.)
        Problem { start, targets, rules: None, ..self.clone() }
    }

    /// A position reflected about the original track.
    pub fn reflect(&self, pos: Vec2) -> Vec2 {
        self.start.pos + self.reflect_vector(pos - self.start.pos)
    }

    /// A vector (a velocity, an offset) reflected about the course's line.
    pub fn reflect_vector(&self, v: Vec2) -> Vec2 {
        let u = self.course_dir();
        let along = u * v.dot(u);
        along - (v - along)
    }

    /// A heading reflected about the course, in [0, 2 pi).
    pub fn reflect_heading(&self, psi: f64) -> f64 {
        (2.0 * self.course - psi).rem_euclid(std::f64::consts::TAU)
    }

    /// The unit vector of the original course.
    pub fn course_dir(&self) -> Vec2 {
        Vec2::from_heading(self.course)
    }

    /// Cross-track offset of a position from the original track, positive
    /// to starboard (`east cos psi0 - north sin psi0` about the start).
    pub fn cross_track(&self, pos: Vec2) -> f64 {
        let d = pos - self.start.pos;
        d.east * self.course.cos() - d.north * self.course.sin()
    }

    /// Along-track progress of a position, metres.
    pub fn along_track(&self, pos: Vec2) -> f64 {
        (pos - self.start.pos).dot(self.course_dir())
    }

    /// A test situation: own ship at the origin heading north at 10 m/s
    /// (the default ship, return to course), a circle of `safe_distance`.
    #[cfg(test)]
    pub fn north_at_10(targets: Vec<crate::model::Target>, safe_distance: f64) -> Problem {
        Problem {
            ship: crate::model::ShipParams::DEFAULT,
            start: crate::model::ShipState { pos: Vec2::ZERO, psi: 0.0, r: 0.0 },
            speed: 10.0,
            course: 0.0,
            mode: TerminalMode::ReturnToCourse,
            safe_distance,
            domain: crate::model::Domain::Circle { radius: safe_distance },
            shape: crate::model::Shape::Circle { radius: safe_distance },
            targets,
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

    /// The mirror image of a situation on course 030 from off the origin:
    /// each target's distance from own ship, its clearance asked, and its
    /// closing rate are the same; mirrored twice it is the situation again.
    #[test]
    fn the_mirror_image_keeps_every_distance_and_mirrored_twice_is_the_same() {
        let course = 30f64.to_radians();
        let start = ShipState { pos: Vec2::new(-300.0, 200.0), psi: course + 0.2, r: 0.01 };
        let targets = vec![
            Target::new(1, Vec2::new(1000.0, 5000.0), 5.0, std::f64::consts::PI),
            Target::new(2, Vec2::new(-800.0, 900.0), 7.0, 1.2),
        ];
        let p = Problem { start, course, ..Problem::north_at_10(targets, 1852.0) };
        let m = p.mirrored();
        assert!((m.start.psi - (course - 0.2)).abs() < 1e-12);
        assert_eq!(m.start.r, -0.01);
        assert_eq!(m.start.pos, p.start.pos);
        for (a, b) in p.targets.iter().zip(&m.targets) {
            for t in [0.0, 300.0, 900.0] {
                let (da, db) = ((a.at(t) - p.start.pos).norm(), (b.at(t) - m.start.pos).norm());
                assert!((da - db).abs() < 1e-6, "target {} at {t} s: {da} against {db}", a.id);
                // On the other side of the track, as far.
                let (xa, xb) = (p.cross_track(a.at(t)), m.cross_track(b.at(t)));
                assert!((xa + xb).abs() < 1e-6 && xa.abs() > 1.0);
            }
        }
        for j in 0..2 {
            assert!((p.required(j) - m.required(j)).abs() < 1e-12);
        }
        let back = m.mirrored();
        assert!((back.start.psi - p.start.psi).abs() < 1e-12 && back.start.r == p.start.r);
        for (a, b) in p.targets.iter().zip(&back.targets) {
            assert!((a.pos - b.pos).norm() < 1e-9 && (a.vel - b.vel).norm() < 1e-12);
            assert!((a.course - b.course).abs() < 1e-12);
        }
    }

    #[test]
    fn later_moves_the_targets_on_and_keeps_what_is_asked() {
        let targets = vec![Target::new(1, Vec2::new(1000.0, 5000.0), 5.0, std::f64::consts::PI)];
        let p = Problem::north_at_10(targets, 1852.0);
        let own = ShipState { pos: Vec2::new(20.0, 600.0), psi: 0.3, r: 0.0 };
        let q = p.later(60.0, own, &[0.9]);
        assert_eq!(q.start, own);
        assert!((q.targets[0].pos - p.targets[0].at(60.0)).norm() < 1e-9);
        assert!((q.targets[0].at(0.0) - Vec2::new(1000.0, 4700.0)).norm() < 1e-6);
        assert_eq!(q.required(0), 0.9);
        assert_eq!(q.time, p.time + 60.0);
        // The course to return to is the same; positions stay in its frame.
        assert_eq!(q.course, p.course);
    }
}
