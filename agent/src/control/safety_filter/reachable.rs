//! The delay-aware barrier (`[safety_filter.delay_aware]`): the pair condition kept for
//! every relative state the pair can be in while the command acts, given how old the
//! states are that vehicle i perceives.
//!
//! # What i knows, and until when it must hold
//! At a tick at time t, i has its own state measured τ_i ago and neighbour j's measured
//! τ_j ago (the ages the state channels deliver; 0 from the frame). The acceleration it
//! computes now reaches its vehicle at most L later (the command link's latency and
//! jitter width) and stays in force for the control period Δt, so it acts on
//! s ∈ [t + L, t + L + Δt]. Every vehicle's acceleration is bounded, ‖a‖ ≤ A: each
//! vehicle's own filter keeps its commanded acceleration inside that ball (an extra set
//! of the projection), and it assumes the same of the others (A2 of the parent module).
//!
//! # The reachable set
//! From p_i(t − τ_i) = p̂_i, v̂_i and p_j(t − τ_j) = p̂_j, v̂_j, at any s of the window
//!
//!   p_ij(s) ∈ B(q + v̂_ij (s − t_m), ½A(H_i² + H_j²)),   v_ij(s) ∈ B(v̂_ij, A(H_i + H_j)),
//!
//! with t_m = t + L + Δt/2 the window's middle, q = p̂_ij + v̂_i (τ_i + L + Δt/2)
//! − v̂_j (τ_j + L + Δt/2) the constant-velocity prediction there, and H_k = τ_k + L + Δt
//! the longest horizon (‖e‖ ≤ ½Ah² after h of ‖ë‖ ≤ A, per vehicle). Over the whole
//! window, p_ij ∈ B(q, r) with r = ½A(H_i² + H_j²) + ‖v̂_ij‖Δt/2 and v_ij ∈ B(v̂_ij, w),
//! w = A(H_i + H_j).
//!
//! # The bound over the set
//! With ρ = ‖q‖ > r, every p in B(q, r) has d = ‖p‖ ≥ ρ − r =: d⁻ and a direction
//! n = p/d within the cap of half-angle φ = asin(r/ρ) around q̂ = q/ρ. Then
//! ḋ = nᵀv ≥ ‖v̂_ij‖ cos(min(ψ + φ, π)) − w =: ḋ⁻, ψ the angle between q̂ and v̂_ij, and
//! with s⁻ = √(2 a_b (d⁻ − D)) (if d⁻ > D) every term of the parent module's
//! b = −γ s − γ ḋ − a_b ḋ / s − ‖v_⊥‖²/d is at most its value at the worst case:
//!
//!   b ≤ b⁺ = −γ s⁻ − γ ḋ⁻ + a_b max(−ḋ⁻, 0) / s⁻
//!
//! (−γs falls with d; −γḋ falls with ḋ; −a_b ḋ/s is at most a_b |ḋ⁻|/s⁻ when closing and
//! negative when not; the tangential term is ≤ 0 and dropped). b⁺ is capped at a_b as b
//! is. The half-condition nᵀa_i ≥ β = b⁺/2 must hold for every n of the cap:
//! min over the cap of nᵀa = cos φ (q̂ᵀa) − sin φ ‖a_⊥‖ for a within π − φ of q̂ (a_⊥ its
//! part across q̂), and −‖a‖ beyond. For β ≥ 0 the set
//!
//!   K(β) = {a : cos φ (q̂ᵀa) − sin φ ‖a_⊥‖ ≥ β}
//!
//! is exactly the robust set (points beyond π − φ have a negative minimum and are
//! outside it as well); for β < 0, K(β cos φ) lies inside the robust set (its points
//! beyond π − φ of q̂ are within |β| of the origin). So the constraint is K(max(β, β cos φ)),
//! a cone with axis q̂, apex q̂ max(β, β cos φ)/cos φ and half-angle π/2 − φ, projected in
//! closed form; with φ = 0 it is the parent's half-space, with the prediction in place
//! of the perceived p.
//!
//! # What is guaranteed, and under which assumptions
//! If every state i perceives of a neighbour within the sensing radius, and its own, is
//! at most `max_age_s` old (the link delivers one at least that often; the neighbour
//! timeout is validated to keep them that long), every command reaches its vehicle within
//! L (validated: the command link loses nothing and its jitter is bounded), every
//! vehicle's acceleration stays within A, and the parent module's (A2)–(A5) hold with
//! the reachable set in place of the exact state (h ≥ 0 for every state of the set when a
//! pair first comes within range), then the true relative state of each pair meets its
//! half-conditions at every instant, their sum is the pair's ḣ ≥ −γh, and d ≥ D. (A4)
//! now needs a_b/2 ≤ A cos φ: the cap widens as the states age or the pair comes close.
//! A state older than `max_age_s` is used the same way over its real age — the vehicle
//! brakes away from everywhere the neighbour could have reached — with no guarantee; when
//! the reachable set reaches inside D (d⁻ ≤ D) the pair pushes apart along q̂ at a_b, as
//! the parent does inside D. Lost messages therefore cost distance, not safety, as long as
//! one arrives within `max_age_s`.
//!
//! # When the sets do not meet
//! (A4) can fail here as in the parent module, and sooner: two neighbours closing from
//! different sides each ask for up to a_b/2 away from themselves over their caps, which
//! together can need more than A. Dykstra then creeps (its increments grow without
//! bound) and a projection with such cones that has not converged within its cycles is
//! taken as that case: the vehicle keeps the pairs' cones and its thrust limits and drops its own
//! ‖a‖ ≤ A — braking away from the neighbours matters more than the bound its neighbours
//! assume of it, which it then breaks, so the guarantee is void for that instant. Where
//! the cones and the thrust limits do not meet either, Dykstra's iterate as far as it got,
//! moved into the thrust limits (how often, and by how much A is exceeded, on the swap:
//! docs/performance.md).
//!
//! # The ground
//! The ground (z = 0, NED) does not brake for the vehicle, so i keeps the whole condition
//! of the barrier h_g = √(2 a_g δ) + δ̇ on its height δ = −z, with a_g = a_b/2 (what each
//! vehicle brings to a pair): ḣ_g ≥ −γ h_g is a_z ≤ γ s_g + γ δ̇ + a_g δ̇/s_g,
//! s_g = √(2 a_g δ). Over its own reachable set (δ ≥ δ̂ − r_g, δ̇ ≥ δ̂̇ − w_g with the
//! horizon H_i alone) the right side is at least γ s⁻ + γ δ̇⁻ + a_g min(δ̇⁻, 0)/s⁻, the
//! half-space the filter keeps; with δ⁻ ≤ 0 it is a_z ≤ −a_g, climbing. So a vehicle
//! started with h_g ≥ 0 over its set never reaches the ground faster than the braking
//! allows (it can touch it at rest: D is 0 here, a landing is not a crash).

