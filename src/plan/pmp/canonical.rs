//! The orders the search takes the targets in, derived from the targets
//! alone, not from how the caller lists them. The search visits targets in
//! its problem's order (escapes, seeds, screening, sums over touches), and
//! in a crowd a difference in the last bit moves a search into another
//! basin: planned in these orders, a plan does not depend on the listing.
//! The first is by id (the targets' stable names: the same order every
//! cycle, so a warm start meets each target where it left it); a cold plan
//! still short is searched again nearest first ([`nearest_first`]), and the
//! better of the two is the plan, so that its best effort does not rest on
//! which target happened to be taken first.

use crate::plan::{Plan, Problem};

/// The indices of `problem`'s targets by id (ties by position and
/// velocity): the k-th target searched is `problem.targets[order[k]]`.
pub(super) fn order(problem: &Problem) -> Vec<usize> {
    sorted(problem, |p, a, b| p.targets[a].id.cmp(&p.targets[b].id))
}

/// The indices of `problem`'s targets nearest first (by the clearance each
/// starts at, in the domain's unit), ties as [`order`].
pub(super) fn nearest_first(problem: &Problem) -> Vec<usize> {
    sorted(problem, |p, a, b| p.start_clearance(a).total_cmp(&p.start_clearance(b)))
}

/// `problem`'s target indices sorted by `first`, then by id, position and
/// velocity (a total order: two targets it cannot tell apart are the same).
fn sorted(problem: &Problem, first: impl Fn(&Problem, usize, usize) -> std::cmp::Ordering) -> Vec<usize> {
    let mut order: Vec<usize> = (0..problem.targets.len()).collect();
    order.sort_by(|&a, &b| {
        let (ta, tb) = (&problem.targets[a], &problem.targets[b]);
        first(problem, a, b)
            .then(ta.id.cmp(&tb.id))
            .then(ta.pos.east.total_cmp(&tb.pos.east))
            .then(ta.pos.north.total_cmp(&tb.pos.north))
            .then(ta.vel.east.total_cmp(&tb.vel.east))
            .then(ta.vel.north.total_cmp(&tb.vel.north))
    });
    order
}

/// Whether `order` leaves every target where it is.
pub(super) fn is_identity(order: &[usize]) -> bool {
    order.iter().enumerate().all(|(k, j)| k == *j)
}

/// `plan`, made for `problem` with its targets in `order`, reported in
/// `problem`'s own order: the passings by index, the COLREGs judgements
/// by their targets' place. (The rows, the figures and the diagnostics,
/// which name targets by id, do not depend on the order.)
pub(super) fn in_problem_order(problem: &Problem, order: &[usize], mut plan: Plan) -> Plan {
    if plan.passings.len() == order.len() {
        let mut passings = plan.passings.clone();
        for (k, &j) in order.iter().enumerate() {
            passings[j] = plan.passings[k];
        }
        plan.passings = passings;
    }
    let place = |id: u32| problem.targets.iter().position(|t| t.id == id).unwrap_or(usize::MAX);
    plan.colregs.sort_by_key(|c| place(c.target_id));
    plan
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Planner;
    use crate::plan::pmp::Pmp;

    fn crossing(ids: &[u32]) -> Problem {
        let mut text = String::from(
            "name = \"three\"\nsafe_distance_nm = 1.0\n[own_ship]\neast_nm = 0.0\nnorth_nm = 0.0\nspeed_kn = 12.0\ncourse_deg = 0.0\n",
        );
        let targets = [(3.0, 6.0, 10.0, 270.0), (-4.0, 5.0, 8.0, 90.0), (0.5, 9.0, 6.0, 180.0)];
        for (id, (e, n, v, c)) in ids.iter().zip(targets) {
            text += &format!(
                "[[targets]]\nid = {id}\neast_nm = {e}\nnorth_nm = {n}\nspeed_kn = {v}\ncourse_deg = {c}\n"
            );
        }
        let s = crate::scenario::Scenario::from_toml(&text).map_err(|e| e.to_string());
        Problem::from_scenario(&s.unwrap_or_else(|e| panic!("{e}")))
    }

    #[test]
    fn the_orders_are_by_id_and_nearest_first_for_any_listing() {
        let p = crossing(&[1, 2, 3]);
        let ids = |p: &Problem, o: &[usize]| o.iter().map(|&j| p.targets[j].id).collect::<Vec<_>>();
        let mut q = p.clone();
        q.targets.reverse();
        for listed in [&p, &q] {
            assert_eq!(ids(listed, &order(listed)), vec![1, 2, 3]);
            assert_eq!(ids(listed, &nearest_first(listed)), vec![2, 1, 3]);
        }
    }

    /// j = 34's shortfall is target 13's own (its escape alone lacks as
    /// much): the cold plan is not searched a second time.
    #[test]
    fn a_shortfall_one_target_sets_by_itself_is_searched_once() {
        let p = Problem::from_scenario(&crate::scenario::Scenario::shipped("lisowski2024-j34"));
        let mut pmp = Pmp::default();
        let plan = pmp.plan(&p);
        assert!(!plan.feasible);
        let tol = crate::plan::pmp::rank::FEASIBILITY_TOLERANCE * p.safe_distance;
        assert!(pmp.unavoidable_m > 10.0, "target 13's escape lacks {:.1} m", pmp.unavoidable_m);
        assert!(
            -plan.smallest_margin() <= pmp.unavoidable_m + tol,
            "{:.1} m short, {:.1} m of it unavoidable",
            -plan.smallest_margin(),
            pmp.unavoidable_m
        );
    }

    #[test]
    fn a_plan_reports_its_passings_in_the_caller_s_order() {
        let p = crossing(&[1, 2, 3]);
        let mut q = p.clone();
        q.targets.reverse();
        let (a, b) = (Pmp::default().plan(&p), Pmp::default().plan(&q));
        let ids = |plan: &Plan| plan.passings.iter().map(|x| x.target_id).collect::<Vec<_>>();
        assert_eq!(ids(&a), vec![1, 2, 3]);
        assert_eq!(ids(&b), vec![3, 2, 1]);
        assert_eq!(a.rows.len(), b.rows.len());
        assert!(a.rows.iter().zip(&b.rows).all(|(x, y)| x.rudder == y.rudder), "the rudder differs");
    }
}
