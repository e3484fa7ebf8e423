//! The machine's floor for a lockstep across processes: one world (this process) and N
//! agent processes that do no work, in one page of shared memory. Each tick the world
//! bumps a sequence word and wakes every agent with one `FUTEX_WAKE`; each agent counts
//! itself in with an atomic add, and the last one wakes the world. Nothing event-driven
//! across processes can tick faster here: it is the floor `swarm bench` sets every
//! multi-process row against, measured in the same run.
//!
//! The work of a real tick comes on top: a run that did its agents' and world's work at
//! the in-process rate r_w and waited like the floor (rate r_f) would tick at
//! 1/(1/r_f + 1/r_w), the *floor including the work*; a row's efficiency is its rate over
//! that.
//!
//! The agents are `fork`ed: between `fork` and `_exit` a child only loads, stores and adds
//! atomics and makes `futex` system calls (no allocation, no lock), which is what POSIX
//! allows in the child of a process that may have other threads.

use std::io;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

use swarm_ipc::futex;

/// The words the world and the agents share.
#[repr(C)]
struct Shared {
    /// The tick the world asks for; the agents wait on it.
    seq: AtomicU32,
    /// Agents done with the current tick; the world waits on it.
    done: AtomicU32,
    /// Set once the measurement is over.
    stop: AtomicU32,
}

/// A measured floor: its tick rate and the round trip of each tick.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorRun {
    pub ticks: u64,
    pub wall_time_s: f64,
    pub ticks_per_s: f64,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

/// One agent: waits for each new tick, counts itself in, wakes the world if last. It dies
/// with the world (`PR_SET_PDEATHSIG`): a killed bench leaves no agent blocked for good.
fn agent(shared: &Shared, agents: u32, world: libc::pid_t) -> ! {
    // SAFETY: prctl and getppid only set and read this process's attributes; if the
    // world died before the death signal was asked for, the parent is no longer it.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
        if libc::getppid() != world {
            libc::_exit(1);
        }
    }
    let mut seen = 0;
    loop {
        let mut seq = shared.seq.load(Ordering::Acquire);
        while seq == seen {
            if shared.stop.load(Ordering::Acquire) != 0 {
                // SAFETY: ends the child without running the parent's destructors or
                // atexit handlers, as a forked child must.
                unsafe { libc::_exit(0) }
            }
            futex::wait(&shared.seq, seen, None);
            seq = shared.seq.load(Ordering::Acquire);
        }
        seen = seq;
        if shared.stop.load(Ordering::Acquire) != 0 {
            // SAFETY: as above.
            unsafe { libc::_exit(0) }
        }
        if shared.done.fetch_add(1, Ordering::AcqRel) + 1 == agents {
            futex::wake(&shared.done);
        }
    }
}

/// The floor of `agents` agent processes over `ticks` ticks (at least 1 of each).
pub fn measure(agents: usize, ticks: u64) -> io::Result<FloorRun> {
    let n = u32::try_from(agents.max(1)).map_err(|_| io::Error::other("too many agents"))?;
    let ticks = u32::try_from(ticks.max(1)).map_err(|_| io::Error::other("too many ticks"))?;
    let len = std::mem::size_of::<Shared>();
    // SAFETY: a fresh anonymous shared mapping, zeroed by the kernel: every word starts
    // at 0, a valid AtomicU32.
    let page = unsafe {
        libc::mmap(
            std::ptr::null_mut(),
            len,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_SHARED | libc::MAP_ANONYMOUS,
            -1,
            0,
        )
    };
    if page == libc::MAP_FAILED {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: the mapping is `len` bytes, page-aligned, and outlives every use below.
    let shared = unsafe { &*(page as *const Shared) };
    let mut children = Vec::with_capacity(n as usize);
    let mut round_trips = Vec::with_capacity(ticks as usize);
    let mut outcome = Ok(());
    // SAFETY: getpid has no preconditions.
    let world = unsafe { libc::getpid() };
    for _ in 0..n {
        // SAFETY: the child runs only `agent` (atomics and futex calls) and `_exit`s.
        match unsafe { libc::fork() } {
            -1 => {
                outcome = Err(io::Error::last_os_error());
                break;
            }
            0 => agent(shared, n, world),
            pid => children.push(pid),
        }
    }
    let started = Instant::now();
    if outcome.is_ok() {
        for t in 1..=ticks {
            let sent = Instant::now();
            shared.done.store(0, Ordering::Release);
            shared.seq.store(t, Ordering::Release);
            futex::wake(&shared.seq);
            loop {
                let done = shared.done.load(Ordering::Acquire);
                if done >= n {
                    break;
                }
                futex::wait(&shared.done, done, None);
            }
            round_trips.push(sent.elapsed().as_nanos() as u64);
        }
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    shared.stop.store(1, Ordering::Release);
    shared.seq.fetch_add(1, Ordering::AcqRel);
    futex::wake(&shared.seq);
    for pid in children {
        // SAFETY: waits for a child of this process; the status is not read.
        while unsafe { libc::waitpid(pid, std::ptr::null_mut(), 0) } == -1
            && io::Error::last_os_error().kind() == io::ErrorKind::Interrupted
        {}
    }
    // SAFETY: the mapping made above; nothing refers to it any more.
    unsafe { libc::munmap(page, len) };
    outcome?;
    round_trips.sort_unstable();
    let at = |q: f64| round_trips[((round_trips.len() - 1) as f64 * q) as usize] as f64 * 1e-3;
    Ok(FloorRun {
        ticks: u64::from(ticks),
        wall_time_s,
        ticks_per_s: f64::from(ticks) / wall_time_s.max(1e-9),
        p50_us: at(0.5),
        p99_us: at(0.99),
        max_us: at(1.0),
    })
}

/// The floor including the work: the rate of a run that waits like `floor` and works at
/// `in_process` (ticks/s): 1/(1/floor + 1/in_process).
pub fn including_work(floor: f64, in_process: f64) -> f64 {
    1.0 / (1.0 / floor + 1.0 / in_process)
}

#[cfg(test)]
mod tests;
