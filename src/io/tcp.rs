//! TCP in and out. An input is a client of `host:port` (kplex, Signal K and
//! OpenCPN serve NMEA on 10110), reconnected with the backoff when the
//! connection drops or stays silent past its `silence_s`. An output is a
//! server that clients such as OpenCPN connect to, at most `max_clients`
//! at once (one more is accepted and closed, counted); each client gets its
//! own sampled mailbox, so one slow client holds up no one, and a client
//! whose write does not finish within [`WRITE_TIMEOUT`] is dropped. Or an
//! output is a client of `host:port` (pypilot's 20220, a Signal K
//! server's 10110), reconnected with the backoff.

use super::gpsd;
use super::reconnect::Backoff;
use super::sink::Mailbox;
use super::{InputEvent, QuietErrors, send};
use futures::StreamExt;
use futures::stream::FuturesUnordered;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};

/// How long a connection attempt may take.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);

/// What a TCP input's peer speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Peer {
    /// Raw NMEA (kplex, Signal K, OpenCPN, a multiplexer).
    Nmea,
    /// gpsd: asked to relay raw NMEA, its own JSON reports dropped.
    Gpsd,
}

impl Peer {
    fn label(self) -> &'static str {
        match self {
            Peer::Nmea => "tcp",
            Peer::Gpsd => "gpsd",
        }
    }
}

/// A TCP input: connects to `connect`, reads until the peer closes or
/// stays silent past `silence`, and reconnects with the backoff.
pub(super) async fn run_input(
    index: usize,
    connect: &str,
    peer: Peer,
    silence: Duration,
    tx: &tokio::sync::mpsc::Sender<InputEvent>,
) {
    let label = peer.label();
    let mut backoff = Backoff::default();
    let mut buf = vec![0u8; 16384];
    loop {
        // A host that does not answer must not hold READY (and systemd's
        // start timeout) for the kernel's two minutes.
        let attempt = tokio::time::timeout(CONNECT_TIMEOUT, TcpStream::connect(connect)).await;
        let why = match attempt {
            Err(_) => format!("{label} {connect}: no answer within {} s", CONNECT_TIMEOUT.as_secs()),
            Ok(Err(e)) => format!("{label} {connect}: {e}"),
            Ok(Ok(mut stream)) => {
                match read_connection(&mut stream, index, peer, silence, &mut buf, &mut backoff, tx).await {
                    Some(why) => format!("{label} {connect}: {why}"),
                    None => return,
                }
            } // The old connection is closed here, before any new attempt.
        };
        if !send(tx, InputEvent::Down { input: index, why }).await {
            return;
        }
        tokio::time::sleep(backoff.next_delay()).await;
    }
}

/// Reads one connection to its end: why it ended, or None when the daemon
/// has stopped listening.
async fn read_connection(
    stream: &mut TcpStream,
    index: usize,
    peer: Peer,
    silence: Duration,
    buf: &mut [u8],
    backoff: &mut Backoff,
    tx: &tokio::sync::mpsc::Sender<InputEvent>,
) -> Option<String> {
    if peer == Peer::Gpsd
        && let Err(e) = stream.write_all(gpsd::WATCH_NMEA).await
    {
        return Some(format!("sending WATCH: {e}"));
    }
    if !send(tx, InputEvent::Up { input: index }).await {
        return None;
    }
    let mut filter = gpsd::JsonFilter::default();
    loop {
        let n = match tokio::time::timeout(silence, stream.read(buf)).await {
            Err(_) => return Some(format!("silent for {:.1} s", silence.as_secs_f64())),
            Ok(Ok(0)) => return Some("connection closed".to_string()),
            Ok(Ok(n)) => n,
            Ok(Err(e)) => return Some(e.to_string()),
        };
        backoff.reset();
        let bytes = match peer {
            Peer::Nmea => buf[..n].to_vec(),
            Peer::Gpsd => filter.push(&buf[..n]),
        };
        if !bytes.is_empty() && !send(tx, InputEvent::Bytes { input: index, bytes }).await {
            return None;
        }
    }
}

/// A write that takes longer is a client that does not read: dropped, so
/// its socket buffer does not hold lines minutes old (a cycle's lines are
/// a few hundred bytes; a reading client takes them in microseconds).
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(5);

