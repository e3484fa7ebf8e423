//! The services of a run: one [`Services`] that opens (or creates) every one of them with
//! the QoS of [`qos`] and holds them, so every process of the run sees the same services.
//! The ports on them are built in `ports`.

use std::sync::{Arc, OnceLock};

use iceoryx2::prelude::*;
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
        // The world, the supervisor, every agent, and spares.
        let nodes = vehicles + 2 + qos::SPARE;
        let frame = tick_service(node, run, "frame", vehicles + 1 + qos::SPARE, nodes)?;
        let applied_commands = tick_service(node, run, "applied-commands", 1 + qos::SPARE, nodes)?;
        let sent_commands = tick_service(node, run, "sent-commands", 1 + qos::SPARE, nodes)?;
        let truth = tick_service(node, run, "truth", 1 + qos::SPARE, nodes)?;
        let link_stats = tick_service(node, run, "link-stats", 1 + qos::SPARE, nodes)?;
        let command = topic::<Command>(
            node,
            run,
            "command",
            qos::COMMAND_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
            nodes,
        )?;
        let beacon = topic::<Beacon>(
            node,
            run,
            "beacon",
            qos::COMMAND_BUFFER,
            vehicles + qos::SPARE,
            1 + qos::SPARE,
            nodes,
        )?;
        let delivered_beacons = tick_service(
            node,
            run,
            "delivered-beacons",
            vehicles + 1 + qos::SPARE,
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
        // A vehicle crashes at most once a run.
        let crashes = topic::<Crash>(
            node,
            run,
            "crashes",
            vehicles,
            1 + qos::SPARE,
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
            beacon,
            delivered_beacons,
            applied_commands,
            sent_commands,
            truth,
            link_stats,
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
            crashes,
            world_stats,
            shutdown: event_service(
                node,
                run,
                "shutdown",
                1 + qos::SPARE,
                vehicles + 1 + qos::SPARE,
                nodes,
            )?,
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
    let nodes = vehicles.max(1) + 2 + qos::SPARE;
    tick_service(
        node,
        run,
        &format!("delivered-states-{id}"),
        1 + qos::SPARE,
        nodes,
    )
}

fn service_name(name: &str) -> Result<ServiceName, ServiceError> {
    ServiceName::new(name).map_err(|e| open_error(name)(cause(e)))
}

/// A per-tick slice service, lossless to every reader but the agents (see
/// [`Services::frame_publisher`]).
fn tick_service<T: std::fmt::Debug + ZeroCopySend>(
    node: &Node<Ipc>,
    run: &RunId,
    what: &str,
    subscribers: usize,
    nodes: usize,
) -> Result<TickService<T>, ServiceError> {
    let name = run.service_name(what);
    node.service_builder(&service_name(&name)?)
        .publish_subscribe::<[T]>()
        .user_header::<FrameHeader>()
        .enable_safe_overflow(false)
        .history_size(qos::HISTORY)
        .subscriber_max_buffer_size(qos::FRAME_BUFFER)
        .subscriber_max_borrowed_samples(qos::MAX_BORROWED)
        .max_publishers(1 + qos::SPARE)
        .max_subscribers(subscribers)
        .max_nodes(nodes)
        .open_or_create()
        .map_err(|e| open_error(&name)(cause(e)))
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

#[cfg(test)]
mod tests;
