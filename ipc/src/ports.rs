//! The ports on the services of a run: one method of [`Services`] per end of every
//! service, setting every port-level QoS value, and the queries of who is connected. Port
//! names tell the world's readers apart: agents' ports are `agent-<id>`, the supervisor's
//! `supervisor`.

use std::sync::{Arc, OnceLock};
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo, SendError};
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::dynamic_config::publish_subscribe::SubscriberDetails;
use iceoryx2::service::port_factory::publish_subscribe;
use iceoryx2::service::port_factory::publisher::PortFactoryPublisher;

use super::error::{cause, port_error};
use super::{
    EventService, Ipc, ServiceError, Services, TickService, TopicService, qos,
    termination_requested,
};
use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, Crash, FrameHeader, SentCommand,
    StateDelivery, Telemetry, VehicleState, VehicleTruth, WorldEvent, WorldStats,
};

/// The world's publisher of per-tick slices.
pub type TickPublisher<T> = Publisher<Ipc, [T], FrameHeader>;
/// A reader of per-tick slices.
pub type TickSubscriber<T> = Subscriber<Ipc, [T], FrameHeader>;
/// The world's frame publisher.
pub type FramePublisher = TickPublisher<VehicleState>;
/// A frame reader.
pub type FrameSubscriber = TickSubscriber<VehicleState>;
/// One received per-tick slice: `user_header()` is its [`FrameHeader`].
pub type TickSample<T> = Sample<Ipc, [T], FrameHeader>;
/// One received frame: `user_header()` is its [`FrameHeader`], `payload()` the states.
pub type FrameSample = TickSample<VehicleState>;
/// A publisher of a topic without user header.
pub type TopicPublisher<T> = Publisher<Ipc, T, ()>;
/// A subscriber of a topic without user header.
pub type TopicSubscriber<T> = Subscriber<Ipc, T, ()>;
/// The sending end of an event service.
pub type EventNotifier = Notifier<Ipc>;
/// The receiving end of an event service.
pub type EventListener = Listener<Ipc>;

/// Names an agent's ports carry; the world tells agents from lossless readers by it.
const AGENT_PORT_PREFIX: &str = "agent-";
/// Name of the supervisor's ports.
const SUPERVISOR_PORT: &str = "supervisor";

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

impl Services {
    /// The world's frame publisher: slices of exactly `vehicles` states. Create it before
    /// any reader subscribes: a subscriber attaches to the publishers that exist when it
    /// is created, and iceoryx2 blocks a publisher only for attached subscribers (one
    /// created earlier attaches on its first `receive`). Then, once the readers are there,
    /// [`Services::fix_lossless_readers`]: those readers block the publisher while
    /// their buffer is full (up to `stall`, then sending fails); agents, and readers that
    /// come later, have frames dropped instead. Until then every reader is lossless.
    pub fn frame_publisher(&self, stall: Duration) -> Result<FramePublisher, ServiceError> {
        let lossless = Arc::clone(&self.lossless_frame_readers);
        agents_drop_publisher(&self.frame, self.vehicles, self.vehicles, lossless, stall)
    }

    /// The world's publisher of the beacons it delivers with each frame: slices of at
    /// most [`Services::delivered_beacons_per_sample`] (more go in further samples). Like
    /// the frame publisher, it blocks for the lossless readers (the log) and drops samples
    /// for an agent whose buffer is full.
    pub fn delivered_beacon_publisher(
        &self,
        stall: Duration,
    ) -> Result<TickPublisher<Beacon>, ServiceError> {
        let lossless = Arc::clone(&self.lossless_beacon_readers);
        let len = self.delivered_beacons_per_sample();
        agents_drop_publisher(&self.delivered_beacons, len, self.vehicles, lossless, stall)
    }

    /// Most delivered beacons in one sample: two copies per vehicle (a follower's beacons
    /// bunch when a jittered link lets one through late).
    pub fn delivered_beacons_per_sample(&self) -> usize {
        2 * self.vehicles
    }

    /// Fixes the subscribers of `frame` and `delivered-beacons` connected now that are not
    /// agents (the supervisor) as the readers that must get everything; returns how many
    /// frame readers that is. Only the first call counts.
    pub fn fix_lossless_readers(&self) -> usize {
        fix_lossless(&self.lossless_beacon_readers, |each| {
            self.delivered_beacons
                .dynamic_config()
                .list_subscribers(each)
        });
        fix_lossless(&self.lossless_frame_readers, |each| {
            self.frame.dynamic_config().list_subscribers(each)
        })
    }

