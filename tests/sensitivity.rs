//! `pontus sensitivity` end to end: a few noisy runs with and without a
//! margin, the report's table and the histogram file.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pontus");

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/scenarios").join(name).display().to_string()
}

/// The table's rows: margin, runs, closest least, p5, p50, p95, inside %,
/// worst shortfall, mean path loss, its cost.
fn rows(report: &str) -> Vec<Vec<f64>> {
    report
        .lines()
        .skip_while(|l| !l.starts_with("margin_m"))
        .skip(1)
        .map(|l| l.split_whitespace().map(|x| x.trim_end_matches('%').parse().expect("a number")).collect())
        .collect()
}

#[test]
fn a_margin_is_compared_with_none_and_drawn() {
    let svg = std::env::temp_dir().join(format!("pontus-sensitivity-{}.svg", std::process::id()));
    let run = |seed: &str| {
        let out = Command::new(BIN)
            .args(["sensitivity", &scenario("lisowski2024-j2.toml"), "--runs", "6", "--seed", seed])
            .args(["--margin-m", "300", "--svg"])
            .arg(&svg)
            .output()
            .expect("runs pontus");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).expect("UTF-8")
    };
    let report = run("7");
    println!("{report}");
    let r = rows(&report);
    assert_eq!(r.len(), 2, "{report}");
    let (none, margin) = (&r[0], &r[1]);
    assert_eq!((none[0], margin[0]), (0.0, 300.0));
    assert!(none[1] == 6.0 && margin[1] == 6.0);
    // Percentiles in order; the margin keeps the true targets farther
    // off at its median and costs path loss.
    // (The least is printed to 0.1 m, the percentiles to 1 m.)
    for x in [none, margin] {
        assert!(x[2] <= x[3] + 0.5 && x[3] <= x[4] && x[4] <= x[5], "{x:?}");
    }
    assert!(margin[4] > none[4], "median {} with the margin, {} without", margin[4], none[4]);
    assert!(margin[8] > none[8], "path loss {} with the margin, {} without", margin[8], none[8]);
    let picture = std::fs::read_to_string(&svg).expect("the SVG is written");
    let _ = std::fs::remove_file(&svg);
    assert!(picture.starts_with("<svg") && picture.contains("margin 300 m (6 runs)"));
    // Seeded: the same seed, the same report; another seed, another.
    assert_eq!(run("7"), report);
    assert_ne!(run("8"), report);
    let _ = std::fs::remove_file(&svg);
}

#[test]
fn bad_arguments_are_named() {
    let out = Command::new(BIN)
        .args(["sensitivity", &scenario("lisowski2024-j2.toml"), "--runs", "2", "--margin-m=-5"])
        .output()
        .expect("runs pontus");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--margin-m"));
    let out = Command::new(BIN)
        .args(["sensitivity", &scenario("lisowski2024-j2.toml"), "--runs", "0"])
        .output()
        .expect("runs");
    assert!(!out.status.success());
}

/// The robust arm plans each picture with every target's own margin
/// (`plan::robust`, as the daemon gives a steady radar track): fewer runs
/// come inside a true target's Dreq than with no margin, and it costs path
/// loss.
#[test]
fn the_robust_margin_keeps_more_runs_outside_dreq_than_none() {
    let out = Command::new(BIN)
        .args(["sensitivity", &scenario("lisowski2024-j2.toml"), "--runs", "12", "--seed", "1", "--robust"])
        .output()
        .expect("runs pontus");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = String::from_utf8(out.stdout).expect("UTF-8");
    println!("{report}");
    let arms: Vec<(String, Vec<f64>)> = report
        .lines()
        .skip_while(|l| !l.starts_with("margin_m"))
        .skip(1)
        .map(|l| {
            let mut f = l.split_whitespace();
            let label = f.next().expect("a label").to_string();
            (label, f.map(|x| x.trim_end_matches('%').parse().expect("a number")).collect())
        })
        .collect();
    assert_eq!(arms.len(), 2, "{report}");
    let ((l0, none), (l1, robust)) = (&arms[0], &arms[1]);
    assert_eq!((l0.as_str(), l1.as_str()), ("0", "robust"));
    // Columns after the label: runs, least, p5, p50, p95, inside %, worst
    // shortfall, mean path loss, its cost.
    assert!(none[5] > 0.0, "without a margin some runs come inside Dreq: {report}");
    assert!(robust[5] < none[5], "inside Dreq: {} % robust, {} % none", robust[5], none[5]);
    assert!(robust[6] < none[6], "worst shortfall {} robust, {} none", robust[6], none[6]);
    assert!(robust[7] > none[7], "path loss {} robust, {} none", robust[7], none[7]);
}
