//! The order the search takes the targets in, derived from the situation
//! alone: nearest first (by the clearance each starts at, in the domain's
//! unit), ties by id. The search visits targets in its problem's order
//! (escapes, seeds, screening, sums over touches), and in a crowd a
//! difference in the last bit moves a search into another basin: planned in
//! this order, the plan does not depend on the order the caller lists the
//! targets in.

use crate::plan::{Plan, Problem};

/// The indices of `problem`'s targets in canonical order: the k-th target
/// searched is `problem.targets[order[k]]`.
pub(super) fn order(problem: &Problem) -> Vec<usize> {
    let mut order: Vec<usize> = (0..problem.targets.len()).collect();
    let key = |j: usize| {
        let t = &problem.targets[j];
        (problem.start_clearance(j), t.id, t.pos.east, t.pos.north, t.vel.east, t.vel.north)
    };
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        (ka.0.total_cmp(&kb.0))
            .then(ka.1.cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(ka.3.total_cmp(&kb.3))
            .then(ka.4.total_cmp(&kb.4))
            .then(ka.5.total_cmp(&kb.5))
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
    fn the_order_is_nearest_first_and_the_same_for_any_listing() {
        let p = crossing(&[1, 2, 3]);
        let ids = |p: &Problem, o: &[usize]| o.iter().map(|&j| p.targets[j].id).collect::<Vec<_>>();
        assert_eq!(ids(&p, &order(&p)), vec![2, 1, 3]);
        let mut q = p.clone();
        q.targets.reverse();
        assert_eq!(ids(&q, &order(&q)), vec![2, 1, 3]);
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
