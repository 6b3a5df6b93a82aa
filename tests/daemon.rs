//! The daemon seen from outside: bytes in over a virtual serial port, UDP
//! or TCP; sentences out over UDP and a TCP server, on loopback only. Each
//! test runs `daemon::run` with a short cycle and stops it through its
//! shutdown future. Every sentence received must parse back and fit in 82
//! characters.

use pontus::config::Config;
use pontus::daemon::{self, BoxPlanner};
use pontus::model::RudderArc;
use pontus::nmea::{self, DecodeOptions, FramerOptions, Sentence};
use pontus::plan::{Method, Plan, Planner, Problem, finish};
use serialport::SerialPort;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::sync::{mpsc, oneshot};
use tokio::time::{Instant, timeout};

/// A planner that always turns to starboard: so that a rudder order goes
/// out whenever the daemon lets one.
struct AlwaysTurn;

impl Planner for AlwaysTurn {
    fn method(&self) -> Method {
        Method::Pmp
    }
    fn plan(&mut self, p: &Problem) -> Plan {
        finish(p, Method::Pmp, p.speed, &[RudderArc { duration: 30.0, rudder: 0.2 }], Default::default())
    }
}

fn with_checksum(body: &str) -> String {
    format!("${body}*{:02X}\r\n", nmea::checksum(body.as_bytes()))
}

/// Own ship heading 000 at 10 kn, fresh.
fn own_ship(heading: bool) -> String {
    let mut s = String::new();
    s += &with_checksum("GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,");
    if heading {
        s += &with_checksum("HEHDT,0.0,T");
    }
    s += &with_checksum("TIROT,0.0,A");
    s += &with_checksum("VWVHW,,T,,M,10.0,N,,K");
    s
}

/// Target 7, 3 nm dead ahead on the reciprocal course: a collision in 9 min.
fn collision_target() -> String {
    with_checksum("RATTM,07,3.000,0.0,T,10.00,180.0,T,,,N,,T,,,A")
}

fn check_line(line: &str) -> Sentence {
    assert!(line.len() <= nmea::MAX_SENTENCE_LEN, "longer than 82: {line:?}");
    assert!(line.ends_with("\r\n"), "{line:?}");
    nmea::decode_line(line, &FramerOptions::default(), &DecodeOptions::default())
        .unwrap_or_else(|e| panic!("sent a sentence that does not parse back: {line:?}: {e}"))
}

