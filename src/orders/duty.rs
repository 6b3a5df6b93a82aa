//! The advisory of a plan held to the COLREGs: the duty that leads it
//! named before the alteration (`GIVE WAY TGT 1 (R15): ALTER 040 STBD`),
//! then as much of the rest as TXT's 61 characters hold, most needed
//! first: a distance left short, a duty broken, the time back on course,
//! the deviation.

use super::identity::Identity;
use crate::plan::Plan;
use crate::plan::colregs::Act;
use crate::plan::colregs::judge::Compliance;
use crate::plan::colregs::rules::duty_words;
use crate::state::TargetView;

/// The duty the manoeuvre is made for: the first target own ship gives
/// way to (or avoids), else the first she stands on for.
fn leading(plan: &Plan) -> Option<&Compliance> {
    let acts = |c: &&Compliance| c.encounter.duty(&Default::default()).act != Act::StandOn;
    plan.colregs.iter().find(acts).or(plan.colregs.first())
}

/// `GIVE WAY TGT 1 (R15): ` for the plan's leading duty, the target by
/// its shortest name; None for a plan without duties.
pub fn prefix(plan: &Plan, targets: &[TargetView]) -> Option<String> {
    let c = leading(plan)?;
    let name = match targets.iter().find(|t| t.id == c.target_id) {
        Some(t) => Identity::of(t).shortest().to_string(),
        None => format!("TGT {}", c.target_id),
    };
    Some(format!("{} {name} ({}): ", duty_words(c.encounter), c.rule.as_str()))
}

/// The advisory's head: the duty's `prefix` and the alteration, after the
/// course held and until when where the plan holds on first (`HOLD 000 TO
/// 12:34, ALTER 040 STBD`: the stand-on vessel keeping her course).
pub fn head(prefix: &str, alter: &str, hold: Option<(String, String)>) -> String {
    match hold {
        Some((course, until)) => format!("{prefix}HOLD {course} TO {until}, {alter}"),
        None => format!("{prefix}{alter}"),
    }
}

/// The first rule the plan breaks, as `BREACH R17 TGT 2`.
pub fn breach(plan: &Plan) -> Option<String> {
    let c = plan.colregs.iter().find(|c| !c.complies())?;
    Some(format!("BREACH {} TGT {}", c.breaches[0].rule(c.rule), c.target_id))
}

/// The advisory: `head` (the duty and the alteration), then each of
/// `unsafe`, the first breach, `rest` in order while it fits `limit`.
pub fn advisory(plan: &Plan, head: String, rest: &[String], limit: usize) -> String {
    let mut text = head;
    let mut parts: Vec<String> = Vec::new();
    if !plan.feasible {
        parts.push("UNSAFE".into());
    }
    parts.extend(breach(plan));
    parts.extend(rest.iter().cloned());
    for p in parts {
        if text.len() + 2 + p.len() <= limit {
            text.push_str("; ");
            text.push_str(&p);
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::colregs::judge::Breach;
    use crate::plan::colregs::{Encounter, Rule};

    fn plan(colregs: Vec<Compliance>, feasible: bool) -> Plan {
        let p = crate::plan::Problem::north_at_10(Vec::new(), 1852.0);
        let mut plan = crate::plan::finish(&p, crate::plan::Method::Pmp, 10.0, &[], Default::default());
        plan.colregs = colregs;
        plan.feasible = feasible;
        plan
    }

    fn c(id: u32, encounter: Encounter, rule: Rule, breaches: Vec<Breach>) -> Compliance {
        Compliance { target_id: id, encounter, rule, breaches }
    }

    #[test]
    fn the_give_way_duty_leads_and_the_text_fits() {
        let p = plan(
            vec![
                c(2, Encounter::CrossingStandOn, Rule::R17, vec![Breach::ActsEarly]),
                c(1, Encounter::CrossingGiveWay, Rule::R15, vec![]),
            ],
            true,
        );
        let head = format!("{}ALTER 040 STBD", prefix(&p, &[]).unwrap());
        assert_eq!(head, "GIVE WAY TGT 1 (R15): ALTER 040 STBD");
        let rest = ["BACK ON 000 AT 12:45".to_string(), "DEV 0.3NM".to_string()];
        let text = advisory(&p, head.clone(), &rest, 61);
        // The breach before the time back; the deviation left out.
        assert_eq!(text, "GIVE WAY TGT 1 (R15): ALTER 040 STBD; BREACH R17 TGT 2");
        assert!(text.len() <= 61);
        let ok = plan(vec![c(1, Encounter::HeadOn, Rule::R14, vec![])], false);
        let head = format!("{}ALTER 035 STBD", prefix(&ok, &[]).unwrap());
        // UNSAFE first; the time back does not fit after it, the deviation does.
        assert_eq!(advisory(&ok, head, &rest, 61), "HEAD ON TGT 1 (R14): ALTER 035 STBD; UNSAFE; DEV 0.3NM");
        assert_eq!(prefix(&plan(Vec::new(), true), &[]), None);
        // The stand-on vessel holding on first says until when.
        let stand_on = plan(vec![c(1, Encounter::CrossingStandOn, Rule::R17, vec![])], true);
        let p = prefix(&stand_on, &[]).unwrap();
        let held = super::head(&p, "ALTER 045 STBD", Some(("000".into(), "12:31".into())));
        assert_eq!(held, "STAND ON TGT 1 (R17): HOLD 000 TO 12:31, ALTER 045 STBD");
        assert!(advisory(&stand_on, held, &rest, 61).len() <= 61);
        // Rule 8's breach is named as Rule 8's.
        let small = plan(vec![c(3, Encounter::Overtaking, Rule::R13, vec![Breach::TooSmall])], true);
        assert_eq!(breach(&small).unwrap(), "BREACH R8 TGT 3");
    }
}
