//! A take-off phase for the adaptive laws (Controllers 3 and 4, `[controller.takeoff]`):
//! not in the thesis, whose fleets start in the air or close to their references.
//!
//! Why. From the ground, p_d is metres away (11 m for a 4 × 4 grid under c3-sine's
//! formation scaled to sixteen), so (4.93), (4.96) ask at once for an F̂ of several g,
//! nearly horizontal: the thrust limits keep hover and the avoidance part whole and cut
//! the tracking part, and the updates (4.97) and (4.109) see velocity errors of 10 m/s
//! that no parameter explains. Measured on scenarios/c3-takeoff-16.toml without the
//! option (seed 1, vehicle 7): 1/m̂ fell to its floor within 0.1 s, then ran to twice its
//! truth by 1 s; the avoidance of the grid's neighbours (1.5 m apart, inside the push
//! zone, where Σ_j β′_ij ≈ −5 makes the common height unstable) pushed the vehicles that
//! had climbed least back down until F3 sat at its floor f_min; three to five of sixteen
//! hit the ground in every seed 1–20.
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
//! Off (no `[controller.takeoff]`), the controller never builds one: the law is the
//! thesis's bit for bit.

use nalgebra::Vector3;
use swarm_schemas::scenario::Takeoff;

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
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: Takeoff = Takeoff {
        climb_s: 2.0,
        horizontal_from_s: 1.0,
        horizontal_s: 3.0,
    };

    /// A reference moving on a parabola, with exact rates.
    fn parabola(t: f64) -> ReferencePoint {
        ReferencePoint {
            position: Vector3::new(5.0 + 0.5 * t, 2.0 - 0.1 * t * t, -3.0 + 0.05 * t * t),
            velocity: Vector3::new(0.5, -0.2 * t, 0.1 * t),
            acceleration: Vector3::new(0.0, -0.2, 0.1),
            heading: 0.3 * t,
            heading_rate: 0.3,
            heading_acceleration: 0.0,
        }
    }

    fn shaped(start: &Vector3<f64>, t0: f64, t: f64) -> ReferencePoint {
        let mut takeoff = TakeoffReference::new(SPEC);
        takeoff.shape(t0, start, true, parabola(t0));
        takeoff.shape(t, start, true, parabola(t))
    }

    #[test]
    fn starts_at_the_vehicle_and_ends_on_the_reference_exactly() {
        let start = Vector3::new(1.0, -1.0, 0.0);
        let first = shaped(&start, 0.5, 0.5);
        assert_eq!(first.position, start);
        assert_eq!(first.velocity, parabola(0.5).velocity, "h′ vanishes at t₀");
        assert_eq!(
            first.heading,
            parabola(0.5).heading,
            "the heading is left alone"
        );
        for t in [4.5, 4.6, 30.0] {
            assert_eq!(shaped(&start, 0.5, t), parabola(t), "over at {t}");
        }
    }

    #[test]
    fn climbs_before_it_moves_over() {
        let start = Vector3::new(1.0, -1.0, 0.0);
        // Before horizontal_from_s the horizontal offset is whole, the vertical fading.
        let r = shaped(&start, 0.0, 0.9);
        let p = parabola(0.9);
        assert!(
            ((r.position - p.position).xy() - (start - parabola(0.0).position).xy()).norm() < 1e-12
        );
        assert!(r.position.z < start.z - 0.5, "{}", r.position.z);
        // After climb_s the height is the reference's.
        assert_eq!(
            shaped(&start, 0.0, 2.5).position.z,
            parabola(2.5).position.z
        );
    }

    #[test]
    fn rates_are_the_derivatives_of_the_shaped_reference() {
        let start = Vector3::new(1.0, -1.0, 0.0);
        let e = 1e-5;
        for i in 1..90 {
            let t = 0.05 * f64::from(i);
            let (before, at, after) = (
                shaped(&start, 0.0, t - e),
                shaped(&start, 0.0, t),
                shaped(&start, 0.0, t + e),
            );
            let velocity = (after.position - before.position) / (2.0 * e);
            let acceleration = (after.velocity - before.velocity) / (2.0 * e);
            assert!(
                (velocity - at.velocity).norm() < 1e-6 * (1.0 + at.velocity.norm()),
                "ṙ at {t}"
            );
            assert!(
                (acceleration - at.acceleration).norm() < 1e-5 * (1.0 + at.acceleration.norm()),
                "r̈ at {t}"
            );
        }
    }

    #[test]
    fn a_follower_waits_for_its_leader() {
        let mut takeoff = TakeoffReference::new(SPEC);
        let start = Vector3::new(1.0, -1.0, 0.0);
        let hold = ReferencePoint {
            position: start,
            ..parabola(0.0)
        };
        assert_eq!(takeoff.shape(0.0, &start, false, hold), hold);
        // Heard at 0.2 s: the offset is taken then, and the clock starts then.
        assert_eq!(
            takeoff.shape(0.2, &start, true, parabola(0.2)).position,
            start
        );
        assert_ne!(
            takeoff.shape(4.1, &start, true, parabola(4.1)),
            parabola(4.1)
        );
        // Over at 0.2 + 4 s; a later loss of the leader does not restart it.
        assert_eq!(
            takeoff.shape(4.2, &start, true, parabola(4.2)),
            parabola(4.2)
        );
        assert_eq!(
            takeoff.shape(4.3, &start, false, parabola(4.3)),
            parabola(4.3)
        );
    }
}
