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
/// other, metres, are tied (a millimetre: the solves' own rounding).
const PATH_LOSS_TIE_M: f64 = 1e-6;
/// Two largest shortfalls within this of each other, normalised, are tied
/// and the path loss decides.
const SHORTFALL_TIE: f64 = 1e-9;

/// The largest of the escapes' shortfalls `bounds` (normalised): what the
/// best effort falls short by at least.
pub(super) fn lead(bounds: &[f64]) -> f64 {
    bounds.iter().copied().fold(0.0, f64::max)
}

/// A candidate is better when it ends on the route (return-to-route: the
/// terminal condition is no distance to trade), then when it keeps more
/// distance (to the 0.1 % level), then when it loses less path.
pub(super) fn better(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    let (ra, rb) = (a.route_miss <= ROUTE_SLACK_M, b.route_miss <= ROUTE_SLACK_M);
    if ra != rb {
        return ra;
    }
    if !ra {
        return a.route_miss < b.route_miss;
    }
    let (fa, fb) = (a.worst <= tol, b.worst <= tol);
    match (fa, fb) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.path_loss < b.path_loss - PATH_LOSS_TIE_M,
        (false, false) => {
            // Largest shortfalls within PROBLEM.md's tolerance of each other
            // are one largest shortfall: then a plan whose other targets
            // keep their Dreq ranks first (two ways round the same target
            // may set the same shortfall to a millimetre, one keeping every
            // other target, the other leaving several short). Where both
            // leave others short, the path loss decides as PROBLEM.md asks
            // (ranked by how short the others fall instead, the stages would
            // follow the others' shortfalls away from the basins that keep
            // every distance).
            let (ka, kb) = (a.keeps_the_rest(), b.keeps_the_rest());
            if ka != kb && (a.worst - b.worst).abs() <= SETTING_BAND {
                return ka;
            }
            a.worst < b.worst - SHORTFALL_TIE
                || (a.worst <= b.worst + SHORTFALL_TIE && a.path_loss < b.path_loss)
        }
    }
}

/// The ranking of the plans a search ends with, PROBLEM.md's best effort:
/// a plan whose targets that do not set its largest shortfall keep their
/// Dreq ranks before one whose do not, however short either falls; then
/// [`better`]. (Not inside the search: there a plan on its way through
/// may leave others short.)
pub(super) fn ranks_first(a: &Outcome, b: &Outcome, tol: f64) -> bool {
    let kept = |o: &Outcome| o.worst <= tol || o.keeps_the_rest();
    let on_route = |o: &Outcome| o.route_miss <= ROUTE_SLACK_M;
    if on_route(a) == on_route(b) && kept(a) != kept(b) {
        return kept(a);
    }
    better(a, b, tol)
}

/// How many targets set `o` (a touch with a multiplier).
pub(super) fn shaped_by(o: &Outcome) -> usize {
    o.multipliers.iter().map(|(t, _)| t.target).collect::<std::collections::BTreeSet<usize>>().len()
}
