//! How a process notices that it is to stop ([`termination_requested`]) and sleeps on an
//! event without missing that ([`timed_wait`], [`IDLE_CHECK_INTERVAL`]), waking on time
//! ([`wake_on_time`]).

use std::os::fd::BorrowedFd;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2_bb_posix::file_descriptor::FileDescriptorBased;
use iceoryx2_bb_posix::signal::SignalHandler;
use nix::errno::Errno;
use nix::poll::{PollFd, PollFlags, ppoll};
use nix::sys::time::TimeSpec;

use super::{EventListener, ListenerWaitError};

/// How often a process that sleeps on an event without getting one checks for
/// `shutdown` (a listener sleeps on one service only). Only an idle process wakes this
/// often: frames and commands wake it long before.
pub const IDLE_CHECK_INTERVAL: Duration = Duration::from_millis(100);

/// Sleeps on `listener` until an event comes or `timeout` passes; returns how many
/// notifications came (0: timeout). A signal ends the wait with
/// [`ListenerWaitError::InterruptSignal`], so a loop sees SIGINT and SIGTERM at once.
///
/// Use it instead of `Listener::timed_wait`, which iceoryx2 0.10 implements with the
/// socket's receive timeout (`SO_RCVTIMEO`): the kernel counts that in whole timer ticks,
/// so at 250 Hz any timeout from 1 µs to 4 ms sleeps 4–8 ms, and a timeout below 1 µs
/// becomes "no timeout", a wait that never ends. The realtime world, which waits for the
/// next frame's due time a fraction of a period away, woke whole periods late. This polls
/// the listener's socket with `ppoll`, whose timeout is a high-resolution timer precise
/// to the thread's timer slack (50 µs by default), then takes the notifications with
/// `try_wait`.
///
/// `try_wait` comes first, before every poll: a notifier sends a datagram only if no
/// notification is pending, and a pending one, whose datagram an earlier drain may have
/// read, is only seen by `try_wait`. A poll that wakes on a datagram whose
/// notification was taken already goes round again until the deadline.
pub fn timed_wait(listener: &EventListener, timeout: Duration) -> Result<u64, ListenerWaitError> {
    let deadline = Instant::now().checked_add(timeout);
    loop {
        let woken = listener.try_wait(|_| {})?;
        if woken > 0 {
            return Ok(woken);
        }
        let left = match deadline {
            Some(deadline) => match deadline.checked_duration_since(Instant::now()) {
                Some(left) if !left.is_zero() => Some(TimeSpec::from_duration(left)),
                _ => return Ok(0),
            },
            None => None,
        };
        // SAFETY: the listener keeps its descriptor open for as long as it lives, which
        // is longer than this borrow; nothing here stores or closes it.
        let socket = unsafe { BorrowedFd::borrow_raw(listener.file_descriptor().native_handle()) };
        match ppoll(&mut [PollFd::new(socket, PollFlags::POLLIN)], left, None) {
            Ok(_) => {}
            Err(Errno::EINTR) => return Err(ListenerWaitError::InterruptSignal),
            Err(_) => return Err(ListenerWaitError::InternalFailure),
        }
    }
}

/// Lets this thread's timed waits end at their timeout: by default the kernel may end
/// them up to the thread's timer slack (50 µs) later, to batch wake-ups. A loop that
/// keeps a wall clock (the realtime world) wants its due times. A kernel that refuses
/// (a sandbox that filters `prctl`) keeps the default, which costs only that precision.
pub fn wake_on_time() {
    // 1 ns: 0 would restore the default.
    let _ = nix::sys::prctl::set_timerslack(1);
}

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
mod tests;
