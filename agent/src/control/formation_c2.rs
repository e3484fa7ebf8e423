//! Controller 2 (thesis §4.3): virtual-structure formation tracking without linear
//! velocity measurement, under unknown disturbances d_v, d_ω, with pairwise collision
//! avoidance, (4.38)–(4.75).
//!
//! The agent measures p, Q, ω and the neighbours' relative positions p_ij; the sensing
//! layer withholds v and v_ij. Observers, per vehicle i (module `estimation`):
//! - own translation: an extended-state observer on p estimates p̂, v̂ and d̂_v together,
//!   with the known input u = g e3 − (T/m) R_Qᵀ(Q) e3 from the last thrust command and
//!   the measured attitude at both ends of the period. It replaces the velocity observer
//!   (4.45), which feeds in the unknown d_v (DESIGN.md); the ESO's third state is that
//!   d_v, so (4.52) is not needed for the translational part;
//! - rotation: the disturbance observer (4.52) for d_ω, ω being measured;
//! - each neighbour slot: an ESO on the sensed p_ij with no known input (the relative
//!   acceleration is its extended state), giving v̂_ij for α̇_v. The thesis exchanges
//!   state estimates between vehicles; estimating v_ij locally needs no link and sees
//!   exactly the neighbours the sensing radius admits. A slot restarts (v̂_ij = 0) when its
//!   neighbour was not perceived at the previous step.
//!
//! Every observer is discretised at the control period (module docs); a step that comes
//! several periods after the previous one (a realtime agent that skipped frames) is
//! predicted over the periods elapsed.
//!
//! Translational step, with neighbours j inside the sensing radius:
//!   p_e = p − p_d,  Ω = p_e + Σ_j β′_ij p_ij                       (4.54), (4.59)
//!   α_v = −k1 Ω + ṗ_d,  v_e = v̂ − α_v                              (4.60), (4.54)
//!   F = k2 v_e + g e3 − α̇_v + Ω + d̂_v                               (4.63)
//! with α_ij = ½‖p_ij‖² (DESIGN.md) and α̇_v = −k1 Ω̇ + p̈_d,
//! Ω̇ = v̂ − ṗ_d + Σ_j (β″_ij (p_ijᵀv̂_ij) p_ij + β′_ij v̂_ij) on the estimates: the
//! full-state errors of module `translational_error`, fed v̂ and v̂_ij for v and v_ij.
//! Two readings of the printed equations: (4.54) writes p̂ where p is measured here, so
//! p_e uses the measurement (the ESO's p̂ differs from it by (1 − l1) times one
//! innovation); and β′_ij multiplies the sensed p_ij, not p̂_i − p̂_j of (4.41).
//!
//! Lyapunov argument, V2 = ½Σ(‖p_e‖² + Σ_j β_ij + ‖v_e‖²) of (4.56), (4.61). Write
//! v = v̂ + ṽ, v_ij = v̂_ij + ṽ_ij, and the ESO's model v̂̇ = g e3 − F + d̂_v + ε, where ε
//! is its correction (l2/T times the innovation; the thesis's d̃_v + k2ṽ + k1p̃ of
//! (4.53)). The offsets L_i are constant, so ṗ_di = ṗ_dj and, as in (4.58),
//!   V̇1 = Σ Ωᵀ(v − ṗ_d) = Σ(−k1‖Ω‖² + Ωᵀv_e + Ωᵀṽ).
//! α̇_v is computed from the estimates; the true one differs by k1 δΩ̇ with
//! δΩ̇ = ṽ + Σ_j(β″_ij (p_ijᵀṽ_ij) p_ij + β′_ij ṽ_ij). With (4.63),
//! v̇_e = −k2 v_e − Ω + ε + k1 δΩ̇, so
//!   V̇2 = Σ(−k1‖Ω‖² − k2‖v_e‖² + Ωᵀṽ + v_eᵀ(ε + k1 δΩ̇)).
//! The printed law is thus consistent with its Lyapunov function. The remaining terms
//! are linear in the observer errors, whose dynamics do not depend on the control (each
//! ESO's error map is (I − l Cᵀ)Φ, with only the truth's d_v, v̇_ij variation driving
//! it), so the closed loop is input-to-state stable with respect to them and V2
//! decreases once they are small.
//! The avoidance term's share of F, k2·(k1 A) + k1 Ȧ + A with A = Σβ′p_ij, and the
//! disturbance compensation d̂_v are the "base" the thrust limits keep whole (module
//! `thrust_limits`): what holding station against the disturbance and the neighbours
//! takes.
//!
//! F is extracted to T and Q_d (4.64)–(4.65), the extracted angles are command-filtered
//! to give ω_d (4.66) and its rate, and the rotational step is the attitude loop of module
//! `attitude` with the d̂_ω compensation of (4.74)
//! ([`RejectingLoop`](super::attitude::RejectingLoop)).
//!
//! C2 assumes m and J known (§4.3); it takes them from the scenario's nominal model.

