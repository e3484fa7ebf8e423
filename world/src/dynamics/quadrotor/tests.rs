use nalgebra::{Matrix3, Vector4};
use proptest::prelude::*;

use super::*;
use crate::integrator::rk4_step;

const NO_DISTURBANCE: Vector3<f64> = Vector3::new(0.0, 0.0, 0.0);

fn body() -> RigidBody {
    RigidBody {
        mass: 0.35,
        inertia: Vector3::new(0.0023, 0.0031, 0.0047),
    }
}

fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Integrates `seconds` of (2.9) with a constant input.
fn simulate(
    mut state: QuadrotorState,
    input: &ThrustTorque,
    body: &RigidBody,
    h: f64,
    steps: usize,
) -> QuadrotorState {
    for k in 0..steps {
        state = rk4_step(&state, k as f64 * h, h, |_, x| {
            rates(x, input, body, &NO_DISTURBANCE, &NO_DISTURBANCE)
        });
    }
    state
}

#[test]
fn attitude_rotation_is_thesis_body_to_earth_matrix() {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(0.3, -0.5, 0.7, 0.2));
    let (eta, v) = (q.w, q.imag());
    let thesis = Matrix3::identity() * (eta * eta - v.dot(&v))
        + v * v.transpose() * 2.0
        + skew(&v) * (2.0 * eta);
    assert!((q.to_rotation_matrix().matrix() - thesis).norm() < 1e-15);
}

#[test]
fn attitude_rate_is_thesis_kq_times_omega() {
    let state = QuadrotorState {
        attitude: UnitQuaternion::from_quaternion(Quaternion::new(0.9, 0.1, -0.3, 0.2)),
        angular_velocity: Vector3::new(0.4, -1.1, 2.3),
        ..QuadrotorState::at_rest(Vector3::zeros())
    };
    let r = rates(
        &state,
        &ThrustTorque::default(),
        &body(),
        &NO_DISTURBANCE,
        &NO_DISTURBANCE,
    );
    // K_Q(Q) of (2.8): ½ [−qᵀ; ηI + S(q)].
    let (eta, q, w) = (
        state.attitude.w,
        state.attitude.imag(),
        state.angular_velocity,
    );
    let scalar = -0.5 * q.dot(&w);
    let vector = (Matrix3::identity() * eta + skew(&q)) * w * 0.5;
    let expected = Vector4::new(vector.x, vector.y, vector.z, scalar);
    assert!((r.attitude.coords - expected).norm() < 1e-15);
}

#[test]
fn torque_free_motion_conserves_momentum_and_energy() {
    let body = body();
    let start = QuadrotorState {
        angular_velocity: Vector3::new(3.0, 0.2, -1.5),
        ..QuadrotorState::at_rest(Vector3::zeros())
    };
    let momentum = |s: &QuadrotorState| {
        // Angular momentum in the earth frame is constant, not only its norm.
        s.attitude * body.inertia.component_mul(&s.angular_velocity)
    };
    let energy = |s: &QuadrotorState| {
        0.5 * s
            .angular_velocity
            .dot(&body.inertia.component_mul(&s.angular_velocity))
    };
    let end = simulate(start, &ThrustTorque::default(), &body, 1e-3, 10_000);

    let momentum_error = (momentum(&end) - momentum(&start)).norm() / momentum(&start).norm();
    let energy_error = (energy(&end) - energy(&start)).abs() / energy(&start);
    // Observed 3.5e-13 and 2e-15 with h = 1 ms over 10 s.
    assert!(momentum_error < 1e-10, "momentum drift {momentum_error:e}");
    assert!(energy_error < 1e-10, "energy drift {energy_error:e}");
    assert!((end.attitude.quaternion().norm() - 1.0).abs() < 1e-12);
    assert!(
        end.angular_velocity.y.abs() > 0.1,
        "the body did not tumble"
    );
}

#[test]
fn hover_thrust_holds_position() {
    let body = body();
    let start = QuadrotorState::at_rest(Vector3::new(1.0, -2.0, -5.0));
    let hover = ThrustTorque {
        thrust: body.mass * GRAVITY_M_S2,
        torque: Vector3::zeros(),
    };
    let end = simulate(start, &hover, &body, 1e-3, 10_000);
    assert!((end.position - start.position).norm() < 1e-9);
}

#[test]
fn thrust_pushes_along_negative_body_z() {
    let pitched = QuadrotorState {
        attitude: UnitQuaternion::from_euler_angles(0.0, 0.3, 0.0),
        ..QuadrotorState::at_rest(Vector3::zeros())
    };
    let body = body();
    let input = ThrustTorque {
        thrust: 2.0,
        torque: Vector3::zeros(),
    };
    let r = rates(&pitched, &input, &body, &NO_DISTURBANCE, &NO_DISTURBANCE);
    // Nose up (positive pitch in FRD) tilts the thrust backwards: towards −x (south).
    let expected = Vector3::new(-0.3f64.sin(), 0.0, -0.3f64.cos()) * (2.0 / body.mass)
        + Vector3::z() * GRAVITY_M_S2;
    assert!((r.acceleration - expected).norm() < 1e-12);
}

proptest! {
    #[test]
    fn attitude_stays_unit_under_random_rates_and_torques(
        omega in prop::array::uniform3(-20.0f64..20.0),
        torque in prop::array::uniform3(-0.05f64..0.05),
    ) {
        let start = QuadrotorState {
            angular_velocity: Vector3::from(omega),
            ..QuadrotorState::at_rest(Vector3::zeros())
        };
        let input = ThrustTorque { thrust: 3.0, torque: Vector3::from(torque) };
        let end = simulate(start, &input, &body(), 1e-3, 500);
        prop_assert!((end.attitude.quaternion().norm() - 1.0).abs() < 1e-12);
    }
}
