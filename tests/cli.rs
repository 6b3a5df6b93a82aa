//! The `pontus` binary's gateway commands as a user runs them:
//! check-config on the shipped file and on broken ones, demo and replay.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pontus");

fn pontus(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(BIN).args(args).env_remove("RUST_LOG").output().expect("runs pontus");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_shipped_config_passes_check_config() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/config/pontus.toml");
    let (ok, out, err) = pontus(&["check-config", file]);
    assert!(ok, "{err}");
    assert!(out.contains(": ok (1 inputs, 1 outputs, planner hold, cycle 1 s)"), "{out}");
}

#[test]
fn check_config_names_the_bad_key() {
    let dir = std::env::temp_dir().join(format!("pontus-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (text, key) in [
        ("[freshness]\nheading_s = 2.0\nrate = 2.0\n", "rate"),
        ("[freshness]\nheading_s = -2.0\n", "freshness.heading_s"),
        ("[[output]]\nname = \"x\"\nkind = \"udp\"\nto = \"nowhere\"\n", "output[0].to"),
    ] {
        let f = dir.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let (ok, _, err) = pontus(&["check-config", f.to_str().unwrap()]);
        assert!(!ok && err.contains(key) && err.contains("bad.toml"), "{text:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_config_accepts_the_dp_planner_and_a_domain() {
    let dir = std::env::temp_dir().join(format!("pontus-cli-dp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("dp.toml");
    for (text, said) in [
        ("planner = \"dp\"\n", "planner dp, cycle 1 s"),
        ("planner = \"pmp\"\n[pmp]\nmax_legs = 5\n", "planner pmp (up to 5 legs), cycle 1 s"),
        (
            "planner = \"dp\"\n[domain]\nkind = \"ellipse\"\nalong_nm = 1.5\nacross_nm = 0.8\n",
            "planner dp, ellipse domain, cycle 1 s",
        ),
    ] {
        // An input: a configuration without one is refused (tests/cli_bounds.rs).
        std::fs::write(&f, format!("{text}[[input]]\nname = \"a\"\nkind = \"stdin\"\n")).unwrap();
        let (ok, out, err) = pontus(&["check-config", f.to_str().unwrap()]);
        assert!(ok && out.contains(said), "{text:?}: {out}{err}");
    }
    std::fs::write(&f, "planner = \"dp\"\n[domain]\nkind = \"ellipse\"\nalong_nm = 1.5\n").unwrap();
    let (ok, _, err) = pontus(&["check-config", f.to_str().unwrap()]);
    assert!(!ok && err.contains("domain.across_nm") && err.contains("line 2"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The demo's command line (the run itself: `tests/closed_loop.rs`, through
/// the entry point this calls).
#[test]
fn demo_takes_speed_svg_and_scenario_and_refuses_a_bad_speed() {
    let (ok, out, err) = pontus(&["demo", "--help"]);
    assert!(ok, "{err}");
    for flag in ["--speed", "--svg", "--scenario", "--duration"] {
        assert!(out.contains(flag), "{out}");
    }
    let (ok, _, err) = pontus(&["demo", "--speed", "0"]);
    assert!(!ok && err.contains("--speed must be a number in [0.01, 1000], found 0"), "{err}");
    let (ok, _, err) = pontus(&["demo", "--scenario", "/nonexistent/j2.toml"]);
    assert!(!ok && err.contains("/nonexistent/j2.toml"), "{err}");
}

#[test]
fn replay_takes_a_log_path() {
    let log = concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/logs/lisowski2024-j18.nmea");
    let (ok, out, err) = pontus(&["replay", log, "--fast"]);
    assert!(ok, "{err}");
    assert!(out.contains(",118,A,V,TGT 18"), "{}", &out[..out.len().min(2000)]);
    let (ok, _, err) = pontus(&["replay", "/nonexistent.nmea", "--fast"]);
    assert!(!ok && err.contains("/nonexistent.nmea"), "{err}");
    let (ok, _, err) = pontus(&["replay", log, "--speed", "0"]);
    assert!(!ok && err.contains("--speed"), "{err}");
}

/// Every subcommand of `pontus --help`, as the man page and completions
/// must list them.
const SUBCOMMANDS: [&str; 10] =
    ["plan", "compare", "sensitivity", "sim", "run", "check-config", "replay", "demo", "completions", "man"];

/// Every argument of every subcommand has help text: in the short help
/// (`-h`) clap prints an argument without one as its name alone.
#[test]
fn every_argument_has_help_text() {
    let (ok, top, err) = pontus(&["--help"]);
    assert!(ok, "{err}");
    for sub in SUBCOMMANDS {
        assert!(
            top.lines().any(|l| l.trim_start().starts_with(sub) && l.trim().len() > sub.len()),
            "{sub}: {top}"
        );
        let (ok, out, err) = pontus(&[sub, "-h"]);
        assert!(ok, "{sub}: {err}");
        let mut section = "";
        for line in out.lines() {
            if line.ends_with(':') && !line.starts_with(' ') {
                section = line;
                continue;
            }
            if (section == "Arguments:" || section == "Options:") && line.starts_with("  ") {
                let text = line.trim();
                // "  -h, --help  Print help", "  <SCENARIO>  The scenario file ...":
                // the name, two spaces or more, the help.
                let has_help = text.split_once("  ").is_some_and(|(_, h)| !h.trim().is_empty());
                let continued = line.starts_with("          ");
                assert!(has_help || continued, "`pontus {sub}`: no help text: {line:?}\n{out}");
            }
        }
    }
}

/// Fixed choices are value enums: `--help` lists them and a wrong one is
/// refused by the parser with the list.
#[test]
fn fixed_choices_are_listed_and_checked() {
    let (_, out, _) = pontus(&["plan", "--help"]);
    assert!(
        out.contains("[default: pmp]")
            && out.contains("pmp")
            && out.contains("dp")
            && out.contains("penalty")
            && out.contains("hold"),
        "{out}"
    );
    let (_, out, _) = pontus(&["compare", "--help"]);
    assert!(out.contains("[default: pmp,dp]"), "{out}");
    let (_, out, _) = pontus(&["completions", "--help"]);
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        assert!(out.contains(shell), "{shell}: {out}");
    }
    let (ok, _, err) = pontus(&["plan", "x.toml", "--method", "pnp"]);
    assert!(
        !ok && err.contains("invalid value 'pnp'") && err.contains("possible values: pmp, dp, penalty, hold"),
        "{err}"
    );
    let (ok, _, err) = pontus(&["compare", "x.toml", "--methods", "pmp,bfs"]);
    assert!(!ok && err.contains("invalid value 'bfs'"), "{err}");
}

/// `pontus completions SHELL` writes a script that knows every subcommand;
/// bash parses the bash one.
#[test]
fn completions_know_every_subcommand() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let (ok, out, err) = pontus(&["completions", shell]);
        assert!(ok, "{shell}: {err}");
        for sub in SUBCOMMANDS {
            assert!(out.contains(sub), "{shell} completion lacks {sub}");
        }
        assert!(out.contains("max-legs") && out.contains("allow-orders"), "{shell}");
    }
    let (_, script, _) = pontus(&["completions", "bash"]);
    let dir = std::env::temp_dir().join(format!("pontus-cli-completions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("pontus.bash");
    std::fs::write(&f, &script).unwrap();
    let out = Command::new("bash").arg("-n").arg(&f).output().expect("runs bash");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// `pontus man` writes a roff man page from the same definitions: it
/// renders (man's own formatter, where installed, reads it without a
/// warning) and names every subcommand and the options' help.
#[test]
fn the_man_page_renders_and_names_every_subcommand() {
    let (ok, page, err) = pontus(&["man"]);
    assert!(ok, "{err}");
    assert!(page.starts_with(".ie") || page.contains(".TH pontus 1"), "{page}");
    assert!(
        page.contains(".SH NAME") && page.contains(".SH SYNOPSIS") && page.contains(".SH SUBCOMMANDS"),
        "{page}"
    );
    for sub in SUBCOMMANDS {
        assert!(page.contains(&format!("pontus\\-{}", sub.replace('-', "\\-"))), "the man page lacks {sub}");
    }
    assert!(page.contains("Safe\\-trajectory gateway"), "{page}");
    // groff, where installed, renders it without a warning.
    let Ok(mut child) = Command::new("groff")
        .args(["-man", "-Tutf8", "-ww", "-z"])
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
    else {
        eprintln!("groff is not installed: the man page's roff is not rendered");
        return;
    };
    use std::io::Write;
    child.stdin.take().unwrap().write_all(page.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    let warnings = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && warnings.trim().is_empty(), "groff: {warnings}");
}

/// Every configuration snippet docs/outputs.md points users to passes
/// check-config.
#[test]
fn every_example_config_passes_check_config() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/config/examples");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).expect("config/examples") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let (ok, out, err) = pontus(&["check-config", path.to_str().unwrap()]);
            assert!(ok && out.contains(": ok ("), "{}: {err}", path.display());
            n += 1;
        }
    }
    assert!(n >= 5, "{n} examples");
    // One for each receiver docs/outputs.md tells users how to connect.
    for name in ["pypilot", "nmea2000-gateway", "iec-heading-controller", "opencpn", "signalk"] {
        assert!(
            std::path::Path::new(dir).join(format!("{name}.toml")).is_file(),
            "config/examples/{name}.toml"
        );
    }
}

/// Every TOML snippet in docs/outputs.md is a verbatim part of a file in
/// config/examples, so what users copy is what CI checks.
#[test]
fn every_output_snippet_in_the_docs_is_an_example() {
    let root = env!("CARGO_MANIFEST_DIR");
    let doc = std::fs::read_to_string(format!("{root}/docs/outputs.md")).unwrap();
    let examples: Vec<String> = std::fs::read_dir(format!("{root}/config/examples"))
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    let snippets: Vec<&str> =
        doc.split("```toml\n").skip(1).map(|rest| rest.split("```").next().unwrap_or("")).collect();
    assert!(snippets.len() >= 5, "{} snippets", snippets.len());
    for snippet in snippets {
        assert!(examples.iter().any(|e| e.contains(snippet)), "not in config/examples: {snippet}");
    }
}

/// `plan`'s COLREGs options as the daemon's `[colregs]` has them: Rule 19
/// classes a vessel forward of the beam by Rule 19, Rule 8's least
/// alteration is the plan's, and an alteration out of range is refused
/// naming the option.
#[test]
fn plan_takes_restricted_visibility_and_the_least_alteration() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = std::env::temp_dir().join(format!("pontus-cli-colregs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = |scenario: &str, extra: &[&str]| {
        let (json, csv) = (dir.join("plan.json"), dir.join("plan.csv"));
        let path = format!("{root}/fixtures/scenarios/imazu/{scenario}.toml");
        let mut args =
            vec!["plan", path.as_str(), "--json", json.to_str().unwrap(), "--csv", csv.to_str().unwrap()];
        args.extend(extra);
        let (ok, _, err) = pontus(&args);
        assert!(ok, "{args:?}: {err}");
        let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        (j, std::fs::read_to_string(&csv).unwrap())
    };
    // Imazu 4: a crossing from port, own ship stand-on in clear weather.
    let (clear, _) = plan("imazu-04", &["--colregs"]);
    assert_eq!(clear["colregs"]["1"]["rule"], "R17", "{}", clear["colregs"]);
    let (fog, _) = plan("imazu-04", &["--restricted-visibility"]);
    assert_eq!(fog["colregs"]["1"]["rule"], "R19", "{}", fog["colregs"]);
    // Imazu 2: give way; the largest alteration is at least the least asked.
    let largest = |csv: &str| {
        let headings: Vec<f64> =
            csv.lines().skip(1).filter_map(|l| l.split(',').nth(3)?.parse::<f64>().ok()).collect();
        let first = headings.first().copied().unwrap_or(f64::NAN);
        headings.iter().map(|h| ((h - first + 180.0).rem_euclid(360.0) - 180.0).abs()).fold(0.0, f64::max)
    };
    for least in [30.0, 60.0] {
        let (j, csv) = plan("imazu-02", &["--min-alteration-deg", &format!("{least}")]);
        assert_eq!(j["colregs"]["1"]["complies"], true, "{}", j["colregs"]);
        assert!(largest(&csv) >= least - 0.5, "asked {least}, altered {:.1} deg", largest(&csv));
    }
    let (ok, _, err) = pontus(&[
        "plan",
        &format!("{root}/fixtures/scenarios/imazu/imazu-02.toml"),
        "--min-alteration-deg",
        "200",
    ]);
    assert!(!ok && err.contains("--min-alteration-deg") && err.contains("5-90"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
