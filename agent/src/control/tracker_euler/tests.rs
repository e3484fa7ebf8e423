use nalgebra::UnitQuaternion;

use super::*;
use crate::control::attitude::tests::advance;

#[test]
fn euler_kinematics_inverts_the_euler_rate_matrix() {
    let k = euler_kinematics(0.4, -0.7);
    let w = euler_rate_matrix(0.4, -0.7);
    assert!((k * w - Matrix3::identity()).norm() < 1e-12);
}

/// V̇4 along the true dynamics equals −k3‖η_e‖² − k4‖ω_e‖² (a forward difference
/// over 10⁻⁷ s), at states with a large pitch where K_η and K_ηᵀ differ; the printed
/// (3.29) would add ω_eᵀ(K_ηᵀ − K_η)η_e, which is not sign-definite.
#[test]
fn euler_loop_lyapunov_derivative_matches_the_derivation() {
    let gains = AttitudeGains { k3: 1.5, k4: 0.7 };
    let inertia = Vector3::new(15.67e-3, 15.67e-3, 28.34e-3);
    let reference = |t: f64| EulerMotion {
        angles: Vector3::new(0.3 * t.sin(), 0.9 + 0.2 * t.cos(), t),
        rates: Vector3::new(0.3 * t.cos(), -0.2 * t.sin(), 1.0),
        accelerations: Vector3::new(-0.3 * t.sin(), -0.2 * t.cos(), 0.0),
    };
    let h = 1e-7;
    for (i, (angles, rate)) in [
        (Vector3::new(0.5, 1.1, 0.3), Vector3::new(0.4, -0.8, 1.2)),
        (Vector3::new(-0.7, 0.6, 2.0), Vector3::new(-1.0, 0.3, 0.5)),
        (Vector3::new(0.2, -0.9, -1.0), Vector3::new(0.0, 1.5, -0.7)),
    ]
    .into_iter()
    .enumerate()
    {
        let t = 0.4 * i as f64;
        let attitude = UnitQuaternion::from_euler_angles(angles.x, angles.y, angles.z);
        let out = euler_attitude_torque(&gains, &inertia, &angles, &rate, &reference(t));
        let accel =
            (out.torque - rate.cross(&inertia.component_mul(&rate))).component_div(&inertia);
        let later = attitude * UnitQuaternion::from_scaled_axis(rate * h);
        let (r, p, y) = later.euler_angles();
        let next = euler_attitude_torque(
            &gains,
            &inertia,
            &Vector3::new(r, p, y),
            &(rate + accel * h),
            &reference(t + h),
        );
        let numeric = (next.lyapunov() - out.lyapunov()) / h;
        let predicted =
            -gains.k3 * out.angle_error.norm_squared() - gains.k4 * out.rate_error.norm_squared();
        assert!(
            (numeric - predicted).abs() < 1e-4 * (1.0 + predicted.abs()),
            "state {i}: V̇4 = {numeric}, derivation {predicted}"
        );
    }
}

/// A rigid body tracking a smooth Euler-angle manoeuvre from a large initial error:
/// V4 = ½‖η_e‖² + ½‖ω_e‖² does not grow and the error vanishes.
#[test]
fn euler_loop_decreases_lyapunov_function_and_converges() {
    let gains = AttitudeGains { k3: 1.0, k4: 1.0 };
    let inertia = Vector3::new(15.67e-3, 15.67e-3, 28.34e-3);
    let reference = |t: f64| EulerMotion {
        angles: Vector3::new(0.3 * t.sin(), 0.2 * (0.7 * t).cos(), t),
        rates: Vector3::new(0.3 * t.cos(), -0.14 * (0.7 * t).sin(), 1.0),
        accelerations: Vector3::new(-0.3 * t.sin(), -0.098 * (0.7 * t).cos(), 0.0),
    };
    let mut attitude = UnitQuaternion::from_euler_angles(0.6, -0.4, 1.0);
    let mut rate = Vector3::new(0.5, -1.0, 0.2);
    let dt = 1e-4;
    let mut previous = f64::INFINITY;
    let mut last = None;
    for step in 0..300_000 {
        let t = step as f64 * dt;
        let (r, p, y) = attitude.euler_angles();
        let out = euler_attitude_torque(
            &gains,
            &inertia,
            &Vector3::new(r, p, y),
            &rate,
            &reference(t),
        );
        let v = out.lyapunov();
        assert!(v <= previous + 1e-9, "V4 grew at t = {t}: {previous} → {v}");
        previous = v;
        let accel =
            (out.torque - rate.cross(&inertia.component_mul(&rate))).component_div(&inertia);
        advance(&mut attitude, &mut rate, &accel, dt);
        last = Some(out);
    }
    let out = last.unwrap();
    assert!(out.angle_error.norm() < 1e-4, "η_e = {}", out.angle_error);
}
