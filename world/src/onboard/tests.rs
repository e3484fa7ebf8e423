use proptest::prelude::*;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::VehicleModel;

use super::*;
use crate::perturbation::Unperturbed;
use crate::vehicle::{Quadrotor, Vehicle};

/// The shipped c1-goal scenario: its quadrotor and its 1 ms physics step.
const SCENARIO: &str = include_str!("../../../scenarios/c1-goal.toml");
const H: f64 = 0.001;

/// A c1-goal quadrotor at rest and level 10 m up, with `onboard` for its loops.
fn vehicle(onboard: Onboard) -> Vehicle {
    let scenario = Scenario::parse(SCENARIO, "onboard-test.toml").expect("the scenario is valid");
    let VehicleModel::Quadrotor(mut params) = scenario.fleet.model else {
        unreachable!("c1-goal flies quadrotors")
    };
    params.onboard = Some(onboard);
    Vehicle::new(
        &VehicleModel::Quadrotor(params),
        Vector3::new(0.0, 0.0, -10.0),
    )
}

fn quadrotor(vehicle: &Vehicle) -> &Quadrotor {
    match vehicle {
        Vehicle::Quadrotor(q) => q,
        Vehicle::PointMass(_) => unreachable!("a quadrotor"),
    }
}

/// Flies `vehicle` holding `command` for `seconds`, calling `each` on the state after
/// every physics step.
fn fly(
    vehicle: &mut Vehicle,
    command: &Command,
    seconds: f64,
    mut each: impl FnMut(&QuadrotorState),
) -> QuadrotorState {
    assert!(vehicle.hold(command), "the setpoint is held");
    let steps = (seconds / H).round() as usize;
    for k in 0..steps {
        vehicle.step(0, k as f64 * H, H, &Unperturbed);
        each(&quadrotor(vehicle).state);
    }
    quadrotor(vehicle).state
}

fn weight() -> f64 {
    0.35 * GRAVITY_M_S2
}

/// Angle of the shortest rotation between two attitudes, rad.
fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}

/// The tilt of the thrust axis from the vertical, rad.
fn tilt(attitude: &UnitQuaternion<f64>) -> f64 {
    (attitude * Vector3::z()).angle(&Vector3::z())
}

#[test]
fn rate_loop_closes_each_rate_error_at_its_gain() {
    let mut v = vehicle(Onboard::default());
    if let Vehicle::Quadrotor(q) = &mut v {
        q.state.angular_velocity = Vector3::new(2.0, -3.0, 1.0);
    }
    let target = Vector3::new(0.5, 0.0, -0.5);
    let command = Command::thrust_rates(0, 0, weight(), target.into());
    let start = (Vector3::new(2.0, -3.0, 1.0) - target).norm();
    // k_ω = 50 1/s: after 0.1 s the error is e^-5 of what it was (0.7 %), the discrete
    // loop a little faster or slower; 2 % bounds both.
    let end = fly(&mut v, &command, 0.1, |_| ());
    let error = (end.angular_velocity - target).norm();
    assert!(error < 0.02 * start, "rate error {error} from {start}");
    assert!(error > 1e-4 * start, "no faster than its gain: {error}");
}

#[test]
fn attitude_loop_rights_a_vehicle_tilted_60_degrees_and_turned_90() {
    let mut v = vehicle(Onboard::default());
    let start = UnitQuaternion::from_euler_angles(1.05, 0.0, 1.57);
    if let Vehicle::Quadrotor(q) = &mut v {
        q.state.attitude = start;
    }
    let target = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
    let t = target.quaternion();
    let command = Command::thrust_attitude(0, 0, weight(), [t.w, t.i, t.j, t.k]);
    let mut fastest: f64 = 0.0;
    let end = fly(&mut v, &command, 2.0, |s| {
        fastest = fastest.max(s.angular_velocity.norm());
    });
    let error = angle_between(&end.attitude, &target);
    assert!(error < 1e-3, "attitude error {error} rad after 2 s");
    // The loop asks for at most max_rate_rad_s; the rate loop may overshoot it by little.
    assert!(
        fastest < 1.1 * Onboard::default().max_rate_rad_s,
        "fastest {fastest}"
    );
}

#[test]
fn attitude_loop_without_gain_does_not_right_the_vehicle() {
    // Negative control for the test above: the same start with k_q almost 0 stays tilted.
    let mut v = vehicle(Onboard {
        attitude_gain_1_s: 0.001,
        ..Onboard::default()
    });
    let start = UnitQuaternion::from_euler_angles(1.05, 0.0, 1.57);
    if let Vehicle::Quadrotor(q) = &mut v {
        q.state.attitude = start;
    }
    let command = Command::thrust_attitude(0, 0, weight(), Command::LEVEL);
    let end = fly(&mut v, &command, 2.0, |_| ());
    assert!(tilt(&end.attitude) > 1.0, "tilt {}", tilt(&end.attitude));
}

