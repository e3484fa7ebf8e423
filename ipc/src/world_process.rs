//! The world process: the [`Scheduler`] of a scenario over the run's shared-memory
//! services ([`swarm_ipc`](crate)). This module only moves messages and waits;
//! the clock, the admission of commands and what is delivered when are the scheduler's
//! (module `schedule`), so the trajectories equal the in-process runner's bit for bit.
//!
//! The run ends alike on both clocks: `WorldStats` is published, then the final frame
//! (flag `FINAL`, the state after the last step), then `frame-ready`; the world then keeps
//! its ports until the supervisor notifies `shutdown` (bounded), so the supervisor can
//! drain everything. SIGINT/SIGTERM end every loop with [`WorldError::Interrupted`].

use std::time::{Duration, Instant};

use crate::{
    EventListener, EventNotifier, FramePublisher, Rendezvous, RunId, ServiceError, Services,
    TickPublisher, TickService, TopicPublisher, TopicSubscriber, UpdateConnections, WaitStrategy,
    termination_requested,
};
use swarm_schemas::Scenario;
use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, Crash, SentCommand, StateDelivery,
    VehicleTruth, WorldEvent, WorldStats,
};

use swarm_network::Network;

use swarm_world::schedule::{Clock, Frame, Log, Scheduler, Transport, Uplink};
use swarm_world::world::World;

/// The world looks at the `shutdown` event every this many ticks (and at the rendezvous
/// page's stop word, which the supervisor sets beside it, every tick).
const SHUTDOWN_EVENT_EVERY: u64 = 16;

/// How long lockstep waits for an agent's command before it declares the agent lost.
pub const DEFAULT_DEADLINE: Duration = Duration::from_secs(2);

/// Settings of the world process.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldOptions {
    pub clock: Clock,
    /// Lockstep: wall time to wait for the commands of one tick before the missing agents
    /// are declared to have missed the deadline. Default [`DEFAULT_DEADLINE`].
    pub deadline: Duration,
    /// Wall time to wait for every agent and the supervisor to connect before frame 0.
    /// Agents still missing then are reported (`AGENT_ABSENT_AT_START`) and the run
    /// starts; a missing supervisor is an error. Default 30 s.
    pub startup_timeout: Duration,
    /// Wall time to wait for the supervisor's `shutdown` after the final frame. Default 10 s.
    pub shutdown_timeout: Duration,
    /// How long a publisher waits for a lossless reader whose buffer stays full before the
    /// run fails. Default [`crate::qos::STALL_TIMEOUT`].
    pub stall_timeout: Duration,
    /// How the world waits for the agents' messages. Default [`WaitStrategy::Event`].
    pub wait: WaitStrategy,
    /// Lockstep: agents started by hand (`swarm run --manual-agent`) or by the user's
    /// program (`[external]`), whose answers the world does not await on the answer tally
    /// (module `rendezvous`): such an agent may be a program that only notifies
    /// `command-ready`, which the world then waits on instead of its bell. Default 0.
    pub manual_agents: usize,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            clock: Clock::Lockstep,
            deadline: DEFAULT_DEADLINE,
            startup_timeout: Duration::from_secs(30),
            shutdown_timeout: Duration::from_secs(10),
            stall_timeout: crate::qos::STALL_TIMEOUT,
            wait: WaitStrategy::Event,
            manual_agents: 0,
        }
    }
}

/// Why the world process stopped before the end of the run.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The run's node or services could not be set up.
    #[error("world of run {run}: shared-memory setup failed")]
    Setup {
        run: RunId,
        #[source]
        source: ServiceError,
    },
    /// The realtime speed is not a positive finite number.
    #[error("world of run {run}: realtime speed {speed} is not a positive number")]
    BadSpeed { run: RunId, speed: f64 },
    /// No supervisor subscribed to the frames within the startup timeout.
    #[error(
        "world of run {run}: no supervisor subscribed to `swarm/{run}/frame` within {waited:?} \
         (hint: start the supervisor, or raise the startup timeout)"
    )]
    SupervisorMissing { run: RunId, waited: Duration },
    /// SIGINT or SIGTERM.
    #[error("world of run {run}: interrupted by a signal at tick {tick}")]
    Interrupted { run: RunId, tick: u64 },
    /// The supervisor notified `shutdown` before the end of the run.
    #[error("world of run {run}: stopped by the supervisor at tick {tick}")]
    Stopped { run: RunId, tick: u64 },
    /// A lossless reader kept its buffer full for longer than the stall timeout.
    #[error(
        "world of run {run}: a reader of `{service}` took nothing for {stall:?} at tick {tick} \
         (hint: the supervisor is stuck or was killed)"
    )]
    Stalled {
        run: RunId,
        service: String,
        tick: u64,
        stall: Duration,
    },
    /// Sending, receiving or waiting on a service failed.
    #[error("world of run {run}: {action} on `{service}` failed at tick {tick}")]
    Transport {
        run: RunId,
        service: String,
        action: &'static str,
        tick: u64,
        #[source]
        source: crate::Cause,
    },
}

