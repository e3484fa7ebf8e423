//! The ports on the services of a run: one method of [`Services`] per end of every
//! service, setting every port-level QoS value, and the queries of who is connected. Port
//! names tell the world's readers apart: agents' ports are `agent-<id>`, the supervisor's
//! `supervisor`.

use std::sync::Arc;
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;

use super::error::{cause, port_error};
use super::{EventService, Ipc, ServiceError, Services, TopicService, qos, termination_requested};
use crate::wire::{Beacon, Command, FrameHeader, Telemetry, VehicleState, WorldEvent, WorldStats};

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

fn port_name(name: &str) -> Result<PortName, ServiceError> {
    PortName::new(name).map_err(|e| ServiceError::Port {
        service: String::new(),
        port: format!("port `{name}`"),
        source: cause(e),
    })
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
