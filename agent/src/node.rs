//! The agent process: one vehicle's [`Agent`] (or a few, `run_agents`) driven over the
//! run's shared-memory services ([`swarm_schemas::services`]). The controller does not
//! know about any of it.
//!
//! Each round: sleep on `frame-ready` (event-driven, bounded so a dead world is noticed),
//! take the newest frame (older queued ones are skipped), take in the beacons the world
//! delivered with it (a follower) and, with state channels, the states, perceive the
//! frame through the sensing layer, step the controller, publish a leader's beacon to the
//! world, then the command and the telemetry; then notify `command-ready` if a command
//! completed the lockstep tick (module `answers` of the services) or the process cannot
//! tell. The beacon goes out before the command, so by the time the world has every
//! command of a tick it has every beacon of that tick, and delivers them with the next
//! frame (module `beacon`). On the final frame the process keeps its ports until the
//! supervisor notifies `shutdown` (bounded), so nothing it published is lost, and
//! returns. It is the same [`Agent::new`] and the same calls as the in-process runner.

use std::ops::Range;
use std::time::{Duration, Instant};

use swarm_schemas::Scenario;
use swarm_schemas::scenario::Role;
use swarm_schemas::services::{
    self, EventListener, FrameReader, FrameSample, FrameSubscriber, RunId, ServiceError, Services,
    TickService, TickSubscriber, WaitStrategy, termination_requested,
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
    /// How the agent waits for frames. Default [`WaitStrategy::Event`].
    pub wait: WaitStrategy,
}

