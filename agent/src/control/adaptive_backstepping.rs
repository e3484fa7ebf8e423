//! The adaptive backstepping law of Lemma 2.3 (thesis §2.7) with the projection of (2.19),
//! for the second-order plant (2.21)
//!
//!   ẋ1 = x2,   ẋ2 = θ1 u + Θ2 φ(x) + f(x, t)
//!
//! on N axes (x1, x2, u ∈ ℝᴺ) that share one unknown input gain θ1 > 0, with P unknown
//! weights per axis (row k of Θ2 ∈ ℝᴺˣᴾ acts on row k of the known regressor φ ∈ ℝᴺˣᴾ) and
//! a known drift f. The quadrotor's loops are of this form: translation with θ1 = 1/m
//! shared by the three earth axes and Θ2 = d_v (φ = 1); rotation one axis at a time with
//! θ1 = 1/J_k and Θ2 = [c_k, d_ωk] on φ = [gyroscopic product, 1] (modules
//! `formation_c3`, `adaptive_attitude`).
//!
//! The caller computes the backstepping errors x1e, x2e = x2 − α2 and the demand
//! w = −k2 x2e − x1e − f + α̇2 − Θ̂2φ on θ1 u (the certainty-equivalent control), and the
//! law turns w into u and adapts. With θ̃ = θ − θ̂ and constant θ1, Θ2, the ẋ2e equation is
//!
//!   ẋ2e = θ1 u + Θ2φ + f − α̇2 = −k2 x2e − x1e + (θ1 u − w) + Θ̃2φ.
//!
//! Two parametrisations of the unknown gain, both from a Lyapunov function
//! V = ½‖x1e‖² + ½‖x2e‖² + V_θ whose derivative is V̇ = −k1‖x1e‖² − k2‖x2e‖²:
//!
//! [`Parametrization::Inverse`], Lemma 2.3 as printed: estimate θ̂1 ≈ θ1 and u = w/θ̂1, so
//! θ1 u − w = θ̃1 u. With V_θ = θ̃1²/(2γ1) + Σ_k θ̃2kᵀΓ2⁻¹θ̃2k,
//!
//!   V̇ = −k1‖x1e‖² − k2‖x2e‖² + θ̃1(x2eᵀu − θ̂̇1/γ1) + Σ_k θ̃2kᵀ(x2e,k φ_k − Γ2⁻¹θ̂̇2k),
//!
//! and the updates θ̂̇1 = proj(γ1 x2eᵀu), θ̂̇2k = Γ2 x2e,k φ_k cancel both brackets. (2.22)
//! writes the same laws; the thesis's own applications (4.97), (4.109) do not (see
//! `formation_c3`).
//!
//! [`Parametrization::Direct`], the form of (3.38) and (3.44), F = Ĵ1(…), τ = Ĵ2(…):
//! estimate b̂ ≈ b = 1/θ1 and u = b̂ w, so θ1 u − w = −(b̃/b) w. With
//! V_θ = b̃²/(2γ1 b) + Σ_k θ̃2kᵀΓ2⁻¹θ̃2k (b > 0 is constant, so weighting by 1/b is allowed
//! though b is unknown),
//!
//!   V̇ = … + (b̃/b)(−x2eᵀw − b̂̇/γ1) + …,
//!
//! and b̂̇ = proj(−γ1 x2eᵀw) cancels it. No division by an estimate: b̂ may approach its
//! bound without the command blowing up.
//!
//! Projection (2.19) keeps the gain estimate at or above its bound ς (a lower bound on θ1
//! for `Inverse`, on b for `Direct`); it needs ς ≤ the true value. When it stops an update
//! the dropped term keeps its sign: at θ̂1 ≤ ς ≤ θ1, θ̃1 ≥ 0 and the update γ1 x2eᵀu < 0, so
//! θ̃1 x2eᵀu ≤ 0 (likewise for b̂); hence V̇ ≤ −k1‖x1e‖² − k2‖x2e‖² throughout. The same
//! holds for an optional upper bound on the gain and a box [−b_j, b_j] on each weight
//! column ([`AdaptiveBackstepping::with_bounds`], module `projection`), as long as the
//! truth lies inside.
//!
//! The updates use the input actually applied (u_a, e.g. T·R(Q)e3 with the measured
//! attitude, or a thrust-limited force) rather than the designed one: then θ1 u_a − w
//! splits into the parameter term, which the update cancels whatever u_a is, and a known
//! residual θ̂1 u_a − w (Inverse) or u_a/b̂ − w (Direct) that vanishes when u_a = u.
//!
//! Time is discrete: the estimates are integrated with explicit Euler over the control
//! period, the projected one through [`ProjectedEstimate`].

use nalgebra::{SMatrix, SVector};

use super::projection::ProjectedEstimate;

/// How the unknown input gain θ1 is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parametrization {
    /// θ̂1 ≈ θ1, u = w/θ̂1, θ̂̇1 = proj(γ1 x2eᵀu): Lemma 2.3, Controller 3.
    Inverse,
    /// b̂ ≈ 1/θ1, u = b̂ w, b̂̇ = proj(−γ1 x2eᵀw): the form of §3.2.
    Direct,
}

/// Adaptation rates of Lemma 2.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptationRates<const P: usize> {
    /// γ1, of the gain estimate; 0 freezes it.
    pub gain: f64,
    /// diag(Γ2), of the weights, one rate per regressor column; 0 freezes a column.
    pub weights: SVector<f64, P>,
}

