//! TCP in and out. An input is a client of `host:port` (kplex, Signal K and
//! OpenCPN serve NMEA on 10110), reconnected with the backoff when the
//! connection drops or stays silent past its `silence_s`. An output is a
//! server that clients such as OpenCPN connect to; each client gets its
//! own sampled mailbox, so one slow client holds up no one.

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

pub(super) async fn run_input(
    index: usize,
    connect: &str,
    silence: Duration,
    tx: &tokio::sync::mpsc::Sender<InputEvent>,
) {
    let mut backoff = Backoff::default();
    let mut buf = vec![0u8; 16384];
    loop {
        // A host that does not answer must not hold READY (and systemd's
        // start timeout) for the kernel's two minutes.
        let attempt = tokio::time::timeout(CONNECT_TIMEOUT, TcpStream::connect(connect)).await;
        let why = match attempt {
            Err(_) => format!("tcp {connect}: no answer within {} s", CONNECT_TIMEOUT.as_secs()),
            Ok(Err(e)) => format!("tcp {connect}: {e}"),
            Ok(Ok(mut stream)) => {
                if !send(tx, InputEvent::Up { input: index }).await {
                    return;
                }
                loop {
                    match tokio::time::timeout(silence, stream.read(&mut buf)).await {
                        Err(_) => break format!("tcp {connect}: silent for {:.1} s", silence.as_secs_f64()),
                        Ok(Ok(0)) => break format!("tcp {connect}: connection closed"),
                        Ok(Ok(n)) => {
                            backoff.reset();
                            if !send(tx, InputEvent::Bytes { input: index, bytes: buf[..n].to_vec() }).await {
                                return;
                            }
                        }
                        Ok(Err(e)) => break format!("tcp {connect}: {e}"),
                    }
                }
                // The old connection is closed here, before any new attempt.
            }
        };
        if !send(tx, InputEvent::Down { input: index, why }).await {
            return;
        }
        tokio::time::sleep(backoff.next_delay()).await;
    }
}

/// Writes one client's lines until it goes away.
async fn serve_client(mut stream: TcpStream, mailbox: Arc<Mailbox>) -> std::io::Result<()> {
    loop {
        let (_, line) = mailbox.take().await;
        stream.write_all(line.as_bytes()).await?;
    }
}

pub(super) async fn run_output(name: &str, listen: SocketAddr, mailbox: &Mailbox) {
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
