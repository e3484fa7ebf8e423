//! The services of a run: one [`Services`] that opens (or creates) every one of them with
//! the QoS of [`qos`] and holds them, so every process of the run sees the same services.
//! The ports on them are built in `ports`.

use std::sync::{Arc, OnceLock};

use iceoryx2::prelude::*;
use iceoryx2::service::builder::Builder as ServiceBuilder;
use iceoryx2::service::builder::publish_subscribe::Builder as PubSubBuilder;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use super::error::{cause, open_error};
use super::{Ipc, RunId, ServiceError, qos};
use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, Crash, FrameHeader, SentCommand,
    StateDelivery, Telemetry, VehicleState, VehicleTruth, WorldEvent, WorldStats,
};

/// A service of per-tick slices with the tick's [`FrameHeader`]: `frame`,
/// `applied-commands`, `sent-commands`, `truth`, `delivered-beacons`.
pub type TickService<T> = publish_subscribe::PortFactory<Ipc, [T], FrameHeader>;
/// The `frame` service.
pub type FrameService = TickService<VehicleState>;
/// A publish-subscribe service without user header.
pub type TopicService<T> = publish_subscribe::PortFactory<Ipc, T, ()>;
/// An event service (`frame-ready`, `command-ready`, `shutdown`).
pub type EventService = event::PortFactory<Ipc>;

/// Every service of a run, opened (or created) with the QoS of [`qos`] for a swarm of
/// `vehicles`. Build ports with the methods; they set every port-level QoS value.
#[derive(Debug)]
pub struct Services {
    pub run: RunId,
    pub vehicles: usize,
    pub frame: FrameService,
    pub frame_ready: EventService,
    /// Agents' commands, to the world.
    pub command: TopicService<Command>,
    /// Group leaders' beacons, to the world.
    pub beacon: TopicService<Beacon>,
    /// The beacons the world delivers, to the followers and the log.
    pub delivered_beacons: TickService<Beacon>,
    /// What the world applied in each tick, to the log.
    pub applied_commands: TickService<AppliedCommand>,
    /// What the world took in from the agents in each tick and what the links did with
    /// it, to the log (scenarios with `[comm]`).
    pub sent_commands: TickService<SentCommand>,
    /// The world's truth at each frame, to the log (scenarios with `[truth]`).
    pub truth: TickService<VehicleTruth>,
    /// What the links did for each vehicle so far, to the log (scenarios with `[comm]`).
    pub link_stats: TickService<AgentLinkStats>,
    pub command_ready: EventService,
    pub telemetry: TopicService<Telemetry>,
    pub world_events: TopicService<WorldEvent>,
    /// Each vehicle's first crash, to the log.
    pub crashes: TopicService<Crash>,
    pub world_stats: TopicService<WorldStats>,
    pub shutdown: EventService,
    /// Frame subscribers that must get every frame, fixed by
    /// [`Services::fix_lossless_readers`]; shared with the frame publisher's
    /// backpressure handler.
    pub(super) lossless_frame_readers: Arc<OnceLock<Vec<u128>>>,
    /// The same for `delivered-beacons`.
    pub(super) lossless_beacon_readers: Arc<OnceLock<Vec<u128>>>,
}

impl Services {
    /// Opens, or creates if it is the first, every service of `run` for `vehicles`
    /// vehicles. Every process of the run must pass the same `vehicles`.
    pub fn open(node: &Node<Ipc>, run: &RunId, vehicles: usize) -> Result<Services, ServiceError> {
        let vehicles = vehicles.max(1);
        let open = Opener {
            node,
            run,
            // The world, the supervisor, every agent, and spares.
            nodes: vehicles + 2 + qos::SPARE,
        };
        let frame = open.tick_service("frame", vehicles + 1 + qos::SPARE)?;
        let applied_commands = open.tick_service("applied-commands", 1 + qos::SPARE)?;
        let sent_commands = open.tick_service("sent-commands", 1 + qos::SPARE)?;
        let truth = open.tick_service("truth", 1 + qos::SPARE)?;
        let link_stats = open.tick_service("link-stats", 1 + qos::SPARE)?;
        let command = open.topic::<Command>(
            "command",
            qos::COMMAND_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
        )?;
        let beacon = open.topic::<Beacon>(
            "beacon",
            qos::COMMAND_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
        )?;
        let delivered_beacons =
            open.tick_service("delivered-beacons", vehicles + 1 + qos::SPARE)?;
        let telemetry = open.topic::<Telemetry>(
            "telemetry",
            qos::TELEMETRY_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
        )?;
        let world_events = open.topic::<WorldEvent>(
            "world-events",
            // The supervisor drains every `OBSERVER_EVERY` frames, and a tick can raise
            // an event per agent.
            qos::WORLD_EVENT_BUFFER + (crate::OBSERVER_EVERY as usize + 2) * vehicles,
            1 + qos::SPARE,
            1 + qos::SPARE,
        )?;
        // A vehicle crashes at most once a run.
        let crashes = open.topic::<Crash>("crashes", vehicles, 1 + qos::SPARE, 1 + qos::SPARE)?;
        let world_stats = open.topic::<WorldStats>(
            "world-stats",
            qos::WORLD_STATS_BUFFER,
            1 + qos::SPARE,
            1 + qos::SPARE,
        )?;
        Ok(Services {
            run: run.clone(),
            vehicles,
            frame,
            frame_ready: open.event_service(
                "frame-ready",
                1 + qos::SPARE,
                vehicles + 1 + qos::SPARE,
            )?,
            command,
            beacon,
            delivered_beacons,
            applied_commands,
            sent_commands,
            truth,
            link_stats,
            command_ready: open.event_service(
                "command-ready",
                vehicles + qos::SPARE,
                1 + qos::SPARE,
            )?,
            telemetry,
            world_events,
            crashes,
            world_stats,
            shutdown: open.event_service("shutdown", 1 + qos::SPARE, vehicles + 1 + qos::SPARE)?,
            lossless_frame_readers: Arc::new(OnceLock::new()),
            lossless_beacon_readers: Arc::new(OnceLock::new()),
        })
    }
}

