//! How a process waits for the next message: asleep on the event (the default), or
//! polling for it first, which trades a core for the wake-up latency ([`WaitStrategy`]).
//! The strategy only decides when a process looks; what it finds, and so every result,
//! is the same with each.

use std::time::{Duration, Instant};

use super::{Bell, EventListener, ListenerWaitError, timed_wait};

/// What a process sleeps on: an iceoryx2 event's listener, or a bell of the run's
/// rendezvous page.
pub trait Sleeper {
    /// Sleeps until woken or `timeout`; true when woken. `ready()` says whether what the
    /// wake announces is there already (a bell looks before it sleeps; an event's
    /// notification is kept until taken, so a listener need not).
    fn sleep(
        &self,
        timeout: Duration,
        ready: &mut dyn FnMut() -> bool,
    ) -> Result<bool, ListenerWaitError>;

    /// Takes a wake that polling made unnecessary, so that it does not end the next
    /// sleep at once.
    fn take_wake(&self) -> Result<(), ListenerWaitError>;
}

impl Sleeper for EventListener {
    fn sleep(
        &self,
        timeout: Duration,
        _ready: &mut dyn FnMut() -> bool,
    ) -> Result<bool, ListenerWaitError> {
        Ok(timed_wait(self, timeout)? > 0)
    }

    fn take_wake(&self) -> Result<(), ListenerWaitError> {
        self.try_wait(|_| {}).map(drop)
    }
}

impl Sleeper for Bell<'_> {
    fn sleep(
        &self,
        timeout: Duration,
        ready: &mut dyn FnMut() -> bool,
    ) -> Result<bool, ListenerWaitError> {
        Bell::sleep(self, timeout, ready)
    }

    /// A bell keeps no wake: a sleeper loads its counter afresh each time.
    fn take_wake(&self) -> Result<(), ListenerWaitError> {
        Ok(())
    }
}

/// How long `spin` polls before it sleeps when no budget is given.
pub const DEFAULT_SPIN: Duration = Duration::from_micros(50);

/// How the world and the agents wait for frames and commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WaitStrategy {
    /// Sleep on the event until the sender notifies: no CPU while waiting, one kernel
    /// wake-up per message.
    #[default]
    Event,
    /// Poll for up to `budget`, then sleep on the event: a message that comes within the
    /// budget is taken without a wake-up. Costs up to the budget of CPU per wait.
    Spin { budget: Duration },
    /// Poll, yielding the core between polls, and never sleep: the lowest latency when
    /// every process has a core of its own; on a shared machine it takes every core.
    Yield,
}

impl WaitStrategy {
    /// `event`, `spin`, `spin:<duration>` (e.g. `spin:20us`) or `yield`.
    pub fn parse(text: &str) -> Result<WaitStrategy, String> {
        match text.split_once(':') {
            None if text == "event" => Ok(WaitStrategy::Event),
            None if text == "yield" => Ok(WaitStrategy::Yield),
            None if text == "spin" => Ok(WaitStrategy::Spin {
                budget: DEFAULT_SPIN,
            }),
            Some(("spin", budget)) => match humantime::parse_duration(budget) {
                Ok(budget) if budget <= Duration::from_millis(10) => {
                    Ok(WaitStrategy::Spin { budget })
                }
                Ok(_) => Err(format!("spin budget {budget} is above 10ms")),
                Err(e) => Err(format!("spin budget `{budget}`: {e}")),
            },
            _ => Err(format!(
                "`{text}`: expected event, spin, spin:<duration> (e.g. spin:20us) or yield"
            )),
        }
    }

    /// Waits until `ready()` or a wake of `sleeper`, at most `timeout`; returns whether
    /// something came (false: the timeout passed). A signal ends the wait with
    /// [`ListenerWaitError::InterruptSignal`], as in [`timed_wait`].
    pub fn wait(
        self,
        sleeper: &impl Sleeper,
        timeout: Duration,
        mut ready: impl FnMut() -> bool,
    ) -> Result<bool, ListenerWaitError> {
        let started = Instant::now();
        let poll_for = match self {
            WaitStrategy::Event => Duration::ZERO,
            WaitStrategy::Spin { budget } => budget.min(timeout),
            WaitStrategy::Yield => timeout,
        };
        while started.elapsed() < poll_for {
            if ready() {
                // The wake that came with it would end the next wait at once.
                sleeper.take_wake()?;
                return Ok(true);
            }
            match self {
                WaitStrategy::Yield => {
                    std::thread::yield_now();
                    if super::termination_requested() {
                        return Err(ListenerWaitError::InterruptSignal);
                    }
                }
                _ => std::hint::spin_loop(),
            }
        }
        let left = timeout.saturating_sub(started.elapsed());
        if left.is_zero() {
            return Ok(ready());
        }
        sleeper.sleep(left, &mut ready)
    }
}

impl std::fmt::Display for WaitStrategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WaitStrategy::Event => write!(f, "event"),
            WaitStrategy::Spin { budget } => {
                write!(f, "spin:{}", humantime::format_duration(*budget))
            }
            WaitStrategy::Yield => write!(f, "yield"),
        }
    }
}

#[cfg(test)]
mod tests;
