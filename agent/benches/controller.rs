//! Cost of one Controller 1 step for a vehicle of c1-goal in the middle of its take-off,
//! with its eleven neighbours in view, including the sensing layer that builds its
//! perception from the frame.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use swarm_agent::Agent;
use swarm_agent::sensing::Perception;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{FrameHeader, VehicleState};

const C1_GOAL: &str = include_str!("../../scenarios/c1-goal.toml");

fn frame(scenario: &Scenario) -> Vec<VehicleState> {
    scenario
        .start_positions()
        .into_iter()
        .enumerate()
        .map(|(i, [x, y, _])| VehicleState {
            position: [x * 0.8, y * 0.8, -2.0 - 0.1 * i as f64],
            velocity: [0.3, -0.2, -1.5],
            attitude: [0.999, 0.02, -0.03, 0.01],
            angular_velocity: [0.1, -0.1, 0.05],
            id: i as u32,
            _reserved: 0,
        })
        .collect()
}

fn c1_step(c: &mut Criterion) {
    let scenario = Scenario::parse(C1_GOAL, "c1-goal.toml").expect("shipped scenario is valid");
    let frame = frame(&scenario);
    let header = FrameHeader {
        tick: 500,
        sim_time_ns: 1_000_000_000,
        flags: 0,
    };
    let mut agent = Agent::new(&scenario, 5);
    let mut perception = Perception::with_capacity(frame.len());
    c.bench_function("c1_sense_and_step_12_vehicles", |b| {
        b.iter(|| {
            agent
                .sensing
                .perceive(&header, black_box(&frame), &mut perception)
                .expect("vehicle 5 is in the frame");
            agent.controller.step(black_box(&perception))
        })
    });
}

criterion_group!(benches, c1_step);
criterion_main!(benches);
