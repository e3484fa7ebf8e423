//! The world's side: a gateway that holds, on the run's iceoryx2 services, the ports of
//! every vehicle's agent, and moves what crosses them to and from agents over Zenoh.
//!
//! Two threads, each with its own iceoryx2 node (ports stay on the thread that made
//! them):
//! * *down* answers the agents' joins (with the scenario) and, once agent `N` has
//!   joined, subscribes to the frames for it. It sleeps on the run's `frames` bell; each frame
//!   goes to each joined agent as one datagram with the beacons and delivered states the
//!   world gave it, as the iceoryx2 agent would read them. A `shutdown` before the final
//!   frame goes to the agents as a stop.
//! * *up* holds every vehicle's command, beacon and telemetry publishers from the start,
//!   and publishes what the agents send, in the order each sent it. A command counts in
//!   the lockstep answer tally as the agent's own would, and the one that completes a
//!   tick wakes the world as the agent's would (`Rendezvous::wake_world`).
//!
//! An agent is present for the world only once it has joined (its frame subscriber
//! exists from then), so frame 0 waits for every remote agent as it does for local ones.
//! The gateway ends when [`Gateway::finish`] is called, after the world's run: the world
//! keeps its ports until the supervisor's `shutdown`, so by then the supervisor has taken
//! everything the agents sent.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use swarm_ipc::{
    self, EventNotifier, FrameReader, FrameSubscriber, Rendezvous, RunId, ServiceError, Services,
    TickService, TickSubscriber, TopicPublisher, WaitStrategy, termination_requested,
};
use swarm_schemas::Scenario;
use swarm_schemas::datagram::{self, DatagramError, STOP_DATAGRAM, Upstream};
use swarm_schemas::scenario::Role;
use swarm_schemas::wire::{
    Beacon, Command, StateDelivery, Telemetry, VehicleState, WorldEvent, WorldEventKind,
};
use zenoh::Wait;
use zenoh::qos::CongestionControl;

use crate::access::{KEY_BYTES, KeyError, RunKeys, USERS_FILE};
use crate::keys::{self, TlsIdentity};

/// Settings of a gateway.
#[derive(Debug, Clone, PartialEq)]
pub struct GatewayOptions {
    /// Where the agents connect: `tcp/HOST:PORT`, `HOST:PORT`, `HOST` or `tls/HOST:PORT`.
    pub listen: String,
    /// The run's key directory ([`crate::access`]): who may fly which vehicle.
    pub keys: PathBuf,
    /// The gateway's certificate and key, for a `tls/` endpoint.
    pub tls: Option<TlsIdentity>,
    /// How long a publisher waits for a reader whose buffer stays full.
    pub stall_timeout: Duration,
    /// How the gateway waits for frames.
    pub wait: WaitStrategy,
}