/// Runs `scenario` (validated) as the world process of `run`, until the final frame has
/// gone out and the supervisor has said `shutdown` (or the shutdown timeout passed).
/// Returns what was also published on `world-stats`.
pub fn run_world(
    scenario: &Scenario,
    run: &RunId,
    options: &WorldOptions,
) -> Result<WorldStats, WorldError> {
    if let Clock::Realtime { speed } = options.clock {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(WorldError::BadSpeed {
                run: run.clone(),
                speed,
            });
        }
        // Frames go out when the wait for their due time ends.
        crate::wake_on_time();
    }
    let setup = |source| WorldError::Setup {
        run: run.clone(),
        source,
    };
    let node = crate::create_node(run, "world").map_err(setup)?;
    let services = Services::open(&node, run, scenario.fleet.count).map_err(setup)?;
    let states = scenario.comm.as_ref().is_some_and(|c| c.models_states());
    // The world sleeps on the `answered` bell unless an agent may be one that only
    // notifies `command-ready` (see the `rendezvous` module).
    let rendezvous = Rendezvous::host(run, options.manual_agents == 0).map_err(setup)?;
    let mut ipc = IpcTransport::connect(run, &services, options, &rendezvous)?;
    if states {
        ipc.connect_states(&node)?;
    }
    let world = World::new(scenario);
    let ticks = scenario.timing.ticks();
    let mut scheduler = Scheduler::new(world, Network::new(scenario), ticks, options.clock);
    for id in ipc.wait_for_readers(scenario.fleet.count)? {
        let waited = options.startup_timeout.as_secs_f64();
        scheduler.absent_at_start(&mut ipc, id, waited)?;
    }
    services.fix_lossless_readers();
    ipc.attach()?;
    tracing::info!(
        "run {run}: stepping {} vehicles for {ticks} ticks, {:?} clock",
        scenario.fleet.count,
        options.clock
    );
    scheduler.run(&mut ipc, options.deadline)?;
    let stats = scheduler.publish_final(&mut ipc, |ipc, stats| {
        ipc.stats
            .send_copy(*stats)
            .map(|_| ())
            .map_err(|e| ipc.send_failure(&ipc.services.world_stats, e))
    })?;
    tracing::info!("run {run}: final frame published; waiting for shutdown");
    ipc.wait_for_shutdown()?;
    Ok(stats)
}

/// The world's ports on the run's services.
struct IpcTransport<'a> {
    run: &'a RunId,
    services: &'a Services,
    options: &'a WorldOptions,
    /// Tick of the last frame published, for error messages.
    tick: u64,
    frames: FramePublisher,
    frame_ready: EventNotifier,
    delivered_beacons: TickPublisher<Beacon>,
    truth: TickPublisher<VehicleTruth>,
    applied: TickPublisher<AppliedCommand>,
    sent: TickPublisher<SentCommand>,
    link_stats: TickPublisher<AgentLinkStats>,
    commands: TopicSubscriber<Command>,
    beacons: TopicSubscriber<Beacon>,
    command_ready: EventListener,
    shutdown: EventListener,
    events: TopicPublisher<WorldEvent>,
    crashes: TopicPublisher<Crash>,
    stats: TopicPublisher<WorldStats>,
    /// With state channels: each agent's `delivered-states` service and the world's
    /// publisher on it, in vehicle order.
    states: Vec<(TickService<StateDelivery>, TickPublisher<StateDelivery>)>,
    /// The answer tally (lockstep) and the bells.
    rendezvous: &'a Rendezvous,
}

