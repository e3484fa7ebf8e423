//! Controller 1 (thesis §4.2): virtual-structure formation tracking with full state and
//! pairwise collision avoidance, (4.12)–(4.32).
//!
//! Translational step, per vehicle i with neighbours j inside the sensing radius:
//!   p_e = p − p_d,  Ω = p_e + Σ_j β′_ij p_ij                       (4.12), (4.17)
//!   α_v = −k1 Ω + ṗ_d,  v_e = v − α_v                              (4.18), (4.12)
//!   F = k2 v_e + g e3 − α̇_v + Ω                                     (4.21)
//! with α_ij = ½‖p_ij‖² (DESIGN.md) and α̇_v = −k1 Ω̇ + p̈_d computed exactly from the
//! sensed relative velocities: Ω̇ = ṗ_e + Σ_j (β″_ij (p_ijᵀv_ij) p_ij + β′_ij v_ij).
//! V2 of (4.19) then has V̇2 = −Σ(k1‖Ω‖² + k2‖v_e‖²) while F is admissible.
//! F is bounded to positive, tilted-at-most-θ_max, capped thrust with the avoidance part
//! kept (module `thrust_limits`), extracted to T and Q_d (4.22)–(4.23), and the
//! extracted angles are command-filtered to give ω_d (4.24) and its rate (with
//! `[safety_filter]`, F passes the safety filter first: module `safety_filter`). Rotational
//! step: the attitude loop of module `attitude`, (4.25)–(4.32).
//!
//! Controller 5 on quadrotors is this controller on a leader–follower reference with the
//! two-sided avoidance (modules `role`, `neighbourhood`): (4.180)/(4.188) steer the double
//! integrator v̇ = F₅ with F₅ = −k2 v_e + α̇_v − Ω; for v̇ = g e3 − F the thrust vector that
//! gives v̇ = F₅ is F = g e3 − F₅ = k2 v_e + g e3 − α̇_v + Ω, which is (4.21) term for term.
//! Only the reference, the β and the attitude gains differ.
//!
//! The §3.1 tracker is this controller's translational law for one vehicle (Ω = p_e, no
//! neighbours) over an Euler-angle loop in place of the quaternion one (module
//! `tracker_euler`): the rotational step is a type parameter.

use nalgebra::Vector3;
use swarm_schemas::scenario::{AttitudeLoop, QuadrotorParams};
use swarm_schemas::wire::Telemetry;
use swarm_schemas::{GRAVITY_M_S2, Scenario};

use super::attitude::{AttitudeGains, KnownInertiaLoop};
use super::cascade::{AttitudeLaw, Cascade, Demand};
use super::neighbourhood::Avoidance;
use super::safety_filter::SafetyFilter;
use super::translational_error::TranslationalError;
use crate::controller::{Controller, Step};
use crate::role::FormationReference;
use crate::sensing::Perception;

/// Controller 1 of one vehicle, over the rotational step `L`. Thesis (4.12)–(4.32).
#[derive(Debug, Clone)]
pub struct FormationC1<L = KnownInertiaLoop> {
    id: u32,
    /// k1 of (4.18).
    k1: f64,
    /// k2 of (4.21).
    k2: f64,
    mass: f64,
    reference: FormationReference,
    /// `None` for a single-vehicle tracker: neighbours are ignored.
    avoidance: Option<Avoidance>,
    cascade: Cascade,
    attitude: L,
}

impl FormationC1 {
    /// Controller 1's law with gains k1, k2 over the cascade `attitude`, for vehicle `id`
    /// of a validated `scenario` of quadrotors with model `params` (C1 assumes m and J
    /// known): Controller 1 itself, or Controller 5 on quadrotors.
    pub fn new(
        scenario: &Scenario,
        id: u32,
        k1: f64,
        k2: f64,
        attitude: &AttitudeLoop,
        params: &QuadrotorParams,
    ) -> Self {
        FormationC1 {
            id,
            k1,
            k2,
            mass: params.mass_kg,
            reference: FormationReference::for_vehicle(scenario, id),
            avoidance: Some(Avoidance::for_vehicle(scenario, id)),
            cascade: Cascade::new(id, attitude, scenario.timing.control_period_s)
                .with_safety_filter(SafetyFilter::for_scenario(scenario)),
            attitude: KnownInertiaLoop {
                gains: AttitudeGains::of(attitude),
                inertia: Vector3::from(params.inertia_kg_m2),
            },
        }
    }
}

impl<L> FormationC1<L> {
    /// This law for a single vehicle, which ignores neighbours, with `attitude` as its
    /// rotational step.
    pub fn single_vehicle<M: AttitudeLaw>(self, attitude: M) -> FormationC1<M> {
        FormationC1 {
            id: self.id,
            k1: self.k1,
            k2: self.k2,
            mass: self.mass,
            reference: self.reference,
            avoidance: None,
            cascade: self.cascade,
            attitude,
        }
    }
}

impl<L: AttitudeLaw> Controller for FormationC1<L> {
    /// Thesis (4.12)–(4.21) for F, then the cascade, (4.22)–(4.32).
    fn step(&mut self, perception: &Perception) -> Step {
        let (k1, k2) = (self.k1, self.k2);
        let own = &perception.own;
        let r = self.reference.at(perception);
        let e =
            TranslationalError::new(k1, own, &r, &perception.neighbours, self.avoidance.as_ref());
        let gravity = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        // F = g e3 + F_avoid + F_track; the avoidance part collects every A and Ȧ term:
        // k2·(k1 A) through v_e, k1 Ȧ through −α̇_v, and A through Ω.
        let out = self.cascade.step(
            &self.attitude,
            &Demand {
                perception,
                reference: &r,
                error: &e,
                // (4.21)
                force: e.specific_force(k2),
                base: gravity + e.avoidance_force(k1, k2),
                mass: self.mass,
                unforced: gravity,
                neighbours: &perception.neighbours,
            },
        );
        // v̇ = g e3 − (T/m) R_Qᵀ(Q) e3 with the measured attitude: what the command does
        // now, not what F asks for once the attitude has followed (in a take-off the two
        // differ by metres per second squared, and a follower would copy the difference).
        let acceleration = gravity - (out.thrust / self.mass) * (own.attitude * Vector3::z());
        Step {
            command: out.command,
            telemetry: Telemetry {
                leader_link: self.reference.link(),
                ..out.telemetry
            },
            beacon: self
                .reference
                .beacon(self.id, perception, &r, &acceleration),
        }
    }
}
