//! The in-process runner: every vehicle's sensing and controller and the world in one
//! process. The world's [`Scheduler`] drives it exactly as it drives the world process,
//! over `Loopback`, a transport that steps the agents when a frame is published and
//! queues what they send; so it runs the same physics, sensing, control and admission
//! code as the separate processes, and is both the fast path for closed-loop tests and
//! the baseline the multi-process runtime must match.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use swarm_agent::Agent;
use swarm_agent::sensing::Perception;
use swarm_network::Network;
use swarm_schemas::Scenario;
use swarm_schemas::grid::Grid;
use swarm_schemas::summary::{Outcome, Summary};
use swarm_schemas::wire::{
    AgentLinkStats, Crash, VehicleState, WorldEvent, WorldEventKind, WorldStats,
};
use swarm_world::{Clock, Frame, Log, Scheduler, Transport, Uplink, World};

use crate::progress::Progress;
use crate::run_summary::{self, RunRecord};
use swarm_measure::safety::SafetyMonitor;
use swarm_measure::swarm_metrics::MetricsMonitor;

/// Every agent has answered before the scheduler looks, so no deadline is reached; this
/// one only has to be representable as an instant from now.
const NO_DEADLINE: Duration = Duration::from_secs(3600);

/// How often the runner asks its progress whether to stop, in ticks: often enough that
/// Ctrl-C takes effect at once to a user, rarely enough that the check costs nothing.
const STOP_CHECK_TICKS: u64 = 64;

/// Fleets at least this large find each agent's neighbours through a [`Grid`] of the
/// frame; smaller ones let every agent go through the whole frame, which is as fast or
/// faster there: a candidate from the grid costs about three times a pair of the plain
/// loop, and in a fleet of a hundred the 27 cubes around a vehicle hold a third of it or
/// more (`cargo bench -p swarm-agent --bench neighbours`; docs/performance.md, "Benchmarks"). Both
/// give the same perceptions bit for bit.
pub const GRID_FROM_VEHICLES: usize = 200;

/// Runs `scenario` (already validated) to its end, or until `progress` asks it to stop
/// (every agent's outcome is then `interrupted`), and summarises the run.
pub fn run(scenario: &Scenario, progress: &mut dyn Progress) -> Summary {
    run_measured(scenario, progress).summary
}

/// A finished in-process run: its summary, the world's stats and the final frame's
/// states (what `swarm bench` compares other transports with, bit for bit).
pub struct Measured {
    pub summary: Summary,
    pub stats: WorldStats,
    pub final_states: Vec<VehicleState>,
}

/// [`run`], with the world's stats and the final states.
pub fn run_measured(scenario: &Scenario, progress: &mut dyn Progress) -> Measured {
    let agents = (0..scenario.fleet.count as u32)
        .map(|id| Agent::new(scenario, id))
        .collect();
    run_agents(scenario, agents, progress)
}

/// [`run_measured`] with these agents, one per vehicle in vehicle order, in place of the
/// scenario's (`swarm verify` of a run with `[external]` vehicles: agents that send the
/// recorded commands).
pub fn run_agents(
    scenario: &Scenario,
    agents: Vec<Agent>,
    progress: &mut dyn Progress,
) -> Measured {
    let started = Instant::now();
    let ticks = scenario.timing.ticks();
    let network = Network::new(scenario);
    let mut scheduler = Scheduler::new(World::new(scenario), network, ticks, Clock::Lockstep);
    let mut loopback = Loopback::new(scenario, agents, progress);
    let stopped = scheduler.run(&mut loopback, NO_DEADLINE).is_err();
    let stats = scheduler
        .publish_final(&mut loopback, |_, _| Ok(()))
        .expect("only the per-tick stop check fails, which the final frame does not make");
    let world = scheduler.world();
    let done = world.header().tick;
    loopback.progress.advance(done, ticks);
    let outcome = if stopped {
        Outcome::Failed("interrupted".to_owned())
    } else {
        Outcome::Completed
    };

    let summary = run_summary::summarise(RunRecord {
        scenario,
        clock: "in-process",
        last_header: world.header(),
        last_frame: &loopback.last_frame,
        safety: &loopback.safety,
        metrics: loopback.metrics.summary(),
        frames_recorded: done + 1,
        frames_lost: 0,
        commands_rejected: world.rejected_commands(),
        comm: None,
        world_stats: Some(stats),
        links: &loopback.links,
        crashes: &loopback.crashes,
        non_finite: &loopback.non_finite,
        outcomes: vec![outcome; scenario.fleet.count],
        wall_time_s: started.elapsed().as_secs_f64(),
    });
    Measured {
        summary,
        stats,
        final_states: loopback.last_frame,
    }
}

