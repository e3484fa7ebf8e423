//! The world's clock, its scheduling of ticks and its admission of commands and beacons:
//! plain code over a [`Transport`], driven alike by the world process (iceoryx2, module
//! `node`) and the in-process runner. Whatever reaches or leaves the world passes here, so
//! this is where a model of the links (delay, loss, rate) takes hold.
//!
//! Lockstep tick k: publish frame k with the beacons due by then, take commands until
//! every agent waited for has answered tick k or the deadline passes, hand each to its
//! link, apply the commands due, publish what was taken in (with `[comm]`: each command
//! with what became of it) and what was applied, integrate one control period.
//! A command of an older tick is late and discarded. An agent that misses the deadline
//! gets a `DEADLINE_MISS` event and is not waited for until it answers a current frame
//! again (`AGENT_RETURNED`); meanwhile its vehicle's motors are cut ([`World::cut_motors`])
//! and it falls to the ground.
//!
//! Realtime: frame k is due at t0 + k·period/speed of wall time. Between frames the world
//! applies each command as its link delivers it (zero-order hold) and measures its age; at
//! the next due time it integrates the period with the commands then held. Commands
//! answering an older frame are late (applied unless a newer one from the agent is held);
//! an agent without a new command in a period counts as missing.
//!
//! With state channels (`[comm.own_state]`, `[comm.neighbour_state]`), each frame also
//! sends every vehicle's state to its own agent and to every agent within the sensing
//! radius, and carries, per agent, the newest state of each sender the links delivered
//! by then ([`Frame::heard`]).
//!
//! On either clock, the crashes an integration finds go out right after it
//! ([`Log::Crash`]), before the frame that shows them; so does a vehicle's first
//! non-finite number, in a refused command or its state (a `NOT_FINITE` event).
//!
//! Files: `transport` (the [`Transport`] trait and what crosses it), `delivery` (what the
//! network layer decides for each message, and the failsafe), `states` (the state
//! channels).

mod delivery;
mod realtime;
mod states;
mod transport;

pub use transport::{Clock, Frame, Log, Transport, Uplink};

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use swarm_network::{Histogram, Network};
use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, CommandFate, FrameHeader, SentCommand,
    VehicleState, VehicleTruth, WorldEvent, WorldEventKind, WorldStats,
};

use crate::command::CommandRejected;
use crate::in_flight::InFlight;
use crate::world::World;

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
    /// Realtime: of `missing`, those whose frame went out late (see `late_frame`).
    missing_late_frame: u64,
    deadline_misses: u64,
    overruns: u64,
}

/// The world of a run with its clock, stepped over a [`Transport`].
pub struct Scheduler {
    world: World,
    clock: Clock,
    ticks: u64,
    agents: Vec<AgentSlot>,
    counts: Counts,
    frame: Vec<VehicleState>,
    /// The links every command and beacon passes through.
    network: Network,
    commands_in_flight: InFlight<Command>,
    /// Beacon copies addressed to followers, delivered with the first frame they are
    /// due by.
    beacons_in_flight: InFlight<Beacon>,
    delivered: Vec<Beacon>,
    /// The state channels' messages in flight and, per agent, what the current frame
    /// delivers (empty without state channels).
    states: states::StateChannels,
    /// Per vehicle: when its newest command took effect (ns), and whether the failsafe
    /// has acted since.
    last_applied_ns: Vec<u64>,
    failsafe_on: Vec<bool>,
    failsafes: u64,
    /// Commands read while looking for beacons, before the frame they meet.
    held_back: VecDeque<Command>,
    applied: Vec<AppliedCommand>,
    /// With `[comm]`: the commands taken in during the tick, with what became of each
    /// (`None` without: every command is then applied as sent).
    sent: Option<Vec<SentCommand>>,
    /// With `[comm]`: ticks between publications of the per-vehicle link counts, and
    /// their buffer.
    link_stats_every: Option<u64>,
    link_stats: Vec<AgentLinkStats>,
    truth: Vec<VehicleTruth>,
    lockstep_latency: Histogram,
    command_age: Histogram,
    /// Realtime, per frame: wall time from its due time to its publication, ns.
    frame_lateness: Histogram,
    started: Instant,
}