    /// A `delivered-beacons` subscriber for `reader` (a follower, or the log).
    pub fn delivered_beacon_subscriber(
        &self,
        reader: FrameReader,
    ) -> Result<TickSubscriber<Beacon>, ServiceError> {
        reader_subscriber(&self.delivered_beacons, reader)
    }

    /// The world's publisher of the commands it applied in each tick: slices of at most
    /// [`Services::applied_commands_per_sample`]; blocks for a full reader, up to `stall`.
    pub fn applied_commands_publisher(
        &self,
        stall: Duration,
    ) -> Result<TickPublisher<AppliedCommand>, ServiceError> {
        tick_publisher(
            &self.applied_commands,
            self.applied_commands_per_sample(),
            stall,
        )
    }

    /// Most applied commands in one sample: two per vehicle (in realtime an agent's late
    /// command and its current one can both land in a period); more go in further samples.
    pub fn applied_commands_per_sample(&self) -> usize {
        2 * self.vehicles
    }

    /// The supervisor's subscriber to the applied commands.
    pub fn applied_commands_subscriber(
        &self,
    ) -> Result<TickSubscriber<AppliedCommand>, ServiceError> {
        reader_subscriber(&self.applied_commands, FrameReader::Supervisor)
    }

    /// The world's publisher of the commands it took in during each tick, with what the
    /// links did with them: slices of at most [`Services::applied_commands_per_sample`]
    /// (more go in further samples); blocks for a full reader, up to `stall`.
    pub fn sent_commands_publisher(
        &self,
        stall: Duration,
    ) -> Result<TickPublisher<SentCommand>, ServiceError> {
        tick_publisher(
            &self.sent_commands,
            self.applied_commands_per_sample(),
            stall,
        )
    }

    /// The supervisor's subscriber to the sent commands.
    pub fn sent_commands_subscriber(&self) -> Result<TickSubscriber<SentCommand>, ServiceError> {
        reader_subscriber(&self.sent_commands, FrameReader::Supervisor)
    }

    /// The world's publisher of every vehicle's truth at each frame; blocks for a full
    /// reader, up to `stall`.
    pub fn truth_publisher(
        &self,
        stall: Duration,
    ) -> Result<TickPublisher<VehicleTruth>, ServiceError> {
        tick_publisher(&self.truth, self.vehicles, stall)
    }

    /// The world's publisher of the per-vehicle link counts: slices of one entry per
    /// vehicle and channel; blocks for a full reader, up to `stall`.
    pub fn link_stats_publisher(
        &self,
        stall: Duration,
    ) -> Result<TickPublisher<AgentLinkStats>, ServiceError> {
        let len = swarm_schemas::channel::Channel::ALL.len() * self.vehicles;
        tick_publisher(&self.link_stats, len, stall)
    }

    /// The supervisor's subscriber to the per-vehicle link counts.
    pub fn link_stats_subscriber(&self) -> Result<TickSubscriber<AgentLinkStats>, ServiceError> {
        reader_subscriber(&self.link_stats, FrameReader::Supervisor)
    }

    /// The supervisor's subscriber to the world's truth.
    pub fn truth_subscriber(&self) -> Result<TickSubscriber<VehicleTruth>, ServiceError> {
        reader_subscriber(&self.truth, FrameReader::Supervisor)
    }

