//! The world process: the [`World`] of a scenario driven over the run's shared-memory
//! services ([`swarm_schemas::services`]). The physics does not know about any of it; this
//! module publishes frames, collects commands and keeps the clock.
//!
//! Lockstep tick k: publish frame k and notify `frame-ready`; wait on `command-ready`
//! (event-driven, no polling) until every agent waited for has answered tick k, or the
//! deadline passes; then integrate one control period. A command of an older tick is late
//! and discarded. An agent that misses the deadline gets a `DEADLINE_MISS` event and is not
//! waited for until it answers a current frame again (`AGENT_RETURNED`); meanwhile its
//! vehicle's motors are cut ([`World::cut_motors`]) and it falls to the ground. Fed the same commands, the trajectories equal the
//! in-process runner's bit for bit: it is the same [`World`].
//!
//! Realtime: frame k is due at t0 + k·period/speed of wall time. Between frames the world
//! applies each command as it arrives (zero-order hold) and measures its age; at the next
//! due time it integrates the period with the commands then held, so a command that
//! arrives within the period of its frame acts over that whole period. Commands answering
//! an older frame are late (applied unless a newer one from the agent is held); an agent
//! without a new command in a period counts as missing.
//!
//! Both clocks end alike: `WorldStats` is published, then the final frame (flag `FINAL`,
//! the state after the last step), then `frame-ready`; the world then keeps its ports
//! until the supervisor notifies `shutdown` (bounded), so the supervisor can drain
//! everything. SIGINT/SIGTERM end every loop with [`NodeError::Interrupted`].

use std::time::{Duration, Instant};

use swarm_schemas::Scenario;
use swarm_schemas::services::{
    self, EventListener, EventNotifier, FramePublisher, RunId, ServiceError, Services,
    TopicPublisher, TopicSubscriber, UpdateConnections, termination_requested,
};
use swarm_schemas::wire::{
    Command, FrameHeader, LatencyStats, VehicleState, WorldEvent, WorldEventKind, WorldStats,
};

use crate::command::CommandRejected;
use crate::world::World;

/// How the world keeps time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clock {
    /// Every tick waits for every agent's command (bounded by the deadline).
    Lockstep,
    /// Ticks follow the wall clock, `speed` simulated seconds per wall second.
    Realtime { speed: f64 },
}

/// Settings of the world process.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldOptions {
    pub clock: Clock,
    /// Lockstep: wall time to wait for the commands of one tick before the missing agents
    /// are declared to have missed the deadline. Default 2 s.
    pub deadline: Duration,
    /// Wall time to wait for every agent and the supervisor to connect before frame 0.
    /// Agents still missing then are reported (`AGENT_ABSENT_AT_START`) and the run
    /// starts; a missing supervisor is an error. Default 30 s.
    pub startup_timeout: Duration,
    /// Wall time to wait for the supervisor's `shutdown` after the final frame. Default 10 s.
    pub shutdown_timeout: Duration,
    /// How long a publisher waits for a lossless reader whose buffer stays full before the
    /// run fails. Default [`services::qos::STALL_TIMEOUT`].
    pub stall_timeout: Duration,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            clock: Clock::Lockstep,
            deadline: Duration::from_secs(2),
            startup_timeout: Duration::from_secs(30),
            shutdown_timeout: Duration::from_secs(10),
            stall_timeout: services::qos::STALL_TIMEOUT,
        }
    }
}

/// Why the world process stopped before the end of the run.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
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
        source: services::Cause,
    },
}

