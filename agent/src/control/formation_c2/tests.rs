use nalgebra::Quaternion;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{FrameHeader, VehicleState};

use swarm_schemas::scenario::{ControllerSpec, FormationSpec, PathSpec, Signal, VehicleModel};

use super::*;
use crate::Agent;

const C2_SINE: &str = include_str!("../../../../scenarios/c2-sine.toml");

fn scenario() -> Scenario {
    Scenario::parse(C2_SINE, "c2-sine.toml").expect("c2-sine is valid")
}

#[test]
fn agent_of_controller_2_perceives_no_linear_velocity() {
    let s = scenario();
    let agent = Agent::new(&s, 4);
    assert!(!agent.sensing.velocity);
    let frame: Vec<VehicleState> = s
        .start_positions()
        .iter()
        .enumerate()
        .map(|(id, p)| VehicleState {
            id: id as u32,
            position: *p,
            velocity: [1.0, 2.0, 3.0],
            attitude: [1.0, 0.0, 0.0, 0.0],
            ..VehicleState::default()
        })
        .collect();
    let mut perception = Perception::with_capacity(frame.len());
    agent
        .sensing
        .perceive(&FrameHeader::default(), &frame, &mut perception)
        .unwrap();
    assert_eq!(perception.own.velocity, None);
    assert!(
        perception
            .neighbours
            .iter()
            .all(|n| n.relative_velocity.is_none())
    );
}

/// Hovering at the reference with the weight exactly balanced: the first step
/// commands the hover thrust, and a vehicle that then stays put is estimated at rest
/// and undisturbed.
#[test]
fn hovering_on_the_reference_commands_the_weight_and_estimates_rest() {
    let s = scenario();
    let ControllerSpec::C2(gains) = s.controller else {
        unreachable!()
    };
    let VehicleModel::Quadrotor(params) = s.fleet.model else {
        unreachable!()
    };
    let mut reference_spec = s.reference.clone();
    reference_spec.path = PathSpec::Goal {
        point_m: [0.0, 0.0, -3.0],
    };
    reference_spec.heading = Signal::default();
    reference_spec.formation = FormationSpec::Offsets {
        offsets_m: vec![[0.0; 3]],
    };
    let reference = ReferenceTrajectory::for_vehicle(&reference_spec, 0, 1, 0);
    let avoidance = Avoidance::Pairwise(crate::control::avoidance::PairwiseAvoidance::from_radii(
        0.632, 2.236,
    ));
    let mut c2 = FormationC2::new(0, 1, gains, &params, reference, avoidance, 0.002);
    let mut perception = Perception::with_capacity(0);
    perception.own.position = Vector3::new(0.0, 0.0, -3.0);
    perception.own.attitude = UnitQuaternion::new_unchecked(Quaternion::identity());
    let mut step = c2.step(&perception);
    for tick in 1..500 {
        perception.tick = tick;
        perception.time_s = tick as f64 * 0.002;
        step = c2.step(&perception);
    }
    assert!((step.command.thrust - params.mass_kg * GRAVITY_M_S2).abs() < 1e-9);
    assert!(Vector3::from(step.command.vector).norm() < 1e-12);
    let t = step.telemetry;
    assert!(Vector3::from(t.velocity_estimate).norm() < 1e-12);
    assert!(Vector3::from(t.velocity_disturbance_estimate).norm() < 1e-9);
    assert!(Vector3::from(t.angular_disturbance_estimate).norm() < 1e-12);
}
