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
mod tests;
