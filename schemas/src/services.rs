//! The shared-memory services of a run, declared once: names, payload types and every QoS
//! value. The world, every agent and the supervisor open them through [`Services::open`]
//! and build their ports with its methods, so both ends of every service agree by
//! construction.
//!
//! Every run has a [`RunId`]. Its services are named `swarm/<run>/<what>` and live in an
//! iceoryx2 instance of their own ([`config`]): a per-run file prefix and a per-run root
//! directory under the system temp dir, so parallel runs and parallel tests never see each
//! other. [`remove_run_resources`] removes what a finished or crashed run left behind.
//!
//! | service          | pattern                                | writers        | readers              |
//! |------------------|----------------------------------------|----------------|----------------------|
//! | `frame`          | `[VehicleState]` + `FrameHeader`       | world          | every agent, supervisor |
//! | `frame-ready`    | event                                  | world          | every agent, supervisor |
//! | `command`        | `Command`                              | every agent    | world, supervisor    |
//! | `command-ready`  | event                                  | every agent    | world                |
//! | `telemetry`      | `Telemetry`                            | every agent    | supervisor           |
//! | `world-events`   | `WorldEvent`                           | world          | supervisor           |
//! | `world-stats`    | `WorldStats`, once per run             | world          | supervisor           |
//! | `shutdown`       | event                                  | supervisor     | world, every agent   |
//!
//! Nothing is lost on the way to the supervisor: no service overflows safely and every
//! publisher blocks while a lossless reader's buffer is full (see [`qos`]). Frames to an
//! agent are the one exception: an agent only ever uses the newest frame, so when an
//! agent's (small) frame buffer is full — it is dead or far behind — the world drops that
//! frame for that agent instead of stalling the swarm.
//!
//! ## The supervisor's part
//!
//! 1. [`create_node`]`(run, "supervisor")`, then [`Services::open`] with the fleet size.
//! 2. Create its ports: [`Services::world_event_subscriber`],
//!    [`Services::world_stats_subscriber`], [`Services::command_subscriber`]`("supervisor")`,
//!    [`Services::telemetry_subscriber`], [`Services::frame_ready_listener`] and
//!    [`Services::shutdown_notifier`]; the frame subscriber
//!    ([`Services::frame_subscriber`]`(FrameReader::Supervisor)`) last, because the world
//!    starts frame 0 as soon as it sees it and every agent's. Best create it once
//!    [`Services::frame_publishers`] is 1: a subscriber attaches to the publishers that
//!    exist when it is made, and iceoryx2 holds a publisher back only for attached
//!    subscribers (an earlier one attaches on its first `receive`).
//! 3. Loop: sleep on `frame-ready` with `timed_wait`, at most [`IDLE_CHECK_INTERVAL`] at a
//!    time, and on every wake (timeouts too) drain every subscriber until `receive` gives
//!    `None`. Agents and the world block while the supervisor's buffers are full.
//! 4. The world publishes `WorldStats`, then the final frame ([`FrameHeader::FINAL`]),
//!    then notifies: once the final frame is in, drain every subscriber once more (all
//!    commands, telemetry and events are in by then) and notify `shutdown`. The world and
//!    the agents keep their ports until that (at most their shutdown timeout) and exit.
//! 5. To stop a run early, notify `shutdown` at any time: the world ends with `Stopped`
//!    at its next tick, the agents once they have been idle for [`IDLE_CHECK_INTERVAL`].
//! 6. After every process has exited, [`remove_run_resources`]: a clean run leaves empty
//!    directories and a management segment behind, a crashed one much more.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use iceoryx2_bb_posix::signal::SignalHandler;

use crate::wire::{Beacon, Command, FrameHeader, Telemetry, VehicleState, WorldEvent, WorldStats};

/// iceoryx2 types the processes handle when they use the ports.
pub use iceoryx2::port::listener::ListenerWaitError;
pub use iceoryx2::port::update_connections::{ConnectionFailure, UpdateConnections};
pub use iceoryx2::port::{ReceiveError, SendError};
pub use iceoryx2::prelude::PortFactory;

/// The iceoryx2 service type of every swarm service: inter-process, single-threaded ports.
pub type Ipc = ipc::Service;
/// The `frame` service.
pub type FrameService = publish_subscribe::PortFactory<Ipc, [VehicleState], FrameHeader>;
/// A publish-subscribe service without user header.
pub type TopicService<T> = publish_subscribe::PortFactory<Ipc, T, ()>;
/// An event service (`frame-ready`, `command-ready`, `shutdown`).
pub type EventService = event::PortFactory<Ipc>;
/// The world's frame publisher.
pub type FramePublisher = Publisher<Ipc, [VehicleState], FrameHeader>;
/// A frame reader.
pub type FrameSubscriber = Subscriber<Ipc, [VehicleState], FrameHeader>;
/// One received frame: `user_header()` is its [`FrameHeader`], `payload()` the states.
pub type FrameSample = Sample<Ipc, [VehicleState], FrameHeader>;
/// A publisher of a topic without user header.
pub type TopicPublisher<T> = Publisher<Ipc, T, ()>;
/// A subscriber of a topic without user header.
pub type TopicSubscriber<T> = Subscriber<Ipc, T, ()>;
/// The sending end of an event service.
pub type EventNotifier = Notifier<Ipc>;
/// The receiving end of an event service.
pub type EventListener = Listener<Ipc>;

/// Every QoS value of the swarm services, in one place. Counts that grow with the swarm
/// are computed from the vehicle count in [`Services::open`].
pub mod qos {
    use std::time::Duration;

