//! The two `futex` calls a lockstep across processes needs, on a word of shared memory:
//! sleep while the word holds a value ([`wait`]) and wake every sleeper on it ([`wake`]).
//! Not `FUTEX_PRIVATE_FLAG`: the word is shared between processes.
//!
//! Only loads, stores and system calls: safe between `fork` and `exec`.

use std::sync::atomic::AtomicU32;
use std::time::Duration;

/// How a [`wait`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Woken {
    /// A wake came, or the word no longer held `expected` when the call began.
    Rung,
    /// The timeout passed first.
    TimedOut,
    /// A signal interrupted the sleep.
    Interrupted,
    /// The call failed otherwise (e.g. a sandbox that forbids `futex`): the errno.
    Failed(i32),
}

/// Sleeps while `word` holds `expected`, until a [`wake`], a signal or `timeout` (none: no
/// timeout). Returns at once when the word holds another value: load the word before
/// looking for what its wake announces, and a wake that comes in between is never missed.
pub fn wait(word: &AtomicU32, expected: u32, timeout: Option<Duration>) -> Woken {
    let deadline = match timeout {
        None => None,
        Some(timeout) => match deadline_after(timeout) {
            Some(deadline) => Some(deadline),
            None => return Woken::TimedOut,
        },
    };
    let deadline_ptr = deadline
        .as_ref()
        .map_or(std::ptr::null(), |d| d as *const libc::timespec);
    // SAFETY: `word` is a live, aligned u32 (in memory shared with other processes);
    // FUTEX_WAIT_BITSET (for its absolute deadline; every bit, as FUTEX_WAIT) only reads
    // it and sleeps on its address until the CLOCK_MONOTONIC deadline `deadline_ptr`
    // points at (or for ever if null), which lives on this stack frame for the call.
    let result = unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAIT_BITSET,
            expected,
            deadline_ptr,
            std::ptr::null::<u32>(),
            libc::FUTEX_BITSET_MATCH_ANY,
        )
    };
    if result == 0 {
        return Woken::Rung;
    }
    match std::io::Error::last_os_error().raw_os_error() {
        Some(libc::ETIMEDOUT) => Woken::TimedOut,
        Some(libc::EINTR) => Woken::Interrupted,
        // The word had changed already.
        Some(libc::EAGAIN) => Woken::Rung,
        // Not expected of a valid word: a caller that took it for a wake would spin.
        errno => Woken::Failed(errno.unwrap_or(0)),
    }
}

/// Wakes every sleeper on `word`; returns how many woke.
pub fn wake(word: &AtomicU32) -> usize {
    // SAFETY: as in `wait`; FUTEX_WAKE only wakes threads sleeping on the word's address.
    let woken =
        unsafe { libc::syscall(libc::SYS_futex, word.as_ptr(), libc::FUTEX_WAKE, i32::MAX) };
    usize::try_from(woken).unwrap_or(0)
}

/// CLOCK_MONOTONIC now + `timeout`, as FUTEX_WAIT_BITSET's absolute deadline; `None` for
/// a zero timeout. A timeout beyond the clock's range saturates.
fn deadline_after(timeout: Duration) -> Option<libc::timespec> {
    if timeout.is_zero() {
        return None;
    }
    let mut now = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `now` is a valid timespec to write; CLOCK_MONOTONIC always exists.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut now) };
    let nanos = i64::from(timeout.subsec_nanos()) + now.tv_nsec;
    let secs = i64::try_from(timeout.as_secs())
        .unwrap_or(i64::MAX)
        .saturating_add(now.tv_sec)
        .saturating_add(nanos / 1_000_000_000);
    Some(libc::timespec {
        tv_sec: secs,
        tv_nsec: nanos % 1_000_000_000,
    })
}

#[cfg(test)]
mod tests;
