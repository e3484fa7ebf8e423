//! The translational backstepping errors the formation controllers start from:
//! p_e, Ω, α_v, v_e and α̇_v of thesis (4.12)–(4.18) and (4.87)–(4.93) (for one vehicle
//! without neighbours, Ω = p_e and these are (3.4)–(3.8)).
//!
//!   p_e = p − p_d,  Ω = p_e + Σ_j β′_ij p_ij,  α_v = −k1 Ω + ṗ_d,  v_e = v − α_v,
//!
//! with α_ij = ½‖p_ij‖² (DESIGN.md) over the neighbours inside the sensing radius (and, for
//! the leader–follower laws, the obstacles: module `neighbourhood`), and α̇_v = −k1 Ω̇ + p̈_d
//! computed exactly from the measured own and sensed relative velocities:
//! Ω̇ = ṗ_e + Ȧ with Ȧ = Σ_j (β″_ij (p_ijᵀv_ij) p_ij + β′_ij v_ij) (+ obstacle terms). No
//! acceleration is needed, so no signal is differentiated numerically.

use nalgebra::Vector3;
use swarm_schemas::GRAVITY_M_S2;

use super::neighbourhood::Avoidance;
use crate::reference::ReferencePoint;
use crate::sensing::{Neighbour, OwnState};

/// The laws built on these errors assume full state: `Agent::new` gives them a sensing
/// layer that measures linear velocity.
const MEASURED_VELOCITY: &str =
    "full-state laws run with velocity sensing (ControllerSpec::measures_linear_velocity)";

/// The errors of one vehicle at one instant. Thesis (4.12)–(4.18), (4.87)–(4.93),
/// (3.4)–(3.8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TranslationalError {
    /// p_e = p − p_d.
    pub position: Vector3<f64>,
    /// Ω = p_e + A, thesis (4.17)/(4.92).
    pub omega: Vector3<f64>,
    /// v_e = v − α_v.
    pub velocity: Vector3<f64>,
    /// α̇_v = −k1 Ω̇ + p̈_d.
    pub virtual_velocity_rate: Vector3<f64>,
    /// A = Σ_j β′_ij p_ij, the avoidance part of Ω.
    pub avoidance: Vector3<f64>,
    /// Ȧ, its exact rate.
    pub avoidance_rate: Vector3<f64>,
    /// ½ Σ_j β_ij (+ Σ_o β_io): this vehicle's share of the avoidance potential in V1 of
    /// (4.19)/(4.89)/(4.124).
    pub potential: f64,
}

impl TranslationalError {
    /// The errors for gain k1 from the own state, the reference and the perceived
    /// neighbours; without `avoidance` (a single-vehicle tracker) the neighbours are
    /// ignored and Ω = p_e. Thesis (4.12)–(4.18), (4.87)–(4.93).
    pub fn new(
        k1: f64,
        own: &OwnState,
        reference: &ReferencePoint,
        neighbours: &[Neighbour],
        avoidance: Option<&Avoidance>,
    ) -> Self {
        let velocity = own.velocity.expect(MEASURED_VELOCITY);
        let field = avoidance.map(|a| a.field(&own.position, &velocity, reference, neighbours));
        let (push, push_rate, potential) = field
            .map_or((Vector3::zeros(), Vector3::zeros(), 0.0), |f| {
                (f.push, f.rate, f.potential)
            });
        let position = own.position - reference.position;
        let omega = position + push;
        let omega_rate = velocity - reference.velocity + push_rate;
        let virtual_velocity = -k1 * omega + reference.velocity;
        TranslationalError {
            position,
            omega,
            velocity: velocity - virtual_velocity,
            virtual_velocity_rate: -k1 * omega_rate + reference.acceleration,
            avoidance: push,
            avoidance_rate: push_rate,
            potential,
        }
    }

    /// F = k2 v_e + g e3 − α̇_v + Ω, the specific force the quadrotor laws ask for before
    /// any disturbance compensation. Thesis (4.21), (3.13); (4.63) and (4.96) add d̂_v.
    pub fn specific_force(&self, k2: f64) -> Vector3<f64> {
        let gravity = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        k2 * self.velocity + gravity - self.virtual_velocity_rate + self.omega
    }

    /// The part of F = k2 v_e + g e3 − α̇_v + Ω that the avoidance terms contribute:
    /// k2·(k1 A) through v_e, k1 Ȧ through −α̇_v and A through Ω. Thesis (4.21), (4.96).
    /// The thrust limits keep it whole (module `thrust_limits`).
    pub fn avoidance_force(&self, k1: f64, k2: f64) -> Vector3<f64> {
        (1.0 + k1 * k2) * self.avoidance + k1 * self.avoidance_rate
    }
}

#[cfg(test)]
mod tests;
