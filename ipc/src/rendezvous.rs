//! Where the world and the agents of a run meet each tick, in one page of shared memory
//! that every process of the run maps: the lockstep tally of answers and the two bells
//! the processes sleep on.
//!
//! **The tally.** How many agents have sent the command of the tick the world waits on,
//! so that only the agent whose command completes the tick wakes the world. Without it
//! every agent would wake the world, and on two cores the world wakes for most of them,
//! drains one command and sleeps again: about one wake-up per agent per tick on top of the
//! agents' own. An agent that cannot tell (no tally, another tick, the realtime clock)
//! wakes the world, as without it: the tally only ever saves a wake-up that the world
//! would not have acted on. The world awaits no count from a manual agent (`swarm run
//! --manual-agent`) or an `[external]` program, which may be a program in another
//! language that only notifies `command-ready`: the last counted answer and every later
//! one wake the world, so whether such an agent counts or not, it costs at most one early
//! wake-up. The round word holds the tick (its low 32 bits, plus one) in the high half and
//! the answers so far in the low half; zero is "no round open" (the realtime clock, or
//! before frame 0), so a page that another process created and nobody wrote yet reads as
//! that. An agent's compare-and-swap counts only in the round of its own tick, so a
//! command that comes after its tick's deadline is not counted in the next round.
//!
//! **The bells.** Each is a counter that a sender bumps after it published what the
//! bell announces, then wakes the sleepers with one `futex` call ([`crate::futex`]):
//! the `frames` bell after each frame (every agent of the run sleeps on it), the
//! `observed` bell every [`OBSERVER_EVERY`] frames and at the final one (the supervisor,
//! whose buffers hold many frames, drains them in batches), the `answered` bell when an
//! answer completes the round. This is the
//! machine's floor for a lockstep across processes — one broadcast wake per tick and one
//! wake back — where an iceoryx2 event costs a datagram per listener and a poll and a
//! drain on each side. A sleeper loads the counter before it looks for the message, so
//! a ring in between is never missed ([`Bell`]). The world rings `frames` and also
//! notifies `frame-ready` for whatever listens to the event (a program in another
//! language, a test probe); the built-in processes and the Zenoh gateway do not listen to
//! it. The world says which it waits on for answers: the `answered` bell when every agent
//! is a built-in one, `command-ready` otherwise ([`Rendezvous::host`]); a program that
//! only notifies the event without being declared makes it change to the event for the
//! rest of the run ([`Rendezvous::wait_on_event`]).
//!
//! **The pace.** The supervisor's log must get every frame, and iceoryx2 holds a publisher
//! back for a full reader only once that reader has attached to it — on its first
//! `receive`, for a subscriber made before the publisher, as the supervisor's are. So the
//! supervisor says in the page that it paces the world ([`Rendezvous::pace_world`]) and,
//! after each drain, which tick it expects next ([`Rendezvous::logged`]); the world
//! publishes no frame [`LOG_AHEAD`] or more ticks past that ([`Rendezvous::wait_for_log`]).
//!
//! Whoever comes first creates the page (agents, the supervisor and the world start in
//! any order); the world removes its name when it ends, and the run's clean-up removes
//! what a killed world left.

use std::num::NonZeroUsize;
use std::os::fd::OwnedFd;
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use nix::fcntl::OFlag;
use nix::sys::mman::{MapFlags, ProtFlags, mmap, munmap, shm_open, shm_unlink};
use nix::sys::stat::Mode;
use swarm_schemas::wire::FrameHeader;

use super::futex::{self, Woken};
use super::{EventNotifier, ListenerWaitError, RunId, ServiceError};

/// The supervisor is woken by every this many frames (and the final one): it drains
/// what came in between at once. Well below [`crate::qos::FRAME_BUFFER`], the frames a
/// lossless reader may have queued before the world blocks.
pub const OBSERVER_EVERY: u64 = 16;

/// How many frames the world may publish past the log's next expected tick: its buffer
/// ([`crate::qos::FRAME_BUFFER`]) less one batch it drains at once ([`OBSERVER_EVERY`]).
pub const LOG_AHEAD: u64 = crate::qos::FRAME_BUFFER as u64 - OBSERVER_EVERY;

/// No round is open: the realtime clock, or before frame 0 (a zeroed page).
const NO_ROUND: u64 = 0;

