//! The lockstep tally of answers: how many agents have sent the command of the tick the
//! world waits on, in one word of shared memory the world and every agent map, so that
//! only the agent whose command completes the tick wakes the world.
//!
//! Without it every agent notifies `command-ready`, and on two cores the world wakes for
//! most of them, drains one command and sleeps again: about one wake-up per agent per
//! tick on top of the agents' own. With it the world wakes once per tick. An agent that
//! cannot tell (no tally, another tick, the realtime clock) notifies, as without it: the
//! tally only ever saves a notification that the world would not have acted on. The world
//! awaits no count from a manual agent (`swarm run --manual-agent`), which may be a
//! program in another language that only notifies: the last counted answer and every
//! later one notify, so whether such an agent counts or not, it costs at most one early
//! wake-up of the world.
//!
//! The word holds the tick (its low 32 bits) in the high half and the answers so far in
//! the low half; the world writes the number it waits for beside it before it publishes
//! the frame. An agent's compare-and-swap counts only in the round of its own tick, so a
//! command that comes after its tick's deadline is not counted in the next round.

use std::num::NonZeroUsize;
use std::os::fd::OwnedFd;
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

use nix::fcntl::OFlag;
use nix::sys::mman::{MapFlags, ProtFlags, mmap, munmap, shm_open, shm_unlink};
use nix::sys::stat::Mode;

use super::RunId;

/// No round is open: the realtime clock, or before frame 0.
const NO_ROUND: u64 = u64::MAX;

/// The shared layout; `repr(C)` so every process maps the same fields at the same places.
#[repr(C)]
struct Shared {
    /// `tick << 32 | answers`, or [`NO_ROUND`].
    round: AtomicU64,
    /// How many answers the world waits for in the open round.
    awaited: AtomicU32,
}

/// One process's mapping of the run's tally.
pub struct AnswerTally {
    shared: NonNull<Shared>,
    /// The world's mapping removes the name when it goes.
    owner: Option<String>,
}

// SAFETY: the mapping is only accessed through atomics and lives as long as the value.
unsafe impl Send for AnswerTally {}

impl AnswerTally {
    /// Creates the run's tally (the world, before frame 0), with no round open. A tally
    /// left by a world of the same run that was killed is replaced.
    pub fn create(run: &RunId) -> nix::Result<AnswerTally> {
        let name = shm_name(run);
        let flags = OFlag::O_CREAT | OFlag::O_RDWR | OFlag::O_TRUNC;
        let fd = shm_open(name.as_str(), flags, Mode::S_IRUSR | Mode::S_IWUSR)?;
        nix::unistd::ftruncate(&fd, size_of::<Shared>() as i64)?;
        let tally = AnswerTally {
            shared: map(fd)?,
            owner: Some(name),
        };
        tally.shared().round.store(NO_ROUND, Ordering::Release);
        Ok(tally)
    }

    /// Maps the run's tally (an agent); an error if the world has not made one.
    pub fn open(run: &RunId) -> nix::Result<AnswerTally> {
        let fd = shm_open(shm_name(run).as_str(), OFlag::O_RDWR, Mode::empty())?;
        if nix::sys::stat::fstat(&fd)?.st_size < size_of::<Shared>() as i64 {
            return Err(nix::Error::EINVAL);
        }
        Ok(AnswerTally {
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

    /// The world: no round is open (the realtime clock): every agent notifies.
    pub fn close(&self) {
        self.shared().round.store(NO_ROUND, Ordering::Release);
    }

    /// An agent, after it has sent its command for `tick`: counts it, and tells whether
    /// the world should be notified — false only if the round of `tick` is open and is
    /// still short of what the world waits for.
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
                // An answer past the awaited count notifies too: a returning agent's may
                // have made up the count before the last awaited one came.
                Ok(_) => {
                    let answers = (round + 1) & u64::from(u32::MAX);
                    return answers >= u64::from(shared.awaited.load(Ordering::Relaxed));
                }
                Err(now) => round = now,
            }
        }
    }

    fn shared(&self) -> &Shared {
        // SAFETY: `shared` points at a live mapping of at least `size_of::<Shared>()`
        // bytes (checked when opened), page-aligned, for as long as `self` lives.
        unsafe { self.shared.as_ref() }
    }
}

impl Drop for AnswerTally {
    fn drop(&mut self) {
        // SAFETY: the mapping was made by `map` with this size and is not used after.
        let _ = unsafe { munmap(self.shared.cast(), size_of::<Shared>()) };
        if let Some(name) = &self.owner {
            let _ = shm_unlink(name.as_str());
        }
    }
}

/// The tick's half of the round word; tick 2³² follows tick 2³² − 1 as round 0 again,
/// which no agent can confuse with a round four billion ticks before.
fn round_of(tick: u64) -> u64 {
    (tick & u64::from(u32::MAX)) << 32
}

/// `/<run prefix>answers`: in the shared-memory file system under the run's prefix, so the
/// run's clean-up removes what a killed world left.
fn shm_name(run: &RunId) -> String {
    format!("/{}answers", run.file_prefix())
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
