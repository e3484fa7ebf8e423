//! The exit codes of `swarm`, in one place.

/// The run completed, no pair came closer than the safety radius and no vehicle crashed;
/// for `swarm sweep`, every run finished, whatever its outcome.
pub const OK: i32 = 0;
/// Something went wrong: a bad scenario or argument, an I/O error.
pub const ERROR: i32 = 1;
/// The run completed, but with a safety violation: a collision or a crash; its outputs
/// are written.
pub const SAFETY_VIOLATION: i32 = 2;
