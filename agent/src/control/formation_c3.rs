//! Controller 3 (thesis §4.4): virtual-structure formation tracking with pairwise
//! collision avoidance when the mass, the inertia and the disturbances d_v, d_ω of (4.81)
//! are unknown; adaptive backstepping (Lemma 2.3) with the projection (2.19),
//! (4.87)–(4.110).
//!
//! Controller 4 (thesis §4.5) is this controller on a leader–follower reference with the
//! two-sided β (modules `role`, `neighbourhood`): (4.122)–(4.157) repeat (4.87)–(4.110)
//! for leaders and followers alike, Ω of (4.127)/(4.136), F̂ of (4.131)/(4.140) and the
//! update laws (4.132)/(4.141), (4.156), which copy the signs of (4.97) and (4.109) and
//! are corrected in the same way (below). The derivation holds unchanged with p_d the
//! leader's or the follower's reference, except for the term A_iᵀṗ_di that the thesis
//! drops by writing ṗ_ijmn = v_eij − v_emn (module `formation_c5`): it vanishes wherever
//! the avoidance is idle.
//!
//! The controller never reads the true m or J: the scenario's nominal `fleet.model`
//! values are only the estimates' starting points, and the projection bounds ς come from
//! the largest mass and moments the scenario allows (`C3Adaptation`).
//!
//! Translational step, per vehicle i (errors as in module `translational_error`):
//!   p_e = p − p_d,  Ω = p_e + Σ_j β′_ij p_ij,  α_v = −k1 Ω + ṗ_d,  v_e = v − α_v
//!                                                                  (4.87), (4.92), (4.93)
//!   F̂ = k2 v_e + g e3 − α̇_v + Ω + d̂_v,   T = ‖F‖/θ̂1,               (4.96), (4.98)
//! where F is F̂ after the thrust limits (the avoidance and g e3 + d̂_v parts kept whole,
//! module `thrust_limits`), θ̂1 ≈ θ1 = 1/m and d̂_v ≈ d_v. F is extracted to T and Q_d
//! (4.98)–(4.99), whose angles are command-filtered for ω_d (4.100) and its rate.
//! Rotational step: module `adaptive_attitude`, per axis θ̂1k ≈ 1/J_k and
//! θ̂2k ≈ [c_k, d_ωk].
//!
//! Lyapunov function: (4.89), (4.94), (4.103), (4.106) (with the ½ that (4.106) drops)
//! plus the estimates' errors θ̃ = θ − θ̂,
//!
//!   V = Σ_i [ ½‖p_ei‖² + ½Σ_j β_ij + ½‖v_ei‖² + θ̃1i²/(2γ1v) + ‖d̃_vi‖²/(2γ2v)
//!             + ½‖q_ei‖² + ½‖ω_ei‖² + Σ_k (θ̃1ik²/(2γ1ω) + c̃_ik²/(2γ_c) + d̃_ωik²/(2γ2ω)) ].
//!
//! For constant parameters, with u_i = T_i R_Qᵀ(Q_i) e3 the thrust vector applied (N,
//! measured attitude), the translational error dynamics are
//!   ṗ_ei = v_ei + α_vi − ṗ_di = v_ei − k1 Ω_i,
//!   v̇_ei = g e3 − θ1i u_i + d_vi − α̇_vi = −k2 v_ei − Ω_i − θ̃1i u_i + d̃_vi + (F̂_i − θ̂1i u_i),
//! so V̇1 = Σ_i (−k1‖Ω_i‖² + Ω_iᵀv_ei) by (4.91) and
//!   V̇2 = Σ_i [ −k1‖Ω_i‖² − k2‖v_ei‖² + θ̃1i(−v_eiᵀu_i − θ̂̇1i/γ1v)
//!              + d̃_viᵀ(v_ei − d̂̇_vi/γ2v) + ρ_i ],   ρ_i = v_eiᵀ(F̂_i − θ̂1i u_i).
//! The updates
//!   θ̂̇1i = proj(−γ1v v_eiᵀ u_i),   d̂̇_vi = γ2v v_ei               (4.97), corrected
//! cancel both brackets (Lemma 2.3 for ẋ2 = θ1 ū + θ2 with ū = −u; module
//! `adaptive_backstepping`). With the rotational part (module `adaptive_attitude`):
//!
//!   V̇ = Σ_i [ −k1‖Ω_i‖² − k2‖v_ei‖² − k3‖G_iᵀq_ei‖² − k4‖ω_ei‖² + ρ_i ].
//!
//! ρ_i is the term the thesis's "ideal case" drops: in it Q_i = Q_di and F inside the
//! limits, so θ̂1 u = F = F̂ and ρ = 0. In closed loop ρ is the coupling of the attitude
//! error (and of an active thrust limit) into the translation; it vanishes as the
//! attitude converges, and [`C3Step::coupling`] reports it.
//!
//! Thrust limits (DESIGN.md; not in the thesis): while they cut F̂ to F, v_e grows for a
//! reason no parameter explains, and the updates above would wind up (d̂_v reached
//! 14 m/s² in the c3-sine take-off). As in command-filtered backstepping (Farrell et al.,
//! 2009, the source of module `command_filter`), the part of v_e the limits cause is
//! filtered out, ξ̇ = −k2 ξ + (F̂ − F), ξ(0) = 0, and the updates use z = v_e − ξ in place
//! of v_e. Then ż = −k2 z − Ω − θ̃1 u + d̃_v + (F − θ̂1 u), and with ½‖z‖² in place of
//! ½‖v_e‖² the same cancellation holds, leaving Ωᵀξ beside ρ; ξ decays at rate k2 once the
//! limits release. Without active limits ξ ≡ 0 and everything above is unchanged.
//!
//! Departures from the printed (4.97) and (4.109) (DESIGN.md):
//! - (4.97) adapts with proj(+γ1v v_eᵀF): the sign of Lemma 2.3 copied although in (4.88)
//!   the input enters as −J1 F, so the update adds to the cross term −θ̃1 v_eᵀu instead of
//!   cancelling it. The sign above is the one V gives.
//! - (4.109) adapts Ĵ⁻¹ from ω_eᵀF (the translational force) and (4.108) computes the
//!   gyroscopic torque from the true J; see module `adaptive_attitude` for the per-axis
//!   law that uses τ and estimates the gyroscopic coefficients instead.
//! - The updates use the applied thrust vector u = T R_Qᵀ(Q)e3 with the measured
//!   attitude, not the designed T R_Qᵀ(Q_d)e3: the parameter terms then cancel whatever
//!   the attitude error, and only the known ρ remains.
//! - (4.88) writes ḋ_v where d_v belongs, and (4.96) divides by Ĵ1 as Lemma 2.3 does,
//!   which is what this module implements (θ̂1 ≥ ς_m keeps the division safe).
//!
//! With time-varying m, J, d (the scenarios of §4.4.3) Lemma 2.3's argument no longer
//! applies; the estimates then track the slowly varying truth with a lag, and the thesis
//! claims only that they stay bounded.

