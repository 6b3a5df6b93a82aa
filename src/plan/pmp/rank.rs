//! How candidates rank: PROBLEM.md's order (every distance kept, then the
//! least largest shortfall, then the least path loss) with the tolerances
//! it is read at.

use super::shooting::{Outcome, SETTING_BAND};

/// A plan ends on the route within this many metres: half PROBLEM.md's
/// 50 m, as the rows fly a little apart from the search's flight.
pub(super) const ROUTE_SLACK_M: f64 = 25.0;
/// Candidates that fall short of the distances asked by no more than this
/// (a fraction of Ds; a tenth of PROBLEM.md's tolerance, within the
/// planning margin) are ranked as keeping them, by path loss: a few
/// decimetres of clearance are not worth kilometres of detour.
pub(super) const RANKING_TOLERANCE: f64 = 5e-4;
/// PROBLEM.md's tolerance on every distance, as a fraction of Ds (the
/// search asks it in its domain's unit: [`Search::feasibility`]).
pub(super) const FEASIBILITY_TOLERANCE: f64 = 0.005;
/// Two plans that keep every distance and lose path within this of each
/// other, metres, are tied (a micrometre: the solves' own rounding).
const PATH_LOSS_TIE_M: f64 = 1e-6;
/// Two largest shortfalls within this of each other, normalised (2 um of a
/// 1 nm domain: rounding), are tied and the path loss decides.
const SHORTFALL_TIE: f64 = 1e-9;

/// The largest of the escapes' shortfalls `bounds` (normalised): what the
/// best effort falls short by at least.
pub(super) fn lead(bounds: &[f64]) -> f64 {
    bounds.iter().copied().fold(0.0, f64::max)
}

/// Where a candidate stands in PROBLEM.md's order: how far it ends off the
/// route, its shortfall vector (each target's shortfall below what is
/// asked of it, largest first, normalised) and its path loss. The search
/// carries the vector's first two levels, all PROBLEM.md's order reads:
/// the largest shortfall, and the largest of the targets that do not set
/// it (short by [`SETTING_BAND`] less or more: 0 where they keep Dreq).
struct Standing {
    route_miss: f64,
    shortfalls: [f64; 2],
    path_loss: f64,
}

impl Standing {
    fn of(o: &Outcome) -> Standing {
        Standing { route_miss: o.route_miss, shortfalls: [o.worst, o.others], path_loss: o.path_loss }
    }

    fn on_route(&self) -> bool {
        self.route_miss <= ROUTE_SLACK_M
    }

    /// The targets that do not set the largest shortfall keep their Dreq.
    fn keeps_the_rest(&self) -> bool {
        self.shortfalls[1] <= SETTING_BAND
    }
}

/// Which of PROBLEM.md's readings a comparison takes.
#[derive(Clone, Copy, PartialEq)]
enum Reading {
    /// Inside the search: a plan that keeps the rest ranks first only
    /// among largest shortfalls within [`SETTING_BAND`] of each other (a
    /// plan on its way through may leave others short, and ranked by how
    /// short the others fall the stages would follow the others'
    /// shortfalls away from the basins that keep every distance).
    Search,
    /// The plans a search ends with: one that keeps the rest (or every
    /// distance) ranks first however short either falls.
    Final,
}

/// The one comparison of two candidates, `a` before `b`. In order:
/// 1. ending on the route (return-to-route: the terminal condition is no
///    distance to trade);
/// 2. ([`Reading::Final`]) keeping every target that does not set the
///    largest shortfall at its Dreq; off the route, the lesser miss;
/// 3. the largest shortfall: none at or under `tol` (a fraction of the
///    domain's radius); within [`SETTING_BAND`] of each other, keeping the
///    rest first; then less by more than [`SHORTFALL_TIE`];
/// 4. the path loss (by more than [`PATH_LOSS_TIE_M`] where both keep
///    every distance).
fn ranks_before(a: &Outcome, b: &Outcome, tol: f64, reading: Reading) -> bool {
    let (a, b) = (Standing::of(a), Standing::of(b));
    if a.on_route() != b.on_route() {
        return a.on_route();
    }
    let (wa, wb) = (a.shortfalls[0], b.shortfalls[0]);
    let (fa, fb) = (wa <= tol, wb <= tol);
    if reading == Reading::Final {
        let (ka, kb) = (fa || a.keeps_the_rest(), fb || b.keeps_the_rest());
        if ka != kb {
            return ka;
        }
    }
    if !a.on_route() {
        return a.route_miss < b.route_miss;
    }
    match (fa, fb) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.path_loss < b.path_loss - PATH_LOSS_TIE_M,
        (false, false) => {
            // Two ways round the same target may set the same shortfall to
            // a millimetre, one keeping every other target, the other
            // leaving several short.
            let (ka, kb) = (a.keeps_the_rest(), b.keeps_the_rest());
            if ka != kb && (wa - wb).abs() <= SETTING_BAND {
                return ka;
            }
            wa < wb - SHORTFALL_TIE || (wa <= wb + SHORTFALL_TIE && a.path_loss < b.path_loss)
        }
    }
}

/// Whether `a` ranks before `b` inside the search ([`Reading::Search`]):
/// every ranking of candidates on their way through.
pub(super) fn better(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    ranks_before(a, b, tol, Reading::Search)
}

/// Whether `a` ranks before `b` among the plans a search ends with
/// ([`Reading::Final`]): PROBLEM.md's best effort, a plan whose targets
/// that do not set its largest shortfall keep their Dreq first.
pub(super) fn ranks_first(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    ranks_before(a, b, tol, Reading::Final)
}

