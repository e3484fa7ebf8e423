use nalgebra::Matrix3;

use super::*;

const PERIOD: f64 = 0.002;

/// The error map M = (I − l Cᵀ)Φ has the characteristic polynomial (z − λ)³: trace
/// 3λ, sum of principal 2×2 minors 3λ², determinant λ³.
#[test]
fn error_poles_sit_at_the_matched_discrete_pole() {
    for bandwidth in [2.0, 20.0, 200.0] {
        let observer = ExtendedStateObserver::new(bandwidth, PERIOD);
        let [l1, l2, l3] = observer.gains();
        let t = PERIOD;
        let phi = Matrix3::new(1.0, t, 0.5 * t * t, 0.0, 1.0, t, 0.0, 0.0, 1.0);
        let correction = Matrix3::new(1.0 - l1, 0.0, 0.0, -l2, 1.0, 0.0, -l3, 0.0, 1.0);
        let m = correction * phi;
        let lambda = (-bandwidth * PERIOD).exp();
        let minors = (0..3)
            .map(|i| {
                let (a, b) = ((i + 1) % 3, (i + 2) % 3);
                m[(a, a)] * m[(b, b)] - m[(a, b)] * m[(b, a)]
            })
            .sum::<f64>();
        assert!((m.trace() - 3.0 * lambda).abs() < 1e-12);
        assert!((minors - 3.0 * lambda * lambda).abs() < 1e-12);
        assert!((m.determinant() - lambda.powi(3)).abs() < 1e-12);
    }
}

/// A double integrator under a known sinusoidal input and an unknown constant
/// disturbance, simulated exactly: the estimates converge to the true v and d.
#[test]
fn converges_on_a_double_integrator_with_constant_disturbance() {
    let d = Vector3::new(0.5, -1.0, 1.5);
    let input = |t: f64| Vector3::new(t.sin(), 2.0 * (0.5 * t).cos(), -0.3);
    let (mut p, mut v) = (Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.2, -0.1, 0.4));
    let mut observer = ExtendedStateObserver::new(20.0, PERIOD);
    observer.update(&p, &Vector3::zeros(), &Vector3::zeros());
    // Fine explicit substeps of the true motion between samples.
    let substeps = 100;
    let h = PERIOD / substeps as f64;
    let mut estimate = Estimate::default();
    for k in 0..1500 {
        let t0 = k as f64 * PERIOD;
        for j in 0..substeps {
            let s = t0 + j as f64 * h;
            let a0 = input(s) + d;
            let a1 = input(s + h) + d;
            p += v * h + (a0 * 2.0 + a1) * (h * h / 6.0);
            v += (a0 + a1) * (0.5 * h);
        }
        estimate = observer.update(&p, &input(t0), &input(t0 + PERIOD));
    }
    assert!((estimate.position - p).norm() < 1e-9);
    assert!(
        (estimate.velocity - v).norm() < 1e-6,
        "{}",
        estimate.velocity - v
    );
    // The input is a sinusoid, not linear over a period: a residual of order T²·ü.
    assert!(
        (estimate.disturbance - d).norm() < 1e-4,
        "{}",
        estimate.disturbance
    );
}

/// Samples that arrive one, two or three periods apart (a realtime agent skipping
/// frames) under a constant input and disturbance: predicted over the elapsed time,
/// the estimates still converge exactly.
#[test]
fn irregular_samples_are_predicted_over_the_elapsed_time() {
    let (u, d) = (Vector3::new(0.3, -0.2, 9.0), Vector3::new(0.5, 1.0, 1.5));
    let (p0, v0) = (Vector3::new(1.0, 2.0, -3.0), Vector3::new(0.2, -0.1, 0.4));
    let truth = |t: f64| (p0 + v0 * t + (u + d) * (0.5 * t * t), v0 + (u + d) * t);
    let mut observer = ExtendedStateObserver::new(20.0, PERIOD);
    observer.update(&truth(0.0).0, &u, &u);
    let (mut t, mut estimate) = (0.0, Estimate::default());
    for k in 0..3000 {
        let elapsed = PERIOD * (1 + k % 3) as f64;
        t += elapsed;
        estimate = observer.update_after(elapsed, &truth(t).0, &u, &u);
    }
    assert!((estimate.velocity - truth(t).1).norm() < 1e-6);
    assert!((estimate.disturbance - d).norm() < 1e-6);
}

/// A disturbance d = A sin(Ωt) with Ω = ω_o/20 is tracked within the predicted
/// lag, 3(Ω/ω_o)A.
#[test]
fn tracks_a_slow_sinusoidal_disturbance_within_the_predicted_lag() {
    let (bandwidth, omega, amplitude) = (20.0, 1.0, 0.2);
    let mut observer = ExtendedStateObserver::new(bandwidth, PERIOD);
    let x = |p: f64| Vector3::new(p, 0.0, 0.0);
    observer.update(&x(0.0), &Vector3::zeros(), &Vector3::zeros());
    let mut worst: f64 = 0.0;
    for k in 1..20_000 {
        let t = k as f64 * PERIOD;
        // Exact motion under d = A sin(Ωt): v = A(1 − cos Ωt)/Ω, p = A(t − sin Ωt/Ω)/Ω.
        let v = amplitude * (1.0 - (omega * t).cos()) / omega;
        let p = amplitude * (t - (omega * t).sin() / omega) / omega;
        let e = observer.update(&x(p), &Vector3::zeros(), &Vector3::zeros());
        if t > 5.0 {
            worst = worst.max((e.disturbance.x - amplitude * (omega * t).sin()).abs());
            assert!((e.velocity.x - v).abs() < 3.0 * omega / bandwidth.powi(2) * amplitude * 1.1);
        }
    }
    let bound = 3.0 * omega / bandwidth * amplitude;
    assert!(
        worst < bound * 1.05 && worst > bound * 0.8,
        "{worst} vs {bound}"
    );
}
