//! A restarted agent's controller joins a flight under way: its attitude filters start
//! from what its vehicle holds (`AttitudeShaper::join`), so its first steps neither tip
//! nor ground the vehicle. The world's scheduler runs in process over a transport that
//! steps every vehicle's agent and, at one tick, replaces vehicle 3's with a new one, as
//! `swarm run --restart-agents` starts a new process; at the moments where restarted
//! processes crashed their vehicles (c1-goal from the ground: 0.036 and 0.046 s into the
//! climb; from 5 m up: 0.964 and 2.274 s), and a few more.

use std::convert::Infallible;
use std::time::Duration;

use swarm_agent::Agent;
use swarm_agent::sensing::Perception;
use swarm_network::Network;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::StartLayout;
use swarm_schemas::wire::Crash;
use swarm_tests::scenario;
use swarm_world::{Clock, Frame, Log, Scheduler, Transport, Uplink, World};

/// Steps every agent on every frame; at `restart_at`, vehicle 3's agent is a new one.
struct Restarting<'a> {
    scenario: &'a Scenario,
    agents: Vec<Agent>,
    perception: Perception,
    restart_at: u64,
    queue: Vec<Uplink>,
    crashes: Vec<Crash>,
}

impl Transport for Restarting<'_> {
    type Error = Infallible;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), Infallible> {
        let header = frame.header;
        if header.is_final() {
            return Ok(());
        }
        if header.tick == self.restart_at {
            self.agents[3] = Agent::new(self.scenario, 3);
        }
        for agent in &mut self.agents {
            let step = agent
                .step(&header, frame.states, &mut self.perception)
                .expect("a frame of this scenario");
            self.queue.push(Uplink::Command(step.command));
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, Infallible> {
        Ok(self.queue.pop())
    }

    fn log(&mut self, entry: Log<'_>) -> Result<(), Infallible> {
        if let Log::Crash(crash) = entry {
            self.crashes.push(*crash);
        }
        Ok(())
    }
}

/// The crashes of `s` with vehicle 3's agent replaced at `tick`.
fn crashes_with_restart_at(s: &Scenario, tick: u64) -> Vec<Crash> {
    let mut transport = Restarting {
        scenario: s,
        agents: (0..s.fleet.count as u32)
            .map(|id| Agent::new(s, id))
            .collect(),
        perception: Perception::with_capacity(s.fleet.count),
        restart_at: tick,
        queue: Vec::new(),
        crashes: Vec::new(),
    };
    let ticks = s.timing.ticks();
    let mut scheduler = Scheduler::new(World::new(s), Network::new(s), ticks, Clock::Lockstep);
    let Ok(()) = scheduler.run(&mut transport, Duration::from_secs(60));
    transport.crashes
}

#[test]
fn a_restarted_controller_joins_the_climb_without_crashing_its_vehicle() {
    let mut ground = scenario("c1-goal");
    ground.timing.duration_s = 4.0;
    let mut aloft = ground.clone();
    let StartLayout::Grid { origin_m, .. } = &mut aloft.fleet.start else {
        panic!("c1-goal starts on a grid");
    };
    origin_m[2] = -5.0;
    // Ticks of 2 ms.
    let cases = [
        (&ground, [5, 18, 23, 50, 250, 560]),
        (&aloft, [28, 263, 482, 638, 1137, 1400]),
    ];
    for (s, ticks) in cases {
        for tick in ticks {
            let crashes = crashes_with_restart_at(s, tick);
            assert!(
                crashes.is_empty(),
                "restarted at tick {tick} (start {:?}): {crashes:?}",
                s.fleet.start
            );
        }
    }
}