/// Agent `id`'s `delivered-states-<id>` (scenarios with state channels): the states its
/// links delivered with each frame. One service per agent, so each slice holds at most
/// one state per vehicle and an agent reads only its own; the world and that agent open
/// it, nobody else.
pub fn delivered_states_service(
    node: &Node<Ipc>,
    run: &RunId,
    vehicles: usize,
    id: u32,
) -> Result<TickService<StateDelivery>, ServiceError> {
    let open = Opener {
        node,
        run,
        nodes: vehicles.max(1) + 2 + qos::SPARE,
    };
    open.tick_service(&format!("delivered-states-{id}"), 1 + qos::SPARE)
}

fn service_name(name: &str) -> Result<ServiceName, ServiceError> {
    ServiceName::new(name).map_err(|e| open_error(name)(cause(e)))
}

/// Opens (or creates) services of `run` for at most `nodes` nodes, each named by
/// [`RunId::service_name`].
struct Opener<'a> {
    node: &'a Node<Ipc>,
    run: &'a RunId,
    nodes: usize,
}

impl Opener<'_> {
    /// The builder of service `what`, and its full name for errors.
    fn builder(&self, what: &str) -> Result<(ServiceBuilder<Ipc>, String), ServiceError> {
        let name = self.run.service_name(what);
        Ok((self.node.service_builder(&service_name(&name)?), name))
    }

    /// A per-tick slice service, lossless to every reader but the agents (see
    /// [`Services::frame_publisher`]).
    fn tick_service<T: std::fmt::Debug + ZeroCopySend>(
        &self,
        what: &str,
        subscribers: usize,
    ) -> Result<TickService<T>, ServiceError> {
        let (builder, name) = self.builder(what)?;
        let builder = builder
            .publish_subscribe::<[T]>()
            .user_header::<FrameHeader>();
        with_qos(
            builder,
            qos::FRAME_BUFFER,
            1 + qos::SPARE,
            subscribers,
            self.nodes,
        )
        .open_or_create()
        .map_err(|e| open_error(&name)(cause(e)))
    }

    /// A topic without user header: readers' buffers of `buffer`.
    fn topic<T: std::fmt::Debug + ZeroCopySend>(
        &self,
        what: &str,
        buffer: usize,
        publishers: usize,
        subscribers: usize,
    ) -> Result<TopicService<T>, ServiceError> {
        let (builder, name) = self.builder(what)?;
        with_qos(
            builder.publish_subscribe::<T>(),
            buffer,
            publishers,
            subscribers,
            self.nodes,
        )
        .open_or_create()
        .map_err(|e| open_error(&name)(cause(e)))
    }

    /// An event service without deadline or notifier events.
    fn event_service(
        &self,
        what: &str,
        notifiers: usize,
        listeners: usize,
    ) -> Result<EventService, ServiceError> {
        let (builder, name) = self.builder(what)?;
        builder
            .event()
            .max_notifiers(notifiers)
            .max_listeners(listeners)
            .max_nodes(self.nodes)
            .event_id_max_value(qos::EVENT_ID_MAX)
            .disable_deadline()
            .disable_notifier_created_event()
            .disable_notifier_dropped_event()
            .disable_notifier_dead_event()
            .open_or_create()
            .map_err(|e| open_error(&name)(cause(e)))
    }
}

/// The QoS of every publish-subscribe service of a run, sized or slice: no safe overflow
/// (a full reader blocks or drops by its publisher's choice), [`qos::HISTORY`] and
/// [`qos::MAX_BORROWED`], readers' buffers of at most `buffer`, and at most `publishers`
/// publishers, `subscribers` subscribers and `nodes` nodes.
fn with_qos<P, H>(
    builder: PubSubBuilder<P, H, Ipc>,
    buffer: usize,
    publishers: usize,
    subscribers: usize,
    nodes: usize,
) -> PubSubBuilder<P, H, Ipc>
where
    P: std::fmt::Debug + IceoryxSend + ?Sized,
    H: std::fmt::Debug + ZeroCopySend,
{
    builder
        .enable_safe_overflow(false)
        .history_size(qos::HISTORY)
        .subscriber_max_buffer_size(buffer)
        .subscriber_max_borrowed_samples(qos::MAX_BORROWED)
        .max_publishers(publishers)
        .max_subscribers(subscribers)
        .max_nodes(nodes)
}

#[cfg(test)]
mod tests;
