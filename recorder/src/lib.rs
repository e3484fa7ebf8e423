//! The MCAP recording of a run, `DIR/run.mcap`: every frame, command (as applied and, with
//! `[comm]`, as sent), telemetry sample, safety measurement and event, as protobuf with
//! each channel's descriptor in the file (schema encoding `protobuf`: a serialized
//! `FileDescriptorSet`), so that Foxglove and any MCAP reader with protobuf support decode
//! it without swarm's code; and [`inspect()`], which reads one back. [`proto`] has swarm's
//! message types for Rust readers.
//!
//! # Channels
//! Every channel's schema and message encoding is `protobuf`: `swarm.*` schemas hold
//! swarm's `swarm/recording.proto` (the [`proto`] types), `foxglove.*` ones Foxglove's own
//! descriptors (the SDK's types), which its 3D and Log panels read.
//!
//! | topic        | schema                     | written                                   |
//! |--------------|----------------------------|-------------------------------------------|
//! | `/frame`     | `swarm.Frame`              | every frame: tick, sim time, every state  |
//! | `/tf`        | `foxglove.FrameTransforms` | at the `/tf` rate (50 Hz by default) and the final frame: `world_enu`→`world`→`vehicle_<id>`, poses in single precision |
//! | `/safety`    | `swarm.Safety`             | at the safety rate (50 Hz), every frame with a new collision, the final frame: closest pair, new collisions |
//! | `/metrics`   | `swarm.Metrics`            | the swarm metrics, at 50 Hz of simulated time |
//! | `/command`   | `swarm.Command`            | every command of a sampled tick, as the world applied it |
//! | `/command_sent` | `swarm.SentCommand`     | every command of a sampled tick as its agent sent it, with what its link did (`[comm]`) |
//! | `/telemetry` | `swarm.Telemetry`          | every telemetry sample of a sampled tick  |
//! | `/events`    | `swarm.Event`              | every event                               |
//! | `/log`       | `foxglove.Log`             | the same events, for Foxglove's Log panel |
//! | `/scene`     | `foxglove.SceneUpdate`     | once at the start (vehicles); obstacles   |
//! | `/truth`     | `swarm.Truth`              | every frame, with a `[truth]` table       |
//! | `/beacon`    | `swarm.Beacon`             | every leader beacon (leader–follower)     |
//! | `/comm`      | `swarm.Comm`               | every 0.1 s of simulated time, with `[comm]` |
//!
//! The sampled ticks are those that are multiples of `round(control rate / sample rate)`
//! (10 Hz by default: every 50th of a 500 Hz run), by the tick a message answers, so a
//! sampled tick has every agent's telemetry and command, sent and applied; the `swarm.run`
//! metadata record says which ticks a file keeps (`sample_every_ticks`,
//! `safety_every_ticks`, `tf_rate_hz`). [`RecordOptions::full_rate`] keeps every message.
//!
//! [`RecordOptions`] choose the channels (`swarm run --record`; a channel not recorded is
//! not declared), the rates, and a live view that every message goes to as well
//! (`--live`, see [`crate::live`]; what it sends never changes the file). The metadata record `swarm.run` holds the run id,
//! clock, version, seed, fleet size, start time, the frame conventions, the sampling and the
//! scenario as TOML and as JSON.
//!
//! Recordings of earlier versions are JSON with JSON Schemas (message encoding `json`);
//! [`inspect()`] reads both, by each channel's message encoding.
//!
//! # Frames
//! Every number in `/frame` is as simulated: earth frame NED (z down), body FRD,
//! quaternions scalar first. For Foxglove's z-up 3D view, `/tf` puts a root frame
//! [`ENU_FRAME`] (x east, y north, z up) above the NED [`WORLD_FRAME`], so the swarm is
//! upright in the display frame `world_enu`, which the 3D panel picks by default; each
//! vehicle's frame `vehicle_<id>` hangs from `world` with its simulated pose, in single
//! precision (a view needs no more, and it halves `/tf`).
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
//! Each record method overwrites one kept message of its kind and encodes it into one
//! reused buffer; after the first frame nothing is allocated per message by the recorder
//! itself (events aside).
//!
//! # Files
//! `topic` lists the channels ([`Topic`], [`TopicSet`]); `proto` and `foxglove` define
//! what each carries, `descriptor` the schema of swarm's; `metadata` writes the
//! `swarm.run` record ([`RunMetadata`]); `event` has the [`Level`] and [`EventKind`] of an
//! event; `writer` the [`Recorder`] itself; `error` its [`RecordError`]; `inspect` checks
//! a file; `read` loads its content as swarm's types ([`Recording`]); `recover` rebuilds
//! one whose writer was killed.

pub mod bounded;
mod descriptor;
mod error;
mod event;
mod foxglove;
mod inspect;
pub mod live;
mod metadata;
mod options;
pub mod proto;
mod read;
mod recover;
mod topic;
mod writer;

pub use error::RecordError;
pub use event::{EventKind, Level};
pub use foxglove::{ENU_FRAME, VerticalCylinder, WORLD_FRAME};
pub use inspect::{FrameTicks, Inspection, SummaryCounts, TopicInspection, inspect};
pub use metadata::{RUN_METADATA, RunMetadata};
pub use options::{FLUSH_PERIOD, RecordCounts, RecordOptions};
pub use read::{
    ReadError, RecordedComm, RecordedEvent, RecordedFrame, RecordedLinkCounts, RecordedMetrics,
    RecordedRun, RecordedSafety, RecordedTruth, Recording, Timed,
};
pub use recover::{
    DamagedEnd, RecoverError, Recovered, Recovery, backup_path, is_finished, recover,
};
pub use swarm_schemas::wire::VehicleTruth;
pub use topic::{Topic, TopicSet};
pub use writer::Recorder;

#[cfg(test)]
mod tests;
