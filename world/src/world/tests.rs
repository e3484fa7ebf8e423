use swarm_schemas::scenario::{PointMassParams, RotorParams, StartLayout, VehicleModel};

use super::*;
use crate::dynamics::quadrotor::GRAVITY_M_S2;
use crate::perturbation::Perturbation;

const MASS: f64 = 0.35;

/// The shipped c1-goal scenario, whose fleet each test replaces.
const QUADROTOR_SCENARIO: &str = include_str!("../../../scenarios/c1-goal.toml");

fn scenario(positions: &[[f64; 3]]) -> Scenario {
    let mut scenario =
        Scenario::parse(QUADROTOR_SCENARIO, "world-test.toml").expect("the test scenario is valid");
    scenario.fleet.count = positions.len();
    scenario.fleet.start = StartLayout::Positions {
        positions_m: positions.to_vec(),
    };
    scenario
}

fn with_model(mut scenario: Scenario, model: VehicleModel) -> Scenario {
    scenario.fleet.model = model;
    scenario
}

fn with_rotors(scenario: Scenario, time_constant_s: f64) -> Scenario {
    let VehicleModel::Quadrotor(mut params) = scenario.fleet.model else {
        unreachable!("the test scenario is a quadrotor one")
    };
    params.rotor = Some(RotorParams {
        min_speed_rad_s: 50.0,
        max_speed_rad_s: 1_500.0,
        time_constant_s,
    });
    with_model(scenario, VehicleModel::Quadrotor(params))
}

fn hover(id: u32) -> Command {
    Command::thrust_torque(id, 0, MASS * GRAVITY_M_S2, [0.0; 3])
}

fn run(world: &mut World, seconds: f64) {
    let ticks = (seconds / (world.control_period_ns() as f64 / NS_PER_S)).round() as u64;
    for _ in 0..ticks {
        world.step();
    }
}

fn only_state(world: &World) -> VehicleState {
    world.frame().next().expect("the world has a vehicle")
}

#[test]
fn new_world_holds_the_fleet_at_rest_and_level() {
    let world = World::new(&scenario(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]));
    let frame: Vec<_> = world.frame().collect();
    assert_eq!(world.vehicle_count(), 2);
    assert_eq!(frame[1].id, 1);
    assert_eq!(frame[1].position, [2.0, 0.0, 0.0]);
    assert_eq!(frame[1].velocity, [0.0; 3]);
    assert_eq!(frame[1].attitude, [1.0, 0.0, 0.0, 0.0]);
    assert_eq!((world.tick(), world.sim_time_ns()), (0, 0));
}

#[test]
fn hover_thrust_from_a_lifted_start_holds_position() {
    let start = [1.0, -2.0, -5.0];
    let mut world = World::new(&scenario(&[start]));
    world.apply(&hover(0)).expect("a hover command is valid");
    run(&mut world, 10.0);
    let drift = Vector3::from(only_state(&world).position) - Vector3::from(start);
    assert!(drift.norm() < 1e-9, "drift {:e} m", drift.norm());
}

#[test]
fn zero_thrust_on_the_ground_stays_on_the_ground() {
    let mut world = World::new(&scenario(&[[3.0, 4.0, 0.0]]));
    run(&mut world, 2.0);
    let state = only_state(&world);
    assert_eq!(state.position, [3.0, 4.0, 0.0]);
    assert_eq!(state.velocity, [0.0; 3]);
}

#[test]
fn falling_vehicle_stops_on_the_ground_without_sliding() {
    let mut world = World::new(&scenario(&[[0.0, 0.0, -1.0]]));
    // A tilted push: thrust with a roll torque, then free fall.
    world
        .apply(&Command::thrust_torque(0, 0, 2.0, [1e-4, 0.0, 0.0]))
        .expect("valid command");
    run(&mut world, 0.5);
    world
        .apply(&Command::thrust_torque(0, 0, 0.0, [0.0; 3]))
        .expect("valid command");
    run(&mut world, 3.0);
    let state = only_state(&world);
    assert_eq!(state.position[2], 0.0);
    assert_eq!(state.velocity, [0.0; 3]);
}

#[test]
fn non_finite_command_is_rejected_counted_and_changes_nothing() {
    let positions = [[0.0, 0.0, -5.0]];
    let held = Command::thrust_torque(0, 0, 4.0, [1e-4, -2e-4, 3e-5]);
    let (mut poked, mut clean) = (
        World::new(&scenario(&positions)),
        World::new(&scenario(&positions)),
    );
    for world in [&mut poked, &mut clean] {
        world.apply(&held).expect("valid command");
        world.step();
    }
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let thrust = Command::thrust_torque(0, 1, bad, [0.0; 3]);
        let torque = Command::thrust_torque(0, 1, 4.0, [0.0, bad, 0.0]);
        for command in [thrust, torque] {
            let rejected = poked.apply(&command);
            assert!(matches!(
                rejected,
                Err(CommandRejected::NotFinite { id: 0, .. })
            ));
        }
    }
    assert_eq!(poked.rejected_commands(), 6);
    run(&mut poked, 1.0);
    run(&mut clean, 1.0);
    assert_eq!(only_state(&poked), only_state(&clean));
    assert_eq!(clean.rejected_commands(), 0);
}