use nalgebra::Vector3;
use swarm_schemas::scenario::DelayBounds;

use super::{Barrier, HalfSpace, Set};
use crate::sensing::{Neighbour, OwnState};

/// `sin φ` below this is taken as 0: the constraint is then the half-space.
const NO_CAP: f64 = 1e-12;

/// {a : cos φ (axisᵀa) − sin φ ‖a − (axisᵀa) axis‖ ≥ offset}: the cone of module doc's
/// K(offset), with apex axis · offset / cos φ and half-angle π/2 − φ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Cap {
    /// q̂, of unit length: from the neighbour's predicted position to the own.
    pub axis: Vector3<f64>,
    pub cos: f64,
    pub sin: f64,
    pub offset: f64,
}

impl Cap {
    /// How far `a` is outside (≤ 0 inside), m/s²: the offset less the smallest nᵀa over
    /// the cap (for a within π − φ of the axis).
    pub fn violation(&self, a: &Vector3<f64>) -> f64 {
        let along = self.axis.dot(a);
        let across = (a - self.axis * along).norm();
        self.offset - (self.cos * along - self.sin * across)
    }

    /// The nearest point of the cone to `a`: itself inside, the apex within the polar
    /// cone, else its component along the nearest generator.
    pub fn project(&self, a: &Vector3<f64>) -> Vector3<f64> {
        let apex = self.axis * (self.offset / self.cos);
        let y = a - apex;
        let z = self.axis.dot(&y);
        let radial = y - self.axis * z;
        let r = radial.norm();
        // Inside: r ≤ z cot φ. Polar cone: r cot φ ≤ −z.
        if r * self.sin <= z * self.cos {
            return *a;
        }
        if r * self.cos <= -z * self.sin {
            return apex;
        }
        // The generator across from y: cos φ e_r + sin φ axis.
        let generator = radial * (self.cos / r) + self.axis * self.sin;
        apex + generator * generator.dot(&y)
    }
}

/// The delay-aware barrier's bounds, as the filter uses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delay {
    /// A, m/s².
    pub acceleration: f64,
    /// L, s.
    pub command_delay: f64,
    /// Δt, s.
    pub hold: f64,
}

impl From<DelayBounds> for Delay {
    fn from(b: DelayBounds) -> Self {
        Delay {
            acceleration: b.acceleration_m_s2,
            command_delay: b.command_delay_s,
            hold: b.hold_s,
        }
    }
}

/// The reachable set of one pair over the window the command acts in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Reachable {
    /// q, the predicted p_ij at the window's middle, m.
    pub centre: Vector3<f64>,
    /// r, m.
    pub radius: f64,
    /// v̂_ij, m/s.
    pub velocity: Vector3<f64>,
    /// w, m/s.
    pub velocity_radius: f64,
}

