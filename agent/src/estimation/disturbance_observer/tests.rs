use super::*;

const PERIOD: f64 = 0.002;

fn inertia() -> Vector3<f64> {
    Vector3::new(15.67e-3, 15.67e-3, 28.34e-3)
}

/// Rigid body J ω̇ = τ − ω × Jω + J d under a varying torque, by fine RK4 substeps;
/// returns the observer's error after `seconds` with disturbance `d(t)`.
fn run(gain: f64, seconds: f64, d: impl Fn(f64) -> Vector3<f64>) -> Vec<(f64, Vector3<f64>)> {
    let j = inertia();
    let torque = |k: u64| {
        let t = k as f64 * PERIOD;
        Vector3::new(2e-3 * t.sin(), -1e-3 * (1.3 * t).cos(), 5e-4)
    };
    let rates = |w: Vector3<f64>, tau: Vector3<f64>, t: f64| {
        (tau - w.cross(&j.component_mul(&w))).component_div(&j) + d(t)
    };
    let mut observer = DisturbanceObserver::new(gain, j, PERIOD);
    let mut w = Vector3::new(0.5, -0.3, 1.0);
    observer.update(&w, &Vector3::zeros());
    let substeps = 20;
    let h = PERIOD / substeps as f64;
    let mut errors = Vec::new();
    for k in 0..(seconds / PERIOD) as u64 {
        let tau = torque(k);
        for i in 0..substeps {
            let s = k as f64 * PERIOD + i as f64 * h;
            let k1 = rates(w, tau, s);
            let k2 = rates(w + k1 * (0.5 * h), tau, s + 0.5 * h);
            let k3 = rates(w + k2 * (0.5 * h), tau, s + 0.5 * h);
            let k4 = rates(w + k3 * h, tau, s + h);
            w += (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (h / 6.0);
        }
        let t = (k + 1) as f64 * PERIOD;
        let estimate = observer.update(&w, &tau);
        errors.push((t, estimate - d(t)));
    }
    errors
}

#[test]
fn converges_to_a_constant_disturbance() {
    let d = Vector3::new(0.1, 0.3, 1.5);
    let errors = run(20.0, 3.0, |_| d);
    let (_, last) = errors.last().unwrap();
    // What is left is the trapezoid's error on the gyroscopic term, O(T²).
    assert!(last.norm() < 1e-4, "{last}");
    // First-order lag 1/k0: after 0.25 s (5 time constants) within 1 % of d.
    let (_, early) = errors.iter().find(|(t, _)| *t >= 0.25).unwrap();
    assert!(early.norm() < 0.01 * d.norm(), "{early}");
}

#[test]
fn tracks_a_sinusoidal_disturbance_within_the_first_order_lag() {
    // d = 0.2 sin(Ωt) per axis lags by about Ω/k0 · 0.2.
    let (gain, omega) = (20.0, 1.25);
    let errors = run(gain, 10.0, |t| Vector3::repeat(0.2 * (omega * t).sin()));
    let worst = errors
        .iter()
        .filter(|(t, _)| *t > 2.0)
        .map(|(_, e)| e.amax())
        .fold(0.0, f64::max);
    let lag = 0.2 * omega / (gain * gain + omega * omega).sqrt();
    assert!(worst < 1.05 * lag && worst > 0.9 * lag, "{worst} vs {lag}");
}