/// Why the gateway failed.
#[derive(Debug, thiserror::Error)]
pub enum GatewayError {
    #[error("gateway of run {run}: cannot listen on {listen}: {why}")]
    Listen {
        run: RunId,
        listen: String,
        why: String,
    },
    #[error("gateway of run {run}: Zenoh {action} failed: {why}")]
    Zenoh {
        run: RunId,
        action: &'static str,
        why: String,
    },
    #[error("gateway of run {run}: shared-memory setup failed")]
    Setup {
        run: RunId,
        #[source]
        source: ServiceError,
    },
    #[error("gateway of run {run}: {action} on `{service}` failed")]
    Transport {
        run: RunId,
        service: String,
        action: &'static str,
        #[source]
        source: swarm_ipc::Cause,
    },
    #[error("gateway of run {run}: vehicle {id}")]
    Datagram {
        run: RunId,
        id: u32,
        #[source]
        source: DatagramError,
    },
    #[error("gateway of run {run}: the vehicles' keys")]
    Keys {
        run: RunId,
        #[source]
        source: KeyError,
    },
    #[error("gateway of run {run}: its {thread} thread panicked")]
    Panicked { run: RunId, thread: &'static str },
}

/// A running gateway; [`Gateway::finish`] ends it.
pub struct Gateway {
    run: RunId,
    session: zenoh::Session,
    done: Arc<AtomicBool>,
    down: JoinHandle<Result<(), GatewayError>>,
    up: JoinHandle<Result<(), GatewayError>>,
}

impl Gateway {
    /// Listens for the agents of every vehicle of `scenario` (validated) and starts
    /// moving their messages; returns once every vehicle's publishers exist.
    pub fn start(
        scenario: &Scenario,
        run: &RunId,
        options: &GatewayOptions,
    ) -> Result<Gateway, GatewayError> {
        let keys = RunKeys::load(&options.keys, scenario.fleet.count).map_err(|source| {
            GatewayError::Keys {
                run: run.clone(),
                source,
            }
        })?;
        let users = options.keys.join(USERS_FILE);
        let config =
            keys::gateway_config(&options.listen, &users, options.tls.as_ref()).map_err(|why| {
                GatewayError::Listen {
                    run: run.clone(),
                    listen: options.listen.clone(),
                    why,
                }
            })?;
        let session = zenoh::open(config)
            .wait()
            .map_err(|e| GatewayError::Listen {
                run: run.clone(),
                listen: options.listen.clone(),
                why: e.to_string(),
            })?;
        let done = Arc::new(AtomicBool::new(false));
        let shared = Arc::new(Shared::new(keys));
        let text = toml_text(scenario, run)?;
        let (ready_tx, ready_rx) = mpsc::channel();
        let up = {
            let (scenario, run, session) = (scenario.clone(), run.clone(), session.clone());
            let (options, done, shared) = (options.clone(), done.clone(), shared.clone());
            std::thread::Builder::new()
                .name("gateway-up".into())
                .spawn(move || {
                    up(
                        &scenario, &run, &session, &options, &shared, &done, ready_tx,
                    )
                })
                .expect("a thread")
        };
        // The world must not see an agent join before its publishers exist.
        if ready_rx.recv().is_err() {
            return Err(join_failed(run, up, "up"));
        }
        let down = {
            let (scenario, run, session) = (scenario.clone(), run.clone(), session.clone());
            let (options, done) = (options.clone(), done.clone());
            std::thread::Builder::new()
                .name("gateway-down".into())
                .spawn(move || down(&scenario, &text, &run, &session, &options, &shared, &done))
                .expect("a thread")
        };
        tracing::info!(
            "gateway of run {run}: listening on {}",
            keys::endpoint(&options.listen)
        );
        Ok(Gateway {
            run: run.clone(),
            session,
            done,
            down,
            up,
        })
    }

    /// Stops both threads, after the up thread has published what was queued; the first
    /// error either of them met.
    pub fn finish(self) -> Result<(), GatewayError> {
        self.done.store(true, Ordering::Relaxed);
        let down = self.down.join();
        let up = self.up.join();
        let _ = self.session.close().wait();
        let run = &self.run;
        let joined = |r: std::thread::Result<Result<(), GatewayError>>, thread| {
            r.unwrap_or_else(|_| {
                Err(GatewayError::Panicked {
                    run: run.clone(),
                    thread,
                })
            })
        };
        joined(down, "down").and(joined(up, "up"))
    }
}

/// The error of a thread that ended before it was ready.
fn join_failed(
    run: &RunId,
    thread: JoinHandle<Result<(), GatewayError>>,
    name: &'static str,
) -> GatewayError {
    match thread.join() {
        Ok(Err(e)) => e,
        _ => GatewayError::Panicked {
            run: run.clone(),
            thread: name,
        },
    }
}

/// The scenario as the agents load it.
fn toml_text(scenario: &Scenario, run: &RunId) -> Result<String, GatewayError> {
    toml::to_string(scenario).map_err(|e| GatewayError::Zenoh {
        run: run.clone(),
        action: "writing the scenario",
        why: e.to_string(),
    })
}

fn zenoh_error(run: &RunId, action: &'static str) -> impl FnOnce(zenoh::Error) -> GatewayError {
    let run = run.clone();
    move |e| GatewayError::Zenoh {
        run,
        action,
        why: e.to_string(),
    }
}

fn transport<E: std::error::Error + Send + Sync + 'static>(
    run: &RunId,
    service: &impl swarm_ipc::PortFactory,
    action: &'static str,
) -> impl FnOnce(E) -> GatewayError {
    let (run, service) = (run.clone(), service.name().to_string());
    move |e| GatewayError::Transport {
        run,
        service,
        action,
        source: Box::new(e),
    }
}

/// What both threads know: the keys, what was refused, the newest frame sent.
struct Shared {
    keys: RunKeys,
    /// Messages refused per vehicle they claimed (see [`WorldEventKind::UPLINK_REFUSED`]).
    refused: Vec<AtomicU64>,
    /// Their sum: while it equals what was reported, the up thread looks at no vehicle.
    refused_total: AtomicU64,
    /// Tick and simulated time of the newest frame sent, for the refusals' events.
    tick: AtomicU64,
    sim_time_ns: AtomicU64,
}

impl Shared {
    fn new(keys: RunKeys) -> Shared {
        Shared {
            refused: keys.keys.iter().map(|_| AtomicU64::new(0)).collect(),
            refused_total: AtomicU64::new(0),
            keys,
            tick: AtomicU64::new(0),
            sim_time_ns: AtomicU64::new(0),
        }
    }

