//! Times the planner on the paper's scenarios (a quick look; the numbers
//! of record come from `cargo bench --bench plan`).
use pontus::plan::{Planner, Problem, pmp::Pmp};
fn main() {
    let only = std::env::args().nth(1);
    for name in ["j2", "j18", "j34"].into_iter().filter(|n| only.as_deref().is_none_or(|o| o == *n)) {
        let s = pontus::scenario::Scenario::load(std::path::Path::new(&format!(
            "fixtures/scenarios/lisowski2024-{name}.toml"
        )))
        .unwrap();
        let p = Problem::from_scenario(&s);
        let n = 20;
        let t = std::time::Instant::now();
        let mut last = None;
        for _ in 0..n {
            last = Some(Pmp::default().plan(&p));
        }
        let plan = last.unwrap();
        println!(
            "{name}: {:.2} ms  feasible {} loss {:.1} solves {} iters {}",
            t.elapsed().as_secs_f64() * 1e3 / n as f64,
            plan.feasible,
            plan.path_loss,
            plan.diagnostics["solves"],
            plan.diagnostics["iterations"]
        );
    }
}