    /// Ports and nodes reserved beyond the world, the agents and the supervisor on every
    /// service: room for a monitor, a replay tool or a test probe.
    pub const SPARE: usize = 2;
    /// Frames a lossless frame reader (the supervisor) can have queued before the world
    /// blocks: how far the log may lag behind the simulation.
    pub const FRAME_BUFFER: usize = 64;
    /// Frames an agent can have queued. An agent reads only the newest frame, so a full
    /// agent buffer means the agent is dead or far behind; the world then drops frames for
    /// that agent rather than block (see the module doc). Small, because the world's frame
    /// memory grows with agents × this.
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
    /// World events a reader can have queued, beyond two per vehicle (a tick can raise one
    /// event per agent).
    pub const WORLD_EVENT_BUFFER: usize = 64;
    /// Beacons a follower can have queued. It uses only the newest (from before its tick),
    /// and an overflowing buffer drops the oldest: a leader never waits for a follower.
    pub const BEACON_BUFFER: usize = 4;
    /// `WorldStats` is published once; room for it and a spare.
    pub const WORLD_STATS_BUFFER: usize = 2;
    /// No service keeps a history for late subscribers: everyone connects before frame 0.
    pub const HISTORY: usize = 0;
    /// Event services carry one event id, 0.
    pub const EVENT_ID_MAX: usize = 1;
    /// Default for how long a lossless publisher waits for a reader whose buffer stays full
    /// before it gives up with an error (the reader is taken for dead).
    pub const STALL_TIMEOUT: Duration = Duration::from_secs(10);
}

/// How often a process that sleeps on an event without getting one checks for
/// `shutdown` (a listener sleeps on one service only). Only an idle process wakes this
/// often: frames and commands wake it long before.
pub const IDLE_CHECK_INTERVAL: Duration = Duration::from_millis(100);

/// Sleeps on `listener` until an event comes or `timeout` passes; returns how many
/// notifications came (0: timeout). Use it instead of `Listener::timed_wait` with a
/// computed timeout: iceoryx2 0.10 hands the timeout to the socket in whole microseconds,
/// and a timeout below 1 µs becomes "no timeout", a wait that never ends. This rounds it
/// up to 1 µs.
pub fn timed_wait(listener: &EventListener, timeout: Duration) -> Result<u64, ListenerWaitError> {
    listener.timed_wait(|_| {}, timeout.max(MIN_WAIT))
}

/// The shortest timeout iceoryx2's listener honours.
const MIN_WAIT: Duration = Duration::from_micros(1);

/// Names an agent's ports carry; the world tells agents from lossless readers by it.
const AGENT_PORT_PREFIX: &str = "agent-";
/// Name of the supervisor's ports.
const SUPERVISOR_PORT: &str = "supervisor";

// ---------------------------------------------------------------------------------------
// Run ids

/// The id of one run: 1 to 40 characters of `a-z`, `0-9` and `-`. Every service and file
/// of the run carries it.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunId(String);

/// Why a string is not a run id.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunIdError {
    /// The id is empty.
    #[error("run id is empty (it takes 1 to {max} characters of a-z, 0-9 and -)", max = RunId::MAX_LEN)]
    Empty,
    /// The id is longer than [`RunId::MAX_LEN`].
    #[error("run id `{id}` has {len} characters, at most {max} are allowed", max = RunId::MAX_LEN)]
    TooLong { id: String, len: usize },
    /// The id has a character other than `a-z`, `0-9` and `-`.
    #[error("run id `{id}` has {found:?} at position {index}; only a-z, 0-9 and - are allowed")]
    BadCharacter {
        id: String,
        found: char,
        index: usize,
    },
}

impl RunId {
    /// The longest run id.
    pub const MAX_LEN: usize = 40;

    /// Checks `id` and makes it a run id.
    pub fn new(id: &str) -> Result<RunId, RunIdError> {
        if id.is_empty() {
            return Err(RunIdError::Empty);
        }
        let len = id.chars().count();
        if len > Self::MAX_LEN {
            return Err(RunIdError::TooLong {
                id: id.to_owned(),
                len,
            });
        }
        if let Some((index, found)) = id
            .chars()
            .enumerate()
            .find(|(_, c)| !matches!(c, 'a'..='z' | '0'..='9' | '-'))
        {
            return Err(RunIdError::BadCharacter {
                id: id.to_owned(),
                found,
                index,
            });
        }
        Ok(RunId(id.to_owned()))
    }

    /// A run id no other run on this machine has: process id, wall time in nanoseconds and
    /// a per-process counter, in hex.
    pub fn generate() -> RunId {
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let count = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        RunId(format!("{:x}-{nanos:x}-{count:x}", std::process::id()))
    }

    /// The id as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The full name of one of the run's services, `swarm/<run>/<what>`.
    pub fn service_name(&self, what: &str) -> String {
        format!("swarm/{}/{what}", self.0)
    }

    /// The prefix of every file of the run, in its root directory and in the shared-memory
    /// file system: `sw<hash>_` with a 64-bit FNV-1a hash of the id in hex. A hash rather
    /// than the id itself, because iceoryx2 puts event sockets at
    /// `<root>/<prefix><39-digit port id>.event` and a Unix socket path has at most 107
    /// bytes.
    pub fn file_prefix(&self) -> String {
        format!("sw{:016x}_", self.hash())
    }

    /// The run's iceoryx2 root directory: `swarm-<hash>` in the system temp dir (see
    /// [`RunId::file_prefix`]).
    pub fn root_dir(&self) -> PathBuf {
        std::env::temp_dir().join(format!("swarm-{:016x}", self.hash()))
    }

