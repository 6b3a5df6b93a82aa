//! pontus's output read by the programs users connect it to: Signal K's
//! own NMEA parser (@signalk/nmea0183-signalk), pynmea2, and a real
//! signalk-server taking pontus's Signal K deltas. They need node, npm and
//! python: `tests/tools/setup.sh --server` installs them under
//! target/interop, and .ci/run runs these tests with `--ignored`.

use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_pontus");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn interop() -> PathBuf {
    let dir = Path::new(ROOT).join("target/interop");
    assert!(
        dir.join("npm/node_modules/@signalk/nmea0183-signalk").is_dir()
            && dir.join("venv/bin/python").exists(),
        "run tests/tools/setup.sh first (installs into {})",
        dir.display()
    );
    dir
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pontus-interop-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `pontus replay --fast --allow-orders` of the shipped j = 2 log with the
/// shipped config, `planner = "pmp"` and the `edits` (text replaced): the
/// lines out.
fn replay_j2(edits: &[(&str, &str)], dir: &Path) -> Vec<String> {
    let config = dir.join("pontus.toml");
    let mut text = std::fs::read_to_string(Path::new(ROOT).join("config/pontus.toml")).unwrap();
    for (from, to) in [("planner = \"hold\"", "planner = \"pmp\"")].iter().chain(edits) {
        assert!(text.contains(from), "the shipped config has no {from:?}");
        text = text.replace(from, to);
    }
    std::fs::write(&config, text).unwrap();
    let log = Path::new(ROOT).join("fixtures/logs/lisowski2024-j2.nmea");
    let out = Command::new(BIN)
        .args(["replay", "--fast", "--allow-orders", "--config"])
        .arg(&config)
        .arg(&log)
        .env_remove("RUST_LOG")
        .output()
        .expect("runs pontus replay");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).lines().map(str::to_string).collect()
}

/// Runs `cmd` with `lines` on stdin: its stdout as JSON.
fn summary(mut cmd: Command, lines: &[String]) -> Value {
    let mut child =
        cmd.stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("runs");
    let mut stdin = child.stdin.take().unwrap();
    let text = lines.join("\n");
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON from the script")
}

fn signalk_parse(lines: &[String]) -> Value {
    let mut cmd = Command::new("node");
    cmd.arg(Path::new(ROOT).join("tests/tools/signalk-parse.js")).arg(interop().join("npm/node_modules"));
    summary(cmd, lines)
}

fn numbers(v: &Value, key: &str) -> Vec<f64> {
    v["paths"][key].as_array().map(|a| a.iter().filter_map(Value::as_f64).collect()).unwrap_or_default()
}

