//! The geometric tracking controller on SE(3) of T. Lee, M. Leok and N. H. McClamroch,
//! "Geometric tracking control of a quadrotor UAV on SE(3)", IEEE CDC 2010: not in the
//! thesis, the practitioners' baseline Controller 1 is compared with (`controller.kind =
//! "se3"`), with Controller 1's avoidance term as a feed-forward acceleration.
//!
//! # Frames
//! The paper's frames are this crate's: e3 points down (NED), the body z axis b3 = R e3
//! points down, and the rotors push along −b3, so m ẍ = m g e3 − f R e3,
//! Ṙ = R Ω̂, J Ω̇ + Ω × JΩ = M, with R body-to-earth (the attitude quaternion), Ω the body
//! rate and (f, M) exactly what a [`Command`] carries. The paper's equations therefore
//! hold as printed; in the z-up form some texts use, the signs of g e3 and ẍ_d flip.
//!
//! # The law
//! With e_x = x − x_d, e_v = v − ẋ_d,
//!
//!   A = −k_x e_x − k_v e_v − m g e3 + m ẍ_d + m a_avoid,
//!   f = −A · R e3,   b3_d = −A / ‖A‖,
//!   b2_d = (b3_d × b1_d) / ‖b3_d × b1_d‖,   R_d = [b2_d × b3_d, b2_d, b3_d],
//!   e_R = ½ (R_dᵀR − RᵀR_d)^∨,   e_Ω = Ω − RᵀR_d Ω_d,
//!   M = −k_R e_R − k_Ω e_Ω + Ω × JΩ − J(Ω̂ RᵀR_d Ω_d − RᵀR_d Ω̇_d),
//!
//! with b1_d = [cos ψ_d, sin ψ_d, 0] the desired heading (ψ_d of the reference, the ZYX
//! yaw of the thesis's extraction; b1 of R_d is its projection on the plane normal to
//! b3_d, so the ZYX yaw of R_d departs from ψ_d by second order in the tilt).
//! In the specific force F = −A/m this crate's cascades use (v̇ = g e3 − (f/m) R e3),
//! F = g e3 − ẍ_d − a_avoid + (k_x e_x + k_v e_v)/m, b3_d = F/‖F‖ and f = m F · R e3.
//!
//! # What the paper proves
//! Attitude (Lee et al. 2010, Proposition 1): with Ψ(R, R_d) = ½ tr(I − R_dᵀR) and
//! V_R = ½ e_Ω · J e_Ω + k_R Ψ + c2 e_R · e_Ω for a small enough c2 > 0, V̇_R is bounded
//! above by a negative-definite quadratic form in (‖e_R‖, ‖e_Ω‖), and the zero
//! equilibrium of (e_R, e_Ω) is exponentially stable for Ψ(R(0), R_d(0)) < 2 and
//! ‖e_Ω(0)‖² < (2/λ_min(J)) k_R (2 − Ψ(R(0), R_d(0))). Position (Proposition 2): with
//! V = V_x + V_R and V_x = ½ k_x ‖e_x‖² + ½ m ‖e_v‖² + c1 e_x · e_v, the zero equilibrium
//! of (e_x, e_v, e_R, e_Ω) is exponentially stable for Ψ(R(0), R_d(0)) < ψ1 < 1 and a
//! bounded initial position error, under conditions on k_x, k_v, k_R, k_Ω, c1, c2 that
//! the paper states; Proposition 3 extends it to almost global exponential
//! attractiveness for Ψ < 2. These need the exact Ω_d, Ω̇_d (from the trajectory's third
//! and fourth derivatives), unbounded f, and no a_avoid.
//!
//! # What this implementation departs with, and why
//! - Ω_d and Ω̇_d are those of the heading alone: Ω_d = R_dᵀ e3 ψ̇_d and Ω̇_d = R_dᵀ e3
//!   ψ̈_d, the body rate R_d would have if only b1_d turned, as the reference's ψ_d
//!   does. The rest of R_d's rate, the turning of b3_d, is the derivative of F: the
//!   paper's closed form needs the jerk and snap of the reference *and* of a_avoid (the
//!   neighbours' accelerations), and the derivative of the limited and filtered force,
//!   none of which is measured here, so that part is left to the feedback (common
//!   practice: the widely used RotorS implementation of this controller feeds forward
//!   the commanded yaw rate alone). A backward difference of R_d over the control
//!   period turns the bounded F's swings in a take-off into body-rate references of tens
//!   of rad/s (docs/design-notes.md, "SE(3): no differenced R_d"). Without the heading term the helix's ψ̇_d = 0.5 rad/s
//!   would leave a steady yaw lag of about (k_Ω/k_R) ψ̇_d = 0.05 rad with the shipped
//!   gains. Propositions 1–3 are therefore not claimed for this implementation; the
//!   closed-loop tests measure it.
//! - a_avoid is Controller 1's avoidance term: C1 tracks Ω = p_e + A with
//!   A = Σ_j β′_ij p_ij and its exact rate Ȧ (module `neighbourhood`), which puts
//!   (1 + k1 k2) A + k1 Ȧ into its F. The same shift of e_x, e_v here gives the
//!   feed-forward a_avoid = −(k_x A + k_v Ȧ)/m; with the shipped gains
//!   (k_x/m = 1 + k1 k2, k_v/m = k1 + k2) the A part is C1's and the Ȧ part has k1 + k2
//!   in place of k1. It is outside the paper's proof (it is state-dependent).
//! - F is bounded as every quadrotor law here bounds it (module `thrust_limits`): with
//!   g e3 − a_avoid kept whole, the tracking part (k_x e_x + k_v e_v)/m − ẍ_d is scaled
//!   into the admissible set, and with `[safety_filter]` the bounded F passes the same
//!   filter Controller 1's does, on the acceleration a = g e3 − F, before b3_d and f are
//!   taken from it (module `cascade`, [`ForceBound`]). f = m F · R e3 ≤ m ‖F‖ stays
//!   within the bound; it is floored at 0 for a tilt error past 90°, where the paper's
//!   f would pull. M is not bounded, as Controller 1's τ is not (a `[fleet.model.rotor]`
//!   model saturates both in the world).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use swarm_schemas::scenario::{QuadrotorParams, Se3Gains};
use swarm_schemas::wire::{Command, Telemetry};
use swarm_schemas::{GRAVITY_M_S2, Scenario};