    /// FNV-1a, 64 bits: the same in every process and build.
    fn hash(&self) -> u64 {
        self.0.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl FromStr for RunId {
    type Err = RunIdError;

    fn from_str(s: &str) -> Result<RunId, RunIdError> {
        RunId::new(s)
    }
}

// ---------------------------------------------------------------------------------------
// Errors

/// A boxed iceoryx2 error, kept as the cause of a [`ServiceError`].
pub type Cause = Box<dyn std::error::Error + Send + Sync>;

/// Why a node, service or port of a run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// The iceoryx2 node of a process could not be created.
    #[error("node `{node}` of run {run} could not be created")]
    Node {
        run: RunId,
        node: String,
        #[source]
        source: Cause,
    },
    /// A service could not be opened or created, e.g. because a stale service of another
    /// configuration has the name.
    #[error("service `{service}` could not be opened")]
    Open {
        service: String,
        #[source]
        source: Cause,
    },
    /// A port of a service could not be created, e.g. because the service is full.
    #[error("the {port} of service `{service}` could not be created")]
    Port {
        service: String,
        port: String,
        #[source]
        source: Cause,
    },
}

fn open_error(service: &str) -> impl FnOnce(Cause) -> ServiceError + '_ {
    move |source| ServiceError::Open {
        service: service.to_owned(),
        source,
    }
}

fn port_error(service: &ServiceName, port: String) -> impl FnOnce(Cause) -> ServiceError + '_ {
    move |source| ServiceError::Port {
        service: service.as_str().to_owned(),
        port,
        source,
    }
}

fn cause<E: std::error::Error + Send + Sync + 'static>(e: E) -> Cause {
    Box::new(e)
}

// ---------------------------------------------------------------------------------------
// Configuration, nodes and signals

/// The iceoryx2 configuration of `run`: iceoryx2's defaults, except that every file the
/// run creates starts with [`RunId::file_prefix`] and lives under [`RunId::root_dir`] (or,
/// for shared memory, in the shared-memory file system with that prefix). Two runs with
/// different ids share nothing.
pub fn config(run: &RunId) -> Config {
    let mut config = Config::default();
    let root = run.root_dir();
    let mut root = root.to_string_lossy().into_owned();
    root.push(std::path::MAIN_SEPARATOR);
    // Neither can fail: a run id is short and of plain characters, and the temp dir is an
    // absolute path the system handed out.
    config.global.set_root_path(
        &Path::new(root.as_bytes()).expect("the temp dir and a run id form a valid path"),
    );
    config.global.prefix = FileName::new(run.file_prefix().as_bytes())
        .expect("a run id forms a valid file name prefix");
    config.global.node.cleanup_dead_nodes_on_creation = true;
    config.global.node.cleanup_dead_nodes_on_destruction = true;
    config.global.service.cleanup_dead_nodes_on_open = true;
    config
}

/// Creates the iceoryx2 node `name` of `run` (`world`, `agent-<id>` or `supervisor`), with
/// iceoryx2's SIGINT/SIGTERM handling installed so [`termination_requested`] sees them.
pub fn create_node(run: &RunId, name: &str) -> Result<Node<Ipc>, ServiceError> {
    let node_error = |source: Cause| ServiceError::Node {
        run: run.clone(),
        node: name.to_owned(),
        source,
    };
    let node_name = NodeName::new(name).map_err(|e| node_error(cause(e)))?;
    // Installs iceoryx2's handler (it is installed on first use).
    termination_requested();
    NodeBuilder::new()
        .name(&node_name)
        .config(&config(run))
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<Ipc>()
        .map_err(|e: NodeCreationFailure| node_error(cause(e)))
}

static TERMINATION: AtomicBool = AtomicBool::new(false);

/// Whether this process got SIGINT or SIGTERM. iceoryx2's signal handler records the
/// signal and forgets it once asked; this remembers it, so every loop and every blocked
/// publisher of the process sees it.
pub fn termination_requested() -> bool {
    if TERMINATION.load(Ordering::Relaxed) {
        return true;
    }
    if SignalHandler::termination_requested() {
        TERMINATION.store(true, Ordering::Relaxed);
        return true;
    }
    false
}

// ---------------------------------------------------------------------------------------
// The services

/// Who reads frames, which decides the name and buffer of its frame subscriber.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameReader {
    /// Agent `id`: a small buffer, and frames may be dropped for it when it is full.
    Agent(u32),
    /// The supervisor, or any other reader that must see every frame.
    Supervisor,
}

impl FrameReader {
    fn port_name(self) -> String {
        match self {
            FrameReader::Agent(id) => agent_port_name(id),
            FrameReader::Supervisor => SUPERVISOR_PORT.to_owned(),
        }
    }
}

fn agent_port_name(id: u32) -> String {
    format!("{AGENT_PORT_PREFIX}{id}")
}

/// Parses `agent-<id>`.
fn agent_of_port(name: &str) -> Option<u32> {
    name.strip_prefix(AGENT_PORT_PREFIX)?.parse().ok()
}

/// Every service of a run, opened (or created) with the QoS of [`qos`] for a swarm of
/// `vehicles`. Build ports with the methods; they set every port-level QoS value.
#[derive(Debug)]
pub struct Services {
    pub run: RunId,
    pub vehicles: usize,
    pub frame: FrameService,
    pub frame_ready: EventService,
    pub command: TopicService<Command>,
    pub command_ready: EventService,
    pub telemetry: TopicService<Telemetry>,
    pub world_events: TopicService<WorldEvent>,
    pub world_stats: TopicService<WorldStats>,
    /// Every leader's beacons, losslessly to the supervisor (the log).
    pub beacon_log: TopicService<Beacon>,
    pub shutdown: EventService,
    /// Frame subscribers that must get every frame, fixed by
    /// [`Services::fix_lossless_frame_readers`]; shared with the frame publisher's
    /// backpressure handler.
    lossless_frame_readers: Arc<OnceLock<Vec<u128>>>,
}

