use super::*;
use proptest::prelude::*;

proptest! {
    #[test]
    fn extraction_round_trips_random_forces(
        fx in -30.0..30.0f64, fy in -30.0..30.0f64, fz in 0.01..40.0f64,
        yaw in -std::f64::consts::PI..std::f64::consts::PI, mass in 0.1..5.0f64,
    ) {
        let force = Vector3::new(fx, fy, fz);
        let e = extract(&force, yaw, mass);
        let q = quaternion_from_euler(e.roll, e.pitch, e.yaw);
        let rebuilt = (e.thrust / mass) * (q * Vector3::z());
        prop_assert!((rebuilt - force).norm() <= 1e-9 * force.norm());
        let (_, _, yaw_of_q) = q.euler_angles();
        let wrapped = (yaw_of_q - yaw + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        prop_assert!(wrapped.abs() < 1e-9);
        prop_assert!((q.quaternion().norm() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn extraction_of_zero_force_is_level_with_no_thrust() {
    let e = extract(&Vector3::zeros(), 0.7, 1.0);
    assert_eq!((e.thrust, e.roll, e.pitch, e.yaw), (0.0, 0.0, 0.0, 0.7));
}

#[test]
fn quaternion_from_euler_matches_nalgebra() {
    let q = quaternion_from_euler(0.3, -0.2, 1.1);
    let reference = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
    assert!(q.angle_to(&reference) < 1e-12);
}

/// Along φ = sin t, θ = 0.5 cos 2t, ψ = 0.3 t², compare (2.18) with the body rate of
/// the quaternion itself, 2·Q* ⊙ Q̇, and its derivative with a central difference.
#[test]
fn body_rate_matches_quaternion_kinematics() {
    let motion = |t: f64| EulerMotion {
        angles: Vector3::new(t.sin(), 0.5 * (2.0 * t).cos(), 0.3 * t * t),
        rates: Vector3::new(t.cos(), -(2.0 * t).sin(), 0.6 * t),
        accelerations: Vector3::new(-t.sin(), -2.0 * (2.0 * t).cos(), 0.6),
    };
    let q = |t: f64| {
        let a = motion(t).angles;
        quaternion_from_euler(a.x, a.y, a.z).into_inner()
    };
    let h = 1e-5;
    for i in 0..50 {
        let t = 0.1 * i as f64;
        let q_dot = (q(t + h) - q(t - h)) / (2.0 * h);
        let omega = (q(t).conjugate() * q_dot * 2.0).imag();
        let (w, w_dot) = body_rate(&motion(t));
        assert!((w - omega).norm() < 1e-8, "ω at t = {t}: {w} vs {omega}");
        let numeric = (body_rate(&motion(t + h)).0 - body_rate(&motion(t - h)).0) / (2.0 * h);
        assert!((w_dot - numeric).norm() < 1e-7, "ω̇ at t = {t}");
    }
}