impl Default for AgentOptions {
    fn default() -> Self {
        AgentOptions {
            startup_timeout: Duration::from_secs(60),
            idle_timeout: Duration::from_secs(10),
            shutdown_timeout: Duration::from_secs(10),
            stall_timeout: services::qos::STALL_TIMEOUT,
            wait: WaitStrategy::Event,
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
    run_agents(scenario, run, id..id + 1, options)
}

/// Runs the vehicles `ids` of `scenario` (validated) in one agent process of `run`
/// (`swarm run --agents-per-process`): each vehicle keeps its own ports, named for it, and
/// its own sensing and controller, so the world sees the same agents as with a process
/// each; the process has one node and opens the services once (the start-up of a large
/// fleet is mostly opening services), sleeps on one `frame-ready`, steps the vehicles in
/// turn and notifies `command-ready` once, so a fleet larger than the cores costs one
/// wake-up per process and not one per vehicle.
pub fn run_agents(
    scenario: &Scenario,
    run: &RunId,
    ids: Range<u32>,
    options: &AgentOptions,
) -> Result<AgentExit, AgentError> {
    let lead = ids.start;
    let setup = |id, source| AgentError::Setup {
        run: run.clone(),
        id,
        source,
    };
    let name = match ids.len() {
        1 => format!("agent-{lead}"),
        n => format!("agents-{lead}-{}", lead as usize + n - 1),
    };
    let node = services::create_node(run, &name).map_err(|e| setup(lead, e))?;
    let services = Services::open(&node, run, scenario.fleet.count).map_err(|e| setup(lead, e))?;
    let mut members = Vec::with_capacity(ids.len());
    for id in ids {
        let member = Member::open(scenario, run, &node, &services, id, options);
        members.push(member.map_err(|e| setup(id, e))?);
    }
    let wakes = Wakes {
        shutdown: services
            .shutdown_listener(&name)
            .map_err(|e| setup(lead, e))?,
        frame_ready: services
            .frame_ready_listener(FrameReader::Agent(lead))
            .map_err(|e| setup(lead, e))?,
        command_ready: services
            .command_ready_notifier(lead)
            .map_err(|e| setup(lead, e))?,
    };
    // Last: the world starts once it sees every agent's frame subscriber, so every other
    // port exists before the first frame.
    for member in &mut members {
        let id = member.id;
        member.frames = Some(
            services
                .frame_subscriber(FrameReader::Agent(id))
                .map_err(|e| setup(id, e))?,
        );
    }
    if members.is_empty() {
        return Ok(AgentExit::Completed {
            commands: 0,
            shutdown: true,
        });
    }
    tracing::info!("{name} of run {run}: connected, waiting for frames");
    let vehicles = scenario.fleet.count;
    let mut process = AgentProcess {
        run,
        options,
        services: &services,
        members,
        wakes,
        answers: None,
        last_tick: None,
        perception: Perception::with_capacity(vehicles),
    };
    process.run()
}

/// One vehicle of an agent process: its controller and its ports.
struct Member {
    id: u32,
    agent: Agent,
    commands: services::TopicPublisher<swarm_schemas::wire::Command>,
    telemetry: services::TopicPublisher<swarm_schemas::wire::Telemetry>,
    /// A group leader's beacon publisher, to the world.
    beacon_out: Option<services::TopicPublisher<Beacon>>,
    /// A follower's subscription to the beacons the world delivers.
    beacon_in: Option<services::TickSubscriber<Beacon>>,
    /// With state channels: this agent's `delivered-states` service and subscription.
    states_in: Option<(TickService<StateDelivery>, TickSubscriber<StateDelivery>)>,
    /// Made after every other port of the process (see [`run_agents`]).
    frames: Option<FrameSubscriber>,
    sent: u64,
}

impl Member {
    fn open(
        scenario: &Scenario,
        run: &RunId,
        node: &services::Node<services::Ipc>,
        services: &Services,
        id: u32,
        options: &AgentOptions,
    ) -> Result<Member, ServiceError> {
        let agent = Agent::new(scenario, id);
        let states_in = match agent.hears_states() {
            true => {
                let service =
                    services::delivered_states_service(node, run, scenario.fleet.count, id)?;
                let subscriber = services::delivered_states_subscriber(&service, id)?;
                Some((service, subscriber))
            }
            false => None,
        };
        let stall = options.stall_timeout;
        Ok(Member {
            id,
            commands: services.command_publisher(id, stall)?,
            telemetry: services.telemetry_publisher(id, stall)?,
            beacon_out: match scenario.role(id as usize) {
                Some((_, Role::Leader)) => Some(services.beacon_publisher(id, stall)?),
                _ => None,
            },
            beacon_in: match scenario.role(id as usize) {
                Some((_, Role::Follower(_))) => {
                    Some(services.delivered_beacon_subscriber(FrameReader::Agent(id))?)
                }
                _ => None,
            },
            states_in,
            frames: None,
            sent: 0,
            agent,
        })
    }

    fn frames(&self) -> &FrameSubscriber {
        self.frames.as_ref().expect("made before the first round")
    }
}

/// The events an agent process sleeps on and sends, one of each for all its vehicles.
struct Wakes {
    shutdown: EventListener,
    frame_ready: EventListener,
    command_ready: services::EventNotifier,
}

struct AgentProcess<'a> {
    run: &'a RunId,
    options: &'a AgentOptions,
    /// Of the process's node, shared by its vehicles.
    services: &'a Services,
    /// In vehicle order; never empty.
    members: Vec<Member>,
    wakes: Wakes,
    /// The lockstep world's count of answers, mapped at the first frame (the world makes
    /// it before frame 0); `None` without one: every round notifies.
    answers: Option<services::AnswerTally>,
    /// Of the first vehicle.
    last_tick: Option<u64>,
    /// Reused by every vehicle's sensing, so a round allocates nothing.
    perception: Perception,
}

/// What waiting for a frame gave.
enum Next {
    Frame(FrameSample),
    Stopped,
}

impl AgentProcess<'_> {
    fn run(&mut self) -> Result<AgentExit, AgentError> {
        loop {
            let timeout = match self.last_tick {
                None => self.options.startup_timeout,
                Some(_) => self.options.idle_timeout,
            };
            let sample = match self.next_frame(0, None, timeout)? {
                Next::Frame(sample) => sample,
                Next::Stopped => {
                    return Ok(AgentExit::Stopped {
                        commands: self.commands(),
                        tick: self.last_tick,
                    });
                }
            };
            let header: FrameHeader = *sample.user_header();
            if header.is_final() {
                drop(sample);
                return Ok(AgentExit::Completed {
                    commands: self.commands(),
                    shutdown: self.wait_for_shutdown()?,
                });
            }
            if self.last_tick.is_none() {
                self.answers = services::AnswerTally::open(self.run).ok();
            }
            self.last_tick = Some(header.tick);
            let mut notify = self.step(0, sample)?;
            for index in 1..self.members.len() {
                // The world notifies once the frame is out to every subscriber: the
                // others have theirs, or get it before the next notification.
                let timeout = self.options.idle_timeout;
                match self.next_frame(index, Some(header.tick), timeout)? {
                    Next::Frame(sample) => notify |= self.step(index, sample)?,
                    Next::Stopped => {
                        return Ok(AgentExit::Stopped {
                            commands: self.commands(),
                            tick: self.last_tick,
                        });
                    }
                }
            }
            if notify && let Err(e) = self.wakes.command_ready.notify() {
                return Err(self.transport(0, &self.services.command_ready, "notifying", e));
            }
        }
    }