impl Delay {
    /// The set every relative state of `own` and `neighbour` lies in while the command
    /// computed now acts (module doc); `None` without the velocities.
    pub(super) fn reachable(&self, own: &OwnState, neighbour: &Neighbour) -> Option<Reachable> {
        let v_i = own.velocity?;
        let v_ij = neighbour.relative_velocity?;
        let v_j = v_i - v_ij;
        let ahead = self.command_delay + 0.5 * self.hold;
        let horizon = self.command_delay + self.hold;
        let (h_i, h_j) = (own.age_s + horizon, neighbour.age_s + horizon);
        let a = self.acceleration;
        Some(Reachable {
            centre: neighbour.relative_position + v_i * (own.age_s + ahead)
                - v_j * (neighbour.age_s + ahead),
            radius: 0.5 * a * (h_i * h_i + h_j * h_j) + v_ij.norm() * 0.5 * self.hold,
            velocity: v_ij,
            velocity_radius: a * (h_i + h_j),
        })
    }
}

impl Barrier {
    /// The worst case over `set`: (q̂, d⁻, s⁻, ḋ⁻, sin φ) of the module doc, with
    /// `None` for s⁻ once the set reaches inside D; `None` where q = 0.
    fn worst_case(&self, set: &Reachable) -> Option<WorstCase> {
        let rho = set.centre.norm();
        if rho <= f64::MIN_POSITIVE {
            return None;
        }
        let axis = set.centre / rho;
        let nearest = rho - set.radius;
        let sin = (set.radius / rho).min(1.0);
        let speed = set.velocity.norm();
        // ψ + φ, the widest angle between a normal of the cap and v̂_ij.
        let widest = if speed > 0.0 {
            (axis.dot(&set.velocity) / speed).clamp(-1.0, 1.0).acos() + sin.asin()
        } else {
            0.0
        };
        let closing = speed * widest.min(std::f64::consts::PI).cos() - set.velocity_radius;
        let room = (nearest > self.distance)
            .then(|| (2.0 * self.braking * (nearest - self.distance)).sqrt());
        Some(WorstCase {
            axis,
            room,
            closing,
            sin,
        })
    }

    /// h⁻ = s⁻ + ḋ⁻, the least h over `set` (a lower bound); `None` once the set reaches
    /// inside D or where q = 0.
    #[cfg(test)]
    pub(super) fn robust_value(&self, set: &Reachable) -> Option<f64> {
        let w = self.worst_case(set)?;
        w.room.map(|s| s + w.closing)
    }

    /// Vehicle i's half-condition over the whole reachable set `set`: a cap of normals
    /// (module doc), the half-space along q̂ at b = a_b once the set reaches inside D,
    /// `None` where q = 0.
    pub(super) fn robust_constraint(&self, set: &Reachable) -> Option<Set> {
        let WorstCase {
            axis,
            room,
            closing,
            sin,
        } = self.worst_case(set)?;
        let Some(s) = room else {
            // The neighbour may be inside D: push apart as hard as the model allows.
            return Some(Set::HalfSpace(HalfSpace {
                normal: -axis,
                offset: -0.5 * self.braking,
            }));
        };
        let b = -self.rate * (s + closing) + self.braking * (-closing).max(0.0) / s;
        let beta = 0.5 * b.min(self.braking);
        if sin < NO_CAP {
            return Some(Set::HalfSpace(HalfSpace {
                normal: -axis,
                offset: -beta,
            }));
        }
        let cos = (1.0 - sin * sin).sqrt();
        Some(Set::Cap(Cap {
            axis,
            cos,
            sin,
            offset: beta.max(beta * cos),
        }))
    }
}

impl Delay {
    /// The ground's half-space on a_i over `own`'s reachable set (module doc, "The
    /// ground"), with `barrier`'s γ and a_b/2; `None` without a measured velocity.
    pub(super) fn ground(&self, barrier: &Barrier, own: &OwnState) -> Option<HalfSpace> {
        let v = own.velocity?;
        let horizon = own.age_s + self.command_delay + self.hold;
        let ahead = own.age_s + self.command_delay + 0.5 * self.hold;
        let braking = 0.5 * barrier.braking;
        // δ = −z and δ̇ = −v_z, predicted to the window's middle, less their uncertainty.
        let height = -(own.position.z + v.z * ahead)
            - (0.5 * self.acceleration * horizon * horizon + v.z.abs() * 0.5 * self.hold);
        let rising = -v.z - self.acceleration * horizon;
        let offset = if height <= 0.0 {
            -braking
        } else {
            let s = (2.0 * braking * height).sqrt();
            barrier.rate * (s + rising) + braking * rising.min(0.0) / s
        };
        Some(HalfSpace {
            normal: Vector3::z(),
            offset,
        })
    }
}

/// The worst case of a pair's barrier over its reachable set.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WorstCase {
    /// q̂.
    axis: Vector3<f64>,
    /// s⁻ = √(2 a_b (d⁻ − D)); `None` when d⁻ ≤ D.
    room: Option<f64>,
    /// ḋ⁻, m/s.
    closing: f64,
    /// sin φ = r/ρ, at most 1.
    sin: f64,
}

#[cfg(test)]
mod tests;