impl Services {
    /// Opens, or creates if it is the first, every service of `run` for `vehicles`
    /// vehicles. Every process of the run must pass the same `vehicles`.
    pub fn open(node: &Node<Ipc>, run: &RunId, vehicles: usize) -> Result<Services, ServiceError> {
        let vehicles = vehicles.max(1);
        // The world, the supervisor, every agent, and spares.
        let nodes = vehicles + 2 + qos::SPARE;
        let frame = {
            let name = run.service_name("frame");
            node.service_builder(&service_name(&name)?)
                .publish_subscribe::<[VehicleState]>()
                .user_header::<FrameHeader>()
                .enable_safe_overflow(false)
                .history_size(qos::HISTORY)
                .subscriber_max_buffer_size(qos::FRAME_BUFFER)
                .subscriber_max_borrowed_samples(qos::MAX_BORROWED)
                .max_publishers(1 + qos::SPARE)
                .max_subscribers(vehicles + 1 + qos::SPARE)
                .max_nodes(nodes)
                .open_or_create()
                .map_err(|e| open_error(&name)(cause(e)))?
        };
        let command = topic::<Command>(
            node,
            run,
            "command",
            qos::COMMAND_BUFFER,
            vehicles + qos::SPARE,
            2 + qos::SPARE,
            nodes,
        )?;
        let telemetry = topic::<Telemetry>(
            node,
            run,
            "telemetry",
            qos::TELEMETRY_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
            nodes,
        )?;
        let world_events = topic::<WorldEvent>(
            node,
            run,
            "world-events",
            qos::WORLD_EVENT_BUFFER + 2 * vehicles,
            1 + qos::SPARE,
            1 + qos::SPARE,
            nodes,
        )?;
        let beacon_log = topic::<Beacon>(
            node,
            run,
            "beacon-log",
            qos::TELEMETRY_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
            nodes,
        )?;
        let world_stats = topic::<WorldStats>(
            node,
            run,
            "world-stats",
            qos::WORLD_STATS_BUFFER,
            1 + qos::SPARE,
            1 + qos::SPARE,
            nodes,
        )?;
        Ok(Services {
            run: run.clone(),
            vehicles,
            frame,
            frame_ready: event_service(
                node,
                run,
                "frame-ready",
                1 + qos::SPARE,
                vehicles + 1 + qos::SPARE,
                nodes,
            )?,
            command,
            command_ready: event_service(
                node,
                run,
                "command-ready",
                vehicles + qos::SPARE,
                1 + qos::SPARE,
                nodes,
            )?,
            telemetry,
            world_events,
            world_stats,
            beacon_log,
            shutdown: event_service(
                node,
                run,
                "shutdown",
                1 + qos::SPARE,
                vehicles + 1 + qos::SPARE,
                nodes,
            )?,
            lossless_frame_readers: Arc::new(OnceLock::new()),
        })
    }

    /// The world's frame publisher: slices of exactly `vehicles` states. Create it before
    /// any reader subscribes: a subscriber attaches to the publishers that exist when it
    /// is created, and iceoryx2 blocks a publisher only for attached subscribers (one
    /// created earlier attaches on its first `receive`). Then, once the readers are there,
    /// [`Services::fix_lossless_frame_readers`]: those readers block the publisher while
    /// their buffer is full (up to `stall`, then sending fails); agents, and readers that
    /// come later, have frames dropped instead. Until then every reader is lossless.
    pub fn frame_publisher(&self, stall: Duration) -> Result<FramePublisher, ServiceError> {
        let slots = self.vehicles * (qos::AGENT_FRAME_BUFFER + qos::MAX_BORROWED)
            + (1 + qos::SPARE) * (qos::FRAME_BUFFER + qos::MAX_BORROWED)
            + qos::MAX_LOANED;
        let lossless = Arc::clone(&self.lossless_frame_readers);
        self.frame
            .publisher_builder()
            .name(&port_name("world")?)
            .initial_max_slice_len(self.vehicles)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(qos::MAX_LOANED)
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            // The worst case assumes every subscriber asks for FRAME_BUFFER; agents ask for
            // AGENT_FRAME_BUFFER, so this many samples suffice and the segment stays small
            // for large swarms.
            .override_sample_preallocation(move |worst| worst.min(slots))
            .set_backpressure_handler(move |info: &BackpressureInfo| match lossless.get() {
                Some(readers) if !readers.contains(&info.receiver_port_id) => {
                    BackpressureAction::DiscardData
                }
                _ => block_unless_stalled(info, stall),
            })
            .create()
            .map_err(|e| port_error(self.frame.name(), "frame publisher".into())(cause(e)))
    }

    /// Fixes the frame subscribers connected now that are not agents (the supervisor) as
    /// the readers that must get every frame; returns how many there are. Only the first
    /// call counts.
    pub fn fix_lossless_frame_readers(&self) -> usize {
        let mut lossless = Vec::with_capacity(1 + qos::SPARE);
        self.frame.dynamic_config().list_subscribers(|details| {
            if agent_of_port(details.subscriber_name.as_str()).is_none() {
                lossless.push(details.subscriber_id.value());
            }
            CallbackProgression::Continue
        });
        let _ = self.lossless_frame_readers.set(lossless);
        self.lossless_frame_readers.get().map_or(0, Vec::len)
    }

