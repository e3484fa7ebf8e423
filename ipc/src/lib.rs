//! The shared-memory services of a run, declared once: names, payload types and every QoS
//! value. The world, every agent and the supervisor open them through [`Services::open`]
//! and build their ports with its methods, so both ends of every service agree by
//! construction.
//!
//! Every run has a [`RunId`]. Its services are named `swarm/<run>/<what>` and live in an
//! iceoryx2 instance of their own ([`config`]): a per-run file prefix and a per-run root
//! directory under the system temp dir ([`RunFiles`]), so parallel runs and parallel tests
//! never see each other. [`remove_run_resources`] removes what a finished or crashed run
//! left behind; [`find_leftovers`] finds the runs that died without removing theirs, which
//! the supervisor claims with [`claim_run`] so that a dead run can be told from a live one.
//!
//! | service          | pattern                                | writers        | readers              |
//! |------------------|----------------------------------------|----------------|----------------------|
//! | `frame`          | `[VehicleState]` + `FrameHeader`       | world          | every agent, supervisor |
//! | `frame-ready`    | event (beside the `frames` bell, see `rendezvous`) | world | agents in other languages, test probes |
//! | `command`        | `Command`                              | every agent    | world                |
//! | `command-ready`  | event (or the `answered` bell, see `rendezvous`) | every agent | world      |
//! | `beacon`         | `Beacon`                               | group leaders  | world                |
//! | `delivered-beacons` | `Beacon`                            | world          | followers, supervisor |
//! | `delivered-states-<id>` | `[StateDelivery]` + `FrameHeader` | world        | agent `id`           |
//! | `applied-commands` | `[AppliedCommand]` + `FrameHeader`   | world          | supervisor           |
//! | `sent-commands`  | `[SentCommand]` + `FrameHeader`, with `[comm]` | world  | supervisor           |
//! | `truth`          | `[VehicleTruth]` + `FrameHeader`       | world          | supervisor           |
//! | `link-stats`     | `[AgentLinkStats]` + `FrameHeader`     | world          | supervisor           |
//! | `telemetry`      | `Telemetry`                            | every agent    | supervisor           |
//! | `world-events`   | `WorldEvent`                           | world          | supervisor           |
//! | `crashes`        | `Crash`, at most one per vehicle       | world          | supervisor           |
//! | `world-stats`    | `WorldStats`, once per run             | world          | supervisor           |
//! | `shutdown`       | event                                  | supervisor     | world, every agent   |
//!
//! The world is the one place that knows what was delivered and applied: agents send it
//! commands and beacons only, and it publishes the frames, the beacons it delivers, the
//! commands it took in (with what their links did) and those it applied, and its truth.
//!
//! Nothing is lost on the way to the supervisor: no service overflows safely and every
//! publisher blocks while a lossless reader's buffer is full (see [`qos`]) — once that
//! reader has attached, which a subscriber made before the publisher does on its first
//! `receive`; so the world also keeps no more than `LOG_AHEAD` frames ahead of what the
//! supervisor has taken in (the pace of module `rendezvous`). Frames and
//! delivered beacons to an agent are the one exception (and the states, which only
//! scenarios with state channels have, one service per agent): an agent only ever uses
//! the newest, so when an agent's (small) buffer is full — it is dead or far behind — the
//! world drops them for that agent instead of stalling the swarm.
//!
//! ## The supervisor's part
//!
//! 1. [`claim_run`], then [`create_node`]`(run, "supervisor")`, then [`Services::open`]
//!    with the fleet size.
//! 2. Create its ports: [`Services::world_event_subscriber`],
//!    [`Services::crash_subscriber`], [`Services::world_stats_subscriber`],
//!    [`Services::applied_commands_subscriber`], [`Services::sent_commands_subscriber`],
//!    [`Services::truth_subscriber`],
//!    [`Services::delivered_beacon_subscriber`], [`Services::telemetry_subscriber`],
//!    [`Rendezvous::join`] (or [`Services::frame_ready_listener`]) and
//!    [`Services::shutdown_notifier`]; the frame subscriber
//!    ([`Services::frame_subscriber`]`(FrameReader::Supervisor)`) last, because the world
//!    starts frame 0 as soon as it sees it and every agent's. Best create it once
//!    [`Services::frame_publishers`] is 1: a subscriber attaches to the publishers that
//!    exist when it is made, and iceoryx2 holds a publisher back only for attached
//!    subscribers (an earlier one attaches on its first `receive`).
//! 3. Loop: sleep on the `observed` bell ([`Rendezvous::observed`], rung every
//!    [`OBSERVER_EVERY`] frames and by the final one) or on `frame-ready` with
//!    `timed_wait`, at most [`IDLE_CHECK_INTERVAL`] at a
//!    time, and on every wake (timeouts too) drain every subscriber until `receive` gives
//!    `None`. Agents and the world block while the supervisor's buffers are full.
//! 4. The world publishes `WorldStats`, then the final frame
//!    ([`FrameHeader::FINAL`](swarm_schemas::wire::FrameHeader::FINAL)), then notifies: once the
//!    final frame is in, drain every subscriber once more (all commands, telemetry and
//!    events are in by then) and notify `shutdown`. The world and the agents keep their
//!    ports until that (at most their shutdown timeout) and exit.
//! 5. To stop a run early, [`Rendezvous::ask_to_stop`] and notify `shutdown` at any
//!    time: the world ends with `Stopped` at its next tick (within 16 ticks on the
//!    event alone), the agents once they have been idle for [`IDLE_CHECK_INTERVAL`].
//! 6. After every process has exited, [`remove_run_resources`]: a clean run leaves empty
//!    directories and a management segment behind, a crashed one much more.
//!
//! ## Files
//!
//! `rendezvous` is where the world and the agents meet each tick: the answer tally that
//! lets the last agent of a lockstep tick alone wake the world, and the bells every
//! built-in process sleeps on ([`Rendezvous`], over [`futex`]);
//! `run_id` names a run ([`RunId`]) and its files ([`RunFiles`]); `owner` records the
//! supervisor that claimed it ([`RunOwner`]); `node` gives a process the run's iceoryx2 instance
//! and its node ([`config`], [`create_node`]); `signals` covers SIGINT/SIGTERM and bounded
//! waits ([`termination_requested`], [`timed_wait`], [`wake_on_time`]); `wait` how the world and
//! the agents wait for messages ([`WaitStrategy`]); [`qos`] holds
//! every QoS value; `catalogue` declares and opens the services ([`Services::open`]);
//! `ports` builds their ends; `error` says why one could not be made; `cleanup` removes
//! what a run left behind; `leftovers` finds the runs that died and left files.