use super::attitude::heading_error;
use super::cascade::ForceBound;
use super::neighbourhood::Avoidance;
use super::safety_filter::SafetyFilter;
use crate::controller::{Controller, Step};
use crate::role::FormationReference;
use crate::sensing::Perception;

/// (S)^∨ for a skew-symmetric S: the vector s with ŝ = S.
pub fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)])
}

/// R_d = [b2_d × b3_d, b2_d, b3_d] with b3_d = F/‖F‖ and b2_d = b3_d × b1_d normalised,
/// b1_d = [cos ψ_d, sin ψ_d, 0]. Lee et al. 2010. For F = 0, or F along b1_d (thrust
/// horizontal along the heading, which the tilt limit excludes), the heading is taken
/// from the level frame instead.
pub fn desired_attitude(force: &Vector3<f64>, heading: f64) -> Rotation3<f64> {
    let norm = force.norm();
    let b3 = if norm > 0.0 {
        force / norm
    } else {
        Vector3::z()
    };
    let b1 = Vector3::new(heading.cos(), heading.sin(), 0.0);
    let b2 = b3.cross(&b1);
    let b2 = if b2.norm() > 1e-9 {
        b2.normalize()
    } else {
        // b3 ∥ b1: keep the heading's normal in the horizontal plane.
        Vector3::new(-heading.sin(), heading.cos(), 0.0)
    };
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[b2.cross(&b3), b2, b3]))
}

/// The attitude errors of Lee et al. 2010 and the moment they give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeStep {
    /// M, N m, body frame.
    pub moment: Vector3<f64>,
    /// e_R = ½ (R_dᵀR − RᵀR_d)^∨.
    pub attitude_error: Vector3<f64>,
    /// e_Ω = Ω − RᵀR_d Ω_d.
    pub rate_error: Vector3<f64>,
}

/// e_R, e_Ω and M = −k_R e_R − k_Ω e_Ω + Ω × JΩ − J(Ω̂ RᵀR_d Ω_d − RᵀR_d Ω̇_d) for
/// attitude R, body rate Ω, the desired R_d with its body rate Ω_d and Ω̇_d, gains k_R,
/// k_Ω and inertia diag(J). Lee et al. 2010.
pub fn attitude_step(
    (k_r, k_omega): (f64, f64),
    inertia: &Vector3<f64>,
    attitude: &Rotation3<f64>,
    rate: &Vector3<f64>,
    desired: &Rotation3<f64>,
    desired_rate: &Vector3<f64>,
    desired_acceleration: &Vector3<f64>,
) -> AttitudeStep {
    let (r, r_d) = (attitude.matrix(), desired.matrix());
    let attitude_error = 0.5 * vee(&(r_d.transpose() * r - r.transpose() * r_d));
    let relative = r.transpose() * r_d;
    let carried = relative * desired_rate;
    let rate_error = rate - carried;
    let j = Matrix3::from_diagonal(inertia);
    let moment = -k_r * attitude_error - k_omega * rate_error + rate.cross(&(j * rate))
        - j * (rate.cross(&carried) - relative * desired_acceleration);
    AttitudeStep {
        moment,
        attitude_error,
        rate_error,
    }
}

