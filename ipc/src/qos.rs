//! Every QoS value of the swarm services, in one place. Counts that grow with the swarm
//! are computed from the vehicle count in [`Services::open`](super::Services::open).

use std::time::Duration;

/// Ports and nodes reserved beyond the world, the agents and the supervisor on every
/// service: room for a monitor, a replay tool or a test probe.
pub const SPARE: usize = 2;
/// Frames a lossless frame reader (the supervisor) can have queued before the world
/// blocks: how far the log may lag behind the simulation.
pub const FRAME_BUFFER: usize = 64;
/// Frames an agent can have queued. An agent reads only the newest frame, so a full
/// agent buffer means the agent is dead or far behind; the world then drops frames for
/// that agent rather than block (see the [`services`](super) doc). Small, because the
/// world's frame memory grows with agents × this.
pub const AGENT_FRAME_BUFFER: usize = 8;
/// Samples a reader may hold at once (the newest frame while draining older ones).
pub const MAX_BORROWED: usize = 2;
/// Samples a publisher may loan at once.
pub const MAX_LOANED: usize = 1;
/// Commands (per agent) and telemetry samples (per agent) a reader can have queued.
/// Deeper than [`FRAME_BUFFER`]: in lockstep an agent sends one of each per frame, so a
/// lagging supervisor blocks the world's frame publisher first and an agent never blocks
/// while the world's deadline is running.
pub const COMMAND_BUFFER: usize = 128;
/// See [`COMMAND_BUFFER`].
pub const TELEMETRY_BUFFER: usize = 128;
/// World events a reader can have queued, beyond `OBSERVER_EVERY + 2` per vehicle (a tick
/// can raise one event per agent, and the supervisor drains every `OBSERVER_EVERY`
/// frames).
pub const WORLD_EVENT_BUFFER: usize = 64;
/// `WorldStats` is published once; room for it and a spare.
pub const WORLD_STATS_BUFFER: usize = 2;
/// No service keeps a history for late subscribers: everyone connects before frame 0.
pub const HISTORY: usize = 0;
/// Event services carry one event id, 0.
pub const EVENT_ID_MAX: usize = 1;
/// Default for how long a lossless publisher waits for a reader whose buffer stays full
/// before it gives up with an error (the reader is taken for dead).
pub const STALL_TIMEOUT: Duration = Duration::from_secs(10);