/// Whether `a` ranks first ([`Reading::Final`]) and falls short by no
/// more than `b` at its largest (within [`SHORTFALL_TIE`]): a repair of
/// the best effort that moves the shortfall vector down, not one that
/// trades the largest shortfall for keeping the rest.
pub(super) fn lowers_the_largest(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    ranks_first(a, b, tol) && a.worst <= b.worst + SHORTFALL_TIE
}

/// Two plans' shortfalls below a target's Dreq within this of each other,
/// as a fraction of Ds, are the same entry of the shortfall vector: the
/// ranking tolerance (a metre of a 1 nm Ds), within the rows' rounding.
const PLAN_SHORTFALL_TIE: f64 = RANKING_TOLERANCE;

/// Whether plan `a` ranks before plan `b` (of one problem, Ds `ds`
/// metres) by PROBLEM.md's best effort as their rows fly: first the plan
/// whose targets that do not set its largest shortfall keep their Dreq;
/// then the shortfall vectors (each target's shortfall below its Dreq,
/// none at or under the tie, largest first) entry by entry, each entry
/// tied within [`PLAN_SHORTFALL_TIE`] of Ds; then the path loss.
pub(super) fn plan_ranks_first(a: &crate::plan::Plan, b: &crate::plan::Plan, ds: f64) -> bool {
    let tie = PLAN_SHORTFALL_TIE * ds;
    let vector = |p: &crate::plan::Plan| {
        let mut v: Vec<f64> = p.passings.iter().map(|q| (-q.margin).max(0.0)).filter(|s| *s > tie).collect();
        v.sort_by(|x, y| y.total_cmp(x));
        v
    };
    let (va, vb) = (vector(a), vector(b));
    // PROBLEM.md's best effort first: the targets that do not set the
    // largest shortfall (short by more than the setting band less) keep
    // their Dreq.
    let keeps_the_rest = |v: &[f64]| v.iter().all(|s| *s >= v[0] - SETTING_BAND * ds);
    let (ka, kb) = (keeps_the_rest(&va), keeps_the_rest(&vb));
    if ka != kb {
        return ka;
    }
    for k in 0..va.len().max(vb.len()) {
        let (x, y) = (va.get(k).copied().unwrap_or(0.0), vb.get(k).copied().unwrap_or(0.0));
        if (x - y).abs() > tie {
            return x < y;
        }
    }
    a.path_loss < b.path_loss
}

/// How many targets set `o` (a touch with a multiplier).
pub(super) fn shaped_by(o: &Outcome) -> usize {
    o.multipliers.iter().map(|(t, _)| t.target).collect::<std::collections::BTreeSet<usize>>().len()
}

/// Shortfalls of two plans held to the rules, both short of a distance,
/// within this of each other are one shortfall and the duties decide,
/// metres: a tenth of PROBLEM.md's 0.5 % tolerance of a 1 nm Ds, rounding
/// of the solves.
const RULES_SHORTFALL_TIE_M: f64 = 1.0;

/// A plan's heading this far to the other side of its course than the
/// side held ([`SideHeld`]) reverses it, radians: 2 deg, above a return
/// turn's overshoot of the course and the heading's settling wander, below
/// any turn another vessel would read as an alteration.
pub(super) const SIDE_REVERSED: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// The side of the course own ship has taken for her duties and holds
/// (the plan in force's), as the ranking of plans held to the rules reads
/// it: the hysteresis of the side, cycle to cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SideHeld {
    /// The course the side is of, radians (the problem's reference).
    pub(super) course: f64,
    /// +1 starboard, -1 port.
    pub(super) sign: f64,
}

impl SideHeld {
    /// Whether `plan` heads more than [`SIDE_REVERSED`] to the other side
    /// of the course.
    pub(super) fn reversed_by(&self, plan: &crate::plan::Plan) -> bool {
        let off = |psi: f64| self.sign * crate::units::wrap_pi(psi - self.course);
        plan.rows.iter().any(|s| off(s.state.psi) < -SIDE_REVERSED)
    }
}

/// Whether plan `a` ranks before `b`, both held to the COLREGs duties: the
/// one owner of that order. Ds first, never traded for a rule: every
/// distance kept first (or, both short, the smaller shortfall beyond
/// [`RULES_SHORTFALL_TIE_M`]); then, where own ship holds a side, the plan
/// that does not reverse it; then the fewer and less severe breaches of
/// the duties; then the less path loss.
pub(super) fn ranks_first_by_the_rules(
    a: &crate::plan::Plan,
    b: &crate::plan::Plan,
    held: Option<SideHeld>,
) -> bool {
    if a.feasible != b.feasible {
        return a.feasible;
    }
    let (ma, mb) = (a.smallest_margin(), b.smallest_margin());
    if !a.feasible && (ma - mb).abs() > RULES_SHORTFALL_TIE_M {
        return ma > mb;
    }
    if let Some(h) = held {
        let (ra, rb) = (h.reversed_by(a), h.reversed_by(b));
        if ra != rb {
            return rb;
        }
    }
    let (wa, wb) =
        (crate::plan::colregs::judge::weight(&a.colregs), crate::plan::colregs::judge::weight(&b.colregs));
    if wa != wb {
        return (wa.1, wa.0) < (wb.1, wb.0);
    }
    a.path_loss < b.path_loss
}