impl<'a> IpcTransport<'a> {
    /// Every port; the frame publisher first, so every reader attaches to it when it
    /// subscribes (see [`Services::frame_publisher`]).
    fn connect(
        run: &'a RunId,
        services: &'a Services,
        options: &'a WorldOptions,
        rendezvous: &'a Rendezvous,
    ) -> Result<IpcTransport<'a>, WorldError> {
        let setup = |source| WorldError::Setup {
            run: run.clone(),
            source,
        };
        let stall = options.stall_timeout;
        Ok(IpcTransport {
            run,
            services,
            options,
            tick: 0,
            frames: services.frame_publisher(stall).map_err(setup)?,
            frame_ready: services.frame_ready_notifier().map_err(setup)?,
            delivered_beacons: services.delivered_beacon_publisher(stall).map_err(setup)?,
            truth: services.truth_publisher(stall).map_err(setup)?,
            applied: services.applied_commands_publisher(stall).map_err(setup)?,
            sent: services.sent_commands_publisher(stall).map_err(setup)?,
            link_stats: services.link_stats_publisher(stall).map_err(setup)?,
            commands: services.command_subscriber().map_err(setup)?,
            beacons: services.beacon_subscriber().map_err(setup)?,
            command_ready: services.command_ready_listener().map_err(setup)?,
            shutdown: services.shutdown_listener("world").map_err(setup)?,
            events: services.world_event_publisher(stall).map_err(setup)?,
            crashes: services.crash_publisher(stall).map_err(setup)?,
            stats: services.world_stats_publisher(stall).map_err(setup)?,
            states: Vec::new(),
            rendezvous,
        })
    }

    /// Every agent's `delivered-states` service and a publisher on it.
    fn connect_states(&mut self, node: &crate::Node<crate::Ipc>) -> Result<(), WorldError> {
        let setup = |source| WorldError::Setup {
            run: self.run.clone(),
            source,
        };
        let vehicles = self.services.vehicles;
        for id in 0..vehicles as u32 {
            let service =
                crate::delivered_states_service(node, self.run, vehicles, id).map_err(setup)?;
            let publisher = crate::delivered_states_publisher(&service, vehicles).map_err(setup)?;
            self.states.push((service, publisher));
        }
        Ok(())
    }

    /// Waits, in short sleeps, until every one of `agents` has its frame subscriber and
    /// command publisher and a supervisor subscribes to the frames, so nobody misses
    /// frame 0. Returns the agents still absent when the startup timeout passed; a missing
    /// supervisor is an error.
    fn wait_for_readers(&mut self, agents: usize) -> Result<Vec<u32>, WorldError> {
        const POLL: Duration = Duration::from_millis(5);
        let started = Instant::now();
        let mut present = vec![false; agents];
        loop {
            let supervisor = self.services.connected_frame_readers(&mut present);
            let agents_ready =
                present.iter().all(|&p| p) && self.services.command_publishers() >= agents;
            if supervisor && agents_ready {
                return Ok(Vec::new());
            }
            if started.elapsed() >= self.options.startup_timeout {
                if !supervisor {
                    return Err(WorldError::SupervisorMissing {
                        run: self.run.clone(),
                        waited: self.options.startup_timeout,
                    });
                }
                return Ok((0..agents as u32)
                    .filter(|&id| !present[id as usize])
                    .collect());
            }
            if termination_requested() {
                return Err(self.interrupted());
            }
            std::thread::sleep(POLL);
        }
    }

    /// Connects every port to the readers and writers that are there now. iceoryx2 would
    /// do it on the first send or receive; done here, the allocations it takes happen
    /// before frame 0 and not when the first event of the run goes out.
    fn attach(&self) -> Result<(), WorldError> {
        let services = self.services;
        self.connect_port(&self.frames, &services.frame)?;
        self.connect_port(&self.delivered_beacons, &services.delivered_beacons)?;
        self.connect_port(&self.truth, &services.truth)?;
        self.connect_port(&self.applied, &services.applied_commands)?;
        self.connect_port(&self.sent, &services.sent_commands)?;
        self.connect_port(&self.link_stats, &services.link_stats)?;
        self.connect_port(&self.commands, &services.command)?;
        self.connect_port(&self.beacons, &services.beacon)?;
        self.connect_port(&self.events, &services.world_events)?;
        for (service, publisher) in &self.states {
            self.connect_port(publisher, service)?;
        }
        self.connect_port(&self.crashes, &services.crashes)?;
        self.connect_port(&self.stats, &services.world_stats)
    }

    fn connect_port(
        &self,
        port: &impl UpdateConnections,
        service: &impl crate::PortFactory,
    ) -> Result<(), WorldError> {
        port.update_connections()
            .map_err(|e| self.transport(service, "connecting", e))
    }

    /// Holds the frame of `tick` back while the log is [`crate::LOG_AHEAD`]
    /// frames behind (module `rendezvous`), checking for a stop at every slice; a log that
    /// takes nothing in for the stall timeout fails the run, as a full reader does.
    fn wait_for_log(&self, tick: u64) -> Result<(), WorldError> {
        let mut since: Option<Instant> = None;
        loop {
            match self
                .rendezvous
                .wait_for_log(tick, crate::IDLE_CHECK_INTERVAL)
            {
                Ok(true) => return Ok(()),
                Ok(false) | Err(crate::ListenerWaitError::InterruptSignal) => {}
                Err(e) => return Err(self.transport(&self.services.frame, "waiting", e)),
            }
            self.stopped(tick)?;
            let started = *since.get_or_insert_with(Instant::now);
            if started.elapsed() > self.options.stall_timeout {
                return Err(WorldError::Stalled {
                    run: self.run.clone(),
                    service: crate::PortFactory::name(&self.services.frame).to_string(),
                    tick,
                    stall: self.options.stall_timeout,
                });
            }
        }
    }

    /// A signal, or the supervisor's stop word in the rendezvous page (no system call),
    /// as the error that ends the run at `tick`.
    fn stopped(&self, tick: u64) -> Result<(), WorldError> {
        if termination_requested() {
            return Err(self.interrupted());
        }
        if self.rendezvous.stop_asked() {
            return Err(WorldError::Stopped {
                run: self.run.clone(),
                tick,
            });
        }
        Ok(())
    }

    /// Keeps the ports until the supervisor's `shutdown`, at most the shutdown timeout.
    fn wait_for_shutdown(&mut self) -> Result<(), WorldError> {
        let until = Instant::now() + self.options.shutdown_timeout;
        loop {
            let now = Instant::now();
            if now >= until || termination_requested() {
                // The run is complete either way; the supervisor may have gone.
                return Ok(());
            }
            match crate::timed_wait(&self.shutdown, until - now) {
                Ok(0) | Err(crate::ListenerWaitError::InterruptSignal) => {}
                Ok(_) => return Ok(()),
                Err(e) => return Err(self.transport(&self.services.shutdown, "waiting", e)),
            }
        }
    }

    fn interrupted(&self) -> WorldError {
        WorldError::Interrupted {
            run: self.run.clone(),
            tick: self.tick,
        }
    }

    /// A failed send: stalled reader, signal, or another failure.
    fn send_failure(
        &self,
        service: &impl crate::PortFactory,
        error: crate::SendError,
    ) -> WorldError {
        if error == crate::SendError::UnableToDeliver {
            if termination_requested() {
                return self.interrupted();
            }
            return WorldError::Stalled {
                run: self.run.clone(),
                service: service.name().to_string(),
                tick: self.tick,
                stall: self.options.stall_timeout,
            };
        }
        self.transport(service, "sending", error)
    }

    fn transport<E: std::error::Error + Send + Sync + 'static>(
        &self,
        service: &impl crate::PortFactory,
        action: &'static str,
        error: E,
    ) -> WorldError {
        WorldError::Transport {
            run: self.run.clone(),
            service: service.name().to_string(),
            action,
            tick: self.tick,
            source: Box::new(error),
        }
    }
}