    /// A frame subscriber for `reader`.
    pub fn frame_subscriber(&self, reader: FrameReader) -> Result<FrameSubscriber, ServiceError> {
        let buffer = match reader {
            FrameReader::Agent(_) => qos::AGENT_FRAME_BUFFER,
            FrameReader::Supervisor => qos::FRAME_BUFFER,
        };
        let name = reader.port_name();
        self.frame
            .subscriber_builder()
            .name(&port_name(&name)?)
            .buffer_size(buffer)
            .history_request(qos::HISTORY)
            .create()
            .map_err(|e| {
                port_error(self.frame.name(), format!("frame subscriber `{name}`"))(cause(e))
            })
    }

    /// Agent `agent`'s command publisher; blocks while a reader's buffer is full, up to
    /// `stall`.
    pub fn command_publisher(
        &self,
        agent: u32,
        stall: Duration,
    ) -> Result<TopicPublisher<Command>, ServiceError> {
        lossless_publisher(&self.command, &agent_port_name(agent), stall)
    }

    /// A command subscriber, named `reader` (`world` or `supervisor`).
    pub fn command_subscriber(
        &self,
        reader: &str,
    ) -> Result<TopicSubscriber<Command>, ServiceError> {
        topic_subscriber(&self.command, reader, qos::COMMAND_BUFFER)
    }

    /// Agent `agent`'s telemetry publisher; blocks while the reader's buffer is full, up to
    /// `stall`.
    pub fn telemetry_publisher(
        &self,
        agent: u32,
        stall: Duration,
    ) -> Result<TopicPublisher<Telemetry>, ServiceError> {
        lossless_publisher(&self.telemetry, &agent_port_name(agent), stall)
    }

    /// The supervisor's telemetry subscriber.
    pub fn telemetry_subscriber(&self) -> Result<TopicSubscriber<Telemetry>, ServiceError> {
        topic_subscriber(&self.telemetry, SUPERVISOR_PORT, qos::TELEMETRY_BUFFER)
    }

    /// The beacon service of group leader `leader`, opened (or created) through `node`:
    /// one publisher, the leader, and a subscriber per follower. Unlike the other topics
    /// it overflows safely (module `qos`, [`qos::BEACON_BUFFER`]).
    pub fn beacon(
        &self,
        node: &Node<Ipc>,
        leader: u32,
    ) -> Result<TopicService<Beacon>, ServiceError> {
        let name = self.run.service_name(&format!("beacon-{leader}"));
        node.service_builder(&service_name(&name)?)
            .publish_subscribe::<Beacon>()
            .enable_safe_overflow(true)
            .history_size(qos::HISTORY)
            .subscriber_max_buffer_size(qos::BEACON_BUFFER)
            .subscriber_max_borrowed_samples(qos::MAX_BORROWED)
            .max_publishers(1 + qos::SPARE)
            .max_subscribers(self.vehicles + qos::SPARE)
            .max_nodes(self.vehicles + 2 + qos::SPARE)
            .open_or_create()
            .map_err(|e| open_error(&name)(cause(e)))
    }

    /// The leader's publisher on its `beacon` service; never blocks.
    pub fn beacon_publisher(
        beacon: &TopicService<Beacon>,
        leader: u32,
    ) -> Result<TopicPublisher<Beacon>, ServiceError> {
        let name = agent_port_name(leader);
        beacon
            .publisher_builder()
            .name(&port_name(&name)?)
            .max_loaned_samples(qos::MAX_LOANED)
            .create()
            .map_err(|e| port_error(beacon.name(), format!("publisher `{name}`"))(cause(e)))
    }

    /// Group leader `leader`'s publisher of its beacons for the log; blocks while the
    /// supervisor's buffer is full, up to `stall`, like telemetry. (The followers' own
    /// `beacon` services drop the oldest instead, so they cannot serve a complete log.)
    pub fn beacon_log_publisher(
        &self,
        leader: u32,
        stall: Duration,
    ) -> Result<TopicPublisher<Beacon>, ServiceError> {
        lossless_publisher(&self.beacon_log, &agent_port_name(leader), stall)
    }

    /// The supervisor's subscriber to every leader's beacons for the log.
    pub fn beacon_log_subscriber(&self) -> Result<TopicSubscriber<Beacon>, ServiceError> {
        topic_subscriber(&self.beacon_log, SUPERVISOR_PORT, qos::TELEMETRY_BUFFER)
    }

    /// Follower `follower`'s subscriber on a `beacon` service.
    pub fn beacon_subscriber(
        beacon: &TopicService<Beacon>,
        follower: u32,
    ) -> Result<TopicSubscriber<Beacon>, ServiceError> {
        topic_subscriber(beacon, &agent_port_name(follower), qos::BEACON_BUFFER)
    }

    /// The world's event publisher; blocks while a reader's buffer is full, up to `stall`.
    pub fn world_event_publisher(
        &self,
        stall: Duration,
    ) -> Result<TopicPublisher<WorldEvent>, ServiceError> {
        lossless_publisher(&self.world_events, "world", stall)
    }

    /// The supervisor's world-event subscriber.
    pub fn world_event_subscriber(&self) -> Result<TopicSubscriber<WorldEvent>, ServiceError> {
        topic_subscriber(
            &self.world_events,
            SUPERVISOR_PORT,
            qos::WORLD_EVENT_BUFFER + 2 * self.vehicles,
        )
    }

    /// The world's stats publisher; blocks while a reader's buffer is full, up to `stall`.
    pub fn world_stats_publisher(
        &self,
        stall: Duration,
    ) -> Result<TopicPublisher<WorldStats>, ServiceError> {
        lossless_publisher(&self.world_stats, "world", stall)
    }