    /// A frame subscriber for `reader`.
    pub fn frame_subscriber(&self, reader: FrameReader) -> Result<FrameSubscriber, ServiceError> {
        reader_subscriber(&self.frame, reader)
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

    /// The world's command subscriber.
    pub fn command_subscriber(&self) -> Result<TopicSubscriber<Command>, ServiceError> {
        subscriber(&self.command, "world", qos::COMMAND_BUFFER)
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
        subscriber(&self.telemetry, SUPERVISOR_PORT, qos::TELEMETRY_BUFFER)
    }

    /// Group leader `leader`'s beacon publisher, to the world; blocks while the world's
    /// buffer is full, up to `stall`, like commands.
    pub fn beacon_publisher(
        &self,
        leader: u32,
        stall: Duration,
    ) -> Result<TopicPublisher<Beacon>, ServiceError> {
        lossless_publisher(&self.beacon, &agent_port_name(leader), stall)
    }

    /// The world's subscriber to the leaders' beacons.
    pub fn beacon_subscriber(&self) -> Result<TopicSubscriber<Beacon>, ServiceError> {
        subscriber(&self.beacon, "world", qos::COMMAND_BUFFER)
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
        subscriber(
            &self.world_events,
            SUPERVISOR_PORT,
            qos::WORLD_EVENT_BUFFER + 2 * self.vehicles,
        )
    }

    /// The world's crash publisher; blocks while a reader's buffer is full, up to `stall`.
    pub fn crash_publisher(&self, stall: Duration) -> Result<TopicPublisher<Crash>, ServiceError> {
        lossless_publisher(&self.crashes, "world", stall)
    }

    /// The supervisor's crash subscriber.
    pub fn crash_subscriber(&self) -> Result<TopicSubscriber<Crash>, ServiceError> {
        subscriber(&self.crashes, SUPERVISOR_PORT, self.vehicles)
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
        subscriber(&self.world_stats, SUPERVISOR_PORT, qos::WORLD_STATS_BUFFER)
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

/// The world's publisher on agent `agent`'s `delivered-states` service: slices of at most
/// one state per vehicle of `vehicles`. Like frames to an agent, a sample that finds the
/// agent's buffer full is dropped for it (it is dead or far behind).
pub fn delivered_states_publisher(
    service: &TickService<StateDelivery>,
    vehicles: usize,
) -> Result<TickPublisher<StateDelivery>, ServiceError> {
    let slots = (1 + qos::SPARE) * (qos::AGENT_FRAME_BUFFER + qos::MAX_BORROWED) + qos::MAX_LOANED;
    let builder = world_slice_publisher(service, vehicles)?
        .backpressure_strategy(BackpressureStrategy::DiscardData)
        .override_sample_preallocation(move |worst| worst.min(slots));
    create_publisher(service, "world", builder)
}

/// Agent `agent`'s subscriber to its `delivered-states` service.
pub fn delivered_states_subscriber(
    service: &TickService<StateDelivery>,
    agent: u32,
) -> Result<TickSubscriber<StateDelivery>, ServiceError> {
    reader_subscriber(service, FrameReader::Agent(agent))
}

/// Sends `items` as one slice sample with `header`.
pub fn send_slice<T: Copy + std::fmt::Debug + ZeroCopySend>(
    publisher: &TickPublisher<T>,
    header: &FrameHeader,
    items: &[T],
) -> Result<(), SendError> {
    let mut sample = publisher.loan_slice_uninit(items.len())?;
    *sample.user_header_mut() = *header;
    sample.write_from_slice(items).send().map(|_| ())
}

fn port_name(name: &str) -> Result<PortName, ServiceError> {
    PortName::new(name).map_err(|e| ServiceError::Port {
        service: String::new(),
        port: format!("port `{name}`"),
        source: cause(e),
    })
}

/// Block for the readers fixed in `lossless` (and for every reader until they are fixed);
/// drop the sample for any other.
fn block_only_lossless(
    lossless: &OnceLock<Vec<u128>>,
    info: &BackpressureInfo,
    stall: Duration,
) -> BackpressureAction {
    match lossless.get() {
        Some(readers) if !readers.contains(&info.receiver_port_id) => {
            BackpressureAction::DiscardData
        }
        _ => block_unless_stalled(info, stall),
    }
}

/// Fixes the subscribers `list` names that are not agents in `lossless`; returns how many.
fn fix_lossless(
    lossless: &OnceLock<Vec<u128>>,
    list: impl FnOnce(&mut dyn FnMut(&SubscriberDetails) -> CallbackProgression),
) -> usize {
    let mut readers = Vec::with_capacity(1 + qos::SPARE);
    list(&mut |details| {
        if agent_of_port(details.subscriber_name.as_str()).is_none() {
            readers.push(details.subscriber_id.value());
        }
        CallbackProgression::Continue
    });
    let _ = lossless.set(readers);
    lossless.get().map_or(0, Vec::len)
}

/// Block (retry) while the reader's buffer is full, until a termination signal or `stall`.
fn block_unless_stalled(info: &BackpressureInfo, stall: Duration) -> BackpressureAction {
    if info.elapsed_time > stall || termination_requested() {
        BackpressureAction::DiscardDataAndFail
    } else {
        BackpressureAction::Retry
    }
}

/// A publisher of a topic, named `name`, that blocks while a reader's buffer is full, up
/// to `stall`.
fn lossless_publisher<T: std::fmt::Debug + ZeroCopySend>(
    service: &TopicService<T>,
    name: &str,
    stall: Duration,
) -> Result<TopicPublisher<T>, ServiceError> {
    let builder = service
        .publisher_builder()
        .name(&port_name(name)?)
        .max_loaned_samples(qos::MAX_LOANED);
    create_publisher(service, name, blocking(builder, stall))
}

/// The world's publisher on a per-tick service that agents and lossless readers share:
/// slices of up to `slice_len`, blocking (up to `stall`) only for the readers fixed in
/// `lossless`, dropping samples for an agent whose buffer is full.
fn agents_drop_publisher<T: std::fmt::Debug + ZeroCopySend>(
    service: &TickService<T>,
    slice_len: usize,
    agents: usize,
    lossless: Arc<OnceLock<Vec<u128>>>,
    stall: Duration,
) -> Result<TickPublisher<T>, ServiceError> {
    // The worst case assumes every subscriber asks for FRAME_BUFFER; agents ask for
    // AGENT_FRAME_BUFFER, so this many samples suffice and the segment stays small for
    // large swarms.
    let slots = agents * (qos::AGENT_FRAME_BUFFER + qos::MAX_BORROWED)
        + (1 + qos::SPARE) * (qos::FRAME_BUFFER + qos::MAX_BORROWED)
        + qos::MAX_LOANED;
    let builder = world_slice_publisher(service, slice_len)?
        .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
        .override_sample_preallocation(move |worst| worst.min(slots))
        .set_backpressure_handler(move |info: &BackpressureInfo| {
            block_only_lossless(&lossless, info, stall)
        });
    create_publisher(service, "world", builder)
}

/// A subscriber on a per-tick service for `reader`: an agent's small buffer (on a service
/// of [`agents_drop_publisher`]), or a lossless reader's deep one.
fn reader_subscriber<T: std::fmt::Debug + ZeroCopySend>(
    service: &TickService<T>,
    reader: FrameReader,
) -> Result<TickSubscriber<T>, ServiceError> {
    let buffer = match reader {
        FrameReader::Agent(_) => qos::AGENT_FRAME_BUFFER,
        FrameReader::Supervisor => qos::FRAME_BUFFER,
    };
    subscriber(service, &reader.port_name(), buffer)
}

/// The world's publisher on a per-tick service: slices of up to `slice_len`, blocking
/// while a reader's buffer is full, up to `stall`.
fn tick_publisher<T: std::fmt::Debug + ZeroCopySend>(
    service: &TickService<T>,
    slice_len: usize,
    stall: Duration,
) -> Result<TickPublisher<T>, ServiceError> {
    let builder = blocking(world_slice_publisher(service, slice_len)?, stall);
    create_publisher(service, "world", builder)
}

/// The start of every world publisher on a per-tick service: named `world`, slices of up
/// to `slice_len` (at least 1) in samples allocated once, at most `qos::MAX_LOANED` loaned;
/// the caller sets the backpressure.
fn world_slice_publisher<T: std::fmt::Debug + ZeroCopySend>(
    service: &TickService<T>,
    slice_len: usize,
) -> Result<PortFactoryPublisher<'_, Ipc, [T], FrameHeader>, ServiceError> {
    Ok(service
        .publisher_builder()
        .name(&port_name("world")?)
        .initial_max_slice_len(slice_len.max(1))
        .allocation_strategy(AllocationStrategy::Static)
        .max_loaned_samples(qos::MAX_LOANED))
}

/// `builder`, blocking (retrying) while a reader's buffer is full, up to `stall`.
fn blocking<P, H>(
    builder: PortFactoryPublisher<'_, Ipc, P, H>,
    stall: Duration,
) -> PortFactoryPublisher<'_, Ipc, P, H>
where
    P: std::fmt::Debug + IceoryxSend + ?Sized,
    H: std::fmt::Debug + ZeroCopySend,
{
    builder
        .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
        .set_backpressure_handler(move |info: &BackpressureInfo| block_unless_stalled(info, stall))
}

/// Creates publisher `name` from `builder` on `service`.
fn create_publisher<P, H>(
    service: &publish_subscribe::PortFactory<Ipc, P, H>,
    name: &str,
    builder: PortFactoryPublisher<'_, Ipc, P, H>,
) -> Result<Publisher<Ipc, P, H>, ServiceError>
where
    P: std::fmt::Debug + IceoryxSend + ?Sized,
    H: std::fmt::Debug + ZeroCopySend,
{
    builder
        .create()
        .map_err(|e| port_error(service.name(), format!("publisher `{name}`"))(cause(e)))
}

/// A subscriber named `name` holding `buffer` samples, on a topic or per-tick service.
fn subscriber<P, H>(
    service: &publish_subscribe::PortFactory<Ipc, P, H>,
    name: &str,
    buffer: usize,
) -> Result<Subscriber<Ipc, P, H>, ServiceError>
where
    P: std::fmt::Debug + IceoryxSend + ?Sized,
    H: std::fmt::Debug + ZeroCopySend,
{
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