/// Runs `scenario` (validated) as the world process of `run`, until the final frame has
/// gone out and the supervisor has said `shutdown` (or the shutdown timeout passed).
/// Returns what was also published on `world-stats`.
pub fn run_world(
    scenario: &Scenario,
    run: &RunId,
    options: &WorldOptions,
) -> Result<WorldStats, NodeError> {
    if let Clock::Realtime { speed } = options.clock
        && !(speed.is_finite() && speed > 0.0)
    {
        return Err(NodeError::BadSpeed {
            run: run.clone(),
            speed,
        });
    }
    let setup = |source| NodeError::Setup {
        run: run.clone(),
        source,
    };
    let node = services::create_node(run, "world").map_err(setup)?;
    let services = Services::open(&node, run, scenario.fleet.count).map_err(setup)?;
    let mut process = WorldProcess::connect(scenario, run, &services, options)?;
    process.wait_for_readers()?;
    services.fix_lossless_frame_readers();
    process.attach()?;
    process.started = Instant::now();
    match options.clock {
        Clock::Lockstep => process.lockstep()?,
        Clock::Realtime { speed } => process.realtime(speed)?,
    }
    process.finish()
}

/// What the world knows of one agent.
#[derive(Debug, Clone, Copy)]
struct AgentSlot {
    /// Lockstep: the world waits for its commands.
    waited: bool,
    /// Tick it was last waited for, while it is not.
    away_since: u64,
    /// Newest tick it answered with an applied or rejected command.
    answered: Option<u64>,
    /// Realtime: a command arrived in the current period.
    fresh: bool,
}

/// Counts of the run, turned into [`WorldStats`] at the end.
#[derive(Debug, Default)]
struct Counts {
    applied: u64,
    rejected_future: u64,
    late: u64,
    missing: u64,
    deadline_misses: u64,
    overruns: u64,
}

struct WorldProcess<'a> {
    run: &'a RunId,
    services: &'a Services,
    options: &'a WorldOptions,
    world: World,
    ticks: u64,
    frame: Vec<VehicleState>,
    frames: FramePublisher,
    frame_ready: EventNotifier,
    commands: TopicSubscriber<Command>,
    command_ready: EventListener,
    shutdown: EventListener,
    events: TopicPublisher<WorldEvent>,
    stats: TopicPublisher<WorldStats>,
    agents: Vec<AgentSlot>,
    counts: Counts,
    lockstep_latency: Histogram,
    command_age: Histogram,
    started: Instant,
    speed: f64,
}