/// Writes lines from `mailbox` to `stream` until a write fails or stalls,
/// or the peer closes. What the peer sends is read and dropped (pypilot's
/// server relays NMEA to its clients), which is also how a peer gone
/// between two writes is noticed.
async fn write_lines(stream: &mut TcpStream, mailbox: &Mailbox) -> std::io::Result<()> {
    let mut scratch = [0u8; 1024];
    loop {
        let line = tokio::select! {
            (_, line) = mailbox.take() => line,
            r = stream.read(&mut scratch) => match r {
                Ok(0) => return Err(std::io::Error::new(std::io::ErrorKind::UnexpectedEof, "closed by the peer")),
                Ok(_) => continue,
                Err(e) => return Err(e),
            },
        };
        match tokio::time::timeout(WRITE_TIMEOUT, stream.write_all(line.as_bytes())).await {
            Ok(r) => r?,
            Err(_) => {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::TimedOut,
                    format!("write stalled for {} s", WRITE_TIMEOUT.as_secs()),
                ));
            }
        }
    }
}

/// Writes one client's lines until it goes away.
async fn serve_client(mut stream: TcpStream, mailbox: Arc<Mailbox>) -> std::io::Result<()> {
    write_lines(&mut stream, &mailbox).await
}

/// A TCP client output: connects to `connect`, writes the mailbox's lines,
/// reconnects with the backoff when the connection fails. Lines put while
/// it is down wait sampled in the mailbox (the newest of each kind).
pub(super) async fn run_client_output(name: &str, connect: &str, mailbox: &Mailbox) {
    let mut backoff = Backoff::default();
    let mut errors = QuietErrors::default();
    loop {
        match tokio::time::timeout(CONNECT_TIMEOUT, TcpStream::connect(connect)).await {
            Err(_) => errors.report(name, &format!("tcp {connect}"), &"no answer"),
            Ok(Err(e)) => errors.report(name, &format!("tcp {connect}"), &e),
            Ok(Ok(mut stream)) => {
                let _ = stream.set_nodelay(true);
                tracing::info!(output = name, connect, "tcp output connected");
                backoff.reset();
                errors.clear();
                let e = write_lines(&mut stream, mailbox).await;
                tracing::warn!(
                    output = name,
                    connect,
                    "tcp output lost: {}",
                    e.err().map_or_else(String::new, |e| e.to_string())
                );
            }
        }
        tokio::time::sleep(backoff.next_delay()).await;
    }
}

/// Clients turned away by the server outputs' limit, in all.
pub static REFUSED_CLIENTS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