    /// The supervisor's world-stats subscriber.
    pub fn world_stats_subscriber(&self) -> Result<TopicSubscriber<WorldStats>, ServiceError> {
        topic_subscriber(&self.world_stats, SUPERVISOR_PORT, qos::WORLD_STATS_BUFFER)
    }

    /// The world's `frame-ready` notifier.
    pub fn frame_ready_notifier(&self) -> Result<EventNotifier, ServiceError> {
        notifier(&self.frame_ready, "world")
    }

    /// A `frame-ready` listener, named `reader` (`agent-<id>` or `supervisor`).
    pub fn frame_ready_listener(&self, reader: FrameReader) -> Result<EventListener, ServiceError> {
        listener(&self.frame_ready, &reader.port_name())
    }

    /// Agent `agent`'s `command-ready` notifier.
    pub fn command_ready_notifier(&self, agent: u32) -> Result<EventNotifier, ServiceError> {
        notifier(&self.command_ready, &agent_port_name(agent))
    }

    /// The world's `command-ready` listener.
    pub fn command_ready_listener(&self) -> Result<EventListener, ServiceError> {
        listener(&self.command_ready, "world")
    }

    /// The supervisor's `shutdown` notifier.
    pub fn shutdown_notifier(&self) -> Result<EventNotifier, ServiceError> {
        notifier(&self.shutdown, SUPERVISOR_PORT)
    }

    /// A `shutdown` listener, named `reader` (`world` or `agent-<id>`).
    pub fn shutdown_listener(&self, reader: &str) -> Result<EventListener, ServiceError> {
        listener(&self.shutdown, reader)
    }

    /// Agents whose frame subscriber is connected, and whether a reader that is no agent
    /// (the supervisor) is: what the world waits for before frame 0. `present[id]` is set
    /// for each connected agent; `present` must have one entry per vehicle.
    pub fn connected_frame_readers(&self, present: &mut [bool]) -> bool {
        present.iter_mut().for_each(|p| *p = false);
        let mut supervisor = false;
        self.frame.dynamic_config().list_subscribers(|details| {
            match agent_of_port(details.subscriber_name.as_str()) {
                Some(id) => {
                    if let Some(p) = present.get_mut(id as usize) {
                        *p = true;
                    }
                }
                None => supervisor = true,
            }
            CallbackProgression::Continue
        });
        supervisor
    }

    /// Frame publishers connected so far: 1 once the world is up.
    pub fn frame_publishers(&self) -> usize {
        self.frame.dynamic_config().number_of_publishers()
    }

    /// Command publishers connected so far.
    pub fn command_publishers(&self) -> usize {
        self.command.dynamic_config().number_of_publishers()
    }
}

fn service_name(name: &str) -> Result<ServiceName, ServiceError> {
    ServiceName::new(name).map_err(|e| open_error(name)(cause(e)))
}

fn port_name(name: &str) -> Result<PortName, ServiceError> {
    PortName::new(name).map_err(|e| ServiceError::Port {
        service: String::new(),
        port: format!("port `{name}`"),
        source: cause(e),
    })
}

fn topic<T: std::fmt::Debug + ZeroCopySend>(
    node: &Node<Ipc>,
    run: &RunId,
    what: &str,
    buffer: usize,
    publishers: usize,
    subscribers: usize,
    nodes: usize,
) -> Result<TopicService<T>, ServiceError> {
    let name = run.service_name(what);
    node.service_builder(&service_name(&name)?)
        .publish_subscribe::<T>()
        .enable_safe_overflow(false)
        .history_size(qos::HISTORY)
        .subscriber_max_buffer_size(buffer)
        .subscriber_max_borrowed_samples(qos::MAX_BORROWED)
        .max_publishers(publishers)
        .max_subscribers(subscribers)
        .max_nodes(nodes)
        .open_or_create()
        .map_err(|e| open_error(&name)(cause(e)))
}

fn event_service(
    node: &Node<Ipc>,
    run: &RunId,
    what: &str,
    notifiers: usize,
    listeners: usize,
    nodes: usize,
) -> Result<EventService, ServiceError> {
    let name = run.service_name(what);
    node.service_builder(&service_name(&name)?)
        .event()
        .max_notifiers(notifiers)
        .max_listeners(listeners)
        .max_nodes(nodes)
        .event_id_max_value(qos::EVENT_ID_MAX)
        .disable_deadline()
        .disable_notifier_created_event()
        .disable_notifier_dropped_event()
        .disable_notifier_dead_event()
        .open_or_create()
        .map_err(|e| open_error(&name)(cause(e)))
}

/// Block (retry) while the reader's buffer is full, until a termination signal or `stall`.
fn block_unless_stalled(info: &BackpressureInfo, stall: Duration) -> BackpressureAction {
    if info.elapsed_time > stall || termination_requested() {
        BackpressureAction::DiscardDataAndFail
    } else {
        BackpressureAction::Retry
    }
}

fn lossless_publisher<T: std::fmt::Debug + ZeroCopySend>(
    service: &TopicService<T>,
    name: &str,
    stall: Duration,
) -> Result<TopicPublisher<T>, ServiceError> {
    service
        .publisher_builder()
        .name(&port_name(name)?)
        .max_loaned_samples(qos::MAX_LOANED)
        .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
        .set_backpressure_handler(move |info: &BackpressureInfo| block_unless_stalled(info, stall))
        .create()
        .map_err(|e| port_error(service.name(), format!("publisher `{name}`"))(cause(e)))
}