pub mod agent_process;
mod catalogue;
mod cleanup;
mod error;
pub mod footprint;
pub mod futex;
mod instance;
mod leftovers;
mod listing;
mod node;
mod owner;
mod ports;
pub mod qos;
mod rendezvous;
mod run_id;
mod signals;
mod wait;
pub mod world_process;

pub use catalogue::{
    EventService, FrameService, Services, TickService, TopicService, delivered_states_service,
};
pub use cleanup::{CleanupError, RunCleanup, remove_run_resources, shared_memory_files};
pub use error::{Cause, ServiceError};
pub use instance::{Ipc, config};
pub use leftovers::{LeftoverRun, Leftovers, OWNERLESS_GRACE, RunState, find_leftovers};
pub use listing::{ListedService, ListingError, list_services, write_iox2_config};
pub use node::{create_agent_node, create_node};
pub use owner::{RunOwner, claim_run};
pub use ports::{
    EventListener, EventNotifier, FramePublisher, FrameReader, FrameSample, FrameSubscriber,
    TickPublisher, TickSample, TickSubscriber, TopicPublisher, TopicSubscriber,
    delivered_states_publisher, delivered_states_subscriber, send_slice,
};
pub use rendezvous::{Bell, LOG_AHEAD, OBSERVER_EVERY, Rendezvous};
pub use run_id::{RunFiles, RunId, RunIdError};
pub use signals::{IDLE_CHECK_INTERVAL, termination_requested, timed_wait, wake_on_time};
pub use wait::{DEFAULT_SPIN, Sleeper, WaitStrategy};

/// iceoryx2 types the processes handle when they use the ports.
pub use iceoryx2::port::listener::ListenerWaitError;
pub use iceoryx2::port::update_connections::{ConnectionFailure, UpdateConnections};
pub use iceoryx2::port::{ReceiveError, SendError};
pub use iceoryx2::prelude::{Node, PortFactory, ZeroCopySend};