impl Scheduler {
    /// `world` run for `ticks` control periods on `clock`, its messages passing through
    /// `network`; every buffer is allocated here, none per tick.
    pub fn new(world: World, network: Network, ticks: u64, clock: Clock) -> Scheduler {
        let count = world.vehicle_count();
        let states = states::StateChannels::new(network.models_states(), count);
        let period_s = world.control_period_ns() as f64 * 1e-9;
        let modelled = network.is_modelled();
        let link_stats_every =
            modelled.then(|| ((AgentLinkStats::PERIOD_S / period_s).round() as u64).max(1));
        Scheduler {
            clock,
            ticks,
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
            frame: Vec::with_capacity(count),
            network,
            commands_in_flight: InFlight::with_capacity(2 * count),
            beacons_in_flight: InFlight::with_capacity(2 * count),
            delivered: Vec::with_capacity(count),
            states,
            last_applied_ns: vec![0; count],
            failsafe_on: vec![false; count],
            failsafes: 0,
            held_back: VecDeque::with_capacity(count),
            applied: Vec::with_capacity(2 * count),
            sent: modelled.then(|| Vec::with_capacity(2 * count)),
            link_stats_every,
            link_stats: Vec::with_capacity(if link_stats_every.is_some() {
                4 * count
            } else {
                0
            }),
            truth: Vec::with_capacity(if world.has_truth() { count } else { 0 }),
            lockstep_latency: Histogram::new(),
            command_age: Histogram::new(),
            frame_lateness: Histogram::new(),
            started: Instant::now(),
            world,
        }
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    /// Reports agent `id` absent when the run starts, after `waited_s` seconds.
    pub fn absent_at_start<T: Transport>(
        &mut self,
        transport: &mut T,
        id: u32,
        waited_s: f64,
    ) -> Result<(), T::Error> {
        self.event(
            transport,
            WorldEventKind::AGENT_ABSENT_AT_START,
            id,
            waited_s,
        )
    }

    /// Runs every tick on the clock; `deadline` bounds the lockstep wait for an agent.
    pub fn run<T: Transport>(
        &mut self,
        transport: &mut T,
        deadline: Duration,
    ) -> Result<(), T::Error> {
        self.started = Instant::now();
        match self.clock {
            Clock::Lockstep => self.lockstep(transport, deadline),
            Clock::Realtime { speed } => self.realtime(transport, speed),
        }
    }

    /// Ends the run: delivers what is due, hands the run's stats to `announce`, then
    /// publishes the final frame (flag `FINAL`, the state after the last step), which no
    /// agent answers. Returns the stats.
    pub fn publish_final<T: Transport>(
        &mut self,
        transport: &mut T,
        announce: impl FnOnce(&mut T, &WorldStats) -> Result<(), T::Error>,
    ) -> Result<WorldStats, T::Error> {
        let header = self.prepare_frame(transport, FrameHeader::FINAL)?;
        if self.link_stats_every.is_some() {
            self.publish_link_stats(transport)?;
        }
        let stats = self.stats();
        announce(transport, &stats)?;
        self.send_frame(transport, header)?;
        Ok(stats)
    }

    fn lockstep<T: Transport>(
        &mut self,
        transport: &mut T,
        deadline: Duration,
    ) -> Result<(), T::Error> {
        for tick in 0..self.ticks {
            transport.check_stop(tick)?;
            // The round trip includes the world's own publish: on two cores an agent often
            // answers before the publishing call has returned.
            let mut pending = self.agents.iter().filter(|a| a.waited).count();
            transport.await_answers(tick, pending);
            let published = Instant::now();
            self.publish_frame(transport, 0)?;
            let due = published + deadline;
            loop {
                pending -= self.drain_lockstep(transport, tick)?;
                if pending == 0 {
                    break;
                }
                let now = Instant::now();
                if now >= due {
                    self.miss_deadline(transport, tick, deadline)?;
                    break;
                }
                self.wait(transport, tick, due - now)?;
            }
            self.lockstep_latency
                .record(published.elapsed().as_nanos() as u64);
            self.deliver_commands(transport, self.world.sim_time_ns(), None)?;
            self.check_failsafe(transport)?;
            for agent in &self.agents {
                if agent.answered != Some(tick) {
                    self.counts.missing += 1;
                }
            }
            self.step(transport)?;
        }
        Ok(())
    }

    /// Takes every queued message; returns how many agents waited for answered `tick`.
    fn drain_lockstep<T: Transport>(
        &mut self,
        transport: &mut T,
        tick: u64,
    ) -> Result<usize, T::Error> {
        let mut answered = 0;
        while let Some(command) = self.next_command(transport)? {
            let now = self.world.sim_time_ns();
            if command.tick > tick {
                self.took_in(&command, now, CommandFate::FUTURE, 0);
                self.reject_future(transport, &command)?;
            } else if command.tick < tick {
                self.took_in(&command, now, CommandFate::LATE, 0);
                self.counts.late += 1;
            } else {
                self.send_command(transport, &command, now)?;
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
                    self.event(transport, WorldEventKind::AGENT_RETURNED, command.id, away)?;
                }
            }
        }
        Ok(answered)
    }