    /// Counts a message claiming vehicle `id` that was refused.
    fn refuse(&self, run: &RunId, id: u32, why: &str) {
        let count = self.refused[id as usize].fetch_add(1, Ordering::Relaxed) + 1;
        self.refused_total.fetch_add(1, Ordering::Relaxed);
        if count == 1 {
            tracing::warn!("gateway of run {run}: refused a message claiming vehicle {id}: {why}");
        }
    }
}

/// What the down thread reads for one joined agent.
struct Downlink {
    id: u32,
    frames: FrameSubscriber,
    beacons: Option<TickSubscriber<Beacon>>,
    states: Option<(TickService<StateDelivery>, TickSubscriber<StateDelivery>)>,
    publisher: zenoh::pubsub::Publisher<'static>,
}

fn down(
    scenario: &Scenario,
    text: &str,
    run: &RunId,
    session: &zenoh::Session,
    options: &GatewayOptions,
    shared: &Shared,
    done: &AtomicBool,
) -> Result<(), GatewayError> {
    let setup = |source| GatewayError::Setup {
        run: run.clone(),
        source,
    };
    let count = scenario.fleet.count;
    let node = swarm_ipc::create_node(run, "gateway-down").map_err(setup)?;
    let services = Services::open(&node, run, count).map_err(setup)?;
    let rendezvous = Rendezvous::join(run).map_err(setup)?;
    let frame_bell = rendezvous.frames();
    let shutdown = services.shutdown_listener("gateway").map_err(setup)?;
    let joins = session
        .declare_queryable(keys::joins(run))
        .wait()
        .map_err(zenoh_error(run, "declaring the join queryable"))?;
    let mut links: Vec<Downlink> = Vec::with_capacity(count);
    let (mut states, mut beacons, mut heard) = (
        Vec::<VehicleState>::with_capacity(count),
        Vec::<Beacon>::with_capacity(count),
        Vec::<StateDelivery>::with_capacity(count),
    );
    let mut bytes = Vec::with_capacity(datagram::MAX_DATAGRAM);
    let mut ended = false;
    while !done.load(Ordering::Relaxed) && !termination_requested() {
        while let Ok(Some(query)) = joins.try_recv() {
            let Some((_, id)) = keys::parse(query.key_expr().as_str()) else {
                continue;
            };
            if id as usize >= count {
                let why = format!("the scenario has vehicles 0 to {}", count - 1);
                let _ = query.reply_err(why).wait();
                continue;
            }
            let key = query.payload().map(|p| p.to_bytes());
            if !key.is_some_and(|k| shared.keys.keys[id as usize].opens(&k)) {
                shared.refuse(run, id, "a join without the vehicle's key");
                let why = format!("the join does not carry vehicle {id}'s key");
                let _ = query.reply_err(why).wait();
                continue;
            }
            query
                .reply(keys::join(run, id), text)
                .wait()
                .map_err(zenoh_error(run, "answering a join"))?;
            if !links.iter().any(|l| l.id == id) {
                links.push(open_downlink(scenario, run, &node, &services, session, id)?);
                tracing::info!("gateway of run {run}: agent {id} joined");
            }
        }
        if links.is_empty() || ended {
            std::thread::sleep(Duration::from_millis(20));
            continue;
        }
        let slice = swarm_ipc::IDLE_CHECK_INTERVAL.min(Duration::from_millis(100));
        let first = &links[0].frames;
        let queued = || first.has_samples().unwrap_or(true);
        match options.wait.wait(&frame_bell, slice, queued) {
            Ok(_) | Err(swarm_ipc::ListenerWaitError::InterruptSignal) => {}
            Err(e) => return Err(transport(run, &services.frame, "waiting")(e)),
        }
        for link in &links {
            let Some(sample) = newest(link, run, &services)? else {
                continue;
            };
            let header = *sample.user_header();
            states.clear();
            states.extend_from_slice(sample.payload());
            drop(sample);
            take_extras(link, run, &services, &mut beacons, &mut heard)?;
            datagram::encode_frame(&header, &states, &beacons, &heard, &mut bytes).map_err(
                |source| GatewayError::Datagram {
                    run: run.clone(),
                    id: link.id,
                    source,
                },
            )?;
            link.publisher
                .put(bytes.as_slice())
                .wait()
                .map_err(zenoh_error(run, "sending a frame"))?;
            ended |= header.is_final();
            shared.tick.store(header.tick, Ordering::Relaxed);
            shared
                .sim_time_ns
                .store(header.sim_time_ns, Ordering::Relaxed);
        }
        match shutdown.try_wait(|_| {}) {
            Ok(0) => {}
            Ok(_) => {
                // Stopped before the final frame: the agents are told, not left to time out.
                for link in &links {
                    let _ = link.publisher.put(&STOP_DATAGRAM[..]).wait();
                }
                ended = true;
            }
            Err(e) => return Err(transport(run, &services.shutdown, "waiting")(e)),
        }
    }
    Ok(())
}