fn topic_subscriber<T: std::fmt::Debug + ZeroCopySend>(
    service: &TopicService<T>,
    name: &str,
    buffer: usize,
) -> Result<TopicSubscriber<T>, ServiceError> {
    service
        .subscriber_builder()
        .name(&port_name(name)?)
        .buffer_size(buffer)
        .history_request(qos::HISTORY)
        .create()
        .map_err(|e| port_error(service.name(), format!("subscriber `{name}`"))(cause(e)))
}

fn notifier(service: &EventService, name: &str) -> Result<EventNotifier, ServiceError> {
    service
        .notifier_builder()
        .name(&port_name(name)?)
        .default_event_id(EventId::new(0))
        .create()
        .map_err(|e| port_error(service.name(), format!("notifier `{name}`"))(cause(e)))
}

fn listener(service: &EventService, name: &str) -> Result<EventListener, ServiceError> {
    service
        .listener_builder()
        .name(&port_name(name)?)
        .create()
        .map_err(|e| port_error(service.name(), format!("listener `{name}`"))(cause(e)))
}

// ---------------------------------------------------------------------------------------
// Cleanup

/// What [`remove_run_resources`] removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunCleanup {
    /// Dead nodes whose stale resources iceoryx2 removed.
    pub dead_nodes: u64,
    /// Files and directories removed afterwards.
    pub files: usize,
}

