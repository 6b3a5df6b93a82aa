//! Bytes in and out: serial ports, UDP, TCP, standard input and output,
//! the recording and the reading of logs. No parsing beyond splitting a
//! datagram off as a line; no state, no sentences.
//!
//! An input is a future that runs until it is dropped: it opens its device
//! or socket, sends [`InputEvent`]s to the daemon and reopens with the
//! [`reconnect`] backoff when the device goes away or falls silent. An
//! output is a future that takes lines from its [`sink::Mailbox`] and
//! writes them. The daemon spawns both and ends them by dropping them.

pub mod gpsd;
pub mod reconnect;
pub mod record;
pub mod serial;
pub mod sink;
pub mod stdio;
pub mod tcp;
pub mod tcp_server;
pub mod udp;

use crate::config::{InputConfig, InputKind, OutputConfig, OutputKind};
use std::sync::Arc;
use tokio::sync::mpsc;

/// What an input tells the daemon. `input` is its index in the config.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputEvent {
    /// The device or socket is open.
    Up { input: usize },
    /// Bytes arrived, as read (a datagram ends with a line terminator).
    Bytes { input: usize, bytes: Vec<u8> },
    /// A datagram arrived from `from` (ends with a line terminator); the
    /// gateway takes it only if the input's allow-list does.
    /// `kernel_drops`: the socket's count of datagrams the kernel dropped
    /// for want of buffer (`SO_RXQ_OVFL`), where the platform gives it.
    Datagram { input: usize, from: std::net::SocketAddr, bytes: Vec<u8>, kernel_drops: Option<u32> },
    /// The device or socket is gone or could not be opened; it is retried.
    Down { input: usize, why: String },
    /// The input ended for good (end of standard input).
    Ended { input: usize },
}

/// Sends an event; `false` once the daemon has stopped listening, which
/// ends the input.
pub(crate) async fn send(tx: &mpsc::Sender<InputEvent>, ev: InputEvent) -> bool {
    tx.send(ev).await.is_ok()
}

/// Runs input `index` until the returned future is dropped or the daemon
/// stops listening.
pub async fn run_input(index: usize, cfg: InputConfig, tx: mpsc::Sender<InputEvent>) {
    let silence = std::time::Duration::from_secs_f64(cfg.silence_s);
    match cfg.kind {
        InputKind::Serial { path, baud } => serial::run_input(index, &path, baud, silence, &tx).await,
        InputKind::Udp { bind, interface, .. } => udp::run_input(index, bind, interface, &tx).await,
        InputKind::Tcp { connect } => tcp::run_input(index, &connect, tcp::Peer::Nmea, silence, &tx).await,
        InputKind::Stdin => stdio::run_input(index, &tx).await,
        InputKind::Gpsd { connect } => tcp::run_input(index, &connect, tcp::Peer::Gpsd, silence, &tx).await,
        InputKind::TcpServer { listen, allow } => tcp_server::run_input(index, listen, &allow, &tx).await,
    }
}

/// Runs an output until the returned future is dropped: takes lines from
/// `mailbox` and writes them, reopening what goes away.
pub async fn run_output(cfg: OutputConfig, mailbox: Arc<sink::Mailbox>) {
    match cfg.kind {
        OutputKind::Serial { path, baud } => serial::run_output(&cfg.name, &path, baud, &mailbox).await,
        OutputKind::Udp { to, broadcast } => udp::run_output(&cfg.name, to, broadcast, &mailbox).await,
        OutputKind::Tcp { listen, max_clients } => {
            tcp::run_output(&cfg.name, listen, max_clients, &mailbox).await
        }
        OutputKind::TcpClient { connect } => tcp::run_client_output(&cfg.name, &connect, &mailbox).await,
        OutputKind::Stdout => stdio::run_output(&mailbox).await,
    }
}

/// Reads a log file as lines (without terminators), for replay.
pub fn read_log(path: &std::path::Path) -> std::io::Result<Vec<Vec<u8>>> {
    let bytes = std::fs::read(path)?;
    Ok(bytes
        .split(|&b| b == b'\n')
        .map(|l| l.strip_suffix(b"\r").unwrap_or(l).to_vec())
        .filter(|l| !l.is_empty())
        .collect())
}

/// Logs a write error at warn the first time and at debug after, so a port
/// that stays broken does not fill the journal.
#[derive(Debug, Default)]
pub(crate) struct QuietErrors {
    seen: u64,
}

impl QuietErrors {
    pub(crate) fn report(&mut self, output: &str, what: &str, e: &dyn std::fmt::Display) {
        self.seen += 1;
        if self.seen == 1 {
            tracing::warn!(output, "{what}: {e} (further errors at debug)");
        } else {
            tracing::debug!(output, count = self.seen, "{what}: {e}");
        }
    }
    pub(crate) fn clear(&mut self) {
        self.seen = 0;
    }
}
