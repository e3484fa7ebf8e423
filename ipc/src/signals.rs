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
mod tests {
    use std::sync::mpsc;

    use nix::sys::pthread::{pthread_kill, pthread_self};
    use nix::sys::signal::{SaFlags, SigAction, SigHandler, SigSet, Signal, sigaction};

    use super::*;
    use crate::{RunId, Services, create_node, remove_run_resources};

    /// Calls `f` with a fresh run and the world's `command-ready` listener on it, then
    /// removes the run's resources.
    fn with_listener<R>(f: impl FnOnce(&RunId, &EventListener) -> R) -> R {
        let run = RunId::generate();
        let result = {
            let node = create_node(&run, "world").unwrap();
            let services = Services::open(&node, &run, 1).unwrap();
            f(&run, &services.command_ready_listener().unwrap())
        };
        remove_run_resources(&run).unwrap();
        result
    }

    #[test]
    fn timed_wait_with_a_sub_microsecond_timeout_returns() {
        // Regression: iceoryx2 0.10 turns a timeout below 1 µs into "wait forever".
        let (done, finished) = mpsc::channel();
        let waiter = std::thread::spawn(move || {
            with_listener(|_, listener| {
                let woken = timed_wait(listener, Duration::from_nanos(300)).unwrap();
                done.send(woken).unwrap();
            })
        });
        assert_eq!(finished.recv_timeout(Duration::from_secs(5)), Ok(0));
        waiter.join().unwrap();
    }

    #[test]
    fn timed_wait_without_an_event_sleeps_its_timeout_and_little_more() {
        // Regression: iceoryx2's timed wait counts its timeout in kernel timer ticks, so
        // 500 µs slept 4–8 ms and the realtime world woke whole periods late. The median
        // of many waits keeps a loaded machine from failing this.
        const TIMEOUT: Duration = Duration::from_micros(500);
        let mut slept: Vec<Duration> = with_listener(|_, listener| {
            (0..21)
                .map(|_| {
                    let start = Instant::now();
                    assert_eq!(timed_wait(listener, TIMEOUT).unwrap(), 0);
                    start.elapsed()
                })
                .collect()
        });
        slept.sort();
        assert!(slept[0] >= TIMEOUT, "returned early: {slept:?}");
        let median = slept[slept.len() / 2];
        assert!(
            median <= Duration::from_micros(1500),
            "median {median:?} of {slept:?}"
        );
    }

    #[test]
    fn timed_wait_wakes_on_an_event_from_another_thread() {
        const TIMEOUT: Duration = Duration::from_secs(10);
        let (woken, waited) = with_listener(|run, listener| {
            let run = run.clone();
            let agent = std::thread::spawn(move || {
                let node = create_node(&run, "agent-0").unwrap();
                let services = Services::open(&node, &run, 1).unwrap();
                let notifier = services.command_ready_notifier(0).unwrap();
                // Late enough that the wait is asleep in its poll by then.
                std::thread::sleep(Duration::from_millis(50));
                notifier.notify().unwrap();
            });
            let start = Instant::now();
            let woken = timed_wait(listener, TIMEOUT).unwrap();
            let waited = start.elapsed();
            agent.join().unwrap();
            (woken, waited)
        });
        assert_eq!(woken, 1);
        assert!(waited < TIMEOUT / 2, "woke after {waited:?}");
    }

    #[test]
    fn wake_on_time_takes_the_timer_slack_away() {
        // Per thread: a fresh one leaves this test's thread as it was.
        std::thread::spawn(|| {
            wake_on_time();
            assert_eq!(nix::sys::prctl::get_timerslack(), Ok(1));
        })
        .join()
        .unwrap();
    }

    #[test]
    fn timed_wait_ends_with_interrupt_signal_on_a_signal() {
        // The processes' loops notice SIGINT and SIGTERM by this error; SIGUSR1 with a
        // handler that does nothing interrupts the wait the same way and stops nothing.
        extern "C" fn ignore(_: nix::libc::c_int) {}
        let action = SigAction::new(
            SigHandler::Handler(ignore),
            SaFlags::empty(),
            SigSet::empty(),
        );
        // SAFETY: the handler does nothing, which is async-signal-safe.
        unsafe { sigaction(Signal::SIGUSR1, &action) }.unwrap();
        let (waiting, thread) = mpsc::channel();
        let (done, finished) = mpsc::channel();
        let waiter = std::thread::spawn(move || {
            with_listener(|_, listener| {
                waiting.send(pthread_self()).unwrap();
                let result = timed_wait(listener, Duration::from_secs(10));
                // No signal after the wait, while the port is being dropped.
                SigSet::from(Signal::SIGUSR1).thread_block().unwrap();
                done.send(result).unwrap();
            })
        });
        let thread = thread.recv().unwrap();
        let start = Instant::now();
        // A signal that comes before the poll interrupts nothing: repeat until one does.
        let result = loop {
            pthread_kill(thread, Signal::SIGUSR1).unwrap();
            match finished.recv_timeout(Duration::from_millis(10)) {
                Ok(result) => break result,
                Err(_) => assert!(start.elapsed() < Duration::from_secs(5), "never woke"),
            }
        };
        assert_eq!(result, Err(ListenerWaitError::InterruptSignal));
        waiter.join().unwrap();
    }
}
