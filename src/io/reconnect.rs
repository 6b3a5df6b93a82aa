//! The reconnect policy shared by every device and connection that can go
//! away: serial ports, TCP connections, sockets that failed to bind.
//!
//! **Backoff:** the first retry comes 0.5 s after a failure, each further
//! one waits twice as long, up to 30 s between attempts; a connection that
//! delivered data starts again at 0.5 s. So an unplugged USB adapter is
//! found again within half a minute of its return, and a dead host is not
//! hammered (OpenCPN#2824 is what reconnecting every few seconds without
//! a limit did to a ship's server). Pure: the caller sleeps.

use std::time::Duration;

/// The first delay after a failure.
pub const FIRST: Duration = Duration::from_millis(500);
/// The longest delay between attempts.
pub const LONGEST: Duration = Duration::from_secs(30);

/// Delays between attempts to (re)open something.
#[derive(Debug, Clone)]
pub struct Backoff {
    next: Duration,
}

impl Default for Backoff {
    fn default() -> Self {
        Backoff { next: FIRST }
    }
}

impl Backoff {
    /// The delay before the next attempt; each call doubles the one after.
    pub fn next_delay(&mut self) -> Duration {
        let d = self.next;
        self.next = (self.next * 2).min(LONGEST);
        d
    }
    /// After a connection that worked: the next failure retries quickly.
    pub fn reset(&mut self) {
        self.next = FIRST;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_up_to_the_cap_and_resets() {
        let mut b = Backoff::default();
        let ms: Vec<u128> = (0..9).map(|_| b.next_delay().as_millis()).collect();
        assert_eq!(ms, [500, 1000, 2000, 4000, 8000, 16000, 30000, 30000, 30000]);
        b.reset();
        assert_eq!(b.next_delay(), FIRST);
    }
}
