use super::*;
use crate::control::attitude::tests::{advance, reference};
use nalgebra::Vector2;

/// A rigid body whose true inertia is not the nominal one (1.6× and a different
/// shape) with a constant d_ω, under the adaptive loop started from the nominal
/// inertia: V4 + V_θ does not grow, the attitude converges, θ̂1 stays above its bound.
fn converges_with(parametrization: Parametrization) {
    let nominal = Vector3::new(15.67e-3, 15.67e-3, 28.34e-3);
    let truth = Vector3::new(25e-3, 22e-3, 40e-3);
    let d_omega = Vector3::new(0.3, -0.5, 0.7);
    let bounds = match parametrization {
        Parametrization::Inverse => [Vector3::repeat(1.0 / 0.1), Vector3::repeat(f64::INFINITY)],
        Parametrization::Direct => [Vector3::repeat(5e-3), Vector3::repeat(f64::INFINITY)],
    };
    let rates = AdaptationRates {
        gain: match parametrization {
            Parametrization::Inverse => 2000.0,
            Parametrization::Direct => 2e-4,
        },
        weights: Vector2::new(1.0, 5.0),
    };
    let mut lp = AdaptiveAttitude::new(
        AttitudeGains { k3: 5.0, k4: 2.0 },
        parametrization,
        &nominal,
        &bounds,
        f64::INFINITY,
        rates,
    );
    let mut attitude = UnitQuaternion::from_euler_angles(1.0, -0.6, 2.0);
    let mut rate = Vector3::new(1.0, -2.0, 0.5);
    let dt = 1e-4;
    let mut previous = f64::INFINITY;
    for step in 0..400_000 {
        let t = step as f64 * dt;
        let out = lp.torque(&attitude, &rate, &reference(t));
        let v = out.tracking.lyapunov() + lp.parameter_energy(&truth, &d_omega);
        assert!(v <= previous + 1e-9, "V grew at t = {t}: {previous} → {v}");
        previous = v;
        lp.adapt(&out, dt);
        for p in lp.projected() {
            assert!(p.value >= p.lower);
        }
        let accel =
            (out.torque - rate.cross(&truth.component_mul(&rate))).component_div(&truth) + d_omega;
        advance(&mut attitude, &mut rate, &accel, dt);
    }
    let end = reference(40.0);
    let error = crate::control::attitude::attitude_error(&end.attitude, &attitude);
    // From 2.4 rad; the estimates need not converge, so the last part is slow.
    assert!(error.angle() < 2e-2, "attitude error {}", error.angle());
}

#[test]
fn adaptive_attitude_inverse_law_decreases_lyapunov_function() {
    converges_with(Parametrization::Inverse);
}

#[test]
fn adaptive_attitude_direct_law_decreases_lyapunov_function() {
    converges_with(Parametrization::Direct);
}

#[test]
fn gyroscopic_coefficients_reproduce_the_gyroscopic_term() {
    let j = Vector3::new(0.02, 0.03, 0.05);
    let w = Vector3::new(0.7, -1.3, 2.1);
    let exact = -(w.cross(&j.component_mul(&w))).component_div(&j);
    let c = gyroscopic_coefficients(&j);
    assert!((c.component_mul(&gyroscopic_products(&w)) - exact).norm() < 1e-12);
}