/// `world_waits_on`: the world sleeps on `command-ready` (a zeroed page).
const ON_EVENT: u32 = 0;
/// `world_waits_on`: the world sleeps on the `answered` bell.
const ON_BELL: u32 = 1;

/// The shared layout; `repr(C)` so every process maps the same fields at the same places.
#[repr(C)]
struct Shared {
    /// `round_of(tick) | answers`, or [`NO_ROUND`].
    round: AtomicU64,
    /// How many answers the world waits for in the open round.
    awaited: AtomicU32,
    /// [`ON_EVENT`] or [`ON_BELL`], set by the world before frame 0.
    world_waits_on: AtomicU32,
    /// Bumped after every frame.
    frames: AtomicU32,
    /// Bumped after every [`OBSERVER_EVERY`]th frame and the final one.
    observed: AtomicU32,
    /// Bumped by every answer that wakes the world while it waits on the bell.
    answered: AtomicU32,
    /// Non-zero once the supervisor has asked every process to stop.
    stop: AtomicU32,
    /// Non-zero once a log (the supervisor) paces the world ([`Rendezvous::pace_world`]).
    paced: AtomicU32,
    /// The log's next expected tick, low 32 bits: every frame before it is taken in.
    logged: AtomicU32,
}

/// One process's mapping of the run's rendezvous page.
pub struct Rendezvous {
    shared: NonNull<Shared>,
    /// The world's mapping removes the name when it goes.
    owner: Option<String>,
}

// SAFETY: the mapping is only accessed through atomics and lives as long as the value.
unsafe impl Send for Rendezvous {}

impl Rendezvous {
    /// The world's mapping (before frame 0), made if no other process has made it: no
    /// round open, and the world waits for answers on the `answered` bell if
    /// `answers_on_bell` (every agent is a built-in one that can ring it), else on
    /// `command-ready`. A page left by a world of the same run that was killed is taken
    /// over.
    pub fn host(run: &RunId, answers_on_bell: bool) -> Result<Rendezvous, ServiceError> {
        let mut rendezvous = Rendezvous::join(run)?;
        rendezvous.owner = Some(shm_name(run));
        let shared = rendezvous.shared();
        shared.round.store(NO_ROUND, Ordering::Release);
        shared.stop.store(0, Ordering::Release);
        let on = if answers_on_bell { ON_BELL } else { ON_EVENT };
        shared.world_waits_on.store(on, Ordering::Release);
        Ok(rendezvous)
    }

    /// Maps the run's page, making it if this process is the first (an agent, the
    /// supervisor, a replay).
    pub fn join(run: &RunId) -> Result<Rendezvous, ServiceError> {
        let name = shm_name(run);
        let mapped = Rendezvous::map_page(&name);
        mapped.map_err(|source| ServiceError::Rendezvous {
            run: run.clone(),
            name,
            source,
        })
    }

    fn map_page(name: &str) -> nix::Result<Rendezvous> {
        let fd = shm_open(
            name,
            OFlag::O_CREAT | OFlag::O_RDWR,
            Mode::S_IRUSR | Mode::S_IWUSR,
        )?;
        // Two processes that both made it both set the same size; a page with more is
        // another layout's, refused as one too small is.
        let size = nix::sys::stat::fstat(&fd)?.st_size;
        if size == 0 {
            nix::unistd::ftruncate(&fd, size_of::<Shared>() as i64)?;
        } else if size != size_of::<Shared>() as i64 {
            return Err(nix::Error::EINVAL);
        }
        Ok(Rendezvous {
            shared: map(fd)?,
            owner: None,
        })
    }

    /// The world: from now on, answers for `tick` count, and `awaited` of them complete
    /// it. Call before the tick's frame goes out.
    pub fn open_round(&self, tick: u64, awaited: usize) {
        let shared = self.shared();
        shared.awaited.store(awaited as u32, Ordering::Relaxed);
        shared.round.store(round_of(tick), Ordering::Release);
    }

    /// An agent, after it has sent its command for `tick`: counts it, and tells whether
    /// the world should be woken ([`Rendezvous::wake_world`]) — false only if the round
    /// of `tick` is open and is still short of what the world waits for.
    pub fn answer(&self, tick: u64) -> bool {
        let shared = self.shared();
        let mine = round_of(tick);
        let mut round = shared.round.load(Ordering::Acquire);
        loop {
            if round & !u64::from(u32::MAX) != mine {
                return true;
            }
            match shared.round.compare_exchange_weak(
                round,
                round + 1,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                // An answer past the awaited count wakes the world too: a returning
                // agent's may have made up the count before the last awaited one came.
                Ok(_) => {
                    let answers = (round + 1) & u64::from(u32::MAX);
                    return answers >= u64::from(shared.awaited.load(Ordering::Relaxed));
                }
                Err(now) => round = now,
            }
        }
    }