/// A UDP socket the daemon sends to; its datagrams arrive as lines.
async fn udp_listener() -> (SocketAddr, mpsc::UnboundedReceiver<String>) {
    let sock = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let addr = sock.local_addr().unwrap();
    let (tx, rx) = mpsc::unbounded_channel();
    tokio::spawn(async move {
        let mut buf = vec![0u8; 2048];
        while let Ok(n) = sock.recv(&mut buf).await {
            let line = String::from_utf8_lossy(&buf[..n]).into_owned();
            check_line(&line);
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (addr, rx)
}

/// A free loopback port (bound and released; the daemon binds it next).
fn free_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn config(extra: &str) -> Config {
    let text = format!("cycle_s = 0.2\nplanner_budget_s = 0.15\n{extra}");
    Config::from_toml(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

struct Running {
    stop: Option<oneshot::Sender<()>>,
    task: tokio::task::JoinHandle<Result<daemon::gateway::Stats, daemon::DaemonError>>,
}

impl Running {
    fn start(cfg: Config, planner: BoxPlanner, steering: bool) -> Running {
        // RUST_LOG=debug shows the daemon's log in a failing test's output.
        if std::env::var_os("RUST_LOG").is_some() {
            let _ = tracing_subscriber::fmt().with_test_writer().try_init();
        }
        let (stop, stopped) = oneshot::channel::<()>();
        let task = tokio::spawn(daemon::run(cfg, planner, steering, async move {
            let _ = stopped.await;
        }));
        Running { stop: Some(stop), task }
    }
    async fn stop(mut self) -> daemon::gateway::Stats {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        timeout(Duration::from_secs(5), self.task).await.expect("daemon stops on shutdown").unwrap().unwrap()
    }
}

/// Receives lines until `pred` holds for one, within `limit`; returns every
/// line received up to and including it.
async fn until(
    rx: &mut mpsc::UnboundedReceiver<String>,
    limit: Duration,
    pred: impl Fn(&str) -> bool,
) -> Vec<String> {
    let end = Instant::now() + limit;
    let mut got = Vec::new();
    loop {
        match tokio::time::timeout_at(end, rx.recv()).await {
            Ok(Some(l)) => {
                let hit = pred(&l);
                got.push(l);
                if hit {
                    return got;
                }
            }
            _ => panic!("no matching line within {limit:?}; got {} lines, last: {:?}", got.len(), got.last()),
        }
    }
}

/// Lines received within `d`.
async fn during(rx: &mut mpsc::UnboundedReceiver<String>, d: Duration) -> Vec<String> {
    let end = Instant::now() + d;
    let mut got = Vec::new();
    while let Ok(Some(l)) = tokio::time::timeout_at(end, rx.recv()).await {
        got.push(l);
    }
    got
}

fn is_cycle_end(l: &str) -> bool {
    l.contains("TXT,")
}

/// An order: an HTC or ROR that is one (`is_order`: not withdrawn), or an
/// HSC that carries a heading to steer.
fn is_rudder(l: &str) -> bool {
    match nmea::decode_line(l, &FramerOptions::default(), &DecodeOptions::default()) {
        Ok(Sentence::Htc(h)) => h.is_order(),
        Ok(Sentence::Ror(r)) => r.is_order(),
        Ok(Sentence::Hsc(h)) => h.heading_true.is_some() || h.heading_magnetic.is_some(),
        _ => false,
    }
}

/// A pseudo-terminal pair whose slave is reached through `link`; the test
/// writes to the master.
fn pty_at(link: &Path) -> tokio_serial::SerialStream {
    let (master, slave) = serialport::TTYPort::pair().unwrap();
    let path = slave.name().unwrap();
    // The daemon opens the slave by path, exclusively (TIOCEXCL and flock):
    // the test's own slave handle, locked too, must be closed first. The
    // slave can be opened again as long as the master lives.
    drop(slave);
    let _ = std::fs::remove_file(link);
    std::os::unix::fs::symlink(&path, link).unwrap();
    tokio_serial::SerialStream::try_from(master).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pontus-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Feeds `text` to the master every 100 ms until told to stop; returns
/// the master at the end.
fn feeder(
    mut master: tokio_serial::SerialStream,
    mut text: tokio::sync::watch::Receiver<String>,
) -> (oneshot::Sender<()>, tokio::task::JoinHandle<tokio_serial::SerialStream>) {
    let (stop, mut stopped) = oneshot::channel::<()>();
    let task = tokio::spawn(async move {
        let mut every = tokio::time::interval(Duration::from_millis(100));
        loop {
            tokio::select! {
                _ = &mut stopped => return master,
                _ = every.tick() => {
                    let t = text.borrow_and_update().clone();
                    if master.write_all(t.as_bytes()).await.is_err() {
                        return master;
                    }
                }
            }
        }
    });
    (stop, task)
}

/// Sends `datagrams` to the daemon's UDP input on `port` every 100 ms until
/// aborted.
fn udp_feeder(port: u16, datagrams: Vec<String>) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        let sender = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
        let mut every = tokio::time::interval(Duration::from_millis(100));
        loop {
            every.tick().await;
            for d in &datagrams {
                let _ = sender.send_to(d.as_bytes(), ("127.0.0.1", port)).await;
            }
        }
    })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serial_pty_collision_alarm_stale_own_ship_and_reconnect() {
    let dir = temp_dir("pty");
    let link = dir.join("gps");
    let master = pty_at(&link);
    let (out_addr, mut rx) = udp_listener().await;
    let cfg = config(&format!(
        "[[input]]\nname = \"nav\"\nkind = \"serial\"\npath = \"{}\"\nbaud = 38400\nsilence_s = 1.0\n\
         [[output]]\nname = \"test\"\nkind = \"udp\"\nto = \"{out_addr}\"\n",
        link.display()
    ));
    let daemon = Running::start(cfg, Box::new(AlwaysTurn), true);

    // Own ship fresh, then a target on a collision course: its ALR (107)
    // before the third cycle ends after the TTM is written (one cycle may
    // already be on its way out when the TTM arrives).
    let (text, text_rx) = tokio::sync::watch::channel(own_ship(true));
    let (stop_feed, feed) = feeder(master, text_rx);
    until(&mut rx, Duration::from_secs(10), |l| l.contains("HTC,")).await;
    during(&mut rx, Duration::from_millis(50)).await;
    text.send(own_ship(true) + &collision_target()).unwrap();
    let got = until(&mut rx, Duration::from_secs(5), |l| l.contains(",107,A,")).await;
    let cycles = got.iter().filter(|l| is_cycle_end(l)).count();
    assert!(cycles <= 2, "ALR 107 came after {cycles} cycle ends: {got:?}");
    assert!(got.last().is_some_and(|l| l.contains(",107,A,V,TGT 7 CPA 0.00NM")), "{got:?}");
    assert!(got.iter().any(|l| is_rudder(l)), "no order while own ship is fresh: {got:?}");

    // Heading stops: once the daemon says so, no rudder order in the
    // cycles that follow.
    text.send(own_ship(false) + &collision_target()).unwrap();
    let got = until(&mut rx, Duration::from_secs(5), |l| l.contains(",011,A,V,OWN SHIP HEADING STALE")).await;
    assert!(got.len() > 1);
    let after = during(&mut rx, Duration::from_millis(1500)).await;
    let cycles = after.iter().filter(|l| is_cycle_end(l)).count();
    assert!(cycles >= 4, "only {cycles} cycles in 1.5 s");
    assert!(!after.iter().any(|l| is_rudder(l)), "rudder order while heading is stale: {after:?}");
    assert!(after.iter().any(|l| l.contains("NO ADVICE: OWN SHIP HEADING STALE")), "{after:?}");

    // The device goes away: the input-lost alarm (020 + index 0).
    let _ = stop_feed.send(());
    let master = feed.await.unwrap();
    drop(master);
    until(&mut rx, Duration::from_secs(5), |l| l.contains(",020,A,V,INPUT nav LOST")).await;

    // It comes back at the same path: reopened, the alarm clears and
    // rudder orders resume with fresh data.
    let master = pty_at(&link);
    let (text, text_rx) = tokio::sync::watch::channel(own_ship(true));
    let (stop_feed, feed) = feeder(master, text_rx);
    until(&mut rx, Duration::from_secs(20), |l| l.contains(",020,V,")).await;
    until(&mut rx, Duration::from_secs(5), |l| l.contains("HTC,")).await;
    drop(text);
    let _ = stop_feed.send(());
    let _ = feed.await;

    let stats = daemon.stop().await;
    assert!(stats.cycles > 10 && stats.plans > 5, "{stats:?}");
    assert_eq!(stats.encode_errors, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn udp_input_and_tcp_output_client() {
    let port = free_port();
    let tcp_port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let cfg = config(&format!(
        "[[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"{port}\"\nallow = [\"127.0.0.1\"]\n\
         [[output]]\nname = \"opencpn\"\nkind = \"tcp\"\nlisten = \"127.0.0.1:{tcp_port}\"\n"
    ));
    let daemon = Running::start(cfg, Box::new(pontus::plan::HoldCourse), false);

    // A TCP client, as OpenCPN connects; retried until the server listens.
    let mut client = None;
    for _ in 0..50 {
        if let Ok(c) = tokio::net::TcpStream::connect(("127.0.0.1", tcp_port)).await {
            client = Some(c);
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let mut client = client.expect("tcp output listening");
    // One datagram with several sentences, one without a final CRLF.
    let feed = udp_feeder(port, vec![own_ship(true) + &collision_target(), "$HEHDT,0.0,T*2F".into()]);
    let mut buf = Vec::new();
    let mut chunk = [0u8; 4096];
    let end = Instant::now() + Duration::from_secs(10);
    let found = loop {
        let n = tokio::time::timeout_at(end, client.read(&mut chunk)).await.expect("lines over tcp").unwrap();
        assert!(n > 0, "tcp output closed");
        buf.extend_from_slice(&chunk[..n]);
        let text = String::from_utf8_lossy(&buf).into_owned();
        if text.contains(",107,A,V,TGT 7") && text.contains("HOLD 000") {
            break text;
        }
    };
    for line in found.split_inclusive("\r\n").filter(|l| l.ends_with("\r\n")) {
        let s = check_line(line);
        // The monitor never orders the rudder.
        assert!(!matches!(s, Sentence::Htc(_) | Sentence::Ror(_) | Sentence::Hsc(_)), "{line}");
    }
    feed.abort();
    let stats = daemon.stop().await;
    // Five sentences in one datagram, one more without its CRLF.
    assert!(stats.sentences >= 6, "{stats:?}");
    assert_eq!(stats.rejects.total(), 0, "{stats:?}");
}

/// `planner = "dp"` as the daemon runs it: on the planning thread within
/// its budget, the plan it returns put in force like any other. Own ship
/// on a collision course with target 7: its alarm, and the DP plan's turn
/// ordered: with `steer = "rudder"` its rudder (HTC mode R), by heading
/// (the default) the heading of its leg (HTC mode H, well off 000).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dp_planner_steers_the_daemon() {
    for steer in ["rudder", "heading"] {
        let port = free_port();
        let (out_addr, mut rx) = udp_listener().await;
        // A longer cycle and budget than the other tests': the DP solves in
        // a few milliseconds, but the machine is shared.
        let text = format!(
            "cycle_s = 0.5\nplanner_budget_s = 0.4\nplanner = \"dp\"\nsteer = \"{steer}\"\n\
             [[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"{port}\"\n\
             [[output]]\nname = \"test\"\nkind = \"udp\"\nto = \"{out_addr}\"\n"
        );
        let cfg = Config::from_toml(&text).unwrap();
        let (planner, steering) = daemon::planner_for(&cfg).unwrap();
        assert!(steering);
        let daemon = Running::start(cfg, planner, steering);
        let feed = udp_feeder(port, vec![own_ship(true) + &collision_target()]);
        let ordered = |l: &str| match check_line(l) {
            Sentence::Htc(h) if steer == "rudder" => {
                h.control.steering_mode == Some(nmea::SteeringMode::RudderControl)
            }
            Sentence::Htc(h) => {
                h.control.steering_mode == Some(nmea::SteeringMode::HeadingControl)
                    && h.control.heading_to_steer.is_some_and(|d| (10.0..350.0).contains(&d.0))
            }
            _ => false,
        };
        let got = until(&mut rx, Duration::from_secs(10), ordered).await;
        let got = [got, until(&mut rx, Duration::from_secs(5), |l| l.starts_with("$PPNT")).await].concat();
        feed.abort();
        let stats = daemon.stop().await;
        assert!(got.iter().any(|l| l.contains(",107,A,V,TGT 7")), "{steer}: {got:?}");
        let ppnt = got.iter().rev().find_map(|l| match check_line(l) {
            Sentence::Ppnt(p) => Some(p),
            _ => None,
        });
        assert!(
            ppnt.as_ref()
                .is_some_and(|p| p.method == pontus::plan::Method::Dp && p.alteration.0.abs() > 10.0),
            "{steer}: {ppnt:?}"
        );
        assert!(got.iter().any(|l| l.contains("TXT,") && l.contains("ALTER ")), "{steer}: {got:?}");
        assert!(stats.plans >= 1 && stats.refused_plans == 0, "{steer}: {stats:?}");
    }
}

/// A planner whose first answer is quick and every later one takes longer
/// than the budget: the cycle must not wait for it.
struct SlowAfterFirst {
    calls: u32,
}

impl Planner for SlowAfterFirst {
    fn method(&self) -> Method {
        Method::Hold
    }
    fn plan(&mut self, p: &Problem) -> Plan {
        self.calls += 1;
        if self.calls > 1 {
            // Computing, as far as the daemon can tell: 0.3 s against a 0.15 s budget.
            std::thread::sleep(Duration::from_millis(300));
        }
        finish(p, Method::Hold, p.speed, &[], Default::default())
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_planner_overruns_nothing_lost_and_recording_replays() {
    let dir = temp_dir("record");
    let rec = dir.join("rec.nmea");
    let port = free_port();
    let (out_addr, mut rx) = udp_listener().await;
    let cfg = config(&format!(
        "[[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"{port}\"\n\
         [[output]]\nname = \"test\"\nkind = \"udp\"\nto = \"{out_addr}\"\n\
         [record]\nenabled = true\npath = \"{}\"\n",
        rec.display()
    ));
    let daemon = Running::start(cfg.clone(), Box::new(SlowAfterFirst { calls: 0 }), false);
    let sender = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let mut out = Vec::new();
    // Two seconds of input, ten datagrams a second, while the planner overruns.
    for _ in 0..20 {
        let text = own_ship(true) + &collision_target() + "garbage line\r\n";
        sender.send_to(text.as_bytes(), ("127.0.0.1", port)).await.unwrap();
        out.extend(during(&mut rx, Duration::from_millis(100)).await);
    }
    let stats = daemon.stop().await;
    // Cycles kept their pace (0.2 s) although each solve took 0.3 s, and a
    // plan was in force throughout: every cycle after the first sent its $PPNT.
    let cycles = out.iter().filter(|l| is_cycle_end(l)).count();
    assert!(cycles >= 8, "{cycles} cycles in 2 s");
    assert!(stats.overruns >= 3, "{stats:?}");
    // Each late plan still went into force for the cycles after its own.
    assert!(stats.plans > stats.overruns, "{stats:?}");
    let first_ppnt = out.iter().position(|l| l.starts_with("$PPNT")).expect("a plan in force");
    let txt_after = out[first_ppnt..].iter().filter(|l| is_cycle_end(l)).count();
    let ppnt_after = out[first_ppnt..].iter().filter(|l| l.starts_with("$PPNT")).count();
    assert!(ppnt_after + 1 >= txt_after, "{ppnt_after} plans for {txt_after} cycles");
    assert!(out.iter().any(|l| l.contains(",107,A,")), "{out:?}");
    // Every framed sentence received is in the recording, with the input's
    // name: up to 20 datagrams of 5 sentences (the garbage is a reject, not
    // a frame; the first may come before the socket is bound).
    let lines = pontus::io::read_log(&rec).unwrap();
    assert!(stats.frames >= 80 && stats.frames <= 100 && stats.frames % 5 == 0, "{stats:?}");
    assert_eq!(lines.len() as u64, stats.frames, "{stats:?}");
    assert!(lines.iter().all(|l| l.starts_with(b"\\s:lan,c:")));
    // And it replays: the same alarm, plus the replay's own.
    let mut planner = pontus::plan::HoldCourse;
    let summary =
        daemon::replay::replay(&cfg, lines, &mut planner, false, daemon::replay::Pace::Fast, false, |o| {
            check_line(&o.line);
        })
        .await;
    assert_eq!(summary.time_source, daemon::replay::TimeSource::TagBlock);
    assert_eq!(summary.sources, ["lan"]);
    assert!(summary.alarms.contains(&107) && summary.alarms.contains(&1), "{:?}", summary.alarms);
    assert_eq!(summary.stats.rejects.total(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// An anytime planner that would search for ever: it answers when the
/// deadline the daemon hands it passes (or after 2 s, so a daemon that
/// hands none fails the test rather than hanging it).
struct SearchesUntilTheDeadline {
    calls: u32,
}

impl Planner for SearchesUntilTheDeadline {
    fn method(&self) -> Method {
        Method::Pmp
    }
    fn plan(&mut self, p: &Problem) -> Plan {
        self.plan_within(p, pontus::plan::Deadline::NONE)
    }
    fn plan_within(&mut self, p: &Problem, deadline: pontus::plan::Deadline<'_>) -> Plan {
        self.calls += 1;
        let give_up = std::time::Instant::now() + Duration::from_secs(2);
        while !deadline.passed() && std::time::Instant::now() < give_up {
            std::thread::sleep(Duration::from_millis(2));
        }
        finish(p, Method::Pmp, p.speed, &[RudderArc { duration: 30.0, rudder: 0.2 }], Default::default())
    }
}

/// The daemon hands the planner its budget as the deadline: a planner that
/// searches until then answers within the budget every cycle, and no plan
/// is discarded as late.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_anytime_planner_answers_by_the_budget_and_no_plan_is_late() {
    let port = free_port();
    let (out_addr, mut rx) = udp_listener().await;
    let cfg = config(&format!(
        "[[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"{port}\"\n\
         [[output]]\nname = \"test\"\nkind = \"udp\"\nto = \"{out_addr}\"\n"
    ));
    let daemon = Running::start(cfg, Box::new(SearchesUntilTheDeadline { calls: 0 }), true);
    let sender = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    for _ in 0..20 {
        let text = own_ship(true) + &collision_target();
        sender.send_to(text.as_bytes(), ("127.0.0.1", port)).await.unwrap();
        during(&mut rx, Duration::from_millis(100)).await;
    }
    let stats = daemon.stop().await;
    assert!(stats.plans >= 5, "{stats:?}");
    assert_eq!(stats.overruns, 0, "{stats:?}");
}