    /// Steps vehicle `index` on its frame `sample` and sends what it computed; returns
    /// whether the world is to be notified (module `answers` of the services).
    fn step(&mut self, index: usize, sample: FrameSample) -> Result<bool, AgentError> {
        let header: FrameHeader = *sample.user_header();
        self.take_beacons(index)?;
        self.take_states(index)?;
        let member = &mut self.members[index];
        let stepped = member
            .agent
            .step(&header, sample.payload(), &mut self.perception);
        drop(sample);
        let step = stepped.map_err(|source| AgentError::Sensing {
            run: self.run.clone(),
            id: member.id,
            tick: header.tick,
            source,
        })?;
        // The beacon before the command: once the world holds every command of a
        // tick, it holds every beacon of that tick too.
        if let (Some(publisher), Some(beacon)) = (&member.beacon_out, step.beacon)
            && let Err(e) = publisher.send_copy(beacon)
        {
            return Err(self.send_failure(index, &self.services.beacon, e));
        }
        if let Err(e) = member.commands.send_copy(step.command) {
            return Err(self.send_failure(index, &self.services.command, e));
        }
        member.sent += 1;
        if let Err(e) = member.telemetry.send_copy(step.telemetry) {
            return Err(self.send_failure(index, &self.services.telemetry, e));
        }
        Ok(self.answers.as_ref().is_none_or(|a| a.answer(header.tick)))
    }

    fn lead(&self) -> &Member {
        &self.members[0]
    }

    fn commands(&self) -> u64 {
        self.members.iter().map(|m| m.sent).sum()
    }

    /// Hands every delivered beacon to a follower's agent, which keeps its leader's.
    fn take_beacons(&mut self, index: usize) -> Result<(), AgentError> {
        let member = &mut self.members[index];
        let Some(subscriber) = &member.beacon_in else {
            return Ok(());
        };
        loop {
            match subscriber.receive() {
                Ok(Some(sample)) => {
                    for &beacon in sample.payload() {
                        member.agent.receive_beacon(beacon);
                    }
                }
                Ok(None) => return Ok(()),
                Err(e) => {
                    let service = &self.services.delivered_beacons;
                    return Err(self.transport(index, service, "receiving", e));
                }
            }
        }
    }

