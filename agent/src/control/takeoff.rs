//! A take-off phase for the adaptive laws (Controllers 3 and 4, `[controller.takeoff]`):
//! not in the thesis, whose fleets start in the air or close to their references.
//!
//! Why. From the ground, p_d is metres away (11 m for a 4 × 4 grid under c3-sine's
//! formation scaled to sixteen), so (4.93), (4.96) ask at once for an F̂ of several g,
//! nearly horizontal: the thrust limits keep hover and the avoidance part whole and cut
//! the tracking part, and the updates (4.97) and (4.109) see velocity errors of 10 m/s
//! that no parameter explains, and the avoidance of the grid's neighbours (inside the push
//! zone, where Σ_j β′_ij makes the common height unstable) pushes the vehicles that have
//! climbed least back down (docs/design-notes.md, "Take-off of the adaptive laws").
//!
//! What. Each vehicle tracks r(t) = p_d(t) + D(t) e₀ instead of p_d(t), with
//! e₀ = p(t₀) − p_d(t₀) its offset at its first step (a follower's: the first step that
//! hears its leader) and D = diag(1 − h_h, 1 − h_h, 1 − h_v), h the smooth step of
//! Lemma 2.1 (module `smooth_step`) in t − t₀: h_v over [0, climb_s], h_h over
//! [horizontal_from_s, horizontal_from_s + horizontal_s]. The vertical offset fades
//! first, so the vehicle climbs above its start, then the horizontal one, so it moves
//! over to its place. ṙ = ṗ_d + Ḋe₀ and r̈ = p̈_d + D̈e₀ are exact (h′, h″ in closed form),
//! so α_v and α̇_v stay exact and nothing is differentiated numerically.
//!
//! Why the thesis's argument still holds. Its derivation of V̇ (module `formation_c3`)
//! asks of p_d only that it be twice differentiable with ṗ_d, p̈_d known; r is (h is C∞),
//! so with p_e = p − r the same V satisfies the same
//!   V̇ = Σ_i [−k1‖Ω_i‖² − k2‖v_ei‖² − k3‖G_iᵀq_ei‖² − k4‖ω_ei‖² + ρ_i]
//! throughout the take-off, and the avoidance terms, functions of the positions alone,
//! are untouched. What changes is V(t₀): with p(t₀) = r(t₀) and ṙ(t₀) = ṗ_d(t₀) (every
//! derivative of h vanishes at its ends) it holds no ½‖p_e‖² and little ½‖v_e‖², and in
//! the ideal case (ρ = 0, constant parameters) every estimate error stays inside
//! θ̃²/(2γ) ≤ V(t₀): the adaptation has nothing to wind up on. From t₀ + end on D = 0,
//! r = p_d exactly (the reference is returned unchanged) and the law is the thesis's,
//! started from the finite V the take-off ended with.
//!
//! Attitude gains (`[controller.takeoff.attitude]`, optional). The shaped reference
//! keeps the errors small, but it does not keep the vehicles apart: a follower's shaped
//! reference moves from its place in the start grid to its place in the formation along
//! a straight line in its leader's frame, and those lines cross (c4-takeoff-16: 51 of the
//! 120 pairs come within the 1.47 m push zone, seven within 0.3 m). From about 3 s the
//! fleet passes through one another's push zones, whose β rises from nothing to a push
//! of several g within a few centimetres; F̂ swings between the tilt limits every few
//! tens of milliseconds and the body rates reach 10–20 rad/s. Controller 4's attitude
//! gains (k3 = k4 = 1, thesis §4.5.3) leave the attitude to the inverse model's feedforward
//! τ = Ĵ(α̇_ω + …): the feedback corrects an attitude error at about 1 rad/s. In that
//! phase the estimates 1/Ĵ swing from bound to bound of their projection (the update
//! θ̂̇1k = γ1ω ω_ek τ_k sees torques of newton-metres), the feedforward is then off by a
//! factor of two either way, and nothing pulls the attitude back in time. Measured on
//! c4-takeoff-16, seeds 1–120: 28 runs with a vehicle that tips past 90° or falls (its
//! 1/m̂ driven to its ceiling by the same attitude errors, so that T = ‖F‖/θ̂1 no
//! longer holds it up); with the true inertia constant, known and not adapted, the same
//! violent phase loses no vehicle in seeds 1–20.
//!
//! So during the take-off the attitude loop may run with gains k3(t), k4(t) of its own,
//! stiff enough for the feedback to hold the attitude whatever the inverse model, and
//! return to the law's over `fade_s` after the reference has: with the smooth step
//! h(t; T_e, T_e + T_f) of Lemma 2.1 (T_e = `Takeoff::end_s`, T_f = `fade_s`) and
//! k = [`controller.attitude`]'s gains, k_T the take-off's,
//!   k(t) = k + (k_T − k)(1 − h),   k̇3(t) = −(k3_T − k3) h′.
//! The thesis's rotational argument (module `attitude`, `adaptive_attitude`) never uses
//! that k3, k4 are constant: with α_ω = −k3(t)Gᵀq_e + R(Q_e)ᵀω_d and the exact
//! α̇_ω, which gains the term −k̇3 Gᵀq_e (`AttitudeTracking::scheduled`),
//!   V̇4 = −k3(t)‖Gᵀq_e‖² − k4(t)‖ω_e‖²
//! at every instant, the parameter terms cancel as before, and from T_e + T_f on the
//! gains are the thesis's exactly.
//!
//! Off (no `[controller.takeoff]`), the controller never builds one: the law is the
//! thesis's bit for bit; without `[controller.takeoff.attitude]` the attitude gains are
//! the law's throughout.

