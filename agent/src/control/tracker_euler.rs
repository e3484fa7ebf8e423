//! The single-vehicle Euler-angle backstepping tracker of thesis §3.1, (3.4)–(3.29):
//! known mass and inertia, no disturbance, attitude as ZYX Euler angles η = [φ, θ, ψ].
//!
//! Translational step (3.4)–(3.19), Controller 1's without neighbours (Ω = p_e; module
//! `formation_c1`, whose controller this tracker is over the loop below):
//!   α_v = −k1 p_e + ṗ_d,  v_e = v − α_v,  F = k2 v_e + g e3 − α̇_v + p_e,      (3.8), (3.13)
//! bounded by the thrust limits (DESIGN.md; the thesis has none), and extracted to
//! T = m‖F‖ and α_η = [α_φ, α_θ, ψ_d] (3.16)–(3.19), whose roll and pitch are
//! command-filtered for α̇_η and α̈_η.
//!
//! Rotational step (3.20)–(3.29), with η̇ = K_η(η) ω (2.3) and W = K_η⁻¹ (2.18):
//!   η_e = η − α_η,  α_ω = W(η)(−k3 η_e + α̇_η),  ω_e = ω − α_ω,
//!   τ = J(−k4 ω_e + α̇_ω − K_ηᵀ(η) η_e) + ω × Jω.
//! V3 = ½‖η_e‖² gives V̇3 = −k3‖η_e‖² + η_eᵀK_η ω_e (3.25), and with V4 = V3 + ½‖ω_e‖²,
//!   V̇4 = −k3‖η_e‖² + ω_eᵀ(J⁻¹τ − J⁻¹(ω × Jω) − α̇_ω + K_ηᵀ η_e) = −k3‖η_e‖² − k4‖ω_e‖².
//!
//! Departures from the printed equations:
//! - (3.28), (3.29) and (3.31) write K_η(η) η_e where η_eᵀK_η ω_e = ω_eᵀ K_ηᵀ η_e makes it
//!   K_ηᵀ(η) η_e; K_η is not symmetric, and with K_η the cross terms do not cancel.
//! - α̇_ω, which (3.29) needs and the thesis does not give, is exact:
//!   α̇_ω = Ẇ(η, η̇)(−k3 η_e + α̇_η) + W(η)(−k3 η̇_e + α̈_η), with η̇ = K_η ω measured.
//! - The yaw error is wrapped to (−π, π] (ψ_d = t grows without bound), and K_η is
//!   evaluated with |cos θ| kept above a small floor: the thrust limits keep the pitch
//!   far from the ±π/2 singularity that §3.2 removes with quaternions.

use nalgebra::{Matrix3, Vector3};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{C1Gains, QuadrotorParams};

use super::attitude::{AttitudeGains, attitude_error, wrap_angle};
use super::attitude_reference::Shaped;
use super::cascade::{AttitudeLaw, RotationalStep};
use super::extraction::{EulerMotion, euler_rate_matrix, euler_rate_matrix_rate};
use super::formation_c1::FormationC1;
use crate::sensing::OwnState;

/// Smallest |cos θ| K_η is evaluated at (θ ≈ ±89.9°).
const MIN_COS_PITCH: f64 = 1e-3;

/// K_η(η): body rates to ZYX Euler-angle rates. Thesis (2.3).
pub fn euler_kinematics(roll: f64, pitch: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let cp = if cp.abs() < MIN_COS_PITCH {
        MIN_COS_PITCH.copysign(cp)
    } else {
        cp
    };
    let tp = sp / cp;
    Matrix3::new(1.0, sr * tp, cr * tp, 0.0, cr, -sr, 0.0, sr / cp, cr / cp)
}

/// The torque of the Euler-angle loop and the errors it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerAttitudeOutput {
    pub torque: Vector3<f64>,
    /// η_e = η − α_η, yaw wrapped.
    pub angle_error: Vector3<f64>,
    /// ω_e = ω − α_ω.
    pub rate_error: Vector3<f64>,
}

impl EulerAttitudeOutput {
    /// V4 = ½‖η_e‖² + ½‖ω_e‖². Thesis (3.27).
    pub fn lyapunov(&self) -> f64 {
        0.5 * self.angle_error.norm_squared() + 0.5 * self.rate_error.norm_squared()
    }
}

/// The torque of (3.29) with the virtual control (3.24), corrected as in the module doc,
/// for known inertia diag(J), measured Euler angles η and body rate ω, and the reference
/// α_η with its first two derivatives. Thesis (3.20)–(3.29).
pub fn euler_attitude_torque(
    gains: &AttitudeGains,
    inertia: &Vector3<f64>,
    angles: &Vector3<f64>,
    rate: &Vector3<f64>,
    reference: &EulerMotion,
) -> EulerAttitudeOutput {
    let (roll, pitch) = (angles.x, angles.y);
    let kinematics = euler_kinematics(roll, pitch);
    let w = euler_rate_matrix(roll, pitch);
    let mut angle_error = angles - reference.angles;
    angle_error.z = wrap_angle(angle_error.z);
    let angle_rate = kinematics * rate;
    let angle_error_rate = angle_rate - reference.rates;
    let shaped = -gains.k3 * angle_error + reference.rates;
    let shaped_rate = -gains.k3 * angle_error_rate + reference.accelerations;
    let w_dot = euler_rate_matrix_rate(roll, pitch, angle_rate.x, angle_rate.y);
    let virtual_rate = w * shaped;
    let virtual_rate_dot = w_dot * shaped + w * shaped_rate;
    let rate_error = rate - virtual_rate;
    let angular_acceleration =
        -gains.k4 * rate_error + virtual_rate_dot - kinematics.transpose() * angle_error;
    let torque =
        inertia.component_mul(&angular_acceleration) + rate.cross(&inertia.component_mul(rate));
    EulerAttitudeOutput {
        torque,
        angle_error,
        rate_error,
    }
}

/// The §3.1 tracker's rotational step: the Euler-angle loop for a known inertia diag(J).
/// Thesis (3.20)–(3.29).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerLoop {
    pub gains: AttitudeGains,
    /// Principal moments diag(J), kg m².
    pub inertia: Vector3<f64>,
}

impl AttitudeLaw for EulerLoop {
    type Output = ();

    /// Thesis (3.20)–(3.29) on the filtered extraction (3.16)–(3.19).
    fn step(&self, own: &OwnState, target: &Shaped) -> RotationalStep<()> {
        let (roll, pitch, yaw) = own.attitude.euler_angles();
        let out = euler_attitude_torque(
            &self.gains,
            &self.inertia,
            &Vector3::new(roll, pitch, yaw),
            &own.angular_velocity,
            &target.motion,
        );
        RotationalStep {
            torque: out.torque,
            error: attitude_error(&target.attitude.attitude, &own.attitude),
            output: (),
        }
    }
}

/// The §3.1 tracker of one vehicle: Controller 1's translational law for one vehicle
/// over the Euler-angle loop. Thesis (3.4)–(3.29).
pub type EulerTracker = FormationC1<EulerLoop>;

/// The tracker for vehicle `id` of a validated single-vehicle `scenario` with known model
/// `params`.
pub fn euler_tracker(
    scenario: &Scenario,
    id: u32,
    gains: &C1Gains,
    params: &QuadrotorParams,
) -> EulerTracker {
    FormationC1::new(scenario, id, gains.k1, gains.k2, &gains.attitude, params).single_vehicle(
        EulerLoop {
            gains: AttitudeGains::of(&gains.attitude),
            inertia: Vector3::from(params.inertia_kg_m2),
        },
    )
}

#[cfg(test)]
mod tests;
