use super::*;

const INERTIA: [f64; 3] = [15.67e-3, 15.67e-3, 28.34e-3];
const MASS: f64 = 0.35;
const GAINS: (f64, f64) = (6.4, 0.64);

/// At hover, level on the heading with no rate, M = 0 and f = m g.
#[test]
fn hover_gives_zero_moment_and_weight_as_thrust() {
    for heading in [0.0, 0.7, -2.5] {
        let force = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        let desired = desired_attitude(&force, heading);
        let level = Rotation3::from_euler_angles(0.0, 0.0, heading);
        assert!((desired.matrix() - level.matrix()).norm() < 1e-12);
        let out = attitude_step(
            GAINS,
            &Vector3::from(INERTIA),
            &level,
            &Vector3::zeros(),
            &desired,
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        assert!(out.moment.norm() < 1e-12, "{}", out.moment);
        assert!((thrust(MASS, &force, &level) - MASS * GRAVITY_M_S2).abs() < 1e-12);
    }
}

/// e_R = 0 at R = R_d; for R = R_d exp(θ̂), e_R = sin‖θ‖ θ/‖θ‖ exactly, ≈ θ for small
/// θ; and e_Ω = 0 when the body turns with the desired frame.
#[test]
fn attitude_error_vanishes_at_the_target_and_is_the_small_rotation() {
    let desired = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
    let rate = Vector3::new(0.4, -0.1, 0.6);
    let same = attitude_step(
        GAINS,
        &Vector3::from(INERTIA),
        &desired,
        &rate,
        &desired,
        &rate,
        &Vector3::zeros(),
    );
    assert!(same.attitude_error.norm() < 1e-15);
    assert!(same.rate_error.norm() < 1e-15);
    for theta in [
        Vector3::new(1e-3, -2e-3, 5e-4),
        Vector3::new(0.02, 0.01, -0.03),
        Vector3::new(0.4, -0.3, 0.2),
    ] {
        let actual = desired * Rotation3::new(theta);
        let e = attitude_step(
            GAINS,
            &Vector3::from(INERTIA),
            &actual,
            &Vector3::zeros(),
            &desired,
            &Vector3::zeros(),
            &Vector3::zeros(),
        )
        .attitude_error;
        let angle = theta.norm();
        assert!(
            (e - theta * (angle.sin() / angle)).norm() < 1e-14,
            "{e} vs {theta}"
        );
        assert!((e - theta).norm() <= angle.powi(3) / 6.0 + 1e-15);
    }
}

/// R_d's third column is F/‖F‖ and its first column points along the heading as far
/// as the tilt allows.
#[test]
fn desired_attitude_points_the_thrust_axis_along_the_force() {
    let force = Vector3::new(3.0, -2.0, 9.0);
    let heading = 0.8;
    let r_d = desired_attitude(&force, heading);
    assert!((r_d * Vector3::z() - force.normalize()).norm() < 1e-12);
    assert!((r_d.matrix().determinant() - 1.0).abs() < 1e-12);
    let b1 = r_d * Vector3::x();
    let b1_d = Vector3::new(heading.cos(), heading.sin(), 0.0);
    // b1 is b1_d projected onto the plane normal to b3_d.
    let b3 = force.normalize();
    let projected = (b1_d - b3 * b3.dot(&b1_d)).normalize();
    assert!((b1 - projected).norm() < 1e-12);
}
