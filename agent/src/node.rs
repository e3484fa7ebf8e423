//! The agent process: one vehicle's [`Agent`] driven over the run's shared-memory services
//! ([`swarm_schemas::services`]). The controller does not know about any of it.
//!
//! Each round: sleep on `frame-ready` (event-driven, bounded so a dead world is noticed),
//! take the newest frame (older queued ones are skipped), take in the beacons the world
//! delivered with it (a follower) and, with state channels, the states, perceive the frame through the sensing layer, step the
//! controller, publish a leader's beacon to the world, then the command and the
//! telemetry, notify `command-ready`. The beacon goes out before the command, so by the
//! time the world has every command of a tick it has every beacon of that tick, and
//! delivers them with the next frame (module `beacon`). On the final frame the agent keeps
//! its ports until the supervisor notifies `shutdown` (bounded), so nothing it published
//! is lost, and returns. It is the same [`Agent::new`] and the same calls as the
//! in-process runner.

use std::time::{Duration, Instant};

use swarm_schemas::Scenario;
use swarm_schemas::scenario::Role;
use swarm_schemas::services::{
    self, EventListener, FrameReader, FrameSample, FrameSubscriber, RunId, ServiceError, Services,
    TickService, TickSubscriber, termination_requested,
};
use swarm_schemas::wire::{Beacon, FrameHeader, StateDelivery};

use crate::controller::Agent;
use crate::sensing::{Perception, SensingError};

/// Settings of an agent process.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentOptions {
    /// Wall time to wait for frame 0. Longer than the world's startup timeout, which it
    /// spends waiting for the other processes. Default 60 s.
    pub startup_timeout: Duration,
    /// Wall time without a frame after which the world is taken for dead. Longer than the
    /// world's lockstep deadline, which it may spend waiting for other agents. Default 10 s.
    pub idle_timeout: Duration,
    /// Wall time to wait for the supervisor's `shutdown` after the final frame. Default 10 s.
    pub shutdown_timeout: Duration,
    /// How long a publisher waits for a reader whose buffer stays full before the agent
    /// fails. Default [`services::qos::STALL_TIMEOUT`].
    pub stall_timeout: Duration,
}

impl Default for AgentOptions {
    fn default() -> Self {
        AgentOptions {
            startup_timeout: Duration::from_secs(60),
            idle_timeout: Duration::from_secs(10),
            shutdown_timeout: Duration::from_secs(10),
            stall_timeout: services::qos::STALL_TIMEOUT,
        }
    }
}

/// How an agent process ended without error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgentExit {
    /// It saw the final frame. `shutdown` tells whether the supervisor's shutdown came
    /// within the timeout.
    Completed { commands: u64, shutdown: bool },
    /// The supervisor notified `shutdown` before the final frame.
    Stopped { commands: u64, tick: Option<u64> },
}

/// Why an agent process failed.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The run's node or services could not be set up.
    #[error("agent {id} of run {run}: shared-memory setup failed")]
    Setup {
        run: RunId,
        id: u32,
        #[source]
        source: ServiceError,
    },
    /// No frame came within the startup or idle timeout.
    #[error(
        "agent {id} of run {run}: no frame for {waited:?} {} (hint: the world process died or is stuck)",
        match last_tick { Some(t) => format!("after tick {t}"), None => "since start".to_owned() }
    )]
    WorldSilent {
        run: RunId,
        id: u32,
        waited: Duration,
        last_tick: Option<u64>,
    },
    /// SIGINT or SIGTERM.
    #[error("agent {id} of run {run}: interrupted by a signal")]
    Interrupted { run: RunId, id: u32 },
    /// The frame has no entry for this vehicle (the processes disagree on the scenario).
    #[error("agent {id} of run {run}: frame of tick {tick} is unusable")]
    Sensing {
        run: RunId,
        id: u32,
        tick: u64,
        #[source]
        source: SensingError,
    },
    /// A reader kept its buffer full for longer than the stall timeout.
    #[error(
        "agent {id} of run {run}: a reader of `{service}` took nothing for {stall:?} \
         (hint: the world or the supervisor is stuck or was killed)"
    )]
    Stalled {
        run: RunId,
        id: u32,
        service: String,
        stall: Duration,
    },
    /// Sending, receiving or waiting on a service failed.
    #[error("agent {id} of run {run}: {action} on `{service}` failed")]
    Transport {
        run: RunId,
        id: u32,
        service: String,
        action: &'static str,
        #[source]
        source: services::Cause,
    },
}