    fn miss_deadline<T: Transport>(
        &mut self,
        transport: &mut T,
        tick: u64,
        deadline: Duration,
    ) -> Result<(), T::Error> {
        for id in 0..self.agents.len() {
            let agent = &mut self.agents[id];
            if agent.waited && agent.answered != Some(tick) {
                agent.waited = false;
                agent.away_since = tick;
                self.world.cut_motors(id as u32);
                self.counts.deadline_misses += 1;
                let waited = deadline.as_secs_f64();
                self.event(transport, WorldEventKind::DEADLINE_MISS, id as u32, waited)?;
            }
        }
        Ok(())
    }

    /// The next queued command; beacons met on the way go to their links.
    fn next_command<T: Transport>(
        &mut self,
        transport: &mut T,
    ) -> Result<Option<Command>, T::Error> {
        if let Some(command) = self.held_back.pop_front() {
            return Ok(Some(command));
        }
        loop {
            match transport.receive()? {
                Some(Uplink::Command(command)) => return Ok(Some(command)),
                Some(Uplink::Beacon(beacon)) => self.send_beacon(&beacon),
                None => return Ok(None),
            }
        }
    }

    fn wait<T: Transport>(
        &mut self,
        transport: &mut T,
        tick: u64,
        timeout: Duration,
    ) -> Result<(), T::Error> {
        transport.wait(timeout)?;
        transport.check_stop(tick)
    }

    /// Applies `command` at simulated time `now`; a rejection is counted (by the world)
    /// and reported. Returns whether it was applied.
    fn apply<T: Transport>(
        &mut self,
        transport: &mut T,
        command: &Command,
        now: u64,
    ) -> Result<bool, T::Error> {
        match self.world.apply(command) {
            Ok(()) => {
                self.counts.applied += 1;
                if let Some(id) = self.last_applied_ns.get_mut(command.id as usize) {
                    *id = now;
                    self.failsafe_on[command.id as usize] = false;
                }
                self.applied.push(AppliedCommand {
                    applied_tick: self.world.tick(),
                    applied_time_ns: now,
                    command: *command,
                });
                Ok(true)
            }
            Err(rejected) => {
                let reason = match rejected {
                    CommandRejected::UnknownVehicle { .. } => WorldEvent::REJECTED_UNKNOWN_VEHICLE,
                    CommandRejected::WrongKind { .. } => WorldEvent::REJECTED_WRONG_KIND,
                    CommandRejected::NotFinite { .. } => WorldEvent::REJECTED_NOT_FINITE,
                    CommandRejected::NoRotation { .. } => WorldEvent::REJECTED_NO_ROTATION,
                };
                let id = rejected.id();
                self.event(transport, WorldEventKind::COMMAND_REJECTED, id, reason)?;
                self.report_non_finite(transport)?;
                Ok(false)
            }
        }
    }

    fn reject_future<T: Transport>(
        &mut self,
        transport: &mut T,
        command: &Command,
    ) -> Result<(), T::Error> {
        self.counts.rejected_future += 1;
        let reason = WorldEvent::REJECTED_FUTURE_TICK;
        self.event(
            transport,
            WorldEventKind::COMMAND_REJECTED,
            command.id,
            reason,
        )
    }