#[test]
fn a_zero_attitude_is_refused_and_the_vehicle_keeps_its_command() {
    let mut v = vehicle(Onboard::default());
    assert!(v.hold(&Command::thrust_torque(0, 0, weight(), [0.0; 3])));
    assert!(!v.hold(&Command::thrust_attitude(0, 0, weight(), [0.0; 4])));
    assert_eq!(quadrotor(&v).setpoint, None);
}

#[test]
fn velocity_loop_reaches_its_velocity_within_its_tilt() {
    let mut v = vehicle(Onboard::default());
    let target = Vector3::new(2.0, -1.0, -0.5);
    let command = Command::velocity(0, 0, target.into(), 0.0);
    let max_tilt = Onboard::default().max_tilt_rad;
    let mut steepest: f64 = 0.0;
    let end = fly(&mut v, &command, 4.0, |s| {
        steepest = steepest.max(tilt(&s.attitude))
    });
    assert!(
        (end.velocity - target).norm() < 0.01,
        "velocity {:?}",
        end.velocity
    );
    assert!(
        steepest < max_tilt + 0.05,
        "tilt {steepest} against {max_tilt}"
    );
}

#[test]
fn hovering_at_zero_velocity_is_an_equilibrium() {
    let mut v = vehicle(Onboard::default());
    let end = fly(&mut v, &Command::velocity(0, 0, [0.0; 3], 0.0), 1.0, |_| ());
    assert!((end.position - Vector3::new(0.0, 0.0, -10.0)).norm() < 1e-9);
    assert!(end.velocity.norm() < 1e-9);
}

#[test]
fn position_loop_flies_to_its_point_and_heading_no_faster_than_its_speed() {
    let mut v = vehicle(Onboard::default());
    let target = Vector3::new(3.0, -2.0, -12.0);
    let yaw = 0.8;
    let command = Command::position(0, 0, target.into(), yaw);
    let max_speed = Onboard::default().max_speed_m_s;
    let mut fastest: f64 = 0.0;
    let end = fly(&mut v, &command, 12.0, |s| {
        fastest = fastest.max(s.velocity.norm());
    });
    assert!(
        (end.position - target).norm() < 0.01,
        "at {:?}",
        end.position
    );
    let (_, _, heading) = end.attitude.euler_angles();
    assert!((heading - yaw).abs() < 1e-3, "heading {heading}");
    // The speed loop lags the speed it is asked for; it does not run away from it.
    assert!(
        fastest < 1.15 * max_speed,
        "fastest {fastest} against {max_speed}"
    );
}

#[test]
fn position_loop_without_velocity_gain_does_not_arrive() {
    // Negative control for the test above: with k_v almost 0 the vehicle barely leaves
    // where it hovers.
    let mut v = vehicle(Onboard {
        velocity_gain_1_s: 0.001,
        ..Onboard::default()
    });
    let target = Vector3::new(3.0, -2.0, -12.0);
    let end = fly(
        &mut v,
        &Command::position(0, 0, target.into(), 0.0),
        12.0,
        |_| (),
    );
    assert!(
        (end.position - target).norm() > 0.5,
        "at {:?}",
        end.position
    );
}

proptest! {
    #[test]
    fn bounded_force_keeps_its_limits(
        x in -100.0..100.0f64, y in -100.0..100.0f64, z in -100.0..100.0f64,
        max_tilt in 0.01..1.5f64, ratio in 1.01..10.0f64,
    ) {
        let max_norm = ratio * GRAVITY_M_S2;
        let f = bounded_force(&Vector3::new(x, y, z), max_tilt, max_norm);
        prop_assert!(f.z > 0.0);
        prop_assert!(f.angle(&Vector3::z()) <= max_tilt + 1e-9);
        prop_assert!(f.norm() <= max_norm * (1.0 + 1e-12));
    }

    #[test]
    fn attitude_of_points_the_body_axis_along_the_force_at_the_heading(
        x in -5.0..5.0f64, y in -5.0..5.0f64, z in 0.5..20.0f64, yaw in -3.1..3.1f64,
    ) {
        let f = Vector3::new(x, y, z);
        let q = attitude_of(&f, yaw);
        prop_assert!((q * Vector3::z() - f.normalize()).norm() < 1e-9);
        // The heading lies in the body's x–z plane (b2 ⟂ it), ahead of the vehicle.
        let heading = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
        prop_assert!((q * Vector3::y()).dot(&heading).abs() < 1e-9);
        prop_assert!((q * Vector3::x()).dot(&heading) > 0.0);
    }
}