use nalgebra::{SMatrix, Vector1, Vector2, Vector3};
use swarm_schemas::GRAVITY_M_S2;
use swarm_schemas::scenario::{AttitudeLoop, C3Gains, QuadrotorParams, Takeoff};
use swarm_schemas::wire::{LeaderLink, Telemetry};

use super::adaptive_attitude::AdaptiveAttitude;
use super::adaptive_backstepping::{AdaptationRates, AdaptiveBackstepping, Parametrization};
use super::attitude::{AttitudeGains, AttitudeTracking};
use super::cascade::{Cascade, Demand};
use super::neighbourhood::Avoidance;
use super::projection::ProjectedEstimate;
use super::safety_filter::SafetyFilter;
use super::takeoff::TakeoffReference;
use super::translational_error::TranslationalError;
use crate::controller::{Controller, Step};
use crate::role::FormationReference;
use crate::sensing::Perception;

/// How an adaptive tracker is set up: gains, parametrisation, starting estimates, bounds
/// and rates. Controller 3 and the §3.2 tracker (module `tracker_quaternion`) differ
/// only in these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveSetup {
    pub k1: f64,
    pub k2: f64,
    /// The cascade: k3, k4, thrust limits and attitude filter.
    pub attitude: AttitudeLoop,
    pub parametrization: Parametrization,
    /// Nominal mass and principal moments: the estimates' starting points.
    pub nominal_mass: f64,
    pub nominal_inertia: Vector3<f64>,
    /// [lower, upper] of the translational gain estimate (1/kg for `Inverse`, kg for
    /// `Direct`); the lower one is ς of (2.19), the upper ∞ unless given.
    pub mass_bounds: [f64; 2],
    /// γ1v; Γ2v = diag(γ2v).
    pub translation_rates: AdaptationRates<1>,
    /// [lower, upper] per axis of the rotational gain estimates.
    pub inertia_bounds: [Vector3<f64>; 2],
    /// |d̂_v| and |d̂_ω| bounds per axis (∞ for none).
    pub velocity_disturbance_bound: f64,
    pub angular_disturbance_bound: f64,
    /// γ1ω; Γ2ω = [γ_c, γ2ω].
    pub attitude_rates: AdaptationRates<2>,
    /// The take-off phase (module `takeoff`), if the scenario asks for one.
    pub takeoff: Option<Takeoff>,
}