use nalgebra::{UnitQuaternion, Vector3};
use swarm_schemas::GRAVITY_M_S2;
use swarm_schemas::scenario::{C2Gains, QuadrotorParams};
use swarm_schemas::wire::Telemetry;

use super::attitude::{AttitudeGains, KnownInertiaLoop};
use super::cascade::{Cascade, Demand};
use super::neighbourhood::Avoidance;
use super::safety_filter::SafetyFilter;
use super::translational_error::TranslationalError;
use crate::controller::{Controller, Step};
use crate::estimation::disturbance_observer::DisturbanceObserver;
use crate::estimation::extended_state_observer::ExtendedStateObserver;
use crate::reference::ReferenceTrajectory;
use crate::sensing::{Neighbour, OwnState, Perception};

/// The observer of one neighbour's relative motion, and the tick it was last fed.
#[derive(Debug, Clone, Copy)]
struct NeighbourSlot {
    observer: ExtendedStateObserver,
    last_tick: Option<u64>,
}

/// The command applied over the period now ending, as the observers need it.
#[derive(Debug, Clone, Copy)]
struct Applied {
    thrust: f64,
    /// R_Qᵀ(Q) e3 at the start of the period.
    thrust_axis: Vector3<f64>,
    torque: Vector3<f64>,
}

/// Controller 2 of one vehicle. Thesis (4.38)–(4.75), with the observers of the module
/// doc.
#[derive(Debug, Clone)]
pub struct FormationC2 {
    gains: C2Gains,
    mass: f64,
    reference: ReferenceTrajectory,
    avoidance: Avoidance,
    cascade: Cascade,
    attitude: KnownInertiaLoop,
    period: f64,
    translation: ExtendedStateObserver,
    rotation: DisturbanceObserver,
    /// One slot per vehicle of the fleet, indexed by id (its own stays unused).
    neighbours: Vec<NeighbourSlot>,
    /// The perceived neighbours with v̂_ij filled in; room for the whole fleet.
    estimated: Vec<Neighbour>,
    applied: Applied,
    /// Tick of the previous step. In lockstep every step is one control period after the
    /// last; a realtime agent may skip frames, and the observers then predict over the
    /// periods actually elapsed.
    last_step: Option<u64>,
}

impl FormationC2 {
    /// This controller with `safety` (module `safety_filter`) on its force after the
    /// thrust limits.
    pub fn with_safety_filter(self, safety: Option<SafetyFilter>) -> Self {
        FormationC2 {
            cascade: self.cascade.with_safety_filter(safety),
            ..self
        }
    }

    /// Controller 2 for vehicle `id` of a fleet of `fleet` vehicles with known model
    /// `params` (C2 assumes m and J known), stepping every `period` seconds.
    pub fn new(
        id: u32,
        fleet: usize,
        gains: C2Gains,
        params: &QuadrotorParams,
        reference: ReferenceTrajectory,
        avoidance: Avoidance,
        period: f64,
    ) -> Self {
        let inertia = Vector3::from(params.inertia_kg_m2);
        let o = &gains.observer;
        let slot = NeighbourSlot {
            observer: ExtendedStateObserver::new(o.neighbour_bandwidth_rad_s, period),
            last_tick: None,
        };
        FormationC2 {
            gains,
            mass: params.mass_kg,
            reference,
            avoidance,
            cascade: Cascade::new(id, &gains.attitude, period),
            attitude: KnownInertiaLoop {
                gains: AttitudeGains::of(&gains.attitude),
                inertia,
            },
            period,
            translation: ExtendedStateObserver::new(o.velocity_bandwidth_rad_s, period),
            rotation: DisturbanceObserver::new(o.angular_disturbance_gain_1_s, inertia, period),
            neighbours: vec![slot; fleet],
            estimated: Vec::with_capacity(fleet),
            applied: Applied {
                thrust: 0.0,
                thrust_axis: Vector3::z(),
                torque: Vector3::zeros(),
            },
            last_step: None,
        }
    }