/// Runs vehicle `id` of `scenario` (validated) as an agent process of `run`, until the
/// final frame and the supervisor's `shutdown`.
pub fn run_agent(
    scenario: &Scenario,
    run: &RunId,
    id: u32,
    options: &AgentOptions,
) -> Result<AgentExit, AgentError> {
    let setup = |source| AgentError::Setup {
        run: run.clone(),
        id,
        source,
    };
    let name = format!("agent-{id}");
    let node = services::create_node(run, &name).map_err(setup)?;
    let services = Services::open(&node, run, scenario.fleet.count).map_err(setup)?;
    let agent = Agent::new(scenario, id);
    let states_in = match agent.hears_states() {
        true => {
            let service = services::delivered_states_service(&node, run, scenario.fleet.count, id)
                .map_err(setup)?;
            let subscriber = services::delivered_states_subscriber(&service, id).map_err(setup)?;
            Some((service, subscriber))
        }
        false => None,
    };
    let ports = Ports {
        shutdown: services.shutdown_listener(&name).map_err(setup)?,
        frame_ready: services
            .frame_ready_listener(FrameReader::Agent(id))
            .map_err(setup)?,
        commands: services
            .command_publisher(id, options.stall_timeout)
            .map_err(setup)?,
        telemetry: services
            .telemetry_publisher(id, options.stall_timeout)
            .map_err(setup)?,
        command_ready: services.command_ready_notifier(id).map_err(setup)?,
        beacon_out: match scenario.role(id as usize) {
            Some((_, Role::Leader)) => Some(
                services
                    .beacon_publisher(id, options.stall_timeout)
                    .map_err(setup)?,
            ),
            _ => None,
        },
        beacon_in: match scenario.role(id as usize) {
            Some((_, Role::Follower(_))) => Some(
                services
                    .delivered_beacon_subscriber(FrameReader::Agent(id))
                    .map_err(setup)?,
            ),
            _ => None,
        },
        states_in,
        // Last: the world starts once it sees every agent's frame subscriber, so every
        // beacon port exists before the first beacon is delivered.
        frames: services
            .frame_subscriber(FrameReader::Agent(id))
            .map_err(setup)?,
    };
    let mut process = AgentProcess {
        run,
        id,
        options,
        services: &services,
        ports,
        commands: 0,
        last_tick: None,
    };
    process.run(agent, scenario.fleet.count)
}

struct Ports {
    shutdown: EventListener,
    frame_ready: EventListener,
    commands: services::TopicPublisher<swarm_schemas::wire::Command>,
    telemetry: services::TopicPublisher<swarm_schemas::wire::Telemetry>,
    command_ready: services::EventNotifier,
    /// A group leader's beacon publisher, to the world.
    beacon_out: Option<services::TopicPublisher<Beacon>>,
    /// A follower's subscription to the beacons the world delivers.
    beacon_in: Option<services::TickSubscriber<Beacon>>,
    /// With state channels: this agent's `delivered-states` service and subscription.
    states_in: Option<(TickService<StateDelivery>, TickSubscriber<StateDelivery>)>,
    frames: FrameSubscriber,
}

struct AgentProcess<'a> {
    run: &'a RunId,
    id: u32,
    options: &'a AgentOptions,
    services: &'a Services,
    ports: Ports,
    commands: u64,
    last_tick: Option<u64>,
}

/// What waiting for a frame gave.
enum Next {
    Frame(FrameSample),
    Stopped,
}