/// Why the resources of a run could not be removed.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    /// Processes of the run are still alive; removing their files would break them.
    #[error("run {run} is still running: node(s) {} alive", alive.join(", "))]
    StillRunning { run: RunId, alive: Vec<String> },
    /// iceoryx2 could not list or clean the run's nodes.
    #[error("the nodes of run {run} could not be cleaned up")]
    Nodes {
        run: RunId,
        #[source]
        source: Cause,
    },
    /// A file of the run could not be removed.
    #[error("{} of run {run} could not be removed", path.display())]
    Remove {
        run: RunId,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// How long to wait for another process that is cleaning up the same dead node.
const CLEANUP_TIMEOUT: Duration = Duration::from_secs(1);

/// Removes everything a finished or crashed run left: the stale resources of its dead
/// nodes (through iceoryx2, which also takes them out of every service), then any file of
/// the run still in the shared-memory file system and the run's root directory. Refuses,
/// and removes nothing, while a node of the run is alive.
pub fn remove_run_resources(run: &RunId) -> Result<RunCleanup, CleanupError> {
    let config = config(run);
    let root = run.root_dir();
    let mut cleanup = RunCleanup::default();
    if root.exists() {
        let mut alive = Vec::new();
        let mut dead = Vec::new();
        Node::<Ipc>::list(&config, |state| {
            match state {
                NodeState::Alive(view) => alive.push(node_label(&view)),
                NodeState::Dead(view) => dead.push(view),
                NodeState::Inaccessible(id) | NodeState::Undefined(id) => {
                    alive.push(format!("{id:?} (state unknown)"))
                }
            }
            CallbackProgression::Continue
        })
        .map_err(|e| CleanupError::Nodes {
            run: run.clone(),
            source: cause(e),
        })?;
        if !alive.is_empty() {
            return Err(CleanupError::StillRunning {
                run: run.clone(),
                alive,
            });
        }
        for view in dead {
            view.blocking_remove_stale_resources(CLEANUP_TIMEOUT)
                .map_err(|e| CleanupError::Nodes {
                    run: run.clone(),
                    source: cause(e),
                })?;
            cleanup.dead_nodes += 1;
        }
    }
    let remove = |path: PathBuf, result: std::io::Result<()>| match result {
        Ok(()) => Ok(1),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(0),
        Err(source) => Err(CleanupError::Remove {
            run: run.clone(),
            path,
            source,
        }),
    };
    for path in shared_memory_files(run) {
        cleanup.files += remove(path.clone(), std::fs::remove_file(&path))?;
    }
    if root.exists() {
        cleanup.files += remove(root.clone(), std::fs::remove_dir_all(&root))?;
    }
    Ok(cleanup)
}

fn node_label<V: iceoryx2::node::NodeView>(view: &V) -> String {
    match view.details() {
        Some(details) => format!(
            "`{}` (pid {})",
            details.name().as_str(),
            details.process_id().value()
        ),
        None => format!("{:?}", view.id()),
    }
}

/// The run's files in the shared-memory file system (POSIX shared memory on Linux).
pub fn shared_memory_files(run: &RunId) -> Vec<PathBuf> {
    let prefix = run.file_prefix();
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    entries
        .filter_map(Result::ok)
        .filter(|entry| entry.file_name().to_string_lossy().starts_with(&prefix))
        .map(|entry| entry.path())
        .collect()
}

/// Where Linux keeps POSIX shared memory objects.
const SHM_DIR: &str = "/dev/shm";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_ids_take_only_lowercase_digits_and_dashes() {
        assert!(RunId::new("c1-goal-2").is_ok());
        assert_eq!(RunId::new(""), Err(RunIdError::Empty));
        assert!(matches!(
            RunId::new("Run"),
            Err(RunIdError::BadCharacter {
                found: 'R',
                index: 0,
                ..
            })
        ));
        assert!(matches!(
            RunId::new("a/b"),
            Err(RunIdError::BadCharacter { found: '/', .. })
        ));
        assert!(RunId::new(&"a".repeat(40)).is_ok());
        assert!(matches!(
            RunId::new(&"a".repeat(41)),
            Err(RunIdError::TooLong { len: 41, .. })
        ));
    }

    #[test]
    fn generated_run_ids_are_valid_and_unique() {
        let (a, b) = (RunId::generate(), RunId::generate());
        assert_ne!(a, b);
        assert_eq!(RunId::new(a.as_str()), Ok(a.clone()));
        assert_eq!(a.service_name("frame"), format!("swarm/{a}/frame"));
    }

    #[test]
    fn services_open_from_two_nodes_and_leave_nothing_behind() {
        let run = RunId::generate();
        {
            let world = create_node(&run, "world").unwrap();
            let agent = create_node(&run, "agent-0").unwrap();
            let from_world = Services::open(&world, &run, 3).unwrap();
            let from_agent = Services::open(&agent, &run, 3).unwrap();
            let frames = from_agent.frame_subscriber(FrameReader::Agent(0)).unwrap();
            let _log = from_world
                .frame_subscriber(FrameReader::Supervisor)
                .unwrap();
            let publisher = from_world.frame_publisher(qos::STALL_TIMEOUT).unwrap();
            let listener = from_agent
                .frame_ready_listener(FrameReader::Agent(0))
                .unwrap();
            let notifier = from_world.frame_ready_notifier().unwrap();
            let header = FrameHeader {
                tick: 7,
                sim_time_ns: 14,
                flags: FrameHeader::FINAL,
            };
            let mut sample = publisher.loan_slice_uninit(3).unwrap();
            *sample.user_header_mut() = header;
            let states: Vec<VehicleState> = (0..3)
                .map(|id| VehicleState {
                    id,
                    ..VehicleState::default()
                })
                .collect();
            assert_eq!(sample.write_from_slice(&states).send().unwrap(), 2);
            notifier.notify().unwrap();
            assert_eq!(
                listener.timed_wait(|_| {}, Duration::from_secs(1)).unwrap(),
                1
            );
            let received = frames.receive().unwrap().unwrap();
            assert_eq!(
                (*received.user_header(), received.payload()),
                (header, &states[..])
            );
            let mut present = [false; 3];
            assert!(from_world.connected_frame_readers(&mut present));
            assert_eq!(present, [true, false, false]);
            assert!(run.root_dir().exists());
            assert!(!shared_memory_files(&run).is_empty());
        }
        // Dropped cleanly, iceoryx2 leaves empty directories and the instance's global
        // management segment.
        let cleanup = remove_run_resources(&run).unwrap();
        assert_eq!(cleanup.dead_nodes, 0);
        assert!(cleanup.files >= 1);
        assert!(!run.root_dir().exists());
        assert!(shared_memory_files(&run).is_empty());
    }

    #[test]
    fn timed_wait_with_a_sub_microsecond_timeout_returns() {
        // Regression: iceoryx2 0.10 turns a timeout below 1 µs into "wait forever".
        let run = RunId::generate();
        let (done, finished) = std::sync::mpsc::channel();
        let waiter_run = run.clone();
        let waiter = std::thread::spawn(move || {
            let node = create_node(&waiter_run, "world").unwrap();
            let services = Services::open(&node, &waiter_run, 1).unwrap();
            let listener = services.command_ready_listener().unwrap();
            let woken = timed_wait(&listener, Duration::from_nanos(300)).unwrap();
            done.send(woken).unwrap();
        });
        assert_eq!(finished.recv_timeout(Duration::from_secs(5)), Ok(0));
        waiter.join().unwrap();
        remove_run_resources(&run).unwrap();
    }

    #[test]
    fn cleanup_refuses_while_a_node_of_the_run_lives() {
        let run = RunId::generate();
        let node = create_node(&run, "supervisor").unwrap();
        let _services = Services::open(&node, &run, 1).unwrap();
        let refused = remove_run_resources(&run);
        assert!(
            matches!(&refused, Err(CleanupError::StillRunning { alive, .. }) if alive.len() == 1),
            "{refused:?}"
        );
        assert!(refused.unwrap_err().to_string().contains("`supervisor`"));
        drop(_services);
        drop(node);
        remove_run_resources(&run).unwrap();
        assert!(!run.root_dir().exists());
    }

    const CRASH_ENV: &str = "SWARM_TEST_CRASH_RUN";

    /// Run by `a_crashed_run_is_cleaned_up_completely` in a child process: opens a run
    /// with ports and a sample in flight, then exits without running any destructor.
    #[test]
    #[ignore = "a helper process of a_crashed_run_is_cleaned_up_completely"]
    fn crashing_process() {
        let Ok(run) = std::env::var(CRASH_ENV) else {
            return;
        };
        let run = RunId::new(&run).unwrap();
        let node = create_node(&run, "world").unwrap();
        let services = Services::open(&node, &run, 2).unwrap();
        let _frames = services.frame_subscriber(FrameReader::Supervisor).unwrap();
        let _listener = services
            .frame_ready_listener(FrameReader::Supervisor)
            .unwrap();
        let publisher = services.frame_publisher(qos::STALL_TIMEOUT).unwrap();
        let commands = services.command_publisher(0, qos::STALL_TIMEOUT).unwrap();
        let _command_reader = services.command_subscriber("world").unwrap();
        let sample = publisher.loan_slice_uninit(2).unwrap();
        sample
            .write_from_fn(|_| VehicleState::default())
            .send()
            .unwrap();
        commands.send_copy(Command::force(0, 0, [0.0; 3])).unwrap();
        services.frame_ready_notifier().unwrap().notify().unwrap();
        std::process::exit(3);
    }

    #[test]
    fn a_crashed_run_is_cleaned_up_completely() {
        let run = RunId::generate();
        let status = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "services::tests::crashing_process", "--ignored"])
            .env(CRASH_ENV, run.as_str())
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(3), "the helper process failed");
        assert!(!shared_memory_files(&run).is_empty());
        let cleanup = remove_run_resources(&run).unwrap();
        assert_eq!(cleanup.dead_nodes, 1);
        assert!(!run.root_dir().exists());
        assert!(shared_memory_files(&run).is_empty());
    }
}