impl AdaptiveSetup {
    /// Controller 3's setup: the inverse parametrisation of Lemma 2.3.
    pub fn c3(gains: &C3Gains, params: &QuadrotorParams) -> Self {
        let a = &gains.adaptation;
        AdaptiveSetup {
            k1: gains.k1,
            k2: gains.k2,
            attitude: gains.attitude,
            parametrization: Parametrization::Inverse,
            nominal_mass: params.mass_kg,
            nominal_inertia: Vector3::from(params.inertia_kg_m2),
            mass_bounds: [
                1.0 / a.max_mass_kg,
                a.min_mass_kg.map_or(f64::INFINITY, |m| 1.0 / m),
            ],
            translation_rates: AdaptationRates {
                gain: a.inverse_mass_rate,
                weights: Vector1::new(a.velocity_disturbance_rate),
            },
            inertia_bounds: [
                Vector3::from(a.max_inertia_kg_m2).map(|j| 1.0 / j),
                a.min_inertia_kg_m2
                    .map_or(Vector3::repeat(f64::INFINITY), |j| {
                        Vector3::from(j).map(|j| 1.0 / j)
                    }),
            ],
            velocity_disturbance_bound: a.max_velocity_disturbance_m_s2.unwrap_or(f64::INFINITY),
            angular_disturbance_bound: a.max_angular_disturbance_rad_s2.unwrap_or(f64::INFINITY),
            attitude_rates: AdaptationRates {
                gain: a.inverse_inertia_rate,
                weights: Vector2::new(a.gyroscopic_rate, a.angular_disturbance_rate),
            },
            takeoff: gains.takeoff,
        }
    }
}

/// The true parameters of one vehicle, for evaluating V (tests and analysis only; the
/// controller never has them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueParameters {
    pub mass: f64,
    pub inertia: Vector3<f64>,
    pub velocity_disturbance: Vector3<f64>,
    pub angular_disturbance: Vector3<f64>,
}

/// What one step computed: the errors, the coupling ρ, and the estimates as they were
/// when the command was computed (before the step's update).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct C3Step {
    pub translation: TranslationalError,
    pub attitude: AttitudeTracking,
    /// ρ = v_eᵀ(F̂ − θ̂1 u), the term of V̇ the ideal case drops (module doc), m²/s³.
    pub coupling: f64,
    /// Whether the thrust limits changed F̂.
    pub limited: bool,
    /// Whether the projection (2.19) acted in this step's update (a gain estimate ends it
    /// at its bound): V̇ then has the extra term θ̃1 x2eᵀu ≤ 0 of the stopped update
    /// (module `adaptive_backstepping`), so over the period V falls faster than −D + ρ.
    pub projecting: bool,
    translation_law: AdaptiveBackstepping<3, 1>,
    attitude_law: AdaptiveAttitude,
}

impl C3Step {
    /// This vehicle's share of V (module doc) for its true parameters; summed over the
    /// fleet it is V. Thesis (4.89), (4.94), (4.103), (4.106) with the estimates' errors.
    /// It uses v_e, which is the compensated error z of the updates only while the thrust
    /// limits have not acted (ξ = 0).
    pub fn lyapunov(&self, truth: &TrueParameters) -> f64 {
        self.translational_lyapunov(truth)
            + self.attitude.lyapunov()
            + self
                .attitude_law
                .parameter_energy(&truth.inertia, &truth.angular_disturbance)
    }

    /// The translational share of [`lyapunov`](Self::lyapunov), Thesis (4.94) with the
    /// estimates' errors: ½‖p_e‖² + ½Σβ + ½‖v_e‖² + θ̃1²/(2γ1v) + ‖d̃_v‖²/(2γ2v). In the
    /// thesis's ideal case (the thrust along Q_d) its rate is −k1‖Ω‖² − k2‖v_e‖²
    /// (module doc with ρ = 0).
    pub fn translational_lyapunov(&self, truth: &TrueParameters) -> f64 {
        let e = &self.translation;
        0.5 * e.position.norm_squared()
            + e.potential
            + 0.5 * e.velocity.norm_squared()
            + self.translation_law.parameter_energy(
                1.0 / truth.mass,
                &SMatrix::<f64, 3, 1>::from(truth.velocity_disturbance),
            )
    }

