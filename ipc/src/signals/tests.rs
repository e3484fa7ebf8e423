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