impl AgentProcess<'_> {
    fn run(&mut self, mut agent: Agent, vehicles: usize) -> Result<AgentExit, AgentError> {
        let mut perception = Perception::with_capacity(vehicles);
        loop {
            let timeout = match self.last_tick {
                None => self.options.startup_timeout,
                Some(_) => self.options.idle_timeout,
            };
            let sample = match self.next_frame(timeout)? {
                Next::Frame(sample) => sample,
                Next::Stopped => {
                    return Ok(AgentExit::Stopped {
                        commands: self.commands,
                        tick: self.last_tick,
                    });
                }
            };
            let header: FrameHeader = *sample.user_header();
            if header.is_final() {
                drop(sample);
                return Ok(AgentExit::Completed {
                    commands: self.commands,
                    shutdown: self.wait_for_shutdown()?,
                });
            }
            self.last_tick = Some(header.tick);
            self.take_beacons(&mut agent)?;
            self.take_states(&mut agent)?;
            let stepped = agent.step(&header, sample.payload(), &mut perception);
            drop(sample);
            let step = stepped.map_err(|source| AgentError::Sensing {
                run: self.run.clone(),
                id: self.id,
                tick: header.tick,
                source,
            })?;
            // The beacon before the command: once the world holds every command of a
            // tick, it holds every beacon of that tick too.
            if let (Some(publisher), Some(beacon)) = (&self.ports.beacon_out, step.beacon)
                && let Err(e) = publisher.send_copy(beacon)
            {
                return Err(self.send_failure(&self.services.beacon, e));
            }
            if let Err(e) = self.ports.commands.send_copy(step.command) {
                return Err(self.send_failure(&self.services.command, e));
            }
            self.commands += 1;
            if let Err(e) = self.ports.telemetry.send_copy(step.telemetry) {
                return Err(self.send_failure(&self.services.telemetry, e));
            }
            if let Err(e) = self.ports.command_ready.notify() {
                return Err(self.transport(&self.services.command_ready, "notifying", e));
            }
        }
    }

    /// Hands every delivered beacon to a follower's `agent`, which keeps its leader's.
    fn take_beacons(&self, agent: &mut Agent) -> Result<(), AgentError> {
        let Some(subscriber) = &self.ports.beacon_in else {
            return Ok(());
        };
        loop {
            match subscriber.receive() {
                Ok(Some(sample)) => {
                    for &beacon in sample.payload() {
                        agent.receive_beacon(beacon);
                    }
                }
                Ok(None) => return Ok(()),
                Err(e) => {
                    return Err(self.transport(&self.services.delivered_beacons, "receiving", e));
                }
            }
        }
    }

    /// Hands every state the links delivered to `agent`, which keeps the newest of each
    /// sender.
    fn take_states(&self, agent: &mut Agent) -> Result<(), AgentError> {
        let Some((service, subscriber)) = &self.ports.states_in else {
            return Ok(());
        };
        loop {
            match subscriber.receive() {
                Ok(Some(sample)) => {
                    for &delivery in sample.payload() {
                        agent.receive_state(delivery);
                    }
                }
                Ok(None) => return Ok(()),
                Err(e) => return Err(self.transport(service, "receiving", e)),
            }
        }
    }

    /// The newest queued frame, sleeping on `frame-ready` until one comes, for at most
    /// `timeout`.
    fn next_frame(&mut self, timeout: Duration) -> Result<Next, AgentError> {
        let until = Instant::now() + timeout;
        loop {
            let mut newest = None;
            loop {
                match self.ports.frames.receive() {
                    Ok(Some(sample)) => newest = Some(sample),
                    Ok(None) => break,
                    Err(e) => return Err(self.transport(&self.services.frame, "receiving", e)),
                }
            }
            if let Some(sample) = newest {
                return Ok(Next::Frame(sample));
            }
            if termination_requested() {
                return Err(self.interrupted());
            }
            let now = Instant::now();
            if now >= until {
                return Err(AgentError::WorldSilent {
                    run: self.run.clone(),
                    id: self.id,
                    waited: timeout,
                    last_tick: self.last_tick,
                });
            }
            let slice = (until - now).min(services::IDLE_CHECK_INTERVAL);
            match services::timed_wait(&self.ports.frame_ready, slice) {
                Ok(0) => {
                    // Idle: has the supervisor said stop?
                    match self.ports.shutdown.try_wait(|_| {}) {
                        Ok(0) => {}
                        Ok(_) => return Ok(Next::Stopped),
                        Err(e) => {
                            return Err(self.transport(&self.services.shutdown, "waiting", e));
                        }
                    }
                }
                Ok(_) | Err(services::ListenerWaitError::InterruptSignal) => {}
                Err(e) => return Err(self.transport(&self.services.frame_ready, "waiting", e)),
            }
        }
    }

    /// Waits for `shutdown`; false if the timeout passed or a signal came first.
    fn wait_for_shutdown(&mut self) -> Result<bool, AgentError> {
        let until = Instant::now() + self.options.shutdown_timeout;
        loop {
            let now = Instant::now();
            if now >= until || termination_requested() {
                return Ok(false);
            }
            match services::timed_wait(&self.ports.shutdown, until - now) {
                Ok(0) | Err(services::ListenerWaitError::InterruptSignal) => {}
                Ok(_) => return Ok(true),
                Err(e) => return Err(self.transport(&self.services.shutdown, "waiting", e)),
            }
        }
    }

    fn interrupted(&self) -> AgentError {
        AgentError::Interrupted {
            run: self.run.clone(),
            id: self.id,
        }
    }

    fn send_failure(
        &self,
        service: &impl services::PortFactory,
        error: services::SendError,
    ) -> AgentError {
        if error == services::SendError::UnableToDeliver {
            if termination_requested() {
                return self.interrupted();
            }
            return AgentError::Stalled {
                run: self.run.clone(),
                id: self.id,
                service: service.name().to_string(),
                stall: self.options.stall_timeout,
            };
        }
        self.transport(service, "sending", error)
    }

    fn transport<E: std::error::Error + Send + Sync + 'static>(
        &self,
        service: &impl services::PortFactory,
        action: &'static str,
        error: E,
    ) -> AgentError {
        AgentError::Transport {
            run: self.run.clone(),
            id: self.id,
            service: service.name().to_string(),
            action,
            source: Box::new(error),
        }
    }
}
