//! The single-vehicle adaptive quaternion tracker of thesis §3.2, (3.36)–(3.44): unknown
//! mass J1, inertia J2 and disturbances d_v, d_ω of (3.34), adaptive backstepping.
//!
//! It is Controller 3's law (module `formation_c3`) for one vehicle without neighbours
//! (Ω = p_e), in the parametrisation §3.2 prints: the controller estimates J1 = m and
//! J2 = diag(J) themselves and multiplies by them,
//!   F = Ĵ1 (k2 v_e + p_e − α̇_v + g e3 + d̂_v),                                   (3.38)
//!   τ_k = Ĵ2k (−k4 ω_ek − (Gᵀq_e)_k + α̇_ωk − ĉ_k g_k − d̂_ωk),                    (3.44)
//! where §4.4 estimates 1/m, 1/J and divides (Lemma 2.3 as printed). The Lyapunov
//! function is the one of `formation_c3` with the gain terms weighted by the unknown
//! constant 1/b (b = m or J_k): (m − m̂)²/(2γv1 m) and (J_k − Ĵ_k)²/(2γω1 J_k). For
//! v̇_e = g e3 − u/m + d_v − α̇_v and u = m̂ F̂ (F̂ the bracket of (3.38)):
//!   u/m = F̂ − ((m − m̂)/m) F̂,
//! so V̇ ⊃ ((m − m̂)/m)(v_eᵀF̂ − m̂̇/γv1) and the update m̂̇ = proj(γv1 v_eᵀ F̂) (with the
//! applied u/m̂ in place of F̂) cancels it; per rotational axis likewise
//! Ĵ̇_k = proj(−γω1 ω_ek τ_k/Ĵ_k), and d̂_v, ĉ, d̂_ω as in Controller 3 (module
//! `adaptive_backstepping`, `Parametrization::Direct`).
//!
//! Departures from the printed equations (DESIGN.md):
//! - (3.38) J̇1 = (Ĵ1ᵀ)⁻¹ proj(γv1 v_eᵀĴ1F) is, for a scalar mass, γv1 m̂ v_eᵀF̂: the right
//!   sign but an extra state-dependent factor m̂ that V does not produce; dropped.
//! - (3.44) adapts Ĵ2 from q_eᵀĴ2τ, but the cross term of V is in ω_e, not q_e; and
//!   S(ω)ω = 0 stands where the gyroscopic term J2⁻¹S(ω)J2ω belongs, which this law
//!   estimates through ĉ instead of computing it from the unknown J2.
//! - (3.39) T = ‖F‖ is T = m̂‖F̂‖ here because F̂ is a specific force (m/s²): the same
//!   thing with the thrust limits acting on the acceleration.
//! - Projection keeps m̂ and Ĵ_k above a lower bound; no division by an estimate.
//! - The thrust limits of the chapter 4 controllers apply (DESIGN.md); the thesis has
//!   none.

use swarm_schemas::scenario::{Ch3QuaternionGains, QuadrotorParams};

use nalgebra::{Vector1, Vector2, Vector3};

use super::adaptive_backstepping::{AdaptationRates, Parametrization};
use super::formation_c3::{AdaptiveSetup, FormationC3};
use crate::controller::{Controller, Step};
use crate::reference::ReferenceTrajectory;
use crate::role::FormationReference;
use crate::sensing::Perception;

/// The §3.2 tracker of one vehicle. Thesis (3.36)–(3.44).
#[derive(Debug, Clone)]
pub struct QuaternionTracker(FormationC3);

impl QuaternionTracker {
    /// The tracker for vehicle `id`, stepping every `period` seconds; `params` gives only
    /// the nominal model the estimates start from.
    pub fn new(
        id: u32,
        gains: &Ch3QuaternionGains,
        params: &QuadrotorParams,
        reference: ReferenceTrajectory,
        period: f64,
    ) -> Self {
        QuaternionTracker(FormationC3::with_setup(
            id,
            setup(gains, params),
            FormationReference::Structure(reference),
            None,
            period,
        ))
    }

    /// The adaptive law underneath, for its last step and estimates.
    pub fn law(&self) -> &FormationC3 {
        &self.0
    }
}

/// The direct parametrisation of §3.2.
fn setup(gains: &Ch3QuaternionGains, params: &QuadrotorParams) -> AdaptiveSetup {
    let a = &gains.adaptation;
    AdaptiveSetup {
        k1: gains.k1,
        k2: gains.k2,
        attitude: gains.attitude,
        parametrization: Parametrization::Direct,
        nominal_mass: params.mass_kg,
        nominal_inertia: Vector3::from(params.inertia_kg_m2),
        mass_bounds: [a.min_mass_kg, f64::INFINITY],
        translation_rates: AdaptationRates {
            gain: a.mass_rate,
            weights: Vector1::new(a.velocity_disturbance_rate),
        },
        inertia_bounds: [
            Vector3::from(a.min_inertia_kg_m2),
            Vector3::repeat(f64::INFINITY),
        ],
        velocity_disturbance_bound: f64::INFINITY,
        angular_disturbance_bound: f64::INFINITY,
        attitude_rates: AdaptationRates {
            gain: a.inertia_rate,
            weights: Vector2::new(a.gyroscopic_rate, a.angular_disturbance_rate),
        },
        takeoff: None,
    }
}

impl Controller for QuaternionTracker {
    /// Controller 3's step in the parametrisation of Thesis (3.38), (3.44).
    fn step(&mut self, perception: &Perception) -> Step {
        self.0.step(perception)
    }
}
