//! `--rt-priority`: the world and agent processes under the SCHED_FIFO real-time policy,
//! so that on a loaded machine the kernel runs them as soon as their wait ends rather
//! than when the fair scheduler gets round to it. The supervisor (recording, the
//! terminal) keeps the normal policy: it must never delay the vehicles. The kernel's
//! real-time throttling (`sched_rt_runtime_us`) still leaves the rest of the machine some
//! CPU, and every wait here is event-driven, so nothing spins at that priority.

/// Why SCHED_FIFO cannot be had.
#[derive(Debug, thiserror::Error)]
#[error(
    "--rt-priority {priority}: this user may not use the SCHED_FIFO real-time policy ({source}) \
     (hint: it needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least {priority}, e.g. `rtprio` in \
     /etc/security/limits.conf; or run without --rt-priority)"
)]
pub struct RtPriorityError {
    pub priority: u8,
    #[source]
    pub source: std::io::Error,
}

/// Checks that processes of this user may run at real-time `priority` (1–99), by trying
/// it on the calling thread and going back to the normal policy.
pub fn check(priority: u8) -> Result<(), RtPriorityError> {
    set(libc::SCHED_FIFO, i32::from(priority))
        .map_err(|source| RtPriorityError { priority, source })?;
    // Leaving a real-time policy is always permitted.
    set(libc::SCHED_OTHER, 0).map_err(|source| RtPriorityError { priority, source })
}

/// Puts the calling process under SCHED_FIFO at `priority`; for a child between fork
/// and exec (one system call, async-signal-safe).
pub fn enter(priority: u8) -> std::io::Result<()> {
    set(libc::SCHED_FIFO, i32::from(priority))
}

fn set(policy: libc::c_int, priority: libc::c_int) -> std::io::Result<()> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is a valid sched_param for the call's duration; pid 0 is the caller.
    match unsafe { libc::sched_setscheduler(0, policy, &param) } {
        0 => Ok(()),
        _ => Err(std::io::Error::last_os_error()),
    }
}

#[cfg(test)]
mod tests;
