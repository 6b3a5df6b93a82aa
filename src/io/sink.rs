//! Sampled outputs: a [`Mailbox`] per output (and per TCP client) holds
//! only the newest line of each kind.
//!
//! The daemon puts every sentence of a cycle into every output's mailbox
//! under a key naming its kind (`HTC`, `ALR:101`, `TXT:1`). A newer line
//! replaces an older one of the same key in place, so it keeps the older
//! one's turn: each kind waits at most one round, a 4800-baud port never
//! builds latency, and a port nobody reads never holds up the cycle (the
//! put never waits). Knows nothing of sentences beyond the key.

use std::collections::{HashMap, VecDeque};
use std::sync::Mutex;
use tokio::sync::Notify;

/// The lines waiting for one writer.
#[derive(Debug, Default)]
pub struct Mailbox {
    pending: Mutex<Pending>,
    notify: Notify,
}

#[derive(Debug, Default)]
struct Pending {
    /// Keys in the order their lines are to go out.
    order: VecDeque<String>,
    lines: HashMap<String, String>,
    /// Lines replaced before they went out.
    replaced: u64,
}

impl Mailbox {
    pub fn new() -> Self {
        Mailbox::default()
    }

    /// Puts `line` under `key`, replacing a waiting line of that key.
    pub fn put(&self, key: &str, line: &str) {
        {
            // A std mutex: held for a few instructions, never across an await.
            let mut p = self.pending.lock().unwrap_or_else(|e| e.into_inner());
            match p.lines.get_mut(key) {
                Some(old) => {
                    old.clear();
                    old.push_str(line);
                    p.replaced += 1;
                }
                None => {
                    p.order.push_back(key.to_string());
                    p.lines.insert(key.to_string(), line.to_string());
                }
            }
        }
        self.notify.notify_one();
    }

    /// The oldest waiting line, if any.
    pub fn try_take(&self) -> Option<(String, String)> {
        let mut p = self.pending.lock().unwrap_or_else(|e| e.into_inner());
        let key = p.order.pop_front()?;
        let line = p.lines.remove(&key)?;
        Some((key, line))
    }

    /// Waits for the oldest waiting line.
    pub async fn take(&self) -> (String, String) {
        loop {
            if let Some(x) = self.try_take() {
                return x;
            }
            self.notify.notified().await;
        }
    }

    /// Lines waiting now.
    pub fn waiting(&self) -> usize {
        self.pending.lock().unwrap_or_else(|e| e.into_inner()).order.len()
    }

    /// Lines replaced by newer ones before they went out.
    pub fn replaced(&self) -> u64 {
        self.pending.lock().unwrap_or_else(|e| e.into_inner()).replaced
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newest_of_a_kind_keeps_its_turn() {
        let m = Mailbox::new();
        m.put("HTC", "a");
        m.put("ALR:101", "b");
        m.put("HTC", "c");
        m.put("TXT:1", "d");
        assert_eq!(m.waiting(), 3);
        assert_eq!(m.replaced(), 1);
        let got: Vec<_> = std::iter::from_fn(|| m.try_take()).collect();
        assert_eq!(
            got,
            [("HTC".into(), "c".into()), ("ALR:101".into(), "b".into()), ("TXT:1".into(), "d".into())]
        );
        assert!(m.try_take().is_none());
    }

    #[tokio::test]
    async fn take_waits_for_a_put() {
        let m = std::sync::Arc::new(Mailbox::new());
        let m2 = m.clone();
        let waiter = tokio::spawn(async move { m2.take().await });
        tokio::task::yield_now().await;
        m.put("ROR", "x");
        assert_eq!(waiter.await.unwrap(), ("ROR".into(), "x".into()));
    }
}
