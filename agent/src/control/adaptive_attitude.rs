//! The attitude loop with unknown inertia and disturbance: step 2 of Controller 3, thesis
//! (4.101)–(4.109), and of the §3.2 tracker, (3.42)–(3.44).
//!
//! The kinematics (Q_e, ω_e, Gᵀq_e, the exact α̇_ω) are those of module `attitude`; only
//! the step from the demanded angular acceleration to the torque differs, because J is
//! unknown. Per body axis k, with g(ω) = (ω_y ω_z, ω_z ω_x, ω_x ω_y), the dynamics (4.81)
//! read
//!
//!   ω̇_k = θ1k τ_k + c_k g_k(ω) + d_ωk,   θ1k = 1/J_k,
//!   c = ((J_y − J_z)/J_x, (J_z − J_x)/J_y, (J_x − J_y)/J_z),
//!
//! since −J⁻¹(ω × Jω) = c ∘ g. That is Lemma 2.3's plant on one axis with θ2k = [c_k, d_ωk]
//! on the regressor φ_k = [g_k, 1]: the gyroscopic coefficients are estimated like the
//! disturbance instead of being computed from a J the controller does not know. (They
//! do not change when J is scaled uniformly, so a nominal start is exact for such
//! variations.)
//!
//! With a = −k4 ω_e + α̇_ω − Gᵀq_e ([`AttitudeTracking::demand`]) and, per axis,
//! w_k = a_k − ĉ_k g_k − d̂_ωk and τ_k = w_k/θ̂1k (or Ĵ_k w_k, module
//! `adaptive_backstepping`), the Lyapunov function
//!
//!   V4 = ½‖q_e‖² + ½‖ω_e‖² + Σ_k V_θk
//!
//! has, using V̇3 = −k3‖Gᵀq_e‖² + ω_eᵀGᵀq_e (module `attitude`),
//!
//!   V̇4 = −k3‖Gᵀq_e‖² + Σ_k ω_ek (θ1k τ_k + c_k g_k + d_ωk − α̇_ωk + (Gᵀq_e)_k) − Σ_k V̇_θk
//!      = −k3‖Gᵀq_e‖² − k4‖ω_e‖²
//!        + Σ_k [ω_ek (θ1k τ_k − w_k) + c̃_k ω_ek g_k + d̃_ωk ω_ek] − Σ_k V̇_θk,
//!
//! and the per-axis updates θ̂̇1k = proj(γ1 ω_ek τ_k), ĉ̇_k = γ_c ω_ek g_k,
//! d̂̇_ωk = γ_d ω_ek cancel the bracket: V̇4 = −k3‖Gᵀq_e‖² − k4‖ω_e‖² ≤ 0.
//!
//! Departures from the printed equations: (4.109) adapts Ĵ⁻¹ with ω_eᵀF — the
//! translational force where the torque belongs — and a whole-vector product where each
//! axis has its own gain; (4.108) keeps the true J in J⁻¹S(ω)Jω and subtracts d̂_ω (an
//! angular acceleration) from a torque; (4.106) drops the ½ of ‖ω_e‖². The law above is
//! what V4 itself gives (DESIGN.md).

use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector1, Vector3};

use super::adaptive_backstepping::{AdaptationRates, AdaptiveBackstepping, Parametrization};
use super::attitude::{AttitudeGains, AttitudeReference, AttitudeTracking};
use super::attitude_reference::Shaped;
use super::cascade::{AttitudeLaw, RotationalStep};
use super::projection::ProjectedEstimate;
use crate::sensing::OwnState;

/// The adaptive attitude loop of one vehicle. Thesis (4.101)–(4.109), (3.42)–(3.44), as
/// derived in the module doc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveAttitude {
    gains: AttitudeGains,
    /// k̇3 while a take-off's gains fade (module `takeoff`); 0 otherwise.
    k3_rate: f64,
    axes: [AdaptiveBackstepping<1, 2>; 3],
}

/// The torque, the errors it came from and the regressor, for [`AdaptiveAttitude::adapt`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveAttitudeOutput {
    pub torque: Vector3<f64>,
    pub tracking: AttitudeTracking,
    /// g(ω) = (ω_y ω_z, ω_z ω_x, ω_x ω_y).
    pub gyroscopic: Vector3<f64>,
}

/// The gyroscopic coefficients c of the module doc for principal moments `inertia`.
pub fn gyroscopic_coefficients(inertia: &Vector3<f64>) -> Vector3<f64> {
    let (x, y, z) = (inertia.x, inertia.y, inertia.z);
    Vector3::new((y - z) / x, (z - x) / y, (x - y) / z)
}

fn gyroscopic_products(rate: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(rate.y * rate.z, rate.z * rate.x, rate.x * rate.y)
}

