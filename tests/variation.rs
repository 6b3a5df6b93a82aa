//! Magnetic variation as own ship's state, through the gateway the daemon
//! runs: taken from HDG, else RMC, else the configuration; magnetic
//! headings made true with it; HSC's magnetic pair made from it, and left
//! out while no variation is known.

use pontus::config::Config;
use pontus::daemon::gateway::Gateway;
use pontus::orders::Feed;
use pontus::plan::{HoldCourse, Planner};
use pontus::state::VariationSource;

fn sentence(body: &str) -> String {
    format!("${body}*{:02X}\r\n", pontus::nmea::checksum(body.as_bytes()))
}

fn gateway(extra: &str) -> Gateway {
    let toml = format!("[[input]]\nname = \"nav\"\nkind = \"udp\"\nbind = \"127.0.0.1:10110\"\n{extra}");
    let c = Config::from_toml(&toml).unwrap();
    Gateway::new(&c, Feed::Live, true)
}

fn feed(gw: &mut Gateway, bodies: &[&str], now: f64) {
    for b in bodies {
        gw.line(0, sentence(b).as_bytes(), now);
    }
}

/// One cycle at `now` with a plan held on the present course: the HSC
/// line sent, if any.
fn hsc(gw: &mut Gateway, now: f64) -> Option<String> {
    let world = gw.snapshot(now);
    let problem = gw.problem(&world)?;
    gw.plan_done(HoldCourse.plan(&problem), now, problem.course, true);
    gw.outputs(&world, now, 0.0).into_iter().map(|o| o.line).find(|l| l.contains("HSC,"))
}

fn heading_deg(gw: &Gateway, now: f64) -> Option<f64> {
    gw.snapshot(now).own.heading.fresh().map(f64::to_degrees)
}

const ROT: &str = "TIROT,0.0,A";
/// RMC with a variation of 3.0 deg W.
const RMC_3W: &str = "GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,100.0,150324,3.0,W,A";
/// RMC without a variation.
const RMC_NONE: &str = "GPRMC,120000.00,A,5430.0000,N,01840.0000,E,6.0,100.0,150324,,,A";

/// HDG's own variation wins over RMC's; HDG without one takes RMC's; the
/// snapshot says which, and HSC's magnetic pair is the true heading less it.
#[test]
fn hdg_and_rmc_variations_make_the_heading_true_and_hsc_magnetic() {
    let mut gw = gateway("");
    feed(&mut gw, &[RMC_3W, "HCHDG,100.0,1.0,E,2.0,E", ROT], 0.0);
    let own = gw.snapshot(0.0).own;
    assert_eq!(own.variation_source, Some(VariationSource::Hdg));
    assert!((heading_deg(&gw, 0.0).unwrap() - 103.0).abs() < 1e-9);
    let l = hsc(&mut gw, 0.0).expect("an HSC with a plan in force");
    assert!(l.starts_with("$IIHSC,103.0,T,101.0,M*"), "{l}");

    // An HDG without variation: RMC's 3 W.
    let mut gw = gateway("");
    feed(&mut gw, &[RMC_3W, "HCHDG,100.0,1.0,E,,", ROT], 0.0);
    let own = gw.snapshot(0.0).own;
    assert_eq!(own.variation_source, Some(VariationSource::Rmc));
    assert!((own.variation.fresh().unwrap().to_degrees() + 3.0).abs() < 1e-9);
    assert!((heading_deg(&gw, 0.0).unwrap() - 98.0).abs() < 1e-9);
    let l = hsc(&mut gw, 0.0).unwrap();
    assert!(l.starts_with("$IIHSC,98.0,T,101.0,M*"), "{l}");

    // RMC first by configuration: its 3 W wins over the HDG's 2 E.
    let mut gw = gateway("[sensors]\nvariation_sources = [\"RMC\", \"HDG\"]\n");
    feed(&mut gw, &[RMC_3W, "HCHDG,100.0,1.0,E,2.0,E", ROT], 0.0);
    assert_eq!(gw.snapshot(0.0).own.variation_source, Some(VariationSource::Rmc));
    assert!((heading_deg(&gw, 0.0).unwrap() - 98.0).abs() < 1e-9);
}

/// HDM takes RMC's variation; the configured one serves only when no
/// sentence's is fresh; a sentence's goes stale after `variation_s`.
#[test]
fn hdm_takes_rmc_s_variation_then_the_configured_one() {
    let mut gw = gateway(
        "[sensors]\nheading_sources = [\"HDM\"]\nvariation_deg = 5.0\n[freshness]\nvariation_s = 60\n",
    );
    feed(&mut gw, &[RMC_3W, "APHDM,200.0,M", ROT], 0.0);
    assert!((heading_deg(&gw, 0.0).unwrap() - 197.0).abs() < 1e-9);
    let l = hsc(&mut gw, 0.0).unwrap();
    assert!(l.starts_with("$IIHSC,197.0,T,200.0,M*"), "{l}");
    // 61 s on, RMC's variation is stale (its position too; the fix comes
    // without a variation): the configured 5 E serves.
    feed(&mut gw, &[RMC_NONE, "APHDM,200.0,M", ROT], 61.0);
    let own = gw.snapshot(61.0).own;
    assert_eq!(own.variation_source, Some(VariationSource::Config));
    assert!((heading_deg(&gw, 61.0).unwrap() - 205.0).abs() < 1e-9);
    // The autopilot's variation is the fallback when [sensors] has none.
    let mut gw = gateway("[autopilot]\nvariation_deg = -1.5\n");
    feed(&mut gw, &[RMC_NONE, "APHDM,200.0,M", ROT], 0.0);
    assert!((heading_deg(&gw, 0.0).unwrap() - 198.5).abs() < 1e-9);
}

/// No variation anywhere: HDM is not believed (counted by reason), and HSC
/// made from a true heading carries the true pair only.
#[test]
fn without_a_variation_hdm_is_refused_and_hsc_has_no_magnetic_pair() {
    let mut gw = gateway("");
    feed(&mut gw, &[RMC_NONE, "APHDM,200.0,M", "APHDM,201.0,M", ROT], 0.0);
    let own = gw.snapshot(0.0).own;
    assert!(own.heading.fresh().is_none() && own.variation.fresh().is_none());
    assert_eq!(gw.stats().ignored.get("magnetic heading without a variation"), Some(&2));
    assert!(hsc(&mut gw, 0.0).is_none(), "no heading: no plan, no order");
    feed(&mut gw, &["HEHDT,201.0,T"], 0.5);
    let l = hsc(&mut gw, 0.5).unwrap();
    assert!(l.starts_with("$IIHSC,201.0,T,,*"), "{l}");
}