    /// Wakes the world, on what it sleeps on: rings `answered`, or notifies
    /// `command-ready` through `event`.
    pub fn wake_world(
        &self,
        event: &EventNotifier,
    ) -> Result<(), iceoryx2::port::notifier::NotifierNotifyError> {
        let shared = self.shared();
        if shared.world_waits_on.load(Ordering::Acquire) == ON_BELL {
            shared.answered.fetch_add(1, Ordering::Release);
            futex::wake(&shared.answered);
            Ok(())
        } else {
            event.notify().map(drop)
        }
    }

    /// The world, from now on: it sleeps on `command-ready`, and every agent notifies it
    /// (an agent that only notifies the event came without being declared manual).
    pub fn wait_on_event(&self) {
        self.shared()
            .world_waits_on
            .store(ON_EVENT, Ordering::Release);
    }

    /// Whether the world sleeps on the `answered` bell (set by [`Rendezvous::host`]).
    pub fn world_waits_on_bell(&self) -> bool {
        self.shared().world_waits_on.load(Ordering::Acquire) == ON_BELL
    }

    /// A frame publisher, after the frame of `header` is out: rings `frames`, and
    /// `observed` every [`OBSERVER_EVERY`] ticks and at the final frame.
    pub fn ring_frame(&self, header: &FrameHeader) {
        let shared = self.shared();
        ring(&shared.frames);
        if header.is_final() || header.tick.is_multiple_of(OBSERVER_EVERY) {
            ring(&shared.observed);
        }
    }

    /// The `frames` bell, rung by every frame: agents sleep on it.
    pub fn frames(&self) -> Bell<'_> {
        Bell {
            word: &self.shared().frames,
        }
    }

    /// The `observed` bell, rung every [`OBSERVER_EVERY`] frames and by the final one:
    /// the supervisor sleeps on it.
    pub fn observed(&self) -> Bell<'_> {
        Bell {
            word: &self.shared().observed,
        }
    }

    /// The `answered` bell, which the world sleeps on.
    pub fn answered(&self) -> Bell<'_> {
        Bell {
            word: &self.shared().answered,
        }
    }

    /// The supervisor: every process is to stop (it notifies `shutdown` too, for the
    /// processes that listen to that). The world sees it at its next tick.
    pub fn ask_to_stop(&self) {
        self.shared().stop.store(1, Ordering::Release);
    }

    /// Whether the supervisor has asked every process to stop ([`Rendezvous::ask_to_stop`]).
    pub fn stop_asked(&self) -> bool {
        self.shared().stop.load(Ordering::Acquire) != 0
    }

    /// The supervisor, before the world starts: the world is to publish no frame more
    /// than [`LOG_AHEAD`] ticks past what the log has taken in ([`Rendezvous::logged`]).
    ///
    /// iceoryx2 blocks a publisher for a full reader only once the reader has attached
    /// to it, which a subscriber made before the publisher does on its first `receive`;
    /// until then a full buffer drops the newest samples. The supervisor subscribes
    /// before it starts the world, so a supervisor slow to its first drain (a loaded
    /// machine) lost every frame past its buffer's 64 until it came. Pacing on this page
    /// holds the world back whether or not the reader has attached, and costs one load a
    /// tick while the log keeps up.
    pub fn pace_world(&self) {
        self.shared().paced.store(1, Ordering::Release);
    }

    /// The supervisor, after a drain: every frame before `next_tick` is taken in; wakes
    /// a world held back by [`Rendezvous::wait_for_log`].
    pub fn logged(&self, next_tick: u64) {
        let shared = self.shared();
        let word = next_tick as u32;
        if shared.logged.swap(word, Ordering::Release) != word {
            futex::wake(&shared.logged);
        }
    }

    /// The world, before it publishes the frame of `tick`: whether the log lets it now
    /// (no log paces it, or `tick` is less than [`LOG_AHEAD`] past the log's next
    /// expected tick); if not, sleeps until the log takes frames in or `timeout` passes.
    /// Call it again after a false return, having checked for a stop.
    pub fn wait_for_log(&self, tick: u64, timeout: Duration) -> Result<bool, ListenerWaitError> {
        let shared = self.shared();
        if shared.paced.load(Ordering::Acquire) == 0 {
            return Ok(true);
        }
        let logged = shared.logged.load(Ordering::Acquire);
        // Wrapping: the log is never 2³¹ ticks behind.
        if u64::from((tick as u32).wrapping_sub(logged)) < LOG_AHEAD {
            return Ok(true);
        }
        let bell = Bell {
            word: &shared.logged,
        };
        bell.sleep_past(Ticket(logged), timeout)?;
        Ok(false)
    }

    fn shared(&self) -> &Shared {
        // SAFETY: `shared` points at a live mapping of `size_of::<Shared>()` bytes
        // (checked when opened), page-aligned, for as long as `self` lives.
        unsafe { self.shared.as_ref() }
    }
}

