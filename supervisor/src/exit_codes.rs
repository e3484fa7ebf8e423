//! The exit codes of `swarm`, in one place, and the one a run's summary maps to.

use swarm_schemas::summary::Summary;

/// The run completed, no pair came closer than the safety radius and no vehicle crashed;
/// for `swarm sweep`, every run finished, whatever its outcome.
pub const OK: i32 = 0;
/// Something went wrong: a bad scenario or argument, an I/O error.
pub const ERROR: i32 = 1;
/// The run completed, but with a safety violation: a collision or a crash; its outputs
/// are written.
pub const SAFETY_VIOLATION: i32 = 2;
/// `swarm verify`, `swarm replay`: the re-run differs from the recording. The same code
/// as [`ERROR`]: a script asking "did it pass?" gets no.
pub const DIFFERENT: i32 = 1;
/// `swarm run`: the run completed, but an agent missed a lockstep deadline, so it does not
/// repeat bit for bit. `swarm verify`: the recorded run cannot be repeated bit for bit (realtime clock, or a
/// lockstep run broken by a deadline miss), and what can be compared exactly — the frames
/// up to the start, or up to the first miss — is identical.
pub const NOT_REPRODUCIBLE: i32 = 3;
/// `swarm run --transport zenoh`: the run completed, but the gateway refused messages
/// claiming a vehicle without its key — someone tried to fly a vehicle not theirs.
pub const REFUSED: i32 = 4;

/// 2 for a safety violation (a collision or a crash), 1 when an agent did not complete,
/// 4 when the gateway refused a stranger's messages, 3 when a lockstep deadline was
/// missed, else 0.
pub fn for_summary(summary: &Summary) -> i32 {
    if summary.collisions > 0 || !summary.crashes.is_empty() {
        SAFETY_VIOLATION
    } else if summary.agents.iter().any(|a| !a.outcome.is_completed()) {
        ERROR
    } else if summary.uplinks_refused > 0 {
        REFUSED
    } else if summary.comm.as_ref().is_some_and(|c| c.lockstep_broken) {
        NOT_REPRODUCIBLE
    } else {
        OK
    }
}
