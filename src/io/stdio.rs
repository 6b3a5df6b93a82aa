//! Standard input and output. Standard input ends for good at end of file
//! (no reopening); standard output takes lines like any other output.

use super::sink::Mailbox;
use super::{InputEvent, send};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

pub(super) async fn run_input(index: usize, tx: &tokio::sync::mpsc::Sender<InputEvent>) {
    let mut stdin = tokio::io::stdin();
    let mut buf = vec![0u8; 8192];
    if !send(tx, InputEvent::Up { input: index }).await {
        return;
    }
    loop {
        match stdin.read(&mut buf).await {
            Ok(0) => break,
            Ok(n) => {
                if !send(tx, InputEvent::Bytes { input: index, bytes: buf[..n].to_vec() }).await {
                    return;
                }
            }
            Err(e) => {
                let _ = send(tx, InputEvent::Down { input: index, why: format!("stdin: {e}") }).await;
                break;
            }
        }
    }
    let _ = send(tx, InputEvent::Ended { input: index }).await;
}

pub(super) async fn run_output(mailbox: &Mailbox) {
    let mut out = tokio::io::stdout();
    loop {
        let (_, line) = mailbox.take().await;
        // A closed stdout (a pipe whose reader left) loses the lines, no more.
        if out.write_all(line.as_bytes()).await.is_ok() {
            let _ = out.flush().await;
        }
    }
}
