//! Controller 5 (thesis §4.6): leader–follower formation of second-order (point-mass)
//! vehicles with two-sided avoidance of neighbours and avoidance of obstacles,
//! (4.164)–(4.189).
//!
//! Every vehicle, leader or follower, runs the same law on its own reference p_d:
//! leaders p_Ldi = p_d + L_LdLi(t) (Control Objective 4.5), followers
//! p_FLdij = p_Li + L_FLdij(t) from the leader's beacon (modules `role`,
//! `reference_follower`):
//!   p_e = p − p_d                                                  (4.171)
//!   Ω = p_e + Σ_j β′_j p_ij + Σ_o β′_o p_io                        (4.176), (4.184)
//!   α_v = −k1 Ω + ṗ_d,  v_e = v − α_v                              (4.177), (4.185)
//!   F = −k2 v_e + α̇_v − Ω                                          (4.180), (4.188)
//! with α = ½‖·‖² (DESIGN.md), j over the vehicles inside the sensing radius and o over
//! the obstacles whose surface is inside it (module `neighbourhood`, which also says
//! which pairs pull and why).
//!
//! Derivation (the Lyapunov function of (4.173), (4.178)). With
//! V1 = Σ_i [½‖p_ei‖² + ½Σ_j β_ij + Σ_o β_io] (each pair shared by its two vehicles) and
//! ∂α_ij/∂p_i = p_ij, ∂α_io/∂p_i = p_io (q_o is the nearest point of a convex body):
//!   V̇1 = Σ_i Ω_iᵀ v_i − p_eiᵀ ṗ_di = Σ_i Ω_iᵀ(v_ei − k1 Ω_i) + A_iᵀ ṗ_di,
//! where A_i = Ω_i − p_ei. The last term is what the thesis drops by writing
//! ṗ_ijmn = v_eij − v_emn (4.174): it vanishes when the references of i and j move alike
//! and wherever the avoidance is idle (A = 0), which is where the tolerance of a scenario
//! is met. With V2 = V1 + ½Σ‖v_ei‖², V̇2 = Σ_i [−k1‖Ω_i‖² + v_eiᵀ(F_i − α̇_vi + Ω_i)] +
//! A_iᵀṗ_di, and F of (4.180)/(4.188) leaves V̇2 = −Σ(k1‖Ω‖² + k2‖v_e‖²) + Σ A_iᵀṗ_di:
//! the thesis's F is consistent with its V2 and is used as printed.
//!
//! The sign that is not: (4.169) subtracts the pull h(α, α^R − δ, α^R)/α, (4.120) adds
//! it, and neither attracts across the whole pull zone. The pairwise β is
//! `TwoSidedAvoidance`, which fixes that (its doc has the derivation).
//!
//! With `avoidance.two_sided.obstacle_circulation` > 0, Ω also holds a term tangential to
//! each obstacle, which removes the equilibria where a reference behind a cylinder holds
//! the vehicle off in front of it; it does no work on the obstacle's potential and
//! vanishes outside its push zone (module `circulation` derives what it does to V̇2).
//! With `obstacle_yield_m`, each obstacle's push fades out near the vehicle's reference
//! when that reference lies inside the push zone, so the reference is an equilibrium
//! (module `obstacle_yield`, with what it does to V̇2).
//!
//! With `[safety_filter]` the point mass's F is bounded, ‖F‖ ≤ `max_acceleration_m_s2`,
//! with the avoidance part −((1 + k1k2)A + k1Ȧ) kept whole and the tracking part scaled
//! (module `thrust_limits`; −Ω, α̇_v and −k2 v_e carry A, −k1Ȧ and k1k2 A), and then
//! passes the safety filter (module `safety_filter`). Obstacles are not in the filter.
//!
//! On quadrotors the same law is the outer loop of Controller 1's extraction and attitude
//! control (module `formation_c1` shows that its F is this one's thrust vector).

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::C5Gains;
use swarm_schemas::wire::{Command, Telemetry};

use super::neighbourhood::Avoidance;
use super::safety_filter::{Bound, SafetyFilter};
use super::thrust_limits::limit_norm;
use super::translational_error::TranslationalError;
use crate::controller::{Controller, Step};
use crate::role::FormationReference;
use crate::sensing::Perception;

/// Controller 5 of one point-mass vehicle. Thesis (4.164)–(4.189).
#[derive(Debug, Clone)]
pub struct FormationC5 {
    id: u32,
    gains: C5Gains,
    mass: f64,
    reference: FormationReference,
    avoidance: Avoidance,
    /// With `[safety_filter]`: the filter and the bound on ‖F‖, m/s².
    safety: Option<(SafetyFilter, f64)>,
}

impl FormationC5 {
    /// Controller 5 for vehicle `id` of a validated c5 `scenario` on point-mass vehicles.
    pub fn new(scenario: &Scenario, id: u32, gains: C5Gains, mass: f64) -> Self {
        FormationC5 {
            id,
            gains,
            mass,
            reference: FormationReference::for_vehicle(scenario, id),
            avoidance: Avoidance::for_vehicle(scenario, id),
            safety: SafetyFilter::for_scenario(scenario).map(|filter| {
                let max = scenario
                    .safety_filter
                    .and_then(|f| f.max_acceleration_m_s2)
                    .expect("validation: a point-mass filter has max_acceleration_m_s2");
                (filter, max)
            }),
        }
    }
}

impl Controller for FormationC5 {
    /// Thesis (4.171)–(4.188).
    fn step(&mut self, perception: &Perception) -> Step {
        let (k1, k2) = (self.gains.k1, self.gains.k2);
        let r = self.reference.at(perception);
        let e = TranslationalError::new(
            k1,
            &perception.own,
            &r,
            &perception.neighbours,
            Some(&self.avoidance),
        );
        // (4.180), (4.188)
        let demanded: Vector3<f64> = -k2 * e.velocity + e.virtual_velocity_rate - e.omega;
        let force = match &mut self.safety {
            None => demanded,
            Some((filter, max)) => {
                let base = -e.avoidance_force(k1, k2);
                let limited = limit_norm(*max, &base, &(demanded - base));
                filter
                    .filter(
                        &limited,
                        &Bound::Ball(*max),
                        &perception.own,
                        &perception.neighbours,
                    )
                    .unwrap_or(limited)
            }
        };
        let telemetry = Telemetry {
            tick: perception.tick,
            position_error: e.position.into(),
            velocity_error: e.velocity.into(),
            demanded_force: demanded.into(),
            force: force.into(),
            avoidance: e.avoidance.into(),
            velocity_estimate: perception
                .own
                .velocity
                .expect("c5 runs with velocity sensing")
                .into(),
            neighbours: perception.neighbours.len() as u32,
            id: self.id,
            leader_link: self.reference.link(),
            ..Telemetry::default()
        };
        Step {
            // The thesis's F is an acceleration (4.164); the wire carries newtons.
            command: Command::force(self.id, perception.tick, (self.mass * force).into()),
            telemetry,
            beacon: self.reference.beacon(self.id, perception, &r, &force),
        }
    }
}