impl Transport for IpcTransport<'_> {
    type Error = WorldError;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), WorldError> {
        self.tick = frame.header.tick;
        self.wait_for_log(frame.header.tick)?;
        for chunk in frame
            .beacons
            .chunks(self.services.delivered_beacons_per_sample())
        {
            if let Err(e) = crate::send_slice(&self.delivered_beacons, &frame.header, chunk) {
                return Err(self.send_failure(&self.services.delivered_beacons, e));
            }
        }
        for ((service, publisher), heard) in self.states.iter().zip(frame.heard) {
            if !heard.is_empty()
                && let Err(e) = crate::send_slice(publisher, &frame.header, heard)
            {
                return Err(self.send_failure(service, e));
            }
        }
        if !frame.truth.is_empty()
            && let Err(e) = crate::send_slice(&self.truth, &frame.header, frame.truth)
        {
            return Err(self.send_failure(&self.services.truth, e));
        }
        if let Err(e) = crate::send_slice(&self.frames, &frame.header, frame.states) {
            return Err(self.send_failure(&self.services.frame, e));
        }
        self.rendezvous.ring_frame(&frame.header);
        // For the readers that listen to the event instead (none when every process is
        // a built-in one: then this sends nothing).
        if let Err(e) = self.frame_ready.notify() {
            return Err(self.transport(&self.services.frame_ready, "notifying", e));
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, WorldError> {
        match self.beacons.receive() {
            Ok(Some(sample)) => return Ok(Some(Uplink::Beacon(*sample.payload()))),
            Ok(None) => {}
            Err(e) => return Err(self.transport(&self.services.beacon, "receiving", e)),
        }
        match self.commands.receive() {
            Ok(sample) => Ok(sample.map(|s| Uplink::Command(*s.payload()))),
            Err(e) => Err(self.transport(&self.services.command, "receiving", e)),
        }
    }

    fn await_answers(&mut self, tick: u64, agents: usize) {
        if self.options.clock == Clock::Lockstep {
            let awaited = agents.saturating_sub(self.options.manual_agents);
            self.rendezvous.open_round(tick, awaited);
        }
    }

    /// Waits for a command or a beacon (sleeps on the `answered` bell or on
    /// `command-ready`, after polling with a polling strategy), at most
    /// [`crate::IDLE_CHECK_INTERVAL`] at a time so that the scheduler checks for a stop
    /// while nothing comes.
    fn wait(&mut self, timeout: Duration) -> Result<(), WorldError> {
        let slice = timeout.min(crate::IDLE_CHECK_INTERVAL);
        let (commands, beacons) = (&self.commands, &self.beacons);
        let queued = || {
            // A failure shows on the next receive: end the wait and let it.
            commands.has_samples().unwrap_or(true) || beacons.has_samples().unwrap_or(true)
        };
        let waited = if self.rendezvous.world_waits_on_bell() {
            let answered = self.rendezvous.answered();
            let started = Instant::now();
            let waited = self.options.wait.wait(&answered, slice, queued);
            // A whole slice without a ring, and a notification on the event: an agent
            // that only notifies `command-ready` (a program not declared manual) would
            // cost a slice a tick from now on.
            if started.elapsed() >= slice
                && self.command_ready.try_wait(|_| {}).is_ok_and(|n| n > 0)
            {
                tracing::warn!(
                    "an agent notifies `command-ready` without counting in the tally: the \
                     world waits on the event from now on (hint: declare it with \
                     --manual-agent, or as [external])"
                );
                self.rendezvous.wait_on_event();
            }
            waited
        } else {
            self.options.wait.wait(&self.command_ready, slice, queued)
        };
        match waited {
            Ok(_) | Err(crate::ListenerWaitError::InterruptSignal) => Ok(()),
            Err(e) => Err(self.transport(&self.services.command_ready, "waiting", e)),
        }
    }

    fn log(&mut self, entry: Log<'_>) -> Result<(), WorldError> {
        let per_sample = self.services.applied_commands_per_sample();
        let s = &self.services;
        match entry {
            Log::Event(event) => (self.events.send_copy(*event).map(drop))
                .map_err(|e| self.send_failure(&s.world_events, e)),
            Log::Crash(crash) => (self.crashes.send_copy(*crash).map(drop))
                .map_err(|e| self.send_failure(&s.crashes, e)),
            Log::Applied(header, applied) => (applied.chunks(per_sample))
                .try_for_each(|chunk| crate::send_slice(&self.applied, header, chunk))
                .map_err(|e| self.send_failure(&s.applied_commands, e)),
            Log::Sent(header, sent) => (sent.chunks(per_sample))
                .try_for_each(|chunk| crate::send_slice(&self.sent, header, chunk))
                .map_err(|e| self.send_failure(&s.sent_commands, e)),
            Log::LinkStats(header, stats) => crate::send_slice(&self.link_stats, header, stats)
                .map_err(|e| self.send_failure(&s.link_stats, e)),
        }
    }

    /// A signal, or the supervisor's `shutdown` before the end: its word in the rendezvous
    /// page at every call, the event (which costs a system call) every
    /// [`SHUTDOWN_EVENT_EVERY`] ticks.
    fn check_stop(&mut self, tick: u64) -> Result<(), WorldError> {
        self.tick = tick;
        self.stopped(tick)?;
        if !tick.is_multiple_of(SHUTDOWN_EVENT_EVERY) {
            return Ok(());
        }
        match self.shutdown.try_wait(|_| {}) {
            Ok(0) => Ok(()),
            Ok(_) => Err(WorldError::Stopped {
                run: self.run.clone(),
                tick,
            }),
            Err(e) => Err(self.transport(&self.services.shutdown, "waiting", e)),
        }
    }
}