/// The adaptive law of Lemma 2.3 on N axes sharing θ1, with P weights per axis. Thesis
/// (2.21)–(2.22).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveBackstepping<const N: usize, const P: usize> {
    parametrization: Parametrization,
    /// θ̂1 (`Inverse`) or b̂ (`Direct`), never below its bound.
    gain: ProjectedEstimate,
    /// Θ̂2, row k for axis k.
    weights: SMatrix<f64, N, P>,
    /// |θ̂2kj| ≤ weight_bounds[j]; ∞ for none.
    weight_bounds: SVector<f64, P>,
    rates: AdaptationRates<P>,
    /// The last update met a bound.
    projecting: bool,
}

impl<const N: usize, const P: usize> AdaptiveBackstepping<N, P> {
    /// A law starting from the gain estimate `gain` (θ̂1(0) or b̂(0), by `parametrization`)
    /// kept at or above `lower_bound` (ς of (2.19), same units), and weights `weights`.
    pub fn new(
        parametrization: Parametrization,
        gain: f64,
        lower_bound: f64,
        weights: SMatrix<f64, N, P>,
        rates: AdaptationRates<P>,
    ) -> Self {
        AdaptiveBackstepping {
            parametrization,
            gain: ProjectedEstimate::new(gain, lower_bound, f64::INFINITY),
            weights,
            weight_bounds: SVector::repeat(f64::INFINITY),
            rates,
            projecting: false,
        }
    }

    /// The same law with the gain estimate also kept at or below `upper` and each weight
    /// of column j within ±`weight_bounds[j]` (∞ for no bound); the initial
    /// estimates are moved inside.
    pub fn with_bounds(mut self, upper: f64, weight_bounds: SVector<f64, P>) -> Self {
        self.gain = ProjectedEstimate::new(self.gain.value, self.gain.lower, upper);
        self.weight_bounds = weight_bounds;
        for k in 0..N {
            for j in 0..P {
                let b = weight_bounds[j];
                self.weights[(k, j)] = self.weights[(k, j)].clamp(-b, b);
            }
        }
        self
    }

    /// Whether the last update ended an estimate on one of its bounds.
    pub fn projecting(&self) -> bool {
        self.projecting
    }

    /// Θ̂2φ: the known-regressor compensation, row k = θ̂2kᵀφ_k.
    pub fn compensation(&self, regressor: &SMatrix<f64, N, P>) -> SVector<f64, N> {
        self.weights.component_mul(regressor).column_sum()
    }

    /// u/w: the factor that turns the demand w on θ1 u into the input u: 1/θ̂1 or b̂.
    /// Thesis (2.22).
    pub fn input_scale(&self) -> f64 {
        match self.parametrization {
            Parametrization::Inverse => 1.0 / self.gain.value,
            Parametrization::Direct => self.gain.value,
        }
    }

    /// The estimate of θ1 itself: θ̂1, or 1/b̂.
    pub fn gain_estimate(&self) -> f64 {
        match self.parametrization {
            Parametrization::Inverse => self.gain.value,
            Parametrization::Direct => 1.0 / self.gain.value,
        }
    }

    /// The projected estimate as integrated (θ̂1 or b̂) with its bound ς.
    pub fn projected(&self) -> ProjectedEstimate {
        self.gain
    }

    /// Θ̂2.
    pub fn weights(&self) -> &SMatrix<f64, N, P> {
        &self.weights
    }

    /// One control period `dt` of the update laws, for the error x2e, the input `applied`
    /// during the period and the regressor φ. Thesis (2.22), with the signs and the
    /// parametrisation of the module doc.
    pub fn adapt(
        &mut self,
        velocity_error: &SVector<f64, N>,
        applied: &SVector<f64, N>,
        regressor: &SMatrix<f64, N, P>,
        dt: f64,
    ) {
        let gain_rate = match self.parametrization {
            Parametrization::Inverse => self.rates.gain * velocity_error.dot(applied),
            Parametrization::Direct => {
                -self.rates.gain * velocity_error.dot(&(applied / self.gain.value))
            }
        };
        self.gain.update(gain_rate, dt);
        self.projecting = self.gain.at_bound();
        for k in 0..N {
            for j in 0..P {
                // The box's projection: an Euler step clamped at the face it would cross.
                let b = self.weight_bounds[j];
                let w = self.weights[(k, j)]
                    + dt * self.rates.weights[j] * velocity_error[k] * regressor[(k, j)];
                self.weights[(k, j)] = w.clamp(-b, b);
                self.projecting |= w.abs() >= b;
            }
        }
    }

    /// V_θ of the module doc for the true θ1 and Θ2: the estimates' share of the
    /// Lyapunov function (infinite for a zero rate: that estimate is not adapted and its
    /// error must then be zero for V to be finite; callers compare only adapted terms).
    pub fn parameter_energy(&self, theta1: f64, theta2: &SMatrix<f64, N, P>) -> f64 {
        let gain = match self.parametrization {
            Parametrization::Inverse => (theta1 - self.gain.value).powi(2) / self.rates.gain,
            Parametrization::Direct => {
                let b = 1.0 / theta1;
                (b - self.gain.value).powi(2) / (self.rates.gain * b)
            }
        };
        // 0/0 for an exact, frozen estimate: it contributes nothing.
        let gain = if gain.is_nan() { 0.0 } else { gain };
        let mut weights = 0.0;
        for k in 0..N {
            for j in 0..P {
                let error = theta2[(k, j)] - self.weights[(k, j)];
                if error != 0.0 {
                    weights += error * error / self.rates.weights[j];
                }
            }
        }
        0.5 * (gain + weights)
    }
}

#[cfg(test)]
mod tests;