/// The agents of a run in this process: a published frame is observed (safety,
/// progress) and stepped by every agent at once; their commands and beacons wait in a
/// queue for the scheduler. The world's crash reports are kept for the summary.
struct Loopback<'a> {
    agents: Vec<Agent>,
    perception: Perception,
    /// The frame's positions filed by the sensing radius, when the fleet is large enough
    /// and the agents perceive the frame (not the state channels).
    grid: Option<Grid>,
    sensing_m: f64,
    /// One agent's candidates from `grid`.
    candidates: Vec<u32>,
    queue: VecDeque<Uplink>,
    safety: SafetyMonitor,
    metrics: MetricsMonitor,
    progress: &'a mut dyn Progress,
    last_frame: Vec<VehicleState>,
    /// The newest per-vehicle link counts.
    links: Vec<AgentLinkStats>,
    crashes: Vec<Crash>,
    /// The world's `NOT_FINITE` events.
    non_finite: Vec<WorldEvent>,
    ticks: u64,
    report_every: u64,
}

impl<'a> Loopback<'a> {
    fn new(
        scenario: &Scenario,
        agents: Vec<Agent>,
        progress: &'a mut dyn Progress,
    ) -> Loopback<'a> {
        let count = scenario.fleet.count;
        let ticks = scenario.timing.ticks();
        let use_grid = count >= GRID_FROM_VEHICLES && !agents.iter().any(Agent::hears_states);
        Loopback {
            agents,
            perception: Perception::with_capacity(count),
            grid: use_grid.then(Grid::new),
            sensing_m: scenario.sensing.radius_m,
            candidates: Vec::with_capacity(count),
            queue: VecDeque::with_capacity(2 * count),
            safety: SafetyMonitor::for_scenario(scenario),
            metrics: MetricsMonitor::for_scenario(scenario),
            progress,
            last_frame: Vec::with_capacity(count),
            links: Vec::new(),
            // At most one per vehicle.
            crashes: Vec::with_capacity(count),
            non_finite: Vec::new(),
            ticks,
            report_every: (ticks / 100).max(1),
        }
    }
}

/// The run was asked to end early ([`Progress::stop_requested`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stopped;

impl Transport for Loopback<'_> {
    type Error = Stopped;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), Stopped> {
        let header = &frame.header;
        for &beacon in frame.beacons {
            if let Some(agent) = self.agents.get_mut(beacon.recipient as usize) {
                agent.receive_beacon(beacon);
            }
        }
        for (agent, heard) in self.agents.iter_mut().zip(frame.heard) {
            for &delivery in heard {
                agent.receive_state(delivery);
            }
        }
        let (closest, _) = self
            .safety
            .observe(header.sim_time_ns as f64 / 1e9, frame.states);
        self.metrics
            .observe(header.tick, frame.states, closest.map(|c| c.distance));
        self.progress.frame(header, frame.states);
        if header.is_final() {
            self.last_frame.clear();
            self.last_frame.extend_from_slice(frame.states);
            return Ok(());
        }
        if let Some(grid) = &mut self.grid {
            grid.build(self.sensing_m, frame.states.iter().map(|s| s.position));
        }
        for (i, agent) in self.agents.iter_mut().enumerate() {
            let candidates = match (&self.grid, frame.states.get(i)) {
                (Some(grid), Some(own)) => {
                    grid.candidates(&own.position, &mut self.candidates);
                    self.candidates.sort_unstable();
                    Some(self.candidates.as_slice())
                }
                _ => None,
            };
            let step = agent
                .step_among(header, frame.states, candidates, &mut self.perception)
                .expect("the world's frame holds every vehicle");
            self.progress
                .telemetry(self.perception.time_s, &step.telemetry);
            if let Some(beacon) = step.beacon {
                self.queue.push_back(Uplink::Beacon(beacon));
            }
            self.queue.push_back(Uplink::Command(step.command));
        }
        if header.tick.is_multiple_of(self.report_every) {
            self.progress.advance(header.tick, self.ticks);
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, Stopped> {
        Ok(self.queue.pop_front())
    }

    fn log(&mut self, entry: Log<'_>) -> Result<(), Stopped> {
        match entry {
            Log::Event(event) if event.kind == WorldEventKind::NOT_FINITE => {
                self.non_finite.push(*event)
            }
            Log::Crash(crash) => self.crashes.push(*crash),
            Log::Sent(_, sent) => sent.iter().for_each(|s| self.progress.command_sent(s)),
            Log::LinkStats(_, stats) => {
                self.links.clear();
                self.links.extend_from_slice(stats);
            }
            Log::Event(_) | Log::Applied(..) => {}
        }
        Ok(())
    }

    /// Asks every [`STOP_CHECK_TICKS`] ticks: the signal check takes iceoryx2's global
    /// lock, which a tick needs no more often.
    fn check_stop(&mut self, tick: u64) -> Result<(), Stopped> {
        if tick.is_multiple_of(STOP_CHECK_TICKS) && self.progress.stop_requested() {
            Err(Stopped)
        } else {
            Ok(())
        }
    }
}
