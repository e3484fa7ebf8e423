//! Cost of the physics: one RK4 step of one quadrotor, and one control period
//! (`World::step`, 2 RK4 steps per vehicle) of a 12-quadrotor fleet.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::wire::Command;
use swarm_world::dynamics::quadrotor::{self, QuadrotorState, RigidBody, ThrustTorque};
use swarm_world::integrator::rk4_step;
use swarm_world::{GRAVITY_M_S2, World};

const MASS: f64 = 0.35;

/// The shipped c1-goal scenario: twelve quadrotors, 1 ms physics step, 2 ms control period.
const FLEET_OF_TWELVE: &str = include_str!("../../scenarios/c1-goal.toml");

fn one_rk4_step(c: &mut Criterion) {
    let body = RigidBody {
        mass: MASS,
        inertia: Vector3::new(0.0023, 0.0031, 0.0047),
    };
    let input = ThrustTorque {
        thrust: MASS * GRAVITY_M_S2,
        torque: Vector3::new(1e-4, -2e-4, 5e-5),
    };
    let state = QuadrotorState {
        angular_velocity: Vector3::new(0.3, -0.2, 0.1),
        ..QuadrotorState::at_rest(Vector3::new(0.0, 0.0, -5.0))
    };
    let none = Vector3::zeros();
    c.bench_function("quadrotor_rk4_step", |b| {
        b.iter(|| {
            rk4_step(black_box(&state), 0.0, 1e-3, |_, x| {
                quadrotor::rates(x, &input, &body, &none, &none)
            })
        })
    });
}

fn world_step_of_twelve(c: &mut Criterion) {
    let scenario =
        Scenario::parse(FLEET_OF_TWELVE, "c1-goal.toml").expect("the bench scenario is valid");
    let mut world = World::new(&scenario);
    for id in 0..12 {
        let hover = Command::thrust_torque(id, 0, MASS * GRAVITY_M_S2, [1e-5, 0.0, 0.0]);
        world.apply(&hover).expect("a hover command is valid");
    }
    c.bench_function("world_step_12_quadrotors", |b| b.iter(|| world.step()));
}

criterion_group!(benches, one_rk4_step, world_step_of_twelve);
criterion_main!(benches);