    /// u = g e3 − (T/m) a for thrust T along the earth-frame axis a, the known input of
    /// the translational ESO. Thesis (4.44).
    fn input(&self, thrust: f64, axis: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, GRAVITY_M_S2) - axis * (thrust / self.mass)
    }

    /// v̂_ij of the neighbour with id `id` at `tick`, `elapsed` s after the previous step,
    /// from its sensed p_ij. A slot continues only if its neighbour was seen at the
    /// previous step; otherwise it restarts at the measurement with v̂_ij = 0.
    fn relative_velocity(
        &mut self,
        id: u32,
        tick: u64,
        elapsed: f64,
        relative: &Vector3<f64>,
    ) -> Vector3<f64> {
        let bandwidth = self.gains.observer.neighbour_bandwidth_rad_s;
        let previous_step = self.last_step;
        let Some(slot) = self.neighbours.get_mut(id as usize) else {
            return Vector3::zeros();
        };
        if previous_step.is_none() || slot.last_tick != previous_step {
            slot.observer = ExtendedStateObserver::new(bandwidth, self.period);
        }
        slot.last_tick = Some(tick);
        let none = Vector3::zeros();
        slot.observer
            .update_after(elapsed, relative, &none, &none)
            .velocity
    }
}

/// R_Qᵀ(Q) e3: the thrust axis in the earth frame.
fn thrust_axis(attitude: &UnitQuaternion<f64>) -> Vector3<f64> {
    attitude * Vector3::z()
}

impl Controller for FormationC2 {
    /// Thesis (4.54)–(4.74): the observers, F of (4.63), then the cascade with d̂_ω
    /// cancelled.
    fn step(&mut self, perception: &Perception) -> Step {
        let gains = self.gains;
        let (k1, k2) = (gains.k1, gains.k2);
        let own = &perception.own;
        let r = self.reference.at(perception.time_s);

        // Observers: p̂, v̂, d̂_v from the ESO on p (replacing (4.45)); d̂_ω from (4.52).
        let axis = thrust_axis(&own.attitude);
        let applied = self.applied;
        let input_start = self.input(applied.thrust, &applied.thrust_axis);
        let input_end = self.input(applied.thrust, &axis);
        // Whole control periods since the previous step: exactly one in lockstep.
        let elapsed = match self.last_step {
            Some(tick) if perception.tick > tick => (perception.tick - tick) as f64 * self.period,
            _ => self.period,
        };
        let estimate =
            self.translation
                .update_after(elapsed, &own.position, &input_start, &input_end);
        let angular_disturbance =
            self.rotation
                .update_after(elapsed, &own.angular_velocity, &applied.torque);
        let velocity = estimate.velocity;
        let velocity_disturbance = estimate.disturbance;

        // The errors of (4.54)–(4.60) on the estimates: v̂ for v, v̂_ij for v_ij.
        let mut estimated = std::mem::take(&mut self.estimated);
        estimated.clear();
        for n in &perception.neighbours {
            estimated.push(Neighbour {
                relative_velocity: Some(self.relative_velocity(
                    n.id,
                    perception.tick,
                    elapsed,
                    &n.relative_position,
                )),
                ..*n
            });
        }
        let own_estimated = OwnState {
            velocity: Some(velocity),
            ..*own
        };
        let e = TranslationalError::new(k1, &own_estimated, &r, &estimated, Some(&self.avoidance));
        self.estimated = estimated;
        // (4.63): F = g e3 + d̂_v + F_avoid + F_track; the base kept whole by the limits
        // holds station against the disturbance and collects every A and Ȧ term, as in C1.
        let demand = Demand {
            neighbours: &self.estimated,
            ..Demand::compensated(perception, &r, &e, k1, k2, velocity_disturbance, self.mass)
        };
        let out = self
            .cascade
            .step(&self.attitude.rejecting(angular_disturbance), &demand);

        self.last_step = Some(perception.tick);
        self.applied = Applied {
            thrust: out.thrust,
            thrust_axis: axis,
            torque: out.torque,
        };
        Step {
            command: out.command,
            telemetry: Telemetry {
                velocity_estimate: velocity.into(),
                velocity_disturbance_estimate: velocity_disturbance.into(),
                angular_disturbance_estimate: angular_disturbance.into(),
                ..out.telemetry
            },
            beacon: None,
        }
    }
}

#[cfg(test)]
mod tests;
