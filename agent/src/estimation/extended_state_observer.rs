//! A linear extended-state observer (ESO) of a double integrator driven by a known input
//! and an unknown disturbance, from position samples alone: it estimates position p,
//! velocity v and the disturbance d together. It replaces the velocity observer (4.45) of
//! Controller 2, which feeds the observer the unknown d_v itself (DESIGN.md).
//!
//! Model, per axis: ṗ = v, v̇ = u + d, ḋ ≈ 0, with y = p measured every period T. The
//! continuous ESO with bandwidth ω_o,
//!   ż1 = z2 + 3ω_o(y − z1),  ż2 = z3 + u + 3ω_o²(y − z1),  ż3 = ω_o³(y − z1),
//! places all three error poles at −ω_o. It is discretised here by pole matching in the
//! current-estimator (predict, then correct with the newest sample) form:
//!
//!   predict over [t_{k−1}, t_k], with u varying linearly from u0 to u1 (exact then):
//!     p⁻ = p + T v + ½T² d + T²(2u0 + u1)/6,  v⁻ = v + T d + ½T(u0 + u1),  d⁻ = d
//!   correct with the innovation e = y_k − p⁻:
//!     p = p⁻ + l1 e,  v = v⁻ + l2 e,  d = d⁻ + l3 e
//!
//! With λ = e^(−ω_o T), the gains l1 = 1 − λ³, l2 = 3(1 − λ)²(1 + λ)/(2T),
//! l3 = (1 − λ)³/T² make the characteristic polynomial of the error map (I − l Cᵀ)Φ equal
//! to (z − λ)³: each continuous pole −ω_o maps to z = e^(−ω_o T), and as T → 0 the gains
//! tend to 3ω_o T, 3ω_o² T, ω_o³ T, the continuous ones times T. The correction uses y_k
//! itself, so the estimate at tick k carries no sample delay. For a constant d the error
//! vanishes; a d varying at Ω ≪ ω_o leaves an error of about 3(Ω/ω_o)|d| in d̂ and
//! 3(Ω/ω_o²)|d| in v̂.
//!
//! A sample that arrives after a longer interval than T (a realtime agent that skipped
//! frames) is predicted over the time actually elapsed, with the gains of that interval.

use nalgebra::Vector3;

/// Position, velocity and disturbance estimates, per axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub disturbance: Vector3<f64>,
}

/// The ESO of three independent axes sharing one bandwidth and period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtendedStateObserver {
    bandwidth: f64,
    period: f64,
    gains: [f64; 3],
    state: Option<Estimate>,
}

/// [l1, l2, l3] for error poles at −`bandwidth` and a sample interval `interval`.
fn gains(bandwidth: f64, interval: f64) -> [f64; 3] {
    let lambda = (-bandwidth * interval).exp();
    let gap = 1.0 - lambda;
    [
        1.0 - lambda.powi(3),
        3.0 * gap * gap * (1.0 + lambda) / (2.0 * interval),
        gap.powi(3) / (interval * interval),
    ]
}

impl ExtendedStateObserver {
    /// An observer with error poles at −`bandwidth` rad/s, sampled every `period` s.
    pub fn new(bandwidth: f64, period: f64) -> Self {
        ExtendedStateObserver {
            bandwidth,
            period,
            gains: gains(bandwidth, period),
            state: None,
        }
    }

    /// The correction gains [l1, l2, l3] at the nominal period.
    pub fn gains(&self) -> [f64; 3] {
        self.gains
    }

    /// The current estimate, if any sample has arrived.
    pub fn estimate(&self) -> Option<Estimate> {
        self.state
    }

    /// Starts the observer at `estimate` (the next update predicts from it).
    pub fn reset(&mut self, estimate: Estimate) {
        self.state = Some(estimate);
    }

    /// Feeds the sample `measured` of p at the end of a period over which the known input
    /// went linearly from `input_start` to `input_end`. The first sample starts the
    /// observer at p̂ = y, v̂ = 0, d̂ = 0 (at rest, undisturbed) and the inputs are ignored.
    pub fn update(
        &mut self,
        measured: &Vector3<f64>,
        input_start: &Vector3<f64>,
        input_end: &Vector3<f64>,
    ) -> Estimate {
        self.update_after(self.period, measured, input_start, input_end)
    }

    /// Like [`ExtendedStateObserver::update`], for a sample `elapsed` seconds after the
    /// previous one.
    pub fn update_after(
        &mut self,
        elapsed: f64,
        measured: &Vector3<f64>,
        input_start: &Vector3<f64>,
        input_end: &Vector3<f64>,
    ) -> Estimate {
        let next = match self.state {
            None => Estimate {
                position: *measured,
                ..Estimate::default()
            },
            Some(x) => {
                let t = elapsed;
                let position = x.position
                    + x.velocity * t
                    + x.disturbance * (0.5 * t * t)
                    + (input_start * 2.0 + input_end) * (t * t / 6.0);
                let velocity =
                    x.velocity + x.disturbance * t + (input_start + input_end) * (0.5 * t);
                let innovation = measured - position;
                let [l1, l2, l3] = if elapsed == self.period {
                    self.gains
                } else {
                    gains(self.bandwidth, elapsed)
                };
                Estimate {
                    position: position + innovation * l1,
                    velocity: velocity + innovation * l2,
                    disturbance: x.disturbance + innovation * l3,
                }
            }
        };
        self.state = Some(next);
        next
    }
}

#[cfg(test)]
mod tests {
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
                assert!(
                    (e.velocity.x - v).abs() < 3.0 * omega / bandwidth.powi(2) * amplitude * 1.1
                );
            }
        }
        let bound = 3.0 * omega / bandwidth * amplitude;
        assert!(
            worst < bound * 1.05 && worst > bound * 0.8,
            "{worst} vs {bound}"
        );
    }
}