    /// The negative-definite part of V̇: k1‖Ω‖² + k2‖v_e‖² + k3‖Gᵀq_e‖² + k4‖ω_e‖².
    pub fn dissipation(&self, setup: &AdaptiveSetup) -> f64 {
        setup.k1 * self.translation.omega.norm_squared()
            + setup.k2 * self.translation.velocity.norm_squared()
            + setup.attitude.k3 * self.attitude.g_q.norm_squared()
            + setup.attitude.k4 * self.attitude.rate_error.norm_squared()
    }
}

/// Controller 3 of one vehicle, and Controller 4's. Thesis (4.87)–(4.110),
/// (4.122)–(4.157).
#[derive(Debug, Clone)]
pub struct FormationC3 {
    id: u32,
    setup: AdaptiveSetup,
    reference: FormationReference,
    /// `None` for a single-vehicle tracker: neighbours are ignored.
    avoidance: Option<Avoidance>,
    /// `None` without `[controller.takeoff]`: the reference is the law's own throughout.
    takeoff: Option<TakeoffReference>,
    translation: AdaptiveBackstepping<3, 1>,
    attitude: AdaptiveAttitude,
    /// ξ, the part of v_e the thrust limits cause (module doc).
    saturation: Vector3<f64>,
    cascade: Cascade,
    period: f64,
    last: Option<C3Step>,
}

/// Height above the ground (m) below which a vehicle counts as resting on it.
const GROUND_CLEARANCE_M: f64 = 0.01;

/// φ = 1 on every axis: d_v enters each axis as a constant.
fn unit_regressor() -> SMatrix<f64, 3, 1> {
    SMatrix::<f64, 3, 1>::repeat(1.0)
}

impl FormationC3 {
    /// This controller with `safety` (module `safety_filter`) on its force after the
    /// thrust limits.
    pub fn with_safety_filter(self, safety: Option<SafetyFilter>) -> Self {
        FormationC3 {
            cascade: self.cascade.with_safety_filter(safety),
            ..self
        }
    }

    /// Controller 3 for vehicle `id`, stepping every `period` seconds; `params` gives only
    /// the nominal model the estimates start from.
    pub fn new(
        id: u32,
        gains: &C3Gains,
        params: &QuadrotorParams,
        reference: FormationReference,
        avoidance: Avoidance,
        period: f64,
    ) -> Self {
        FormationC3::with_setup(
            id,
            AdaptiveSetup::c3(gains, params),
            reference,
            Some(avoidance),
            period,
        )
    }

    /// The adaptive tracker of `setup`, with pairwise avoidance when `avoidance` is given.
    pub fn with_setup(
        id: u32,
        setup: AdaptiveSetup,
        reference: FormationReference,
        avoidance: Option<Avoidance>,
        period: f64,
    ) -> Self {
        let mass_gain = match setup.parametrization {
            Parametrization::Inverse => 1.0 / setup.nominal_mass,
            Parametrization::Direct => setup.nominal_mass,
        };
        FormationC3 {
            id,
            setup,
            reference,
            avoidance,
            takeoff: setup.takeoff.map(TakeoffReference::new),
            translation: AdaptiveBackstepping::new(
                setup.parametrization,
                mass_gain,
                setup.mass_bounds[0],
                SMatrix::zeros(),
                setup.translation_rates,
            )
            .with_bounds(
                setup.mass_bounds[1],
                SMatrix::<f64, 1, 1>::new(setup.velocity_disturbance_bound),
            ),
            attitude: AdaptiveAttitude::new(
                AttitudeGains::of(&setup.attitude),
                setup.parametrization,
                &setup.nominal_inertia,
                &setup.inertia_bounds,
                setup.angular_disturbance_bound,
                setup.attitude_rates,
            ),
            saturation: Vector3::zeros(),
            cascade: Cascade::new(id, &setup.attitude, period),
            period,
            last: None,
        }
    }

    /// What the last step computed; `None` before the first.
    pub fn last_step(&self) -> Option<&C3Step> {
        self.last.as_ref()
    }

    /// The setup the controller runs with.
    pub fn setup(&self) -> &AdaptiveSetup {
        &self.setup
    }

