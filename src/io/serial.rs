//! Serial ports in and out (tokio-serial), opened exclusively so that no
//! second process (ModemManager, gpsd, a second pontus) reads the port too.
//!
//! An input port is reopened when a read fails or returns end of file (the
//! device went away: a USB adapter unplugged, a pty closed) and when it has
//! been silent for its `silence_s` (a stale descriptor after a USB reset,
//! SignalK/signalk-server#1566), with the [`super::reconnect`] backoff.

use super::reconnect::Backoff;
use super::sink::Mailbox;
use super::{InputEvent, QuietErrors, send};
use std::path::Path;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_serial::{SerialPortBuilderExt, SerialStream};

fn open(path: &Path, baud: u32) -> Result<SerialStream, String> {
    let p = path.to_string_lossy();
    tokio_serial::new(p, baud)
        .exclusive(true)
        .open_native_async()
        .map_err(|e| format!("{}: {e}", path.display()))
}

pub(super) async fn run_input(
    index: usize,
    path: &Path,
    baud: u32,
    silence: Duration,
    tx: &tokio::sync::mpsc::Sender<InputEvent>,
) {
    let mut backoff = Backoff::default();
    let mut buf = vec![0u8; 4096];
    loop {
        let why = match open(path, baud) {
            Err(e) => e,
            Ok(mut port) => {
                if !send(tx, InputEvent::Up { input: index }).await {
                    return;
                }
                loop {
                    match tokio::time::timeout(silence, port.read(&mut buf)).await {
                        Err(_) => {
                            break format!("{}: silent for {:.1} s", path.display(), silence.as_secs_f64());
                        }
                        Ok(Ok(0)) => break format!("{}: device closed", path.display()),
                        Ok(Ok(n)) => {
                            backoff.reset();
                            if !send(tx, InputEvent::Bytes { input: index, bytes: buf[..n].to_vec() }).await {
                                return;
                            }
                        }
                        Ok(Err(e)) => break format!("{}: {e}", path.display()),
                    }
                }
            }
        };
        if !send(tx, InputEvent::Down { input: index, why }).await {
            return;
        }
        tokio::time::sleep(backoff.next_delay()).await;
    }
}

/// Seconds a line of `bytes` takes on the wire at `baud` (8N1: 10 bits a
/// byte). Writes are paced by it, so the kernel's buffer stays empty and
/// the newest line of each kind, waiting in the mailbox, is the one sent.
fn wire_time(bytes: usize, baud: u32) -> Duration {
    Duration::from_secs_f64(bytes as f64 * 10.0 / baud.max(1) as f64)
}

pub(super) async fn run_output(name: &str, path: &Path, baud: u32, mailbox: &Mailbox) {
    let mut backoff = Backoff::default();
    let mut errors = QuietErrors::default();
    loop {
        match open(path, baud) {
            Err(e) => errors.report(name, "cannot open", &e),
            Ok(mut port) => {
                backoff.reset();
                errors.clear();
                loop {
                    let (_, line) = mailbox.take().await;
                    if let Err(e) = port.write_all(line.as_bytes()).await {
                        errors.report(name, "write failed", &e);
                        break;
                    }
                    tokio::time::sleep(wire_time(line.len(), baud)).await;
                }
            }
        }
        tokio::time::sleep(backoff.next_delay()).await;
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn wire_time_at_4800_baud() {
        // An 80-byte sentence takes 1/6 s at 4800 baud.
        assert!((super::wire_time(80, 4800).as_secs_f64() - 80.0 / 480.0).abs() < 1e-9);
    }
}