impl<'a> WorldProcess<'a> {
    /// Every port; the frame publisher first, so every reader attaches to it when it
    /// subscribes (see [`Services::frame_publisher`]).
    fn connect(
        scenario: &Scenario,
        run: &'a RunId,
        services: &'a Services,
        options: &'a WorldOptions,
    ) -> Result<WorldProcess<'a>, NodeError> {
        let setup = |source| NodeError::Setup {
            run: run.clone(),
            source,
        };
        let count = scenario.fleet.count;
        Ok(WorldProcess {
            run,
            services,
            options,
            world: World::new(scenario),
            ticks: scenario.timing.ticks(),
            frame: Vec::with_capacity(count),
            frames: services
                .frame_publisher(options.stall_timeout)
                .map_err(setup)?,
            frame_ready: services.frame_ready_notifier().map_err(setup)?,
            commands: services.command_subscriber("world").map_err(setup)?,
            command_ready: services.command_ready_listener().map_err(setup)?,
            shutdown: services.shutdown_listener("world").map_err(setup)?,
            events: services
                .world_event_publisher(options.stall_timeout)
                .map_err(setup)?,
            stats: services
                .world_stats_publisher(options.stall_timeout)
                .map_err(setup)?,
            agents: vec![
                AgentSlot {
                    waited: true,
                    away_since: 0,
                    answered: None,
                    fresh: false,
                };
                count
            ],
            counts: Counts::default(),
            lockstep_latency: Histogram::new(),
            command_age: Histogram::new(),
            started: Instant::now(),
            speed: 0.0,
        })
    }

    /// Waits, in short sleeps, until every agent has its frame subscriber and command
    /// publisher and a supervisor subscribes to the frames, so nobody misses frame 0.
    fn wait_for_readers(&mut self) -> Result<(), NodeError> {
        const POLL: Duration = Duration::from_millis(5);
        let started = Instant::now();
        let mut present = vec![false; self.agents.len()];
        loop {
            let supervisor = self.services.connected_frame_readers(&mut present);
            let agents_ready = present.iter().all(|&p| p)
                && self.services.command_publishers() >= self.agents.len();
            if supervisor && agents_ready {
                return Ok(());
            }
            if started.elapsed() >= self.options.startup_timeout {
                if !supervisor {
                    return Err(NodeError::SupervisorMissing {
                        run: self.run.clone(),
                        waited: self.options.startup_timeout,
                    });
                }
                let waited = self.options.startup_timeout.as_secs_f64();
                for id in (0..present.len()).filter(|&id| !present[id]) {
                    self.event(WorldEventKind::AGENT_ABSENT_AT_START, id as u32, waited)?;
                }
                return Ok(());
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
    fn attach(&self) -> Result<(), NodeError> {
        let services = self.services;
        self.connect_port(&self.frames, &services.frame)?;
        self.connect_port(&self.commands, &services.command)?;
        self.connect_port(&self.events, &services.world_events)?;
        self.connect_port(&self.stats, &services.world_stats)
    }

    fn connect_port(
        &self,
        port: &impl UpdateConnections,
        service: &impl services::PortFactory,
    ) -> Result<(), NodeError> {
        port.update_connections()
            .map_err(|e| self.transport(service, "connecting", e))
    }

    fn lockstep(&mut self) -> Result<(), NodeError> {
        let deadline = self.options.deadline;
        for tick in 0..self.ticks {
            self.check_stop()?;
            // The round trip includes the world's own publish and notify: on two cores an
            // agent often answers before the notify call has returned.
            let published = Instant::now();
            self.publish_frame(0)?;
            let due = published + deadline;
            let mut pending = self.agents.iter().filter(|a| a.waited).count();
            loop {
                pending -= self.drain_lockstep(tick)?;
                if pending == 0 {
                    break;
                }
                let now = Instant::now();
                if now >= due {
                    self.miss_deadline(tick)?;
                    break;
                }
                self.wait_for_commands(due - now)?;
            }
            self.lockstep_latency
                .record(published.elapsed().as_nanos() as u64);
            for agent in &self.agents {
                if agent.answered != Some(tick) {
                    self.counts.missing += 1;
                }
            }
            self.world.step();
        }
        Ok(())
    }

    /// Takes every queued command; returns how many agents waited for answered `tick`.
    fn drain_lockstep(&mut self, tick: u64) -> Result<usize, NodeError> {
        let mut answered = 0;
        while let Some(command) = self.receive_command()? {
            if command.tick > tick {
                self.reject_future(&command)?;
            } else if command.tick < tick {
                self.counts.late += 1;
            } else {
                self.apply(&command)?;
                let Some(agent) = self.agents.get_mut(command.id as usize) else {
                    continue;
                };
                if agent.answered == Some(tick) {
                    continue;
                }
                agent.answered = Some(tick);
                if agent.waited {
                    answered += 1;
                } else {
                    agent.waited = true;
                    let away = (tick - agent.away_since) as f64;
                    self.event(WorldEventKind::AGENT_RETURNED, command.id, away)?;
                }
            }
        }
        Ok(answered)
    }

    fn miss_deadline(&mut self, tick: u64) -> Result<(), NodeError> {
        let deadline = self.options.deadline.as_secs_f64();
        for id in 0..self.agents.len() {
            let agent = &mut self.agents[id];
            if agent.waited && agent.answered != Some(tick) {
                agent.waited = false;
                agent.away_since = tick;
                self.world.cut_motors(id as u32);
                self.counts.deadline_misses += 1;
                self.event(WorldEventKind::DEADLINE_MISS, id as u32, deadline)?;
            }
        }
        Ok(())
    }

    fn realtime(&mut self, speed: f64) -> Result<(), NodeError> {
        self.speed = speed;
        let period_s = self.world.control_period_ns() as f64 * 1e-9 / speed;
        let due = |tick: u64| Duration::from_secs_f64(tick as f64 * period_s);
        let t0 = self.started;
        for tick in 0..self.ticks {
            self.check_stop()?;
            if t0.elapsed() > due(tick + 1) {
                self.counts.overruns += 1;
            }
            self.publish_frame(0)?;
            let next = t0 + due(tick + 1);
            loop {
                self.drain_realtime(tick)?;
                let now = Instant::now();
                if now >= next {
                    break;
                }
                self.wait_for_commands(next - now)?;
            }
            for agent in &mut self.agents {
                if !agent.fresh {
                    self.counts.missing += 1;
                }
                agent.fresh = false;
            }
            self.world.step();
        }
        Ok(())
    }

    fn drain_realtime(&mut self, tick: u64) -> Result<(), NodeError> {
        let period_ns = self.world.control_period_ns();
        while let Some(command) = self.receive_command()? {
            if command.tick > tick {
                self.reject_future(&command)?;
                continue;
            }
            if command.tick < tick {
                self.counts.late += 1;
            }
            if let Some(agent) = self.agents.get(command.id as usize)
                && agent.answered.is_some_and(|newest| newest > command.tick)
            {
                // The agent's newer command is held already.
                continue;
            }
            if self.apply(&command)? {
                let sim_now = self.started.elapsed().as_secs_f64() * self.speed * 1e9;
                let age = sim_now - (command.tick * period_ns) as f64;
                self.command_age.record(age.max(0.0) as u64);
            }
            if let Some(agent) = self.agents.get_mut(command.id as usize) {
                agent.answered = Some(command.tick);
                agent.fresh = true;
            }
        }
        Ok(())
    }

    /// Applies `command`; a rejection is counted (by the world) and reported. Returns
    /// whether it was applied.
    fn apply(&mut self, command: &Command) -> Result<bool, NodeError> {
        match self.world.apply(command) {
            Ok(()) => {
                self.counts.applied += 1;
                Ok(true)
            }
            Err(rejected) => {
                let reason = match rejected {
                    CommandRejected::UnknownVehicle { .. } => WorldEvent::REJECTED_UNKNOWN_VEHICLE,
                    CommandRejected::WrongKind { .. } => WorldEvent::REJECTED_WRONG_KIND,
                    CommandRejected::NotFinite { .. } => WorldEvent::REJECTED_NOT_FINITE,
                };
                self.event(WorldEventKind::COMMAND_REJECTED, rejected.id(), reason)?;
                Ok(false)
            }
        }
    }

    fn reject_future(&mut self, command: &Command) -> Result<(), NodeError> {
        self.counts.rejected_future += 1;
        self.event(
            WorldEventKind::COMMAND_REJECTED,
            command.id,
            WorldEvent::REJECTED_FUTURE_TICK,
        )
    }

    fn receive_command(&mut self) -> Result<Option<Command>, NodeError> {
        match self.commands.receive() {
            Ok(sample) => Ok(sample.map(|s| *s.payload())),
            Err(e) => Err(self.transport(&self.services.command, "receiving", e)),
        }
    }

    /// Sleeps on `command-ready` for at most `timeout`; checks for a stop when nothing
    /// came for [`services::IDLE_CHECK_INTERVAL`].
    fn wait_for_commands(&mut self, timeout: Duration) -> Result<(), NodeError> {
        let slice = timeout.min(services::IDLE_CHECK_INTERVAL);
        match services::timed_wait(&self.command_ready, slice) {
            Ok(0) if slice < timeout => self.check_stop(),
            Ok(_) => Ok(()),
            Err(services::ListenerWaitError::InterruptSignal) => {
                if termination_requested() {
                    Err(self.interrupted())
                } else {
                    Ok(())
                }
            }
            Err(e) => Err(self.transport(&self.services.command_ready, "waiting", e)),
        }
    }

    /// A signal, or the supervisor's `shutdown` before the end.
    fn check_stop(&mut self) -> Result<(), NodeError> {
        if termination_requested() {
            return Err(self.interrupted());
        }
        match self.shutdown.try_wait(|_| {}) {
            Ok(0) => Ok(()),
            Ok(_) => Err(NodeError::Stopped {
                run: self.run.clone(),
                tick: self.world.tick(),
            }),
            Err(e) => Err(self.transport(&self.services.shutdown, "waiting", e)),
        }
    }

    fn publish_frame(&mut self, flags: u64) -> Result<(), NodeError> {
        let header = FrameHeader {
            flags,
            ..self.world.header()
        };
        self.world.write_frame(&mut self.frame);
        let sent = self
            .frames
            .loan_slice_uninit(self.frame.len())
            .map_err(services::SendError::from)
            .and_then(|mut sample| {
                *sample.user_header_mut() = header;
                sample.write_from_slice(&self.frame).send()
            });
        if let Err(e) = sent {
            return Err(self.send_failure(&self.services.frame, e));
        }
        if let Err(e) = self.frame_ready.notify() {
            return Err(self.transport(&self.services.frame_ready, "notifying", e));
        }
        Ok(())
    }

    fn event(&mut self, kind: WorldEventKind, agent: u32, value: f64) -> Result<(), NodeError> {
        let header = self.world.header();
        let event = WorldEvent {
            tick: header.tick,
            sim_time_ns: header.sim_time_ns,
            kind,
            agent,
            value,
        };
        match self.events.send_copy(event) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.send_failure(&self.services.world_events, e)),
        }
    }

    /// Publishes the stats and the final frame, then waits for `shutdown`.
    fn finish(mut self) -> Result<WorldStats, NodeError> {
        let stats = self.world_stats();
        if let Err(e) = self.stats.send_copy(stats) {
            return Err(self.send_failure(&self.services.world_stats, e));
        }
        self.publish_frame(FrameHeader::FINAL)?;
        let until = Instant::now() + self.options.shutdown_timeout;
        loop {
            let now = Instant::now();
            if now >= until || termination_requested() {
                // The run is complete either way; the supervisor may have gone.
                return Ok(stats);
            }
            match services::timed_wait(&self.shutdown, until - now) {
                Ok(0) | Err(services::ListenerWaitError::InterruptSignal) => {}
                Ok(_) => return Ok(stats),
                Err(e) => return Err(self.transport(&self.services.shutdown, "waiting", e)),
            }
        }
    }

    fn world_stats(&self) -> WorldStats {
        let (clock, speed) = match self.options.clock {
            Clock::Lockstep => (WorldStats::LOCKSTEP, 0.0),
            Clock::Realtime { speed } => (WorldStats::REALTIME, speed),
        };
        WorldStats {
            ticks: self.world.tick(),
            sim_time_ns: self.world.sim_time_ns(),
            wall_time_ns: self.started.elapsed().as_nanos() as u64,
            clock,
            _reserved: 0,
            speed,
            commands_applied: self.counts.applied,
            commands_rejected: self.world.rejected_commands() + self.counts.rejected_future,
            commands_late: self.counts.late,
            commands_missing: self.counts.missing,
            deadline_misses: self.counts.deadline_misses,
            overruns: self.counts.overruns,
            lockstep_latency: self.lockstep_latency.stats(),
            command_age: self.command_age.stats(),
        }
    }

    fn interrupted(&self) -> NodeError {
        NodeError::Interrupted {
            run: self.run.clone(),
            tick: self.world.tick(),
        }
    }

    /// A failed send: stalled reader, signal, or another failure.
    fn send_failure(
        &self,
        service: &impl services::PortFactory,
        error: services::SendError,
    ) -> NodeError {
        if error == services::SendError::UnableToDeliver {
            if termination_requested() {
                return self.interrupted();
            }
            return NodeError::Stalled {
                run: self.run.clone(),
                service: service.name().to_string(),
                tick: self.world.tick(),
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
    ) -> NodeError {
        NodeError::Transport {
            run: self.run.clone(),
            service: service.name().to_string(),
            action,
            tick: self.world.tick(),
            source: Box::new(error),
        }
    }
}

/// A log-linear histogram of nanosecond values, allocated once: values below 64 have a
/// bucket each, larger ones 32 buckets per power of two (relative width 1/32).
struct Histogram {
    buckets: Vec<u64>,
    count: u64,
    max: u64,
}

impl Histogram {
    const SUB: u32 = 32;
    /// Index of the bucket of `u64::MAX` (shift 63 − 5, top 2 SUB − 1), plus one.
    const LEN: usize = (Self::SUB as usize) * (63 - 5) + 2 * Self::SUB as usize;

    fn new() -> Histogram {
        Histogram {
            buckets: vec![0; Self::LEN],
            count: 0,
            max: 0,
        }
    }

    fn index(value: u64) -> usize {
        if value < 2 * u64::from(Self::SUB) {
            return value as usize;
        }
        // value >> shift is in [SUB, 2 SUB).
        let shift = 63 - value.leading_zeros() - Self::SUB.trailing_zeros();
        (Self::SUB * shift) as usize + (value >> shift) as usize
    }

    /// The largest value of bucket `index`.
    fn upper(index: usize) -> u64 {
        if index < 2 * Self::SUB as usize {
            return index as u64;
        }
        let shift = index as u32 / Self::SUB - 1;
        let top = index as u64 - u64::from(Self::SUB * shift);
        ((top + 1) << shift).wrapping_sub(1)
    }

    fn record(&mut self, value: u64) {
        self.buckets[Self::index(value)] += 1;
        self.count += 1;
        self.max = self.max.max(value);
    }

    /// The smallest bucket bound with at least `fraction` of the values at or below it,
    /// capped by the exact maximum.
    fn quantile(&self, fraction: f64) -> u64 {
        let rank = ((fraction * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (index, &n) in self.buckets.iter().enumerate() {
            seen += n;
            if seen >= rank {
                return Self::upper(index).min(self.max);
            }
        }
        self.max
    }

    fn stats(&self) -> LatencyStats {
        if self.count == 0 {
            return LatencyStats::default();
        }
        LatencyStats {
            count: self.count,
            p50_ns: self.quantile(0.5),
            p99_ns: self.quantile(0.99),
            max_ns: self.max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_buckets_are_contiguous_and_tight() {
        let mut previous = None;
        for value in (0..5_000u64).chain([u64::MAX / 3, u64::MAX - 1, u64::MAX]) {
            let index = Histogram::index(value);
            assert!(index < Histogram::LEN, "{value} → {index}");
            assert!(Histogram::upper(index) >= value, "{value}");
            if let Some((v, i)) = previous
                && value == v + 1
            {
                assert!(index == i || index == i + 1, "{value}: {i} → {index}");
            }
            previous = Some((value, index));
            if value >= 64 {
                let width = Histogram::upper(index) - (Histogram::upper(index - 1));
                assert!(width as f64 <= value as f64 / 32.0 + 1.0, "{value}");
            }
        }
    }

    #[test]
    fn histogram_percentiles_of_a_uniform_ramp() {
        let mut histogram = Histogram::new();
        for value in 1..=1_000u64 {
            histogram.record(value * 1_000);
        }
        let stats = histogram.stats();
        assert_eq!((stats.count, stats.max_ns), (1_000, 1_000_000));
        let close = |got: u64, want: f64| (got as f64 - want).abs() <= want / 32.0;
        assert!(close(stats.p50_ns, 500_000.0), "p50 {}", stats.p50_ns);
        assert!(close(stats.p99_ns, 990_000.0), "p99 {}", stats.p99_ns);
        assert_eq!(Histogram::new().stats(), LatencyStats::default());
    }
}