/// Agent `id`'s subscriptions, as its own process would make them; the frame subscriber
/// last, since the world takes it for the agent's presence.
fn open_downlink(
    scenario: &Scenario,
    run: &RunId,
    node: &swarm_ipc::Node<swarm_ipc::Ipc>,
    services: &Services,
    session: &zenoh::Session,
    id: u32,
) -> Result<Downlink, GatewayError> {
    let setup = |source| GatewayError::Setup {
        run: run.clone(),
        source,
    };
    let beacons = match scenario.role(id as usize) {
        Some((_, Role::Follower(_))) => Some(
            services
                .delivered_beacon_subscriber(FrameReader::Agent(id))
                .map_err(setup)?,
        ),
        _ => None,
    };
    let states = match scenario.comm.as_ref().is_some_and(|c| c.models_states()) {
        true => {
            let service = swarm_ipc::delivered_states_service(node, run, scenario.fleet.count, id)
                .map_err(setup)?;
            let subscriber = swarm_ipc::delivered_states_subscriber(&service, id).map_err(setup)?;
            Some((service, subscriber))
        }
        false => None,
    };
    let publisher = session
        .declare_publisher(keys::frame(run, id))
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(zenoh_error(run, "declaring a frame publisher"))?;
    let frames = services
        .frame_subscriber(FrameReader::Agent(id))
        .map_err(setup)?;
    Ok(Downlink {
        id,
        frames,
        beacons,
        states,
        publisher,
    })
}

/// The newest frame queued for `link`; older ones are skipped, as an agent skips them.
fn newest(
    link: &Downlink,
    run: &RunId,
    services: &Services,
) -> Result<Option<swarm_ipc::FrameSample>, GatewayError> {
    let mut newest = None;
    loop {
        match link.frames.receive() {
            Ok(Some(sample)) => newest = Some(sample),
            Ok(None) => return Ok(newest),
            Err(e) => return Err(transport(run, &services.frame, "receiving")(e)),
        }
    }
}

/// Every beacon and delivered state queued for `link`, into `beacons` and `heard`.
fn take_extras(
    link: &Downlink,
    run: &RunId,
    services: &Services,
    beacons: &mut Vec<Beacon>,
    heard: &mut Vec<StateDelivery>,
) -> Result<(), GatewayError> {
    beacons.clear();
    heard.clear();
    if let Some(subscriber) = &link.beacons {
        loop {
            match subscriber.receive() {
                Ok(Some(sample)) => beacons.extend_from_slice(sample.payload()),
                Ok(None) => break,
                Err(e) => return Err(transport(run, &services.delivered_beacons, "receiving")(e)),
            }
        }
    }
    if let Some((service, subscriber)) = &link.states {
        loop {
            match subscriber.receive() {
                Ok(Some(sample)) => heard.extend_from_slice(sample.payload()),
                Ok(None) => break,
                Err(e) => return Err(transport(run, service, "receiving")(e)),
            }
        }
    }
    Ok(())
}

/// One vehicle's publishers, to the world and the log.
struct Uplink {
    commands: TopicPublisher<Command>,
    telemetry: TopicPublisher<Telemetry>,
    beacons: Option<TopicPublisher<Beacon>>,
}

