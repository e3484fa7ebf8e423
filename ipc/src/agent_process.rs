//! The agent process: one vehicle's [`Agent`] (or a few, `run_agents`) driven by the one
//! agent loop ([`swarm_agent::agent_loop`]) over the run's shared-memory services: this
//! module is its [`AgentPort`]. The controller does not know about any of it.
//!
//! Each round: sleep on the run's `frames` bell (module `rendezvous`; bounded so a dead
//! world is noticed),
//! take the newest frame (older queued ones are skipped), take in the beacons the world
//! delivered with it (a follower) and, with state channels, the states, perceive the
//! frame through the sensing layer, step the controller, publish a leader's beacon to the
//! world, then the command and the telemetry; then wake the world (its `answered` bell,
//! or `command-ready`) if a command completed the lockstep tick (the tally of module
//! `rendezvous`) or the process cannot tell. The beacon goes out before the command, so by the time the world has every
//! command of a tick it has every beacon of that tick, and delivers them with the next
//! frame (module `beacon`). On the final frame the process keeps its ports until the
//! supervisor notifies `shutdown` (bounded), so nothing it published is lost, and
//! returns. It is the same [`Agent::new`] and the same calls as the in-process runner.

use std::ops::Range;
use std::time::{Duration, Instant};

use crate::{
    EventListener, FrameReader, FrameSample, FrameSubscriber, Rendezvous, RunId, ServiceError,
    Services, TickService, TickSubscriber, WaitStrategy, termination_requested,
};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::Role;
use swarm_schemas::wire::{Beacon, StateDelivery};

pub use swarm_agent::agent_loop::AgentExit;
use swarm_agent::agent_loop::{AgentPort, LoopTimeouts, Next, PortFrame, fly};
use swarm_agent::sensing::{Perception, SensingError};
use swarm_agent::{Agent, Step};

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
    /// fails. Default [`crate::qos::STALL_TIMEOUT`].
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
            stall_timeout: crate::qos::STALL_TIMEOUT,
            wait: WaitStrategy::Event,
        }
    }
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
        source: crate::Cause,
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
/// fleet is mostly opening services), sleeps once on the `frames` bell, steps the
/// vehicles in turn and wakes the world at most once, so a fleet larger than the cores
/// costs one wake-up per process and not one per vehicle.
pub fn run_agents(
    scenario: &Scenario,
    run: &RunId,
    ids: Range<u32>,
    options: &AgentOptions,
) -> Result<AgentExit, AgentError> {
    run_agents_with(scenario, run, ids, options, |id| Agent::new(scenario, id))
}

/// [`run_agents`] with the agents `make` builds for each vehicle id: an external program's
/// own controller under the scenario's sensing (`swarm-agent-sdk`), over the same ports
/// and the same loop as the built-in agent.
pub fn run_agents_with(
    scenario: &Scenario,
    run: &RunId,
    ids: Range<u32>,
    options: &AgentOptions,
    mut make: impl FnMut(u32) -> Agent,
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
    let node = crate::create_agent_node(run, &name).map_err(|e| setup(lead, e))?;
    let services = Services::open(&node, run, scenario.fleet.count).map_err(|e| setup(lead, e))?;
    let mut members = Vec::with_capacity(ids.len());
    let mut agents = Vec::with_capacity(ids.len());
    for id in ids {
        let agent = make(id);
        let member = Member::open(scenario, run, &node, &services, &agent, options)
            .map_err(|e| setup(id, e))?;
        members.push(member);
        agents.push(agent);
    }
    let wakes = Wakes {
        shutdown: services
            .shutdown_listener(&name)
            .map_err(|e| setup(lead, e))?,
        command_ready: services
            .command_ready_notifier(lead)
            .map_err(|e| setup(lead, e))?,
    };
    let rendezvous = Rendezvous::join(run).map_err(|e| setup(lead, e))?;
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
    let mut port = IpcPort {
        run,
        options,
        services: &services,
        members,
        wakes,
        rendezvous,
        notify: false,
        last_tick: None,
    };
    let mut perception = Perception::with_capacity(scenario.fleet.count);
    let timeouts = LoopTimeouts {
        startup: options.startup_timeout,
        idle: options.idle_timeout,
    };
    fly(&mut port, &mut agents, &mut perception, timeouts)
}

/// One vehicle of an agent process: its ports, and the frame it is stepping on.
struct Member {
    id: u32,
    commands: crate::TopicPublisher<swarm_schemas::wire::Command>,
    telemetry: crate::TopicPublisher<swarm_schemas::wire::Telemetry>,
    /// A group leader's beacon publisher, to the world.
    beacon_out: Option<crate::TopicPublisher<Beacon>>,
    /// A follower's subscription to the beacons the world delivers.
    beacon_in: Option<crate::TickSubscriber<Beacon>>,
    /// With state channels: this agent's `delivered-states` service and subscription.
    states_in: Option<(TickService<StateDelivery>, TickSubscriber<StateDelivery>)>,
    /// Made after every other port of the process (see [`run_agents`]).
    frames: Option<FrameSubscriber>,
    /// The frame the loop is stepping this vehicle on, released when it sends.
    current: Option<FrameSample>,
}

impl Member {
    fn open(
        scenario: &Scenario,
        run: &RunId,
        node: &crate::Node<crate::Ipc>,
        services: &Services,
        agent: &Agent,
        options: &AgentOptions,
    ) -> Result<Member, ServiceError> {
        let id = agent.sensing.id;
        let states_in = match agent.hears_states() {
            true => {
                let service = crate::delivered_states_service(node, run, scenario.fleet.count, id)?;
                let subscriber = crate::delivered_states_subscriber(&service, id)?;
                Some((service, subscriber))
            }
            false => None,
        };
        let stall = options.stall_timeout;
        let member = Member {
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
            current: None,
        };
        Ok(member)
    }

