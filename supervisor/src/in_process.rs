//! The in-process runner: every vehicle's sensing and controller and the world in one
//! process, stepped in lockstep. It runs the same physics, sensing and control code as the
//! separate processes, so it is both the fast path for closed-loop tests and the baseline
//! the multi-process runtime must match.

use std::time::Instant;

use swarm_agent::Agent;
use swarm_agent::sensing::Perception;
use swarm_schemas::Scenario;
use swarm_schemas::summary::Summary;
use swarm_schemas::wire::VehicleState;
use swarm_world::World;

use crate::progress::Progress;
use crate::report::{self, RunRecord};
use crate::safety::SafetyMonitor;

/// Runs `scenario` (already validated) to its end and summarises the run.
pub fn run(scenario: &Scenario, progress: &mut dyn Progress) -> Summary {
    let started = Instant::now();
    let count = scenario.fleet.count;
    let mut world = World::new(scenario);
    let mut agents: Vec<Agent> = (0..count as u32)
        .map(|id| Agent::new(scenario, id))
        .collect();
    let mut perception = Perception::with_capacity(count);
    let mut frame: Vec<VehicleState> = Vec::with_capacity(count);
    let mut safety = SafetyMonitor::for_scenario(scenario);
    let ticks = scenario.timing.ticks();
    let report_every = (ticks / 100).max(1);
    // The leaders' beacons of a tick, handed to the followers before the next one (module
    // `beacon` of the agent crate: a step uses the newest beacon from before its tick).
    let mut beacons = Vec::with_capacity(scenario.fleet.groups.len());

    for tick in 0..ticks {
        let header = world.header();
        world.write_frame(&mut frame);
        safety.observe(world.time_s(), &frame);
        progress.frame(&header, &frame);
        for agent in &mut agents {
            let step = agent
                .step(&header, &frame, &mut perception)
                .expect("the world's frame holds every vehicle");
            progress.telemetry(perception.time_s, &step.telemetry);
            beacons.extend(step.beacon);
            // A rejected command is counted by the world, which holds the previous one.
            let _ = world.apply(&step.command);
        }
        for beacon in beacons.drain(..) {
            for agent in &mut agents {
                agent.receive_beacon(beacon);
            }
        }
        world.step();
        if tick % report_every == 0 {
            progress.advance(tick, ticks);
        }
    }
    world.write_frame(&mut frame);
    safety.observe(world.time_s(), &frame);
    progress.frame(&world.header(), &frame);
    progress.advance(ticks, ticks);

    report::summarise(RunRecord {
        scenario,
        clock: "in-process",
        last_header: world.header(),
        last_frame: &frame,
        safety: &safety,
        frames_recorded: ticks + 1,
        frames_lost: 0,
        commands_rejected: world.rejected_commands(),
        comm: None,
        outcomes: vec!["completed".to_owned(); count],
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}