impl AdaptiveAttitude {
    /// The loop with gains k3, k4, starting from the nominal principal moments `inertia`
    /// (θ̂1k = 1/J_k or Ĵ_k = J_k by `parametrization`, ĉ = c(J), d̂_ω = 0). `bounds` are
    /// the projection bounds [lower, upper] per axis in the units of the estimate
    /// (1/(kg m²) for `Inverse`, kg m² for `Direct`), `disturbance_bound` that of |d̂_ωk|.
    /// `rates`: γ1 of the gain; Γ2 = [γ_c, γ_d].
    ///
    /// ĉ is kept in [−1, 1], which holds every rigid body: principal moments satisfy the
    /// triangle inequality J_z ≤ J_x + J_y (and cyclically), so |J_y − J_z| ≤ J_x.
    pub fn new(
        gains: AttitudeGains,
        parametrization: Parametrization,
        inertia: &Vector3<f64>,
        bounds: &[Vector3<f64>; 2],
        disturbance_bound: f64,
        rates: AdaptationRates<2>,
    ) -> Self {
        let c = gyroscopic_coefficients(inertia);
        let axes = std::array::from_fn(|k| {
            let gain = match parametrization {
                Parametrization::Inverse => 1.0 / inertia[k],
                Parametrization::Direct => inertia[k],
            };
            AdaptiveBackstepping::new(
                parametrization,
                gain,
                bounds[0][k],
                SMatrix::<f64, 1, 2>::new(c[k], 0.0),
                rates,
            )
            .with_bounds(bounds[1][k], SVector::<f64, 2>::new(1.0, disturbance_bound))
        });
        AdaptiveAttitude {
            gains,
            k3_rate: 0.0,
            axes,
        }
    }

    /// The gains of the next steps, k3 changing at `k3_rate` (a take-off's schedule,
    /// module `takeoff`; [`AttitudeTracking::scheduled`] has what that does to V4).
    pub fn schedule(&mut self, gains: AttitudeGains, k3_rate: f64) {
        self.gains = gains;
        self.k3_rate = k3_rate;
    }

    /// The gains the loop runs with now.
    pub fn gains(&self) -> AttitudeGains {
        self.gains
    }

    /// The torque for attitude Q and body rate ω towards `reference`. Thesis (4.108),
    /// as derived in the module doc.
    pub fn torque(
        &self,
        attitude: &UnitQuaternion<f64>,
        rate: &Vector3<f64>,
        reference: &AttitudeReference,
    ) -> AdaptiveAttitudeOutput {
        let tracking = if self.k3_rate == 0.0 {
            AttitudeTracking::new(self.gains.k3, attitude, rate, reference)
        } else {
            AttitudeTracking::scheduled(self.gains.k3, self.k3_rate, attitude, rate, reference)
        };
        let demand = tracking.demand(self.gains.k4);
        let gyroscopic = gyroscopic_products(rate);
        let torque = Vector3::from_fn(|k, _| {
            let law = &self.axes[k];
            let w = demand[k] - law.compensation(&Self::regressor(gyroscopic[k]))[0];
            law.input_scale() * w
        });
        AdaptiveAttitudeOutput {
            torque,
            tracking,
            gyroscopic,
        }
    }

    /// One control period `dt` of the update laws, for the output of [`Self::torque`]
    /// whose torque was applied. Thesis (4.109), as derived in the module doc.
    pub fn adapt(&mut self, output: &AdaptiveAttitudeOutput, dt: f64) {
        for (k, law) in self.axes.iter_mut().enumerate() {
            law.adapt(
                &Vector1::new(output.tracking.rate_error[k]),
                &Vector1::new(output.torque[k]),
                &Self::regressor(output.gyroscopic[k]),
                dt,
            );
        }
    }

    fn regressor(gyroscopic: f64) -> SMatrix<f64, 1, 2> {
        SMatrix::<f64, 1, 2>::new(gyroscopic, 1.0)
    }

    /// θ̂1 = estimate of diag(J)⁻¹.
    pub fn inverse_inertia(&self) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.axes[k].gain_estimate())
    }

    /// The projected estimates (θ̂1k or Ĵ_k) with their bounds.
    pub fn projected(&self) -> [ProjectedEstimate; 3] {
        self.axes.map(|law| law.projected())
    }

    /// Whether the last update ended an estimate on one of its bounds.
    pub fn projecting(&self) -> bool {
        self.axes.iter().any(|law| law.projecting())
    }

    /// ĉ, the estimated gyroscopic coefficients.
    pub fn gyroscopic(&self) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.axes[k].weights()[(0, 0)])
    }

    /// d̂_ω, rad/s².
    pub fn disturbance(&self) -> Vector3<f64> {
        Vector3::from_fn(|k, _| self.axes[k].weights()[(0, 1)])
    }

    /// Σ_k V_θk for the true principal moments and disturbance.
    pub fn parameter_energy(&self, inertia: &Vector3<f64>, d_omega: &Vector3<f64>) -> f64 {
        let c = gyroscopic_coefficients(inertia);
        (0..3)
            .map(|k| {
                self.axes[k].parameter_energy(
                    1.0 / inertia[k],
                    &SMatrix::<f64, 1, 2>::new(c[k], d_omega[k]),
                )
            })
            .sum()
    }
}

impl AttitudeLaw for AdaptiveAttitude {
    type Output = AdaptiveAttitudeOutput;

    /// Thesis (4.108), as derived in the module doc.
    fn step(&self, own: &OwnState, target: &Shaped) -> RotationalStep<AdaptiveAttitudeOutput> {
        let out = self.torque(&own.attitude, &own.angular_velocity, &target.attitude);
        RotationalStep {
            torque: out.torque,
            error: out.tracking.error,
            output: out,
        }
    }
}

#[cfg(test)]
mod tests;
