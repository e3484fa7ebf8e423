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
mod tests {
    use super::*;
    use crate::control::avoidance::PairwiseAvoidance;
    use nalgebra::UnitQuaternion;

    fn own(position: Vector3<f64>, velocity: Vector3<f64>) -> OwnState {
        OwnState {
            position,
            velocity: Some(velocity),
            attitude: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
            age_s: 0.0,
        }
    }

    /// Ω and α_v along a straight-line approach of two vehicles: α̇_v matches the central
    /// difference of α_v.
    #[test]
    fn virtual_velocity_rate_is_the_derivative_of_alpha_v() {
        let avoidance = Avoidance::Pairwise(PairwiseAvoidance::from_radii(0.6, 2.2));
        let reference = ReferencePoint {
            position: Vector3::new(1.0, 0.0, -2.0),
            velocity: Vector3::new(0.2, 0.0, 0.0),
            acceleration: Vector3::zeros(),
            heading: 0.0,
            heading_rate: 0.0,
            heading_acceleration: 0.0,
        };
        let (v_self, v_other) = (Vector3::new(0.5, 0.1, 0.0), Vector3::new(-0.4, 0.0, 0.1));
        let state = |t: f64| {
            let p_self = Vector3::new(0.0, 0.0, -2.0) + v_self * t;
            let p_other = Vector3::new(1.5, 0.3, -2.0) + v_other * t;
            let reference = ReferencePoint {
                position: reference.position + reference.velocity * t,
                ..reference
            };
            let neighbour = Neighbour {
                id: 1,
                relative_position: p_self - p_other,
                relative_velocity: Some(v_self - v_other),
                age_s: 0.0,
            };
            TranslationalError::new(
                1.5,
                &own(p_self, v_self),
                &reference,
                &[neighbour],
                Some(&avoidance),
            )
        };
        // α_v = v − v_e.
        let alpha_v = |e: &TranslationalError| v_self - e.velocity;
        let h = 1e-6;
        for i in 0..10 {
            let t = 0.1 * i as f64;
            let numeric = (alpha_v(&state(t + h)) - alpha_v(&state(t - h))) / (2.0 * h);
            let e = state(t);
            assert!(
                e.avoidance.norm() > 0.0,
                "inside the avoidance radius at t = {t}"
            );
            assert!((numeric - e.virtual_velocity_rate).norm() < 1e-6, "t = {t}");
        }
    }
}
