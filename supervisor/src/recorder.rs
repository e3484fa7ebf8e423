//! The MCAP recording of a run, `DIR/run.mcap`: every frame, command, telemetry sample,
//! safety measurement and event, as JSON with JSON Schemas, so that Foxglove and any MCAP
//! reader open it without swarm's code; and [`inspect()`], which reads one back.
//!
//! # Channels
//! | topic        | schema                     | written                                   |
//! |--------------|----------------------------|-------------------------------------------|
//! | `/frame`     | `swarm.Frame`              | every frame: tick, sim time, every state  |
//! | `/tf`        | `foxglove.FrameTransforms` | every frame: `world_enu`→`world`→`vehicle_<id>` |
//! | `/safety`    | `swarm.Safety`             | every frame: closest pair, new collisions |
//! | `/command`   | `swarm.Command`            | every command                             |
//! | `/telemetry` | `swarm.Telemetry`          | every telemetry sample                    |
//! | `/events`    | `swarm.Event`              | every event                               |
//! | `/log`       | `foxglove.Log`             | the same events, for Foxglove's Log panel |
//! | `/scene`     | `foxglove.SceneUpdate`     | once at the start (vehicles); obstacles   |
//! | `/truth`     | `swarm.Truth`              | every frame, with a `[truth]` table       |
//! | `/beacon`    | `swarm.Beacon`             | every leader beacon (leader–follower)     |
//!
//! The metadata record `swarm.run` holds the run id, clock, version, seed, fleet size,
//! start time, the frame conventions and the scenario as TOML and as JSON.
//!
//! # Frames
//! Every number in `/frame` is as simulated: earth frame NED (z down), body FRD,
//! quaternions scalar first. For Foxglove's z-up 3D view, `/tf` puts a root frame
//! [`ENU_FRAME`] (x east, y north, z up) above the NED [`WORLD_FRAME`], so the swarm is
//! upright in the display frame `world_enu`, which the 3D panel picks by default; each
//! vehicle's frame `vehicle_<id>` hangs from `world` with its simulated pose.
//!
//! # Time
//! `log_time` and `publish_time` are the simulated time in nanoseconds, and never decrease
//! through the file: the recorder keeps the last time it wrote and a message given an
//! earlier time is written at that last time (the time inside the message, e.g. the
//! `timestamp` of a `/log` entry, stays the one given). Readers that play messages in
//! log-time order then see them in the order they were recorded.
//!
//! # Ending
//! [`Recorder::finish`] writes the summary section (statistics, indexes) and flushes the
//! file. A recorder dropped without it — a panic, an early return — finishes the file
//! from `Drop`, ignoring errors, so a run that ends abnormally still leaves a complete,
//! indexed file. Only a process killed outright (SIGKILL, abort, power loss aside) leaves
//! a file without a summary: every chunk closed until then is on disk, the last one
//! unfinished. Chunks close at 1 MiB of messages and the supervisor calls
//! [`Recorder::flush_if_due`] on every wake, which closes one at least every
//! [`FLUSH_PERIOD`], so such a file lacks at most the last half second or so. [`recover()`]
//! rebuilds a complete file from its intact chunks; [`is_finished`] tells such a file
//! from a complete one at a glance.
//!
//! Each record method encodes into one reused buffer; after the first frame nothing is
//! allocated per message by the recorder itself.
//!
//! # Files
//! `topic` lists the channels ([`Topic`]); `messages` and `foxglove` define what each
//! carries and its schema; `metadata` writes the `swarm.run` record ([`RunMetadata`]);
//! `event` has the [`Level`] and [`EventKind`] of an event; `writer` the [`Recorder`]
//! itself; `error` its [`RecordError`]; `inspect` reads a file back; `recover` rebuilds
//! one whose writer was killed.

mod error;
mod event;
mod foxglove;
mod inspect;
mod messages;
mod metadata;
mod read;
mod recover;
mod topic;
mod writer;

pub use error::RecordError;
pub use event::{EventKind, Level};
pub use foxglove::{ENU_FRAME, VerticalCylinder, WORLD_FRAME};
pub use inspect::{FrameTicks, Inspection, SummaryCounts, TopicInspection, inspect};
pub use metadata::{RUN_METADATA, RunMetadata};
pub use read::{
    ReadError, RecordedComm, RecordedEvent, RecordedFrame, RecordedLinkCounts, RecordedRun,
    RecordedSafety, RecordedTruth, Recording, Timed,
};
pub use recover::{
    DamagedEnd, RecoverError, Recovered, Recovery, backup_path, is_finished, recover,
};
pub use swarm_schemas::wire::VehicleTruth;
pub use topic::Topic;
pub use writer::{FLUSH_PERIOD, RecordCounts, Recorder};

#[cfg(test)]
mod tests;