/// The acceptance replay: j = 2 with `planner = "pmp"`. Signal K's
/// parser turns APB into `steering.autopilot.target.headingTrue`, and,
/// once the variation is known, HSC into both heading paths; pynmea2
/// parses every APB; ALR goes out per alarm only on change and every
/// 30 s; no text carries a `^` escape.
#[test]
#[ignore = "needs node and python: tests/tools/setup.sh"]
fn signal_k_and_pynmea2_read_a_replay_of_j2() {
    let dir = scratch("j2");
    let lines = replay_j2(&[], &dir);
    assert!(lines.len() > 1000, "{} lines", lines.len());
    assert!(!lines.iter().any(|l| l.contains('^')), "an escape on the wire");

    let sk = signalk_parse(&lines);
    let apb = numbers(&sk, "APB:steering.autopilot.target.headingTrue");
    let apb_lines = sk["kinds"]["APB"]["lines"].as_u64().unwrap_or(0);
    assert!(apb_lines > 100 && apb.len() as u64 == apb_lines, "{}", sk["kinds"]);
    // j = 2: own ship on 000 alters and comes back. (The log's own ship does
    // not answer the orders, so the later replans ask for more.)
    assert!(apb.iter().all(|h| (0.0..std::f64::consts::TAU).contains(h)), "{apb:?}");
    let off = |h: f64| (h + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let most = apb.iter().map(|h| off(*h).abs()).fold(0.0, f64::max);
    assert!(most > 10f64.to_radians() && most < 150f64.to_radians(), "the largest alteration ordered {most}");
    assert!(off(*apb.last().unwrap()).abs() < 1f64.to_radians(), "back on 000 at the end: {apb:?}");
    // Without the variation HSC carries only the true pair: Signal K drops it.
    assert_eq!(sk["kinds"]["HSC"]["deltas"].as_u64(), Some(0), "{}", sk["kinds"]);

    let py = {
        let mut cmd = Command::new(interop().join("venv/bin/python"));
        cmd.arg(Path::new(ROOT).join("tests/tools/pynmea2-parse.py"));
        summary(cmd, &lines)
    };
    // Every steering, text and alarm line, each field as pynmea2 types it
    // (ALR through pynmea2's extension point: pynmea2 has no ALR type).
    assert_eq!(py["declared_here"], serde_json::json!(["ALR"]));
    for kind in ["APB", "RMB", "XTE", "HSC", "TXT", "ALR"] {
        let sent = lines.iter().filter(|l| l.get(3..7) == Some(&format!("{kind},"))).count() as u64;
        let k = &py["kinds"][kind];
        assert!(sent > 0, "no {kind} in the replay");
        assert_eq!((k["parsed"].as_u64(), k["refused"].as_u64()), (Some(sent), Some(0)), "{kind}: {k}");
    }
    assert_eq!(py["kinds"]["APB"]["parsed"].as_u64(), Some(apb_lines));
    for a in py["alr"].as_array().unwrap() {
        assert!(a["condition"] == "A" || a["condition"] == "V", "{a}");
        assert!(a["ack"] == "A" || a["ack"] == "V", "{a}");
        assert!(a["alarm"].as_u64().is_some_and(|n| n < 1000) && a["time"].is_string(), "{a}");
    }
    let first = &py["apb"][0];
    assert_eq!((first["status"].as_str(), first["reference"].as_str()), (Some("A"), Some("T")), "{first}");
    let py_heading: f64 = first["heading"].as_str().unwrap().parse().unwrap();
    assert!((py_heading.to_radians() - apb[0]).abs() < 1e-3, "{py_heading} vs {}", apb[0]);

    // ALR per alarm: on change, then every 30 s of the log's time while
    // active (the replay's cycles are 1 s: one ALR of an alarm in 30 cycles
    // unless it changed in between, and the next 30 or 31 cycles on).
    let mut per_alarm: BTreeMap<String, Vec<(usize, String)>> = BTreeMap::new();
    let mut cycle = 0usize;
    for l in &lines {
        if l.starts_with("$IITXT") {
            cycle += 1;
        }
        if let Some(rest) = l.strip_prefix("$IIALR,") {
            let f: Vec<&str> = rest.split(',').collect();
            per_alarm.entry(f[1].to_string()).or_default().push((cycle, format!("{}{}", f[2], f[3])));
        }
    }
    assert!(!per_alarm.is_empty());
    for (n, sent) in &per_alarm {
        let (last, state) = sent.last().unwrap();
        assert!(
            !state.starts_with('A') || cycle - last <= 31,
            "active alarm {n} silent at the end: {sent:?}"
        );
    }
    for (n, sent) in &per_alarm {
        for w in sent.windows(2) {
            let changed = w[0].1 != w[1].1;
            let gap = w[1].0 - w[0].0;
            assert!(changed || (30..=31).contains(&gap), "alarm {n} repeated after {gap} cycles: {sent:?}");
        }
    }
    let alr = lines.iter().filter(|l| l.starts_with("$IIALR")).count();
    assert!(alr * 10 < cycle, "{alr} ALR over {cycle} cycles");

    // With the variation known, HSC carries both pairs and Signal K takes both.
    let lines = replay_j2(&[("# variation_deg = 4.5", "variation_deg = 4.0")], &dir);
    let lines: Vec<String> = lines.into_iter().filter(|l| l.starts_with("$IIHSC")).collect();
    let sk = signalk_parse(&lines);
    let t = numbers(&sk, "HSC:steering.autopilot.target.headingTrue");
    let m = numbers(&sk, "HSC:steering.autopilot.target.headingMagnetic");
    assert!(!t.is_empty() && t.len() == m.len() && t.len() == lines.len(), "{}", sk["kinds"]);
    for (t, m) in t.iter().zip(&m) {
        let d = (t - m - 4f64.to_radians()).rem_euclid(std::f64::consts::TAU);
        assert!(!(1e-3..=std::f64::consts::TAU - 1e-3).contains(&d), "true {t} magnetic {m}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A free loopback port (UDP or TCP), from the kernel.
fn free_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// Kills the child when dropped (a failed assertion must not leave a
/// server running).
struct Running(std::process::Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// GET `path` from the server on loopback: status and body.
fn http_get(port: u16, path: &str) -> Option<(u16, String)> {
    use std::io::Read;
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).ok()?;
    s.set_read_timeout(Some(std::time::Duration::from_secs(5))).ok()?;
    write!(s, "GET {path} HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n").ok()?;
    let mut text = String::new();
    s.read_to_string(&mut text).ok()?;
    let status = text.split(' ').nth(1)?.parse().ok()?;
    let body = text.split_once("\r\n\r\n").map(|(_, b)| b.to_string())?;
    Some((status, body))
}

fn nmea(body: &str) -> String {
    format!("${body}*{:02X}\r\n", body.bytes().fold(0u8, |a, b| a ^ b))
}

/// pontus's Signal K deltas into a real signalk-server (npm) over UDP, as
/// a `SignalK` data provider: the heading to steer, the target's closest
/// approach in its own context and the CPA alarm's notification read back
/// from the server's REST API.
#[test]
#[ignore = "needs signalk-server: tests/tools/setup.sh --server"]
fn signalk_server_takes_the_deltas() {
    let bin = interop().join("signalk/node_modules/.bin/signalk-server");
    assert!(bin.exists(), "run tests/tools/setup.sh --server");
    let dir = scratch("server");
    let (http, sk_udp, pontus_in) = (free_port(), free_port(), free_port());
    let sk_config = dir.join("signalk");
    std::fs::create_dir_all(&sk_config).unwrap();
    // Only the REST and WebSocket interfaces: no NMEA or Signal K TCP
    // servers, no app store, no mDNS (nothing leaves the loopback).
    let off = ["nmea-tcp", "tcp", "appstore", "plugins", "webapps", "logfiles", "playground", "wasm"];
    let interfaces: serde_json::Map<String, Value> =
        off.iter().map(|k| (k.to_string(), Value::Bool(false))).collect();
    let settings = serde_json::json!({
        "mdns": false,
        "interfaces": interfaces,
        "pipedProviders": [{
            "id": "pontus",
            "enabled": true,
            "pipeElements": [{
                "type": "providers/simple",
                "options": {"logging": false, "type": "SignalK", "subOptions": {"type": "udp", "port": sk_udp}}
            }]
        }]
    });
    std::fs::write(sk_config.join("settings.json"), settings.to_string()).unwrap();
    std::fs::write(sk_config.join("package.json"), "{}").unwrap();
    let server = Running(
        Command::new(&bin)
            .arg("-c")
            .arg(&sk_config)
            .env("PORT", http.to_string())
            .env("SIGNALK_DISABLE_SERVER_UPDATES", "1")
            .env("HOME", &dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("starts signalk-server"),
    );

    let config = dir.join("pontus.toml");
    std::fs::write(
        &config,
        format!(
            "planner = \"pmp\"\n[[input]]\nname = \"sensors\"\nkind = \"udp\"\nbind = \"127.0.0.1:{pontus_in}\"\n\
             [[output]]\nname = \"signalk\"\nkind = \"udp\"\nto = \"127.0.0.1:{sk_udp}\"\nformat = \"signalk\"\n"
        ),
    )
    .unwrap();
    let daemon = Running(
        Command::new(BIN)
            .args(["run", "--config"])
            .arg(&config)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("starts pontus"),
    );

    // Own ship north at 10 kn, target 7 3 nm ahead coming south: a
    // collision course, CPA 0.
    let feed = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let sentences = [
        "GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,",
        "HEHDT,0.0,T",
        "TIROT,0.0,A",
        "VWVHW,,T,,M,10.0,N,,K",
        "RATTM,07,3.000,0.0,T,10.00,180.0,T,,,N,,T,,,A",
    ];
    let target = "/signalk/v1/api/vessels/urn:mrn:signalk:uuid:00000000-0000-4000-8000-000000000007/navigation/closestApproach";
    let heading = "/signalk/v1/api/vessels/self/steering/autopilot/target/headingTrue";
    let alarm = "/signalk/v1/api/vessels/self/notifications/pontus/cpatcpa/107";
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(90);
    let mut got: BTreeMap<&str, Value> = BTreeMap::new();
    while got.len() < 3 && std::time::Instant::now() < deadline {
        for s in sentences {
            let _ = feed.send_to(nmea(s).as_bytes(), ("127.0.0.1", pontus_in));
        }
        std::thread::sleep(std::time::Duration::from_millis(250));
        for p in [heading, target, alarm] {
            if let Some((200, body)) = http_get(http, p)
                && let Ok(v) = serde_json::from_str::<Value>(&body)
                && !v["value"].is_null()
            {
                got.insert(p, v);
            }
        }
    }
    drop(daemon);
    drop(server);
    assert_eq!(got.len(), 3, "read back from signalk-server: {got:?}");
    let h = got[heading]["value"].as_f64().expect("a heading in radians");
    assert!((0.0..std::f64::consts::TAU).contains(&h), "{h}");
    assert_eq!(
        got[heading]["$source"].as_str().map(|s| s.starts_with("pontus")),
        Some(true),
        "{}",
        got[heading]
    );
    let cpa = &got[target]["value"];
    assert!(cpa["distance"].as_f64().is_some_and(|d| d < 100.0), "{cpa}");
    assert!(cpa["timeTo"].as_f64().is_some_and(|t| t > 300.0 && t < 600.0), "{cpa}");
    let n = &got[alarm]["value"];
    assert_eq!(n["state"].as_str(), Some("alarm"), "{n}");
    assert!(n["message"].as_str().is_some_and(|m| m.starts_with("TGT 7 CPA")), "{n}");
    assert!(n["method"].as_array().is_some_and(|m| m.iter().any(|x| x == "sound")), "{n}");
    let _ = std::fs::remove_dir_all(&dir);
}