#[test]
fn command_with_wrong_kind_or_unknown_id_is_rejected() {
    let mut world = World::new(&scenario(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]));
    let unknown = world.apply(&hover(2));
    assert_eq!(
        unknown,
        Err(CommandRejected::UnknownVehicle {
            id: 2,
            vehicle_count: 2
        })
    );
    let wrong_kind = world.apply(&Command::force(1, 0, [0.0, 0.0, -10.0]));
    assert!(matches!(
        wrong_kind,
        Err(CommandRejected::WrongKind { id: 1, .. })
    ));
    assert_eq!(world.rejected_commands(), 2);
    run(&mut world, 0.5);
    assert!(world.frame().all(|s| s.position[2] == 0.0));
}

#[test]
fn point_mass_takes_force_commands_and_follows_the_parabola() {
    let model = VehicleModel::PointMass(PointMassParams { mass_kg: 2.0 });
    let mut world = World::new(&with_model(scenario(&[[0.0, 0.0, -1.0]]), model));
    assert!(matches!(
        world.apply(&hover(0)),
        Err(CommandRejected::WrongKind { .. })
    ));
    world
        .apply(&Command::force(0, 0, [1.0, 0.5, -2.0]))
        .expect("a force command is valid");
    run(&mut world, 3.0);
    let t = world.time_s();
    let expected = Vector3::new(0.0, 0.0, -1.0) + Vector3::new(0.5, 0.25, -1.0) * (0.5 * t * t);
    let position = Vector3::from(only_state(&world).position);
    assert!((position - expected).norm() < 1e-11);
}

#[test]
fn perturbation_is_sampled_at_every_rk4_stage() {
    // d_v = c·t along x under hover thrust: x = c t³/6, which RK4 integrates exactly
    // only if it samples d_v at the stage times.
    let c = 0.3;
    let ramp = move |_vehicle: usize, t: f64| Perturbation {
        d_v: Vector3::new(c * t, 0.0, 0.0),
        ..Perturbation::default()
    };
    let mut world = World::with_perturbations(&scenario(&[[0.0, 0.0, -5.0]]), Box::new(ramp));
    world.apply(&hover(0)).expect("valid command");
    run(&mut world, 2.0);
    let t = world.time_s();
    let x = only_state(&world).position[0];
    assert!((x - c * t.powi(3) / 6.0).abs() < 1e-12, "x = {x}");
}

#[test]
fn heavier_truth_than_nominal_sinks_under_nominal_hover_thrust() {
    let heavier = |_vehicle: usize, _t: f64| Perturbation {
        mass_scale: 1.25,
        ..Perturbation::default()
    };
    let mut world = World::with_perturbations(&scenario(&[[0.0, 0.0, -5.0]]), Box::new(heavier));
    world.apply(&hover(0)).expect("valid command");
    run(&mut world, 1.0);
    // v̇ = g (1 − 1/1.25) downwards.
    let expected = -5.0 + 0.5 * GRAVITY_M_S2 * 0.2;
    assert!((only_state(&world).position[2] - expected).abs() < 1e-12);
}

#[test]
fn rotor_model_without_lag_reproduces_the_hover_command() {
    let start = [0.0, 0.0, -5.0];
    let mut world = World::new(&with_rotors(scenario(&[start]), 0.0));
    world.apply(&hover(0)).expect("valid command");
    run(&mut world, 10.0);
    let drift = Vector3::from(only_state(&world).position) - Vector3::from(start);
    assert!(drift.norm() < 1e-9, "drift {:e} m", drift.norm());
}

#[test]
fn rotor_lag_delays_the_climb() {
    let climb = Command::thrust_torque(0, 0, 2.0 * MASS * GRAVITY_M_S2, [0.0; 3]);
    let height_after = |time_constant_s: f64| {
        let mut world = World::new(&with_rotors(scenario(&[[0.0, 0.0, 0.0]]), time_constant_s));
        world.apply(&climb).expect("valid command");
        run(&mut world, 0.2);
        -only_state(&world).position[2]
    };
    let (instant, lagged) = (height_after(0.0), height_after(0.05));
    // Instant rotors give ½ g t² = 0.196 m. Lagged ones reach the weight only once
    // (1 − e^(−t/τ))² > ½, after about 1.2 τ, and climb far less.
    assert!((instant - 0.5 * GRAVITY_M_S2 * 0.04).abs() < 1e-9);
    assert!(
        lagged > 0.0 && lagged < 0.5 * instant,
        "{lagged} vs {instant}"
    );
}

#[test]
fn sim_time_is_tick_times_control_period_in_whole_nanoseconds() {
    let mut world = World::new(&scenario(&[[0.0, 0.0, 0.0]]));
    run(&mut world, 10.0);
    assert_eq!(world.tick(), 5_000);
    assert_eq!(world.control_period_ns(), 2_000_000);
    assert_eq!(world.sim_time_ns(), 10_000_000_000);
    assert_eq!(world.time_s(), 10.0);
    assert_eq!(world.header().tick, 5_000);
}

#[test]
fn write_frame_reuses_the_buffer() {
    let mut world = World::new(&scenario(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]));
    let mut frame = Vec::with_capacity(2);
    let buffer = frame.as_ptr();
    world.write_frame(&mut frame);
    world.step();
    world.write_frame(&mut frame);
    assert_eq!(frame.len(), 2);
    assert_eq!(frame.as_ptr(), buffer);
}