    /// The projected estimates now: the translational gain estimate and the three
    /// rotational ones, each with its bound.
    pub fn projected(&self) -> [ProjectedEstimate; 4] {
        let [x, y, z] = self.attitude.projected();
        [self.translation.projected(), x, y, z]
    }
}

impl Controller for FormationC3 {
    /// Thesis (4.87)–(4.96) for F̂, the cascade with the adaptive torque, (4.98)–(4.108),
    /// then the update laws (4.97), (4.109) as derived in the module doc.
    fn step(&mut self, perception: &Perception) -> Step {
        let AdaptiveSetup { k1, k2, .. } = self.setup;
        let own = &perception.own;
        let r = self.reference.at(perception);
        // A follower's reference is its formation's once it has heard its leader.
        let formed = self.reference.link() != LeaderLink::NEVER_SEEN;
        let r = match &mut self.takeoff {
            Some(t) => t.shape(perception.time_s, &own.position, formed, r),
            None => r,
        };
        // The take-off's attitude gains, if it has its own (module `takeoff`).
        if let Some((gains, k3_rate)) = self.takeoff.as_ref().and_then(|t| {
            t.attitude_gains(perception.time_s, AttitudeGains::of(&self.setup.attitude))
        }) {
            self.attitude.schedule(gains, k3_rate);
        }
        let e =
            TranslationalError::new(k1, own, &r, &perception.neighbours, self.avoidance.as_ref());
        let unit = unit_regressor();
        let d_v = self.translation.compensation(&unit);
        let gravity = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        // (4.96): θ̂1 u = F̂ = k2 v_e + g e3 − α̇_v + Ω + d̂_v. Hover against gravity and the
        // estimated disturbance, and the avoidance, are kept whole by the limits; the
        // tracking part is scaled.
        let mass = self.translation.input_scale();
        let demand = Demand::compensated(perception, &r, &e, k1, k2, d_v, mass);
        let demanded = demand.force;
        let out = self.cascade.step(&self.attitude, &demand);
        let (force, attitude) = (out.force, out.attitude);

        // The thrust vector u = T R_Qᵀ(Q) e3 as applied, with the measured attitude.
        let thrust_vector = out.thrust * (own.attitude * Vector3::z());
        let gain = self.translation.gain_estimate();
        self.last = Some(C3Step {
            translation: e,
            attitude: attitude.tracking,
            coupling: e.velocity.dot(&(demanded - gain * thrust_vector)),
            limited: force != demanded,
            projecting: false,
            translation_law: self.translation,
            attitude_law: self.attitude,
        });
        let telemetry = Telemetry {
            velocity_disturbance_estimate: d_v.into(),
            angular_disturbance_estimate: self.attitude.disturbance().into(),
            inverse_mass_estimate: gain,
            inverse_inertia_estimate: self.attitude.inverse_inertia().into(),
            leader_link: self.reference.link(),
            ..out.telemetry
        };
        // v̇ = g e3 − θ1 u + d_v, estimated with the applied u (as for Controller 1).
        let acceleration = gravity - gain * thrust_vector + d_v;
        let beacon = self
            .reference
            .beacon(self.id, perception, &r, &acceleration);

        // (4.97), (4.109) as derived in the module doc: the input enters v̇ as −θ1 u, and
        // the part ξ of v_e that the thrust limits cause is left out. On the ground the
        // plant is not (4.81): the ground's reaction holds the vehicle whatever the
        // thrust, and adapting to it drove 1/m̂ to its ceiling (thrust below weight) and
        // d̂_v to an upward bias, so a follower that had fallen never took off again
        // (measured on c4-one-leader). The estimates wait until the vehicle is airborne.
        // (Controller 3 and the §3.2 tracker wait likewise; their runs start airborne or
        // lift off at once, so only the c4 take-offs are changed by it.)
        let airborne = own.position.z < -GROUND_CLEARANCE_M;
        if airborne {
            let compensated = e.velocity - self.saturation;
            self.translation
                .adapt(&compensated, &-thrust_vector, &unit, self.period);
            self.attitude.adapt(&attitude, self.period);
        }
        self.saturation += self.period * (-k2 * self.saturation + (demanded - force));
        let projecting = airborne && (self.translation.projecting() || self.attitude.projecting());
        if let Some(step) = &mut self.last {
            step.projecting = projecting;
        }
        Step {
            command: out.command,
            telemetry,
            beacon,
        }
    }
}
