//! How a process notices that it is to stop ([`termination_requested`]) and sleeps on an
//! event without missing that ([`timed_wait`], [`IDLE_CHECK_INTERVAL`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use iceoryx2_bb_posix::signal::SignalHandler;

use super::{EventListener, ListenerWaitError};

/// How often a process that sleeps on an event without getting one checks for
/// `shutdown` (a listener sleeps on one service only). Only an idle process wakes this
/// often: frames and commands wake it long before.
pub const IDLE_CHECK_INTERVAL: Duration = Duration::from_millis(100);

/// Sleeps on `listener` until an event comes or `timeout` passes; returns how many
/// notifications came (0: timeout). Use it instead of `Listener::timed_wait` with a
/// computed timeout: iceoryx2 0.10 hands the timeout to the socket in whole microseconds,
/// and a timeout below 1 µs becomes "no timeout", a wait that never ends. This rounds it
/// up to 1 µs.
pub fn timed_wait(listener: &EventListener, timeout: Duration) -> Result<u64, ListenerWaitError> {
    listener.timed_wait(|_| {}, timeout.max(MIN_WAIT))
}

/// The shortest timeout iceoryx2's listener honours.
const MIN_WAIT: Duration = Duration::from_micros(1);

static TERMINATION: AtomicBool = AtomicBool::new(false);

/// Whether this process got SIGINT or SIGTERM. iceoryx2's signal handler records the
/// signal and forgets it once asked; this remembers it, so every loop and every blocked
/// publisher of the process sees it.
pub fn termination_requested() -> bool {
    if TERMINATION.load(Ordering::Relaxed) {
        return true;
    }
    if SignalHandler::termination_requested() {
        TERMINATION.store(true, Ordering::Relaxed);
        return true;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::services::{RunId, Services, create_node, remove_run_resources};

    #[test]
    fn timed_wait_with_a_sub_microsecond_timeout_returns() {
        // Regression: iceoryx2 0.10 turns a timeout below 1 µs into "wait forever".
        let run = RunId::generate();
        let (done, finished) = std::sync::mpsc::channel();
        let waiter_run = run.clone();
        let waiter = std::thread::spawn(move || {
            let node = create_node(&waiter_run, "world").unwrap();
            let services = Services::open(&node, &waiter_run, 1).unwrap();
            let listener = services.command_ready_listener().unwrap();
            let woken = timed_wait(&listener, Duration::from_nanos(300)).unwrap();
            done.send(woken).unwrap();
        });
        assert_eq!(finished.recv_timeout(Duration::from_secs(5)), Ok(0));
        waiter.join().unwrap();
        remove_run_resources(&run).unwrap();
    }
}
