use super::*;

#[test]
fn quadrotor_state_round_trips_through_the_wire() {
    let state = QuadrotorState {
        position: Vector3::new(1.0, -2.0, -3.0),
        velocity: Vector3::new(0.1, 0.2, -0.3),
        attitude: UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
        angular_velocity: Vector3::new(-0.5, 0.25, 2.0),
    };
    let wire = state.to_wire(7);
    assert_eq!(wire.id, 7);
    let back = QuadrotorState::from_wire(&wire);
    assert_eq!(back.position, state.position);
    assert_eq!(back.velocity, state.velocity);
    assert_eq!(back.angular_velocity, state.angular_velocity);
    assert!((back.attitude.coords - state.attitude.coords).norm() < 1e-15);
}

#[test]
fn wire_attitude_is_scalar_first() {
    let quarter_yaw = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    let [eta, q1, q2, q3] = attitude_to_wire(&quarter_yaw);
    let half = std::f64::consts::FRAC_1_SQRT_2;
    assert!((eta - half).abs() < 1e-15 && (q3 - half).abs() < 1e-15);
    assert_eq!((q1, q2), (0.0, 0.0));
}
