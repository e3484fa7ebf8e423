//! The in-process runner: every vehicle's sensing and controller and the world in one
//! process, stepped in lockstep. It runs the same physics, sensing and control code as the
//! separate processes, so it is both the fast path for closed-loop tests and the baseline
//! the multi-process runtime must match.

use std::time::Instant;

use swarm_agent::Agent;
use swarm_agent::control::attitude::heading_error;
use swarm_agent::reference::ReferenceTrajectory;
use swarm_agent::sensing::Perception;
use swarm_schemas::Scenario;
use swarm_schemas::summary::{AgentOutcome, ErrorStats, FinalState, MaxStat, Summary};
use swarm_schemas::wire::VehicleState;
use swarm_world::World;

use crate::safety::SafetyMonitor;

/// What a runner reports as it goes: ticks done out of the total.
pub trait Progress {
    fn advance(&mut self, done: u64, total: u64);
}

impl Progress for () {
    fn advance(&mut self, _: u64, _: u64) {}
}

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
    let mut safety = SafetyMonitor::new(scenario.avoidance.safety_radius_m, count);
    let ticks = scenario.timing.ticks();
    let report_every = (ticks / 100).max(1);

    for tick in 0..ticks {
        let header = world.header();
        world.write_frame(&mut frame);
        safety.observe(world.time_s(), &frame);
        for agent in &mut agents {
            agent
                .sensing
                .perceive(&header, &frame, &mut perception)
                .expect("the world's frame holds every vehicle");
            let command = agent.controller.step(&perception);
            // A rejected command is counted by the world, which holds the previous one.
            let _ = world.apply(&command);
        }
        world.step();
        if tick % report_every == 0 {
            progress.advance(tick, ticks);
        }
    }
    world.write_frame(&mut frame);
    safety.observe(world.time_s(), &frame);
    progress.advance(ticks, ticks);

    summarise(
        scenario,
        &world,
        &frame,
        &safety,
        started.elapsed().as_secs_f64(),
    )
}

/// Each vehicle's final position and heading error against its reference.
fn final_errors(scenario: &Scenario, time_s: f64, frame: &[VehicleState]) -> Vec<(f64, f64)> {
    frame
        .iter()
        .map(|state| {
            let reference = ReferenceTrajectory::for_vehicle(
                &scenario.reference,
                state.id as usize,
                scenario.fleet.count,
            )
            .at(time_s);
            let position = nalgebra::Vector3::from(state.position);
            let [w, x, y, z] = state.attitude;
            let attitude =
                nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z));
            (
                (position - reference.position).norm(),
                heading_error(&attitude, reference.heading).abs(),
            )
        })
        .collect()
}

fn summarise(
    scenario: &Scenario,
    world: &World,
    frame: &[VehicleState],
    safety: &SafetyMonitor,
    wall_time_s: f64,
) -> Summary {
    let errors = final_errors(scenario, world.time_s(), frame);
    let closest = safety.closest();
    let agents = frame
        .iter()
        .zip(&errors)
        .map(|(s, &(position, heading))| AgentOutcome {
            id: s.id,
            outcome: "completed".to_owned(),
            final_position_error_m: position,
            final_heading_error_rad: heading,
            final_state: FinalState {
                position: s.position,
                velocity: s.velocity,
                attitude: s.attitude,
                angular_velocity: s.angular_velocity,
            },
        })
        .collect();
    let max = |values: &mut dyn Iterator<Item = f64>| values.fold(0.0, f64::max);
    Summary {
        scenario: scenario.name.clone(),
        controller: scenario.controller.name().to_owned(),
        vehicles: scenario.fleet.count,
        seed: scenario.seed,
        clock: "in-process".to_owned(),
        sim_time_s: world.time_s(),
        wall_time_s,
        ticks: world.tick(),
        min_inter_agent_distance_m: closest.map_or(f64::INFINITY, |c| c.distance),
        min_distance_time_s: closest.map_or(0.0, |c| c.time_s),
        min_distance_pair: closest.map_or([0, 0], |c| c.pair),
        min_obstacle_distance_m: None,
        safety_radius_m: scenario.avoidance.safety_radius_m,
        collisions: safety.collisions(),
        final_position_error_m: ErrorStats {
            max: max(&mut errors.iter().map(|e| e.0)),
            mean: errors.iter().map(|e| e.0).sum::<f64>() / errors.len() as f64,
        },
        final_heading_error_rad: MaxStat {
            max: max(&mut errors.iter().map(|e| e.1)),
        },
        commands_rejected: world.rejected_commands(),
        agents,
    }
}
