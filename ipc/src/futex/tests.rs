use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use super::*;

#[test]
fn a_word_that_changed_returns_at_once() {
    let word = AtomicU32::new(5);
    let started = Instant::now();
    let woken = wait(&word, 4, Some(Duration::from_secs(5)));
    assert_eq!(woken, Woken::Rung);
    assert!(started.elapsed() < Duration::from_secs(1));
}

#[test]
fn an_unrung_word_times_out() {
    let word = AtomicU32::new(0);
    let started = Instant::now();
    let woken = wait(&word, 0, Some(Duration::from_millis(20)));
    assert_eq!(woken, Woken::TimedOut);
    assert!(started.elapsed() >= Duration::from_millis(20));
    assert_eq!(wait(&word, 0, Some(Duration::ZERO)), Woken::TimedOut);
}

#[test]
fn many_sleepers_wake_on_one_call() {
    let word = AtomicU32::new(0);
    std::thread::scope(|scope| {
        let sleepers: Vec<_> = (0..4)
            .map(|_| {
                scope.spawn(|| {
                    loop {
                        if word.load(Ordering::Acquire) == 1 {
                            return;
                        }
                        wait(&word, 0, Some(Duration::from_secs(10)));
                    }
                })
            })
            .collect();
        std::thread::sleep(Duration::from_millis(50));
        word.store(1, Ordering::Release);
        wake(&word);
        for sleeper in sleepers {
            sleeper.join().unwrap();
        }
    });
}