pub(super) async fn run_output(name: &str, listen: SocketAddr, max_clients: usize, mailbox: &Mailbox) {
    let mut backoff = Backoff::default();
    let mut errors = QuietErrors::default();
    loop {
        let listener = match TcpListener::bind(listen).await {
            Ok(l) => l,
            Err(e) => {
                errors.report(name, &format!("cannot listen on {listen}"), &e);
                tokio::time::sleep(backoff.next_delay()).await;
                continue;
            }
        };
        tracing::info!(output = name, %listen, "tcp server listening");
        let mut clients: Vec<(SocketAddr, Arc<Mailbox>)> = Vec::new();
        let mut writers = FuturesUnordered::new();
        loop {
            tokio::select! {
                accepted = listener.accept() => match accepted {
                    Ok((stream, peer)) if clients.len() >= max_clients => {
                        let n = REFUSED_CLIENTS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        tracing::warn!(output = name, %peer, refused = n, "tcp client refused: {max_clients} clients already");
                        drop(stream);
                    }
                    Ok((stream, peer)) => {
                        tracing::info!(output = name, %peer, "tcp client connected");
                        let _ = stream.set_nodelay(true);
                        let mb = Arc::new(Mailbox::new());
                        clients.push((peer, mb.clone()));
                        writers.push(async move { (peer, serve_client(stream, mb).await) });
                    }
                    Err(e) => {
                        // Out of descriptors and the like: wait, keep the clients.
                        errors.report(name, "accept failed", &e);
                        tokio::time::sleep(backoff.next_delay()).await;
                    }
                },
                (key, line) = mailbox.take() => {
                    for (_, mb) in &clients {
                        mb.put(&key, &line);
                    }
                }
                Some((peer, result)) = writers.next(), if !writers.is_empty() => {
                    tracing::info!(output = name, %peer, "tcp client gone: {}",
                        result.err().map_or_else(|| "closed".to_string(), |e| e.to_string()));
                    clients.retain(|(p, _)| *p != peer);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tokio::io::{AsyncBufReadExt, BufReader};

    fn free_port() -> SocketAddr {
        std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap()
    }

    async fn line_of(stream: &mut BufReader<TcpStream>) -> String {
        let mut l = String::new();
        tokio::time::timeout(Duration::from_secs(10), stream.read_line(&mut l)).await.unwrap().unwrap();
        l
    }

    /// The TCP client output reconnects when the peer drops it and sends
    /// what was put meanwhile (the newest of each kind).
    #[tokio::test]
    async fn the_client_output_reconnects() {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let at = listener.local_addr().unwrap().to_string();
        let mb = Arc::new(Mailbox::new());
        let out = tokio::spawn({
            let mb = mb.clone();
            async move { run_client_output("test", &at, &mb).await }
        });
        mb.put("HTC", "$IIHTC,1\r\n");
        let (s, _) = listener.accept().await.unwrap();
        let mut s = BufReader::new(s);
        assert_eq!(line_of(&mut s).await, "$IIHTC,1\r\n");
        drop(s);
        // Down: the next put finds the connection closed, and waits.
        mb.put("APB", "$IIAPB,1\r\n");
        mb.put("APB", "$IIAPB,2\r\n");
        let (s, _) = tokio::time::timeout(Duration::from_secs(20), listener.accept()).await.unwrap().unwrap();
        let mut s = BufReader::new(s);
        mb.put("HTC", "$IIHTC,3\r\n");
        let mut got = vec![line_of(&mut s).await];
        while got.last().is_some_and(|l| !l.starts_with("$IIHTC,3")) {
            got.push(line_of(&mut s).await);
        }
        assert!(got.contains(&"$IIHTC,3\r\n".to_string()), "{got:?}");
        assert!(!got.contains(&"$IIAPB,1\r\n".to_string()), "replaced while down: {got:?}");
        out.abort();
    }

    /// The server takes `max_clients`; one more is closed at once, counted;
    /// a client that never reads holds up neither the others nor the put.
    #[tokio::test]
    async fn the_server_limits_its_clients_and_a_stuck_one_stalls_nothing() {
        let listen = free_port();
        let mb = Arc::new(Mailbox::new());
        let server = tokio::spawn({
            let mb = mb.clone();
            async move { run_output("test", listen, 2, &mb).await }
        });
        let connect = || async {
            for _ in 0..100 {
                if let Ok(s) = TcpStream::connect(listen).await {
                    return s;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            panic!("server not up")
        };
        let stuck = connect().await; // never reads
        let mut reader = BufReader::new(connect().await);
        tokio::time::sleep(Duration::from_millis(200)).await;
        let refused_before = REFUSED_CLIENTS.load(std::sync::atomic::Ordering::Relaxed);
        let mut third = connect().await;
        let mut buf = [0u8; 16];
        let n = tokio::time::timeout(Duration::from_secs(5), third.read(&mut buf)).await.unwrap();
        assert!(matches!(n, Ok(0) | Err(_)), "the third client is closed: {n:?}");
        assert!(REFUSED_CLIENTS.load(std::sync::atomic::Ordering::Relaxed) > refused_before);
        // 2000 cycles of a kilobyte each: the stuck client's socket fills,
        // the put never waits, the reading client keeps up.
        let big = format!("$IITXT,{}\r\n", "x".repeat(1000));
        let started = std::time::Instant::now();
        for i in 0..2000 {
            mb.put("TXT:1", &big);
            mb.put("HTC", &format!("$IIHTC,{i}\r\n"));
            tokio::task::yield_now().await;
        }
        assert!(started.elapsed() < Duration::from_secs(10));
        let mut last = String::new();
        while !last.starts_with("$IIHTC,1999") {
            last = line_of(&mut reader).await;
        }
        drop(stuck);
        server.abort();
    }
}