/// Bumps a bell's counter (after what it announces is published) and wakes its sleepers.
fn ring(word: &AtomicU32) {
    word.fetch_add(1, Ordering::Release);
    futex::wake(word);
}

/// One bell of a [`Rendezvous`].
#[derive(Clone, Copy)]
pub struct Bell<'a> {
    word: &'a AtomicU32,
}

/// What a [`Bell`] had rung when a sleeper looked: sleeping past it misses no ring since.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ticket(u32);

impl Bell<'_> {
    /// The bell's count now: take it before looking for what the bell announces.
    pub fn ticket(&self) -> Ticket {
        Ticket(self.word.load(Ordering::Acquire))
    }

    /// Sleeps until the bell rings past `ticket` (at once if it has) or `timeout`
    /// passes; true when rung, false at the timeout; a signal ends it with
    /// [`ListenerWaitError::InterruptSignal`].
    pub fn sleep_past(&self, ticket: Ticket, timeout: Duration) -> Result<bool, ListenerWaitError> {
        match futex::wait(self.word, ticket.0, Some(timeout)) {
            Woken::Rung => Ok(true),
            Woken::TimedOut => Ok(false),
            Woken::Interrupted => Err(ListenerWaitError::InterruptSignal),
            Woken::Failed(errno) => {
                tracing::error!("futex wait failed: errno {errno}");
                Err(ListenerWaitError::InternalFailure)
            }
        }
    }

    /// Sleeps until the bell rings or `timeout` passes, unless `ready()` (what the bell
    /// announces is there), which is asked after the ticket is taken. True when rung or
    /// ready, false at the timeout.
    pub fn sleep(
        &self,
        timeout: Duration,
        ready: &mut dyn FnMut() -> bool,
    ) -> Result<bool, ListenerWaitError> {
        let until = Instant::now() + timeout;
        let ticket = self.ticket();
        if ready() {
            return Ok(true);
        }
        let left = until.saturating_duration_since(Instant::now());
        Ok(self.sleep_past(ticket, left)? || ready())
    }
}

impl Drop for Rendezvous {
    fn drop(&mut self) {
        // SAFETY: the mapping was made by `map` with this size and is not used after.
        let _ = unsafe { munmap(self.shared.cast(), size_of::<Shared>()) };
        if let Some(name) = &self.owner {
            let _ = shm_unlink(name.as_str());
        }
    }
}

/// The tick's half of the round word, never zero ([`NO_ROUND`]): tick mod (2³² − 1),
/// plus one. The rounds repeat every 2³² − 1 ticks, which no agent can confuse with a
/// round four billion ticks before.
fn round_of(tick: u64) -> u64 {
    ((tick % u64::from(u32::MAX)) + 1) << 32
}

/// `/<run prefix>rendezvous`: in the shared-memory file system under the run's prefix, so the
/// run's clean-up removes what a killed world left.
fn shm_name(run: &RunId) -> String {
    format!("/{}rendezvous", run.file_prefix())
}

fn map(fd: OwnedFd) -> nix::Result<NonNull<Shared>> {
    let length = NonZeroUsize::new(size_of::<Shared>()).expect("a non-empty layout");
    // SAFETY: a fresh shared mapping of the object's first bytes; no Rust reference
    // aliases it, and it is read and written only through atomics.
    let address = unsafe {
        mmap(
            None,
            length,
            ProtFlags::PROT_READ | ProtFlags::PROT_WRITE,
            MapFlags::MAP_SHARED,
            fd,
            0,
        )?
    };
    Ok(address.cast())
}

#[cfg(test)]
mod tests;
