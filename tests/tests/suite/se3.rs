//! The SE(3) geometric controller (Lee, Leok, McClamroch 2010; agent `control::se3`) on
//! the world's quadrotor dynamics: one vehicle from a 1 m offset and a 30° tilt settles on
//! its reference (the shipped se3-goal and se3-helix are flown by the generated `shipped`
//! tests).

use nalgebra::{UnitQuaternion, Vector3};
use swarm_agent::control::se3::GeometricSe3;
use swarm_agent::controller::Controller;
use swarm_agent::reference::ReferenceTrajectory;
use swarm_agent::sensing::{OwnState, Perception};
use swarm_schemas::scenario::{ControllerSpec, VehicleModel};
use swarm_tests::scenario;
use swarm_world::dynamics::quadrotor::rates;
use swarm_world::integrator::rk4_step;
use swarm_world::{QuadrotorState, RigidBody, ThrustTorque};

/// Vehicle 0 of se3-goal alone (no neighbours), started at rest 1 m from its goal and
/// tilted 30°, with RK4 physics at 1 ms under commands held for the 2 ms control period:
/// within 15 s its position error is below 1 cm and its attitude level on the heading.
#[test]
fn se3_converges_from_a_metre_off_and_a_thirty_degree_tilt() {
    let s = scenario("se3-goal");
    let (ControllerSpec::Se3(gains), VehicleModel::Quadrotor(params)) =
        (&s.controller, &s.fleet.model)
    else {
        unreachable!("se3-goal flies quadrotors with se3")
    };
    let mut controller = GeometricSe3::new(&s, 0, gains, params);
    let reference =
        ReferenceTrajectory::for_vehicle(&s.reference, 0, s.fleet.count, s.seed).at(0.0);
    let body = RigidBody {
        mass: params.mass_kg,
        inertia: Vector3::from(params.inertia_kg_m2),
    };
    let offset: Vector3<f64> = Vector3::new(0.6, -0.48, 0.64);
    assert!((offset.norm() - 1.0).abs() < 1e-12);
    let tilt = UnitQuaternion::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0)),
        30f64.to_radians(),
    );
    let mut state = QuadrotorState {
        attitude: tilt,
        ..QuadrotorState::at_rest(reference.position + offset)
    };
    let period = s.timing.control_period_s;
    let substeps = s.timing.substeps();
    let h = period / substeps as f64;
    let zero = Vector3::zeros();
    let mut worst_late = 0.0f64;
    let ticks = (15.0 / period).round() as u64;
    for tick in 0..ticks {
        let time_s = tick as f64 * period;
        let perception = Perception {
            tick,
            time_s,
            own: OwnState {
                position: state.position,
                velocity: Some(state.velocity),
                attitude: state.attitude,
                angular_velocity: state.angular_velocity,
                age_s: 0.0,
            },
            neighbours: Vec::new(),
            leader: None,
        };
        let step = controller.step(&perception);
        let input = ThrustTorque {
            thrust: step.command.thrust,
            torque: Vector3::from(step.command.vector),
        };
        for k in 0..substeps {
            state = rk4_step(&state, time_s + k as f64 * h, h, |_, x| {
                rates(x, &input, &body, &zero, &zero)
            });
        }
        if time_s >= 12.0 {
            worst_late = worst_late.max((state.position - reference.position).norm());
        }
    }
    let error = (state.position - reference.position).norm();
    assert!(
        worst_late < 0.01,
        "error after 12 s up to {worst_late} m (end {error} m)"
    );
    let level = UnitQuaternion::from_euler_angles(0.0, 0.0, reference.heading);
    assert!(state.attitude.angle_to(&level) < 1e-3);
    assert!(state.angular_velocity.norm() < 1e-3);
}