use nalgebra::Vector3;
use swarm_schemas::scenario::Takeoff;

use super::attitude::AttitudeGains;
use super::smooth_step::smooth_step;
use crate::reference::ReferencePoint;

/// One vehicle's take-off: the spec and, once started, t₀ and e₀.
#[derive(Debug, Clone, PartialEq)]
pub struct TakeoffReference {
    spec: Takeoff,
    start: Option<(f64, Vector3<f64>)>,
}

impl TakeoffReference {
    pub fn new(spec: Takeoff) -> Self {
        TakeoffReference { spec, start: None }
    }

    /// The reference to track at `time_s` for a vehicle at `position` whose law's
    /// reference is `reference`: r = p_d + D e₀ with its exact rates (module doc).
    /// `formed` says whether `reference` is the formation's; a follower that has not yet
    /// heard its leader tracks the hold point it is given, and its take-off starts at
    /// its first step that has.
    pub fn shape(
        &mut self,
        time_s: f64,
        position: &Vector3<f64>,
        formed: bool,
        reference: ReferencePoint,
    ) -> ReferencePoint {
        if self.start.is_none() && !formed {
            return reference;
        }
        let (t0, offset) = *self
            .start
            .get_or_insert((time_s, position - reference.position));
        let t = time_s - t0;
        let Takeoff {
            climb_s,
            horizontal_from_s,
            horizontal_s,
            ..
        } = self.spec;
        if t >= self.spec.end_s() {
            return reference;
        }
        let v = smooth_step(t, 0.0, climb_s);
        let h = smooth_step(t, horizontal_from_s, horizontal_from_s + horizontal_s);
        // D = diag(1 − h_h, 1 − h_h, 1 − h_v), Ḋ = −diag(h_h′, …), D̈ = −diag(h_h″, …).
        let weight = Vector3::new(h.complement, h.complement, v.complement);
        let rate = -Vector3::new(h.d1, h.d1, v.d1);
        let curvature = -Vector3::new(h.d2, h.d2, v.d2);
        ReferencePoint {
            position: reference.position + weight.component_mul(&offset),
            velocity: reference.velocity + rate.component_mul(&offset),
            acceleration: reference.acceleration + curvature.component_mul(&offset),
            ..reference
        }
    }

    /// The attitude gains at `time_s` for a law whose own are `law`, with k̇3 (module
    /// doc); `None` without `[controller.takeoff.attitude]`. Before the take-off has
    /// started (a follower that has not heard its leader) the take-off's gains hold.
    pub fn attitude_gains(&self, time_s: f64, law: AttitudeGains) -> Option<(AttitudeGains, f64)> {
        let spec = self.spec.attitude?;
        let t = self.start.map_or(0.0, |(t0, _)| time_s - t0);
        let end = self.spec.end_s();
        if t >= self.spec.over_s() {
            return Some((law, 0.0));
        }
        let h = smooth_step(t, end, end + spec.fade_s);
        let gains = AttitudeGains {
            k3: law.k3 + (spec.k3 - law.k3) * h.complement,
            k4: law.k4 + (spec.k4 - law.k4) * h.complement,
        };
        Some((gains, -(spec.k3 - law.k3) * h.d1))
    }
}

#[cfg(test)]
mod tests;