    fn frames(&self) -> &FrameSubscriber {
        self.frames.as_ref().expect("made before the first round")
    }
}

/// The events an agent process sleeps on and sends, one of each for all its vehicles.
struct Wakes {
    shutdown: EventListener,
    command_ready: crate::EventNotifier,
}

/// The agent loop's port over the run's services, for every vehicle of the process.
struct IpcPort<'a> {
    run: &'a RunId,
    options: &'a AgentOptions,
    /// Of the process's node, shared by its vehicles.
    services: &'a Services,
    /// In vehicle order; never empty.
    members: Vec<Member>,
    wakes: Wakes,
    /// The lockstep tally and the bells, mapped before the frame subscribers.
    rendezvous: Rendezvous,
    /// Whether a command of this round completed the tick (or the process cannot tell).
    notify: bool,
    /// The newest tick the first vehicle got a frame of.
    last_tick: Option<u64>,
}

impl AgentPort for IpcPort<'_> {
    type Error = AgentError;

    fn next_frame(
        &mut self,
        index: usize,
        at_least: Option<u64>,
        timeout: Duration,
        agent: &mut Agent,
    ) -> Result<Next<'_>, AgentError> {
        let sample = match self.wait_frame(index, at_least, timeout)? {
            Some(sample) => sample,
            None => return Ok(Next::Stopped),
        };
        let header = *sample.user_header();
        if index == 0 && !header.is_final() {
            self.last_tick = Some(header.tick);
        }
        self.take_beacons(index, agent)?;
        self.take_states(index, agent)?;
        let member = &mut self.members[index];
        let sample = member.current.insert(sample);
        Ok(Next::Frame(PortFrame {
            header,
            states: sample.payload(),
        }))
    }

    fn send(&mut self, index: usize, tick: u64, step: &Step) -> Result<(), AgentError> {
        let member = &mut self.members[index];
        member.current = None;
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
        if let Err(e) = member.telemetry.send_copy(step.telemetry) {
            return Err(self.send_failure(index, &self.services.telemetry, e));
        }
        self.notify |= self.rendezvous.answer(tick);
        Ok(())
    }

    /// Wakes the world if a command of the round completed the lockstep tick (the
    /// tally of module `rendezvous`) or the process cannot tell.
    fn end_round(&mut self, _tick: u64) -> Result<(), AgentError> {
        if std::mem::take(&mut self.notify)
            && let Err(e) = self.rendezvous.wake_world(&self.wakes.command_ready)
        {
            return Err(self.transport(0, &self.services.command_ready, "notifying", e));
        }
        Ok(())
    }

    /// Keeps the ports until the supervisor's `shutdown` (bounded), so nothing this
    /// process published is lost; whether it came.
    fn finish(&mut self) -> Result<bool, AgentError> {
        for member in &mut self.members {
            member.current = None;
        }
        self.wait_for_shutdown()
    }

    fn unusable_frame(&self, index: usize, tick: u64, source: SensingError) -> AgentError {
        AgentError::Sensing {
            run: self.run.clone(),
            id: self.members[index].id,
            tick,
            source,
        }
    }
}

impl IpcPort<'_> {
    fn lead(&self) -> &Member {
        &self.members[0]
    }

    /// Hands every delivered beacon to a follower's agent, which keeps its leader's.
    fn take_beacons(&mut self, index: usize, agent: &mut Agent) -> Result<(), AgentError> {
        let Some(subscriber) = &self.members[index].beacon_in else {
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
                    let service = &self.services.delivered_beacons;
                    return Err(self.transport(index, service, "receiving", e));
                }
            }
        }
    }

    /// Hands every state the links delivered to the agent, which keeps the newest of
    /// each sender.
    fn take_states(&mut self, index: usize, agent: &mut Agent) -> Result<(), AgentError> {
        let Some((service, subscriber)) = &self.members[index].states_in else {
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
                Err(e) => return Err(self.transport(index, service, "receiving", e)),
            }
        }
    }

    /// Vehicle `index`'s newest queued frame, of tick `at_least` or later if given,
    /// sleeping on the `frames` bell until one comes, for at most `timeout`; `None` when the
    /// supervisor said stop.
    fn wait_frame(
        &mut self,
        index: usize,
        at_least: Option<u64>,
        timeout: Duration,
    ) -> Result<Option<FrameSample>, AgentError> {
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
                return Ok(Some(sample));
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
            let slice = (until - now).min(crate::IDLE_CHECK_INTERVAL);
            let frames = self.members[index].frames();
            let queued = || frames.has_samples().unwrap_or(true);
            let bell = self.rendezvous.frames();
            match self.options.wait.wait(&bell, slice, queued) {
                Ok(false) => {
                    // Idle: has the supervisor said stop?
                    match self.wakes.shutdown.try_wait(|_| {}) {
                        Ok(0) => {}
                        Ok(_) => return Ok(None),
                        Err(e) => {
                            let service = &self.services.shutdown;
                            return Err(self.transport(0, service, "waiting", e));
                        }
                    }
                }
                Ok(true) | Err(crate::ListenerWaitError::InterruptSignal) => {}
                Err(e) => {
                    let service = &self.services.frame;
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
            match crate::timed_wait(&self.wakes.shutdown, until - now) {
                Ok(0) | Err(crate::ListenerWaitError::InterruptSignal) => {}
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
        service: &impl crate::PortFactory,
        error: crate::SendError,
    ) -> AgentError {
        if error == crate::SendError::UnableToDeliver {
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
        service: &impl crate::PortFactory,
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
