//! The counters the daemon logs while running (`[log] counters_every_s`,
//! once a minute by default): with a short interval, each report counts
//! what was fed before it (lines received, sentences, rejects by reason,
//! values not believed by reason, drops, late cycles), cumulatively.

use pontus::config::Config;
use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The daemon's log, kept in memory.
#[derive(Clone, Default)]
struct Log(Arc<Mutex<Vec<u8>>>);

impl Write for Log {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Log {
    /// The counters' lines so far, from "received" on.
    fn reports(&self) -> Vec<String> {
        let text = String::from_utf8_lossy(&self.0.lock().unwrap()).into_owned();
        text.lines().filter_map(|l| l.split_once("counters: ").map(|(_, r)| r.to_string())).collect()
    }
}

fn line(body: &str) -> String {
    format!("${body}*{:02X}\r\n", pontus::nmea::checksum(body.as_bytes()))
}

/// One burst: own ship (4 sentences), two lines with a wrong checksum, a
/// sentence pontus does not decode, and a rate of turn no ship has.
fn burst() -> Vec<String> {
    vec![
        line("GPGGA,120000.00,5430.0000,N,01840.0000,E,1,08,0.9,10.0,M,30.0,M,,"),
        line("HEHDT,0.0,T"),
        line("TIROT,0.0,A"),
        line("VWVHW,,T,,M,10.0,N,,K"),
        "$HEHDT,1.0,T*00\r\n".into(),
        "$TIROT,1.0,A*00\r\n".into(),
        line("GPGSV,1,1,00"),
        line("TIROT,99999.0,A"),
    ]
}

/// Waits (up to 10 s) until the log holds `n` reports.
async fn reports(log: &Log, n: usize) -> Vec<String> {
    let end = Instant::now() + Duration::from_secs(10);
    loop {
        let r = log.reports();
        if r.len() >= n || Instant::now() > end {
            return r;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[test]
fn the_counters_report_what_was_fed_each_interval() {
    let port = std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let toml = format!(
        "cycle_s = 0.2\nplanner_budget_s = 0.15\n[log]\ncounters_every_s = 1.0\n\
         [[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"127.0.0.1:{port}\"\nallow = [\"127.0.0.1\"]\n"
    );
    let config = Config::from_toml(&toml).unwrap();
    let log = Log::default();
    let writer = log.clone();
    let subscriber = tracing_subscriber::fmt()
        .with_writer(move || writer.clone())
        .with_ansi(false)
        .with_max_level(tracing::Level::INFO)
        .finish();
    let _guard = tracing::subscriber::set_default(subscriber);
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let daemon = tokio::spawn(pontus::daemon::run(
            config,
            Box::new(pontus::plan::HoldCourse),
            false,
            async move {
                let _ = stopped.await;
            },
        ));
        let sender = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
        // The input binds within its first moments; a report comes each second.
        tokio::time::sleep(Duration::from_millis(200)).await;
        for l in burst() {
            sender.send_to(l.as_bytes(), ("127.0.0.1", port)).await.unwrap();
        }
        let first = reports(&log, 1).await;
        for l in burst() {
            sender.send_to(l.as_bytes(), ("127.0.0.1", port)).await.unwrap();
        }
        let all = reports(&log, 2).await;
        let _ = stop.send(());
        let stats = daemon.await.unwrap().unwrap();
        assert!(!first.is_empty() && all.len() >= 2, "{all:?}");
        // Per burst: 8 lines, 6 framed and decoded or not, 5 sentences; 2
        // checksum rejects, 1 unknown sentence; 1 implausible rate.
        for (k, r) in all[..2].iter().enumerate() {
            let n = k as u64 + 1;
            for part in [
                format!("received {} lines ({} sentences)", 8 * n, 5 * n),
                format!("checksum {}", 2 * n),
                format!("unknown sentence {n}"),
                format!("implausible rate of turn: {n}"),
                "dropped 0 by the kernel, 0 by the recording".to_string(),
            ] {
                assert!(r.contains(&part), "report {}: no {part:?} in {r}", k + 1);
            }
            let late: u64 = r
                .split_once(" late")
                .and_then(|(a, _)| a.rsplit(' ').next())
                .and_then(|x| x.parse().ok())
                .expect("a late-cycle count");
            assert_eq!(late, 0, "{r}");
        }
        // The reports are the counters the daemon ends with.
        assert_eq!((stats.lines, stats.sentences, stats.rejects.total()), (16, 10, 6), "{stats:?}");
        eprintln!("{all:#?}");
    });
}