fn up(
    scenario: &Scenario,
    run: &RunId,
    session: &zenoh::Session,
    options: &GatewayOptions,
    shared: &Shared,
    done: &AtomicBool,
    ready: mpsc::Sender<()>,
) -> Result<(), GatewayError> {
    let setup = |source| GatewayError::Setup {
        run: run.clone(),
        source,
    };
    let count = scenario.fleet.count;
    let node = swarm_ipc::create_node(run, "gateway-up").map_err(setup)?;
    let services = Services::open(&node, run, count).map_err(setup)?;
    let stall = options.stall_timeout;
    let mut links = Vec::with_capacity(count);
    for id in 0..count as u32 {
        links.push(Uplink {
            beacons: match scenario.role(id as usize) {
                Some((_, Role::Leader)) => {
                    Some(services.beacon_publisher(id, stall).map_err(setup)?)
                }
                _ => None,
            },
            telemetry: services.telemetry_publisher(id, stall).map_err(setup)?,
            commands: services.command_publisher(id, stall).map_err(setup)?,
        });
    }
    let command_ready: EventNotifier = services.command_ready_notifier(0).map_err(setup)?;
    let events = services.world_event_publisher(stall).map_err(setup)?;
    let mut reported = Reported {
        total: 0,
        each: vec![(0, Instant::now()); count],
    };
    let subscriber = session
        .declare_subscriber(keys::uplinks(run))
        .wait()
        .map_err(zenoh_error(run, "declaring the uplink subscriber"))?;
    let _ = ready.send(());
    let rendezvous = Rendezvous::join(run).map_err(setup)?;
    loop {
        report_refusals(run, &services, &events, shared, &mut reported)?;
        let sample = match subscriber.recv_timeout(REPORT_EVERY) {
            Ok(Some(sample)) => sample,
            Ok(None) if done.load(Ordering::Relaxed) || termination_requested() => {
                return Ok(());
            }
            Ok(None) => continue,
            Err(e) => {
                return Err(GatewayError::Zenoh {
                    run: run.clone(),
                    action: "receiving",
                    why: e.to_string(),
                });
            }
        };
        let Some((_, id)) = keys::parse(sample.key_expr().as_str()) else {
            continue;
        };
        let Some(link) = links.get(id as usize) else {
            continue;
        };
        let bytes = sample.payload().to_bytes();
        if !shared.keys.keys[id as usize].opens(&bytes) {
            shared.refuse(run, id, "an uplink without the vehicle's key");
            continue;
        }
        let Ok(upstream) = datagram::decode_upstream(&bytes[KEY_BYTES..]) else {
            shared.refuse(run, id, "an uplink that does not decode");
            continue;
        };
        if !upstream_is_of(&upstream, id) {
            shared.refuse(run, id, "an uplink naming another vehicle inside");
            continue;
        }
        match upstream {
            Upstream::Telemetry(t) => {
                link.telemetry.send_copy(t).map_err(transport(
                    run,
                    &services.telemetry,
                    "sending",
                ))?;
            }
            Upstream::Uplink(beacon, command) => {
                if let (Some(publisher), Some(beacon)) = (&link.beacons, beacon) {
                    publisher.send_copy(beacon).map_err(transport(
                        run,
                        &services.beacon,
                        "sending",
                    ))?;
                }
                link.commands.send_copy(command).map_err(transport(
                    run,
                    &services.command,
                    "sending",
                ))?;
                if rendezvous.answer(command.tick) {
                    rendezvous.wake_world(&command_ready).map_err(transport(
                        run,
                        &services.command_ready,
                        "notifying",
                    ))?;
                }
            }
        }
    }
}

/// How often, at most, the refusals for one vehicle are reported to the log.
const REPORT_EVERY: Duration = Duration::from_millis(50);

/// Whether every vehicle id inside `upstream` is `id`.
fn upstream_is_of(upstream: &Upstream, id: u32) -> bool {
    match upstream {
        Upstream::Telemetry(t) => t.id == id,
        Upstream::Uplink(beacon, command) => {
            command.id == id && beacon.is_none_or(|b| b.leader == id)
        }
    }
}

/// The refusal counts reported so far: their sum, and each vehicle's with when.
struct Reported {
    total: u64,
    each: Vec<(u64, Instant)>,
}

/// Publishes, as a world event, each vehicle's refusal count that grew since it was last
/// reported, at most every [`REPORT_EVERY`] per vehicle.
fn report_refusals(
    run: &RunId,
    services: &Services,
    events: &TopicPublisher<WorldEvent>,
    shared: &Shared,
    reported: &mut Reported,
) -> Result<(), GatewayError> {
    if shared.refused_total.load(Ordering::Relaxed) == reported.total {
        return Ok(());
    }
    reported.total = 0;
    for (id, (count, at)) in reported.each.iter_mut().enumerate() {
        reported.total += *count;
        let now = shared.refused[id].load(Ordering::Relaxed);
        if now == *count || (*count > 0 && at.elapsed() < REPORT_EVERY) {
            continue;
        }
        let event = WorldEvent {
            tick: shared.tick.load(Ordering::Relaxed),
            sim_time_ns: shared.sim_time_ns.load(Ordering::Relaxed),
            kind: WorldEventKind::UPLINK_REFUSED,
            agent: id as u32,
            value: now as f64,
        };
        events
            .send_copy(event)
            .map_err(transport(run, &services.world_events, "sending"))?;
        reported.total += now - *count;
        (*count, *at) = (now, Instant::now());
    }
    Ok(())
}
