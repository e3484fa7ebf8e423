//! The disturbance observer of Lemma 4.1, thesis (4.52), for the rotational disturbance
//! d_ω of Controller 2, where the angular velocity ω is measured.
//!
//! Rotational part of (4.51), with d_ω an angular acceleration as the world applies it
//! (ω̇ = J⁻¹(τ − ω × Jω) + d_ω, the (4.81) reading): x2 = ω, G2 = I,
//! F2 = J⁻¹(τ − ω × Jω). Then (4.52) reads
//!   d̂ = z + K0 ω,  ż = −K0 z − K0 (F2 + K0 ω),
//! so that d̂̇ = K0 (d − d̂): d̂ follows d through a first-order lag 1/K0 and never needs
//! ω̇. Here K0 = k0·I.
//!
//! Discretisation at the control period T, for a torque held over the period (it is) and
//! a disturbance constant over it: the exact sampled lag is
//!   d̂_k = a d̂_{k−1} + (1 − a) [ (ω_k − ω_{k−1})/T − F̄2 ],  a = e^(−k0 T),
//! with F̄2 the period's mean of F2 (trapezoid in ω for the gyroscopic term). In the form
//! of (4.52) this is
//!   z_k = a z_{k−1} − (1 − a)(F̄2 + c ω_{k−1}),  d̂_k = z_k + c ω_k,  c = (1 − a)/T,
//! i.e. (4.52) integrated exactly over the period with K0 in the feedthrough replaced by
//! its discrete equivalent c (c → k0 as T → 0). Integrating the continuous z-equation
//! with K0 itself would leave a bias of about ½k0T·F̄2 (F̄2 can be tens of rad/s²).
//! A sample that arrives after a longer interval (a realtime agent that skipped frames)
//! uses a and c of the interval actually elapsed.

use nalgebra::Vector3;

/// The observer of d_ω for a body of known principal inertia. Thesis (4.52).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceObserver {
    gain: f64,
    period: f64,
    inertia: Vector3<f64>,
    /// a = e^(−k0 T).
    decay: f64,
    /// c = (1 − a)/T.
    feedthrough: f64,
    /// The ω of the previous update.
    previous_rate: Option<Vector3<f64>>,
    estimate: Vector3<f64>,
}

impl DisturbanceObserver {
    /// An observer with gain K0 = `gain`·I (1/s) for inertia diag(`inertia`), sampled
    /// every `period` s.
    pub fn new(gain: f64, inertia: Vector3<f64>, period: f64) -> Self {
        let decay = (-gain * period).exp();
        DisturbanceObserver {
            gain,
            period,
            inertia,
            decay,
            feedthrough: (1.0 - decay) / period,
            previous_rate: None,
            estimate: Vector3::zeros(),
        }
    }

    /// The current d̂_ω, rad/s².
    pub fn estimate(&self) -> Vector3<f64> {
        self.estimate
    }

    /// Feeds the measured ω at the end of a period over which `torque` was applied; the
    /// first call starts at d̂ = 0 and ignores the torque. Thesis (4.52).
    pub fn update(&mut self, rate: &Vector3<f64>, torque: &Vector3<f64>) -> Vector3<f64> {
        self.update_after(self.period, rate, torque)
    }

    /// Like [`DisturbanceObserver::update`], for a sample `elapsed` seconds after the
    /// previous one.
    pub fn update_after(
        &mut self,
        elapsed: f64,
        rate: &Vector3<f64>,
        torque: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (a, c) = if elapsed == self.period {
            (self.decay, self.feedthrough)
        } else {
            let a = (-self.gain * elapsed).exp();
            (a, (1.0 - a) / elapsed)
        };
        // z_{k−1} = d̂_{k−1} − c ω_{k−1}, so z_k + c ω_k is the recursion of the module doc
        // in d̂ form, which stays exact when the interval (and with it c) changes.
        if let Some(previous) = self.previous_rate {
            let gyroscopic = 0.5
                * (previous.cross(&self.inertia.component_mul(&previous))
                    + rate.cross(&self.inertia.component_mul(rate)));
            let drift = (torque - gyroscopic).component_div(&self.inertia);
            let z = a * (self.estimate - c * previous) - (1.0 - a) * (drift + c * previous);
            self.estimate = z + c * rate;
        }
        self.previous_rate = Some(*rate);
        self.estimate
    }
}

#[cfg(test)]
mod tests;