/// f = m F · R e3 for specific force F and attitude R, floored at zero (the rotors only
/// push).
pub fn thrust(mass: f64, force: &Vector3<f64>, attitude: &Rotation3<f64>) -> f64 {
    (mass * force.dot(&(attitude * Vector3::z()))).max(0.0)
}

/// The SE(3) controller of one vehicle (module doc).
#[derive(Debug, Clone)]
pub struct GeometricSe3 {
    id: u32,
    gains: Se3Gains,
    mass: f64,
    /// diag(J), kg m².
    inertia: Vector3<f64>,
    reference: FormationReference,
    avoidance: Avoidance,
    bound: ForceBound,
}

impl GeometricSe3 {
    /// The controller of vehicle `id` of a validated `scenario` of quadrotors with model
    /// `params` (m and J known, as for Controller 1).
    pub fn new(scenario: &Scenario, id: u32, gains: &Se3Gains, params: &QuadrotorParams) -> Self {
        GeometricSe3 {
            id,
            gains: *gains,
            mass: params.mass_kg,
            inertia: Vector3::from(params.inertia_kg_m2),
            reference: FormationReference::for_vehicle(scenario, id),
            avoidance: Avoidance::for_vehicle(scenario, id),
            bound: ForceBound {
                limits: gains.limits,
                safety: SafetyFilter::for_scenario(scenario),
            },
        }
    }
}

impl Controller for GeometricSe3 {
    fn step(&mut self, perception: &Perception) -> Step {
        let own = &perception.own;
        let g = &self.gains;
        let m = self.mass;
        let r = self.reference.at(perception);
        let velocity = own
            .velocity
            .expect("se3 runs with velocity sensing (ControllerSpec::measures_linear_velocity)");
        let e_x = own.position - r.position;
        let e_v = velocity - r.velocity;
        let field = self
            .avoidance
            .field(&own.position, &velocity, &r, &perception.neighbours);
        let gravity = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        // −a_avoid: Controller 1's A, Ȧ through this law's own error gains.
        let avoidance = (g.k_x * field.push + g.k_v * field.rate) / m;
        // F = −A/m; the limits keep g e3 + (−a_avoid) whole and scale the rest.
        let tracking = (g.k_x * e_x + g.k_v * e_v) / m - r.acceleration;
        let base = gravity + avoidance;
        let demanded = base + tracking;
        let force = self
            .bound
            .apply(&demanded, &base, &gravity, own, &perception.neighbours);
        let desired = desired_attitude(&force, r.heading);
        // Ω_d and Ω̇_d of the heading alone (module doc): R_dᵀ e3 ψ̇_d, R_dᵀ e3 ψ̈_d.
        let down = desired.inverse() * Vector3::z();
        let desired_rate = down * r.heading_rate;
        let desired_acceleration = down * r.heading_acceleration;
        let attitude = own.attitude.to_rotation_matrix();
        let out = attitude_step(
            (g.k_r, g.k_omega),
            &self.inertia,
            &attitude,
            &own.angular_velocity,
            &desired,
            &desired_rate,
            &desired_acceleration,
        );
        let thrust = thrust(m, &force, &attitude);
        let attitude_error = UnitQuaternion::from_rotation_matrix(&desired).angle_to(&own.attitude);
        let applied = gravity - (thrust / m) * (own.attitude * Vector3::z());
        Step {
            command: Command::thrust_torque(self.id, perception.tick, thrust, out.moment.into()),
            telemetry: Telemetry {
                tick: perception.tick,
                position_error: e_x.into(),
                velocity_error: e_v.into(),
                heading_error: heading_error(&own.attitude, r.heading),
                attitude_error,
                demanded_force: demanded.into(),
                force: force.into(),
                avoidance: field.push.into(),
                neighbours: perception.neighbours.len() as u32,
                id: self.id,
                leader_link: self.reference.link(),
                ..Telemetry::default()
            },
            beacon: self.reference.beacon(self.id, perception, &r, &applied),
        }
    }
}

#[cfg(test)]
mod tests;
