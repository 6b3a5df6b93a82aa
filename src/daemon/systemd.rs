//! The service manager's notifications (sd_notify): READY once the inputs
//! are open, WATCHDOG from the cycle loop, STATUS for `systemctl status`,
//! STOPPING at shutdown. Without `NOTIFY_SOCKET` (not under systemd, in
//! tests) every call does nothing.

use sd_notify::NotifyState;
use std::time::Duration;

fn notify(states: &[NotifyState]) {
    if let Err(e) = sd_notify::notify(states) {
        tracing::debug!("sd_notify: {e}");
    }
}

pub fn ready(status: &str) {
    notify(&[NotifyState::Ready, NotifyState::Status(status)]);
}

pub fn watchdog() {
    notify(&[NotifyState::Watchdog]);
}

pub fn status(status: &str) {
    notify(&[NotifyState::Status(status)]);
}

pub fn stopping() {
    notify(&[NotifyState::Stopping]);
}

/// How often to send WATCHDOG: half the period systemd expects, or None
/// when it expects none.
pub fn watchdog_period() -> Option<Duration> {
    sd_notify::watchdog_enabled().map(|d| (d / 2).max(Duration::from_millis(10)))
}