    /// Hands every state the links delivered to the agent, which keeps the newest of
    /// each sender.
    fn take_states(&mut self, index: usize) -> Result<(), AgentError> {
        let member = &mut self.members[index];
        let Some((_, subscriber)) = &member.states_in else {
            return Ok(());
        };
        loop {
            match subscriber.receive() {
                Ok(Some(sample)) => {
                    for &delivery in sample.payload() {
                        member.agent.receive_state(delivery);
                    }
                }
                Ok(None) => return Ok(()),
                Err(e) => {
                    let (service, _) = self.members[index].states_in.as_ref().expect("above");
                    return Err(self.transport(index, service, "receiving", e));
                }
            }
        }
    }

    /// Vehicle `index`'s newest queued frame, of tick `at_least` or later if given,
    /// sleeping on `frame-ready` until one comes, for at most `timeout`.
    fn next_frame(
        &mut self,
        index: usize,
        at_least: Option<u64>,
        timeout: Duration,
    ) -> Result<Next, AgentError> {
        let until = Instant::now() + timeout;
        loop {
            let mut newest = None;
            loop {
                match self.members[index].frames().receive() {
                    Ok(Some(sample)) => newest = Some(sample),
                    Ok(None) => break,
                    Err(e) => {
                        let service = &self.services.frame;
                        return Err(self.transport(index, service, "receiving", e));
                    }
                }
            }
            if let Some(sample) = newest
                && at_least.is_none_or(|tick| sample.user_header().tick >= tick)
            {
                return Ok(Next::Frame(sample));
            }
            if termination_requested() {
                return Err(self.interrupted());
            }
            let now = Instant::now();
            if now >= until {
                return Err(AgentError::WorldSilent {
                    run: self.run.clone(),
                    id: self.members[index].id,
                    waited: timeout,
                    last_tick: self.last_tick,
                });
            }
            let slice = (until - now).min(services::IDLE_CHECK_INTERVAL);
            let frames = self.members[index].frames();
            let queued = || frames.has_samples().unwrap_or(true);
            match self
                .options
                .wait
                .wait(&self.wakes.frame_ready, slice, queued)
            {
                Ok(false) => {
                    // Idle: has the supervisor said stop?
                    match self.wakes.shutdown.try_wait(|_| {}) {
                        Ok(0) => {}
                        Ok(_) => return Ok(Next::Stopped),
                        Err(e) => {
                            let service = &self.services.shutdown;
                            return Err(self.transport(0, service, "waiting", e));
                        }
                    }
                }
                Ok(true) | Err(services::ListenerWaitError::InterruptSignal) => {}
                Err(e) => {
                    let service = &self.services.frame_ready;
                    return Err(self.transport(0, service, "waiting", e));
                }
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
            match services::timed_wait(&self.wakes.shutdown, until - now) {
                Ok(0) | Err(services::ListenerWaitError::InterruptSignal) => {}
                Ok(_) => return Ok(true),
                Err(e) => {
                    let service = &self.services.shutdown;
                    return Err(self.transport(0, service, "waiting", e));
                }
            }
        }
    }

    fn interrupted(&self) -> AgentError {
        AgentError::Interrupted {
            run: self.run.clone(),
            id: self.lead().id,
        }
    }

    fn send_failure(
        &self,
        index: usize,
        service: &impl services::PortFactory,
        error: services::SendError,
    ) -> AgentError {
        if error == services::SendError::UnableToDeliver {
            if termination_requested() {
                return self.interrupted();
            }
            return AgentError::Stalled {
                run: self.run.clone(),
                id: self.members[index].id,
                service: service.name().to_string(),
                stall: self.options.stall_timeout,
            };
        }
        self.transport(index, service, "sending", error)
    }

    fn transport<E: std::error::Error + Send + Sync + 'static>(
        &self,
        index: usize,
        service: &impl services::PortFactory,
        action: &'static str,
        error: E,
    ) -> AgentError {
        AgentError::Transport {
            run: self.run.clone(),
            id: self.members[index].id,
            service: service.name().to_string(),
            action,
            source: Box::new(error),
        }
    }
}
