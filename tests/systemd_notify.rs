//! sd_notify without systemd: `NOTIFY_SOCKET` points at a datagram socket
//! the test reads, so READY (once the inputs are open), WATCHDOG (from the
//! cycle loop, at half of WATCHDOG_USEC) and STOPPING are seen as systemd
//! would see them. One test in its own binary: it sets the environment
//! before any thread starts.

use std::os::unix::net::UnixDatagram;
use std::time::Duration;

#[test]
fn ready_watchdog_stopping() {
    let dir = std::env::temp_dir().join(format!("pontus-notify-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let sock_path = dir.join("notify.sock");
    let sock = UnixDatagram::bind(&sock_path).unwrap();
    sock.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    // SAFETY: no other thread exists yet in this test binary.
    unsafe {
        std::env::set_var("NOTIFY_SOCKET", &sock_path);
        std::env::set_var("WATCHDOG_USEC", "200000");
        std::env::set_var("WATCHDOG_PID", std::process::id().to_string());
    }
    let port = std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let cfg = pontus::config::Config::from_toml(&format!(
        "cycle_s = 0.5\n[[input]]\nname = \"lan\"\nkind = \"udp\"\nbind = \"{port}\"\n"
    ))
    .unwrap();
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let daemon = rt.spawn(pontus::daemon::run(cfg, Box::new(pontus::plan::HoldCourse), false, async move {
        let _ = stopped.await;
    }));
    let mut buf = [0u8; 512];
    let mut got: Vec<String> = Vec::new();
    // READY first; then, at 0.1 s, several WATCHDOGs within a 0.5 s cycle.
    while got.iter().filter(|m| m.contains("WATCHDOG=1")).count() < 3 {
        let n = sock.recv(&mut buf).expect("notifications arrive");
        got.push(String::from_utf8_lossy(&buf[..n]).into_owned());
    }
    assert!(got[0].starts_with("READY=1\n"), "{got:?}");
    let _ = stop.send(());
    rt.block_on(daemon).unwrap().unwrap();
    loop {
        let n = sock.recv(&mut buf).expect("STOPPING arrives");
        let m = String::from_utf8_lossy(&buf[..n]).into_owned();
        if m.contains("STOPPING=1") {
            break;
        }
    }
    rt.shutdown_timeout(Duration::from_secs(1));
    let _ = std::fs::remove_dir_all(&dir);
}