    /// Hands the log what the tick took in and applied (and now and then the link counts),
    /// integrates it, and reports the crashes it found.
    fn step<T: Transport>(&mut self, transport: &mut T) -> Result<(), T::Error> {
        let header = self.world.header();
        if let Some(sent) = &mut self.sent {
            transport.log(Log::Sent(&header, sent))?;
            sent.clear();
        }
        transport.log(Log::Applied(&header, &self.applied))?;
        self.applied.clear();
        if let Some(every) = self.link_stats_every
            && (self.world.tick() + 1).is_multiple_of(every)
        {
            self.publish_link_stats(transport)?;
        }
        self.world.step();
        self.world
            .new_crashes()
            .try_for_each(|crash| transport.log(Log::Crash(crash)))?;
        self.report_non_finite(transport)
    }

    /// Sends a `NOT_FINITE` event for each first non-finite number the world found.
    fn report_non_finite<T: Transport>(&mut self, transport: &mut T) -> Result<(), T::Error> {
        self.world.take_non_finite().try_for_each(|n| {
            transport.log(Log::Event(&WorldEvent {
                tick: n.tick,
                sim_time_ns: n.sim_time_ns,
                kind: WorldEventKind::NOT_FINITE,
                agent: n.id,
                value: n.field as f64,
            }))
        })
    }

    fn publish_link_stats<T: Transport>(&mut self, transport: &mut T) -> Result<(), T::Error> {
        self.network.vehicle_stats(&mut self.link_stats);
        transport.log(Log::LinkStats(&self.world.header(), &self.link_stats))
    }

    /// Publishes the current frame with the beacons due by its time.
    fn publish_frame<T: Transport>(
        &mut self,
        transport: &mut T,
        flags: u64,
    ) -> Result<(), T::Error> {
        let header = self.prepare_frame(transport, flags)?;
        self.send_frame(transport, header)
    }

    /// Takes in what is still queued and collects the beacons due by the current frame.
    fn prepare_frame<T: Transport>(
        &mut self,
        transport: &mut T,
        flags: u64,
    ) -> Result<FrameHeader, T::Error> {
        // A beacon sent before the last command of the tick may still be queued behind
        // it: read the queue to its end, holding back the commands for the next drain,
        // which judges them against the tick they meet.
        while let Some(message) = transport.receive()? {
            match message {
                Uplink::Beacon(beacon) => self.send_beacon(&beacon),
                Uplink::Command(command) => self.held_back.push_back(command),
            }
        }
        let header = FrameHeader {
            flags,
            ..self.world.header()
        };
        self.delivered.clear();
        let (delivered, stats) = (&mut self.delivered, &mut self.network.beacon_stats);
        let _: Result<(), ()> =
            self.beacons_in_flight
                .take_due(header.sim_time_ns, |sent, beacon| {
                    stats.delivered(beacon.recipient as usize, sent, header.sim_time_ns);
                    delivered.push(beacon);
                    Ok(())
                });
        Ok(header)
    }

    fn send_frame<T: Transport>(
        &mut self,
        transport: &mut T,
        header: FrameHeader,
    ) -> Result<(), T::Error> {
        self.world.write_frame(&mut self.frame);
        self.world.write_truth(&mut self.truth);
        self.states.exchange(
            &mut self.network,
            &self.frame,
            header.sim_time_ns,
            !header.is_final(),
        );
        transport.publish_frame(&Frame {
            header,
            states: &self.frame,
            beacons: &self.delivered,
            heard: self.states.heard(),
            truth: &self.truth,
        })
    }

    fn event<T: Transport>(
        &mut self,
        transport: &mut T,
        kind: WorldEventKind,
        agent: u32,
        value: f64,
    ) -> Result<(), T::Error> {
        let header = self.world.header();
        transport.log(Log::Event(&WorldEvent {
            tick: header.tick,
            sim_time_ns: header.sim_time_ns,
            kind,
            agent,
            value,
        }))
    }

    /// Timing and admission counts of the run so far.
    pub fn stats(&self) -> WorldStats {
        let (clock, speed) = match self.clock {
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
            commands_missing_late_frame: self.counts.missing_late_frame,
            deadline_misses: self.counts.deadline_misses,
            overruns: self.counts.overruns,
            lockstep_latency: self.lockstep_latency.stats(),
            command_age: self.command_age.stats(),
            frame_lateness: self.frame_lateness.stats(),
            command_link: self.network.command_stats.to_wire(),
            beacon_link: self.network.beacon_stats.to_wire(),
            own_state_link: self.network.own_state_stats.to_wire(),
            neighbour_state_link: self.network.neighbour_state_stats.to_wire(),
            failsafes: self.failsafes,
        }
    }
}
