//! The closed loop on one simulated clock with own ship as a yacht's
//! instruments send it: RMC (position, speed and course over ground) and a
//! fluxgate HDG (magnetic, with the variation), no ROT and no log. The
//! daemon takes its heading from HDG made true, its speed from RMC's speed
//! over ground, and derives the rate of turn from the heading; it must
//! steer the paper's j = 2 as it does from the bridge's GGA, HDT, ROT, VHW.

mod common;
mod loop_support;

use loop_support as closed;
use pontus::sim::{OwnShipForm, SimOptions};
use pontus::units::Degrees;

/// j = 2 from RMC + HDG without ROT: every target passed at Ds (2 % for
/// sensor timing), back on course, and the path loss within 15 % of the
/// offline plan's from true data; the daemon's advisories say SOG.
#[test]
fn j2_from_rmc_and_hdg_without_rot_keeps_ds_and_returns_to_course() {
    let s = closed::scenario("lisowski2024-j2");
    let plan = closed::offline_plan(&s);
    let sim = SimOptions {
        own_ship_form: OwnShipForm::RmcHdg { variation: Degrees(-4.0).radians() },
        ..SimOptions::default()
    };
    let out = closed::pmp_lockstep(&s, sim, 600.0, 0.0, closed::exact_config());
    let o = closed::verdict(&s, &out, &plan, 0.02);
    eprintln!("j2 from RMC + HDG: {o:?}\noffline plan: path loss {:.0} m", plan.path_loss);
    closed::assert_back_on_course(&o, 60.0);
    closed::assert_path_loss_near(&o, &plan, 0.15);
    assert!(out.stats.orders_applied > 500 && out.stats.orders_refused == 0, "{:?}", out.stats);
    assert_eq!(out.daemon.refused_plans, 0, "{:?}", out.daemon);
    assert!(
        out.bridge.advisory.as_deref().is_some_and(|a| a.ends_with("; SOG")),
        "{:?}",
        out.bridge.advisory
    );
}
