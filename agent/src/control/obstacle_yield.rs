//! The obstacle push yielding to the vehicle's reference (`avoidance.two_sided.obstacle_yield_m`
//! = R): where the formation puts a reference inside an obstacle's push zone, the push
//! of (4.168) fades out over the last R metres before the reference's distance from the
//! surface, so the reference is an equilibrium of the law instead of a point the push
//! holds the vehicle off. Not in the thesis; without the option this module is not
//! called and the push is the thesis's.
//!
//! Why. β_o of (4.168)/(4.169) is a function of the vehicle's distance d_v to the surface
//! alone. A reference at d_r inside the push zone (safety < d_r < the zone's edge) has
//! β′_o ≠ 0 there, so p = p_d is no equilibrium: V1 of (4.173) is least where
//! p_e = −β′_o p_io, with the vehicle held farther out than its reference by up to the
//! reference's depth in the zone (c5-obstacles-goal: five vehicles 0.14–0.49 m off).
//!
//! The term. With α = ½ d_v², ρ = ½ d_r² (the reference's own distance to the same
//! obstacle, measured like the vehicle's), σ = ½‖p_e‖², D = e − s the push zone's depth
//! (s the safety radius, e the zone's edge) and smooth steps h of Lemma 2.1,
//!   β̃_o = (1 − y) β_o,   y = W(d_r) · h(d_v − d_r; −R, 0) · b(σ),
//!   W = h(d_r; s + R, s + 2R),   b = 1 − h(σ; ½D², ½(2D)²).
//! h(d_v − d_r) is 0 closer than d_r − R and 1 from d_r on: the vehicle feels the thesis's
//! push wherever it is more than R nearer the surface than its reference, a push fading
//! to nothing over the next R, and nothing at or beyond its reference's distance. W
//! switches the yield off for references too near the surface: none within s + R, all of
//! it from s + 2R. b confines it to the vehicle's own approach: all of it within D of the
//! reference (which holds every point the thesis's push holds a vehicle at: p_e =
//! −β′ p_io leaves it farther out than its reference, inside the zone), none beyond 2D, so
//! a vehicle passing an obstacle far from its reference (arriving at speed, or with its
//! reference on another side) meets the thesis's push, not a zone squeezed into R.
//!
//! What it keeps. (i) The thesis's push wherever the vehicle is within the safety radius
//! of a surface: y > 0 needs W > 0, so d_r > s + R, and h > 0, so d_v > d_r − R > s.
//! β̃ = β there and wherever d_v ≤ d_r − R, so the barrier (β = 1/α below α^S, growing
//! without bound towards the surface) is the thesis's, and the bound on V2 that keeps the
//! vehicle off the surface bounds the same function there. (ii) Nothing towards the
//! surface: ∇_p β̃ = β̃′ p_io + β̃_σ p_e with β̃′ = (1 − y) β′ − y_α β ≤ 0 (β′ ≤ 0 ≤ β,
//! 0 ≤ y ≤ 1, y_α ≥ 0) and β̃_σ = −y_σ β ≥ 0 (b′ ≤ 0): the first term still pushes along
//! p_io, the second draws the vehicle towards its reference, which lies more than s + R
//! from the surface; 0 ≤ β̃ ≤ β. (iii) The reference as equilibrium: at p = p_d with
//! W = 1, 1 − y = 0 and y_α = y_σ = 0 (h is flat at its ends), so the obstacle drops out
//! of Ω; with W < 1 (s + R < d_r < s + 2R) a push (1 − W) β′ is left, and within s + R
//! the thesis's whole push.
//!
//! What it does to the Lyapunov argument. V1 = Σ_i [½‖p_e‖² + ½ Σ_j β_ij + Σ_o β̃_io]
//! keeps ∇_p V1 = Ω with the obstacle's part of A now β̃′ p_io + β̃_σ p_e, and β̃ depends
//! on time through ρ (ρ̇ = p_roᵀ ṗ_d, p_ro the reference's distance vector: ∇ρ = p_ro as
//! for p_io) and through σ (∂σ/∂p_d = −p_e). The σ part of ∂β̃/∂t, −β̃_σ p_eᵀ ṗ_d,
//! cancels the β̃_σ p_eᵀ ṗ_d that the new term of A adds to Aᵀ ṗ_d, so, as in module
//! `formation_c5`,
//!   V̇2 = −Σ (k1‖Ω‖² + k2‖v_e‖²) + Σ_i [A′_iᵀ ṗ_di − Σ_o β_io y_ρ,io ρ̇_io],
//! A′ = A without the β̃_σ p_e terms and y_ρ = ∂y/∂ρ. The new residual vanishes for a
//! reference at rest relative to the obstacle and wherever the vehicle is not in the
//! fading shell (d_r − R, d_r) of a reference with W > 0; it is negative while the
//! reference nears the surface (the shell moves in and lowers β̃) and positive while it
//! recedes, the same kind of term as the thesis's own Aᵀ ṗ_d. The law keeps Ω̇ exact, the
//! reference's motion included: with ∂ for partial derivatives in (α, ρ, σ),
//!   d/dt β̃′ = ∂_α β̃′ α̇ + ∂_ρ β̃′ ρ̇ + ∂_σ β̃′ σ̇,   ∂_α β̃′ = (1 − y) β″ − 2 y_α β′ − y_αα β,
//!   ∂_ρ β̃′ = −y_ρ β′ − y_αρ β,   ∂_σ β̃′ = −y_σ β′ − y_ασ β,
//!   d/dt β̃_σ = −(y_ασ β + y_σ β′) α̇ − y_ρσ β ρ̇ − y_σσ β σ̇,
//! with y = g b, g(d_v, d_r) = W(d_r) h(d_v − d_r) taken to α and ρ by d = √(2α):
//!   g_α = g_v / d_v,  g_αα = (g_vv − g_v / d_v) / d_v²,  g_ρ = g_r / d_r,
//!   g_αρ = g_vr / (d_v d_r),   g_v = W h′,  g_vv = W h″,  g_r = W′ h − W h′,
//!   g_vr = W′ h′ − W h″.
//!
//! Limits. The shell is steep: β̃ falls from β(d_r − R) to 0 over R, so its curvature
//! is of order β h″/R², well above the thesis's push at the same depth, and above what the
//! sampled loop (F carries k1 Ȧ, the Hessian times v) holds at 500 Hz with k1 = 2 once a
//! vehicle is driven into the shell at speed. Measured on c5-obstacles-goal's formation:
//! with the shipped grid every vehicle stays 0.48 m or more from a surface; with the grid
//! of obstacle seed 1, where vehicles are wedged between cylinders, one is driven into a
//! shell at 1 m/s and thrown out at 200 m/s (0.18 m from a surface with R = 0.1 m, crashes
//! with R = 0.12 and 0.14 m). The continuous-time argument above does not cover that.
//!
//! The circulation (module `circulation`) follows the push it turns: C_o is built on β̃′,
//! so it too vanishes at the reference and stays at most κ times the push along p_io.

use super::avoidance::Potential;
use super::smooth_step::smooth_step;

/// One obstacle's term of A, β̃′ p_io: the potential β̃ (the vehicle's share of V1), its
/// derivative in α, and that derivative's rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstaclePush {
    pub value: f64,
    /// ∂β̃/∂α; negative pushes away from the surface.
    pub d1: f64,
    /// d/dt ∂β̃/∂α, with the reference's motion.
    pub d1_rate: f64,
}

impl ObstaclePush {
    /// The thesis's push β of (4.168) at α̇ = `alpha_rate`.
    pub fn thesis(beta: &Potential, alpha_rate: f64) -> Self {
        ObstaclePush {
            value: beta.value,
            d1: beta.d1,
            d1_rate: beta.d2 * alpha_rate,
        }
    }
}

/// The yielding push: β̃′ p_io + ∂β̃/∂σ p_e, the second term (towards the reference) from
/// the ball's edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yielded {
    pub push: ObstaclePush,
    /// ∂β̃/∂σ, ≥ 0: with p_e in Ω, it draws the vehicle towards its reference.
    pub error_d1: f64,
    /// Its rate.
    pub error_d1_rate: f64,
}

/// Where the vehicle and its reference are from one obstacle and from each other, in
/// α = ½ d² units, with their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearances {
    /// α = ½ d_v² and α̇.
    pub vehicle: f64,
    pub vehicle_rate: f64,
    /// ρ = ½ d_r² and ρ̇.
    pub reference: f64,
    pub reference_rate: f64,
    /// σ = ½‖p_e‖² and σ̇.
    pub error: f64,
    pub error_rate: f64,
}

/// The yield of width R for a safety radius s and a push zone of depth D (module doc):
/// distances in metres, the ball in σ units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleYield {
    /// R.
    width: f64,
    /// s + R: a reference this near a surface, or nearer, gets no yield.
    none: f64,
    /// s + 2R: from here on, the whole yield.
    whole: f64,
    /// ½ D², ½ (2D)²: the ball's whole and outer radii.
    ball: (f64, f64),
}

impl ObstacleYield {
    /// The yield of width `width_m` for a safety radius of `safety_m` and a push zone that
    /// ends `edge_m` from the surface.
    pub fn new(width_m: f64, safety_m: f64, edge_m: f64) -> Self {
        let depth = edge_m - safety_m;
        ObstacleYield {
            width: width_m,
            none: safety_m + width_m,
            whole: safety_m + 2.0 * width_m,
            ball: (0.5 * depth * depth, 2.0 * depth * depth),
        }
    }

    /// β̃ of the thesis's push `beta` at `at`; `None` where y vanishes with all its
    /// derivatives (the vehicle more than R nearer the surface than its reference or
    /// beyond the ball, or the reference within s + R of the surface): there β̃ is β.
    pub fn push(&self, beta: &Potential, at: &Clearances) -> Option<Yielded> {
        let d_r = (2.0 * at.reference).sqrt();
        if d_r <= self.none || at.error >= self.ball.1 {
            return None;
        }
        let d_v = (2.0 * at.vehicle).sqrt();
        if d_v - d_r <= -self.width {
            return None;
        }
        let w = smooth_step(d_r, self.none, self.whole);
        let h = smooth_step(d_v - d_r, -self.width, 0.0);
        let ball = smooth_step(at.error, self.ball.0, self.ball.1);
        // g(d_v, d_r) = W h and its derivatives in d_v (v) and d_r (r).
        let g = w.value * h.value;
        let (g_v, g_vv) = (w.value * h.d1, w.value * h.d2);
        let g_r = w.d1 * h.value - g_v;
        let g_vr = w.d1 * h.d1 - g_vv;
        // In α and ρ (d = √(2α)).
        let g_a = g_v / d_v;
        let g_aa = (g_vv - g_v / d_v) / (d_v * d_v);
        let g_p = g_r / d_r;
        let g_ap = g_vr / (d_v * d_r);
        // y = g b, b = 1 − h(σ; ½D², 2D²), b′ = −h′, b″ = −h″.
        let b = ball.complement;
        let (b1, b2) = (-ball.d1, -ball.d2);
        // 1 − y = (1 − g) + g (1 − b), with 1 − g = (1 − W) + W (1 − h): exact where all
        // are 1.
        let keep = w.complement + w.value * h.complement + g * ball.value;
        let (y_a, y_aa, y_p, y_ap) = (g_a * b, g_aa * b, g_p * b, g_ap * b);
        let (y_s, y_as, y_ps, y_ss) = (g * b1, g_a * b1, g_p * b1, g * b2);
        let (b0, b_1, b_2) = (beta.value, beta.d1, beta.d2);
        let (a_rate, p_rate, s_rate) = (at.vehicle_rate, at.reference_rate, at.error_rate);
        Some(Yielded {
            push: ObstaclePush {
                value: keep * b0,
                d1: keep * b_1 - y_a * b0,
                d1_rate: (keep * b_2 - 2.0 * y_a * b_1 - y_aa * b0) * a_rate
                    - (y_p * b_1 + y_ap * b0) * p_rate
                    - (y_s * b_1 + y_as * b0) * s_rate,
            },
            error_d1: -y_s * b0,
            error_d1_rate: -(y_as * b0 + y_s * b_1) * a_rate
                - y_ps * b0 * p_rate
                - y_ss * b0 * s_rate,
        })
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use swarm_schemas::scenario::Cylinder;

    use super::*;
    use crate::control::avoidance::TwoSidedAvoidance;
    use crate::control::neighbourhood::{Avoidance, LeaderFollowerAvoidance};
    use crate::reference::ReferencePoint;

    /// c5-obstacles-goal's push zone (safety 0.3 m, δ = 0.5: out to 1.044 m) and a yield
    /// of 0.08 m: none for references within 0.38 m of a surface, all of it from 0.46 m,
    /// in a ball of 0.744 m round the reference, none beyond 1.489 m.
    fn push() -> TwoSidedAvoidance {
        TwoSidedAvoidance::new(0.3, 10.0, 0.5, 1.0)
    }

    fn yielding() -> ObstacleYield {
        ObstacleYield::new(0.08, 0.3, 1.09_f64.sqrt())
    }

    fn alpha(d: f64) -> f64 {
        0.5 * d * d
    }

    /// β̃ for a vehicle at `d_v` and a reference at `d_r` (m) on the same normal, at rest.
    fn at(d_v: f64, d_r: f64) -> (ObstaclePush, f64) {
        let beta = push().push(alpha(d_v));
        let clearances = Clearances {
            vehicle: alpha(d_v),
            vehicle_rate: 0.0,
            reference: alpha(d_r),
            reference_rate: 0.0,
            error: alpha(d_v - d_r),
            error_rate: 0.0,
        };
        match yielding().push(&beta, &clearances) {
            None => (ObstaclePush::thesis(&beta, 0.0), 0.0),
            Some(y) => (y.push, y.error_d1),
        }
    }

    #[test]
    fn the_reference_is_an_equilibrium_and_nothing_pushes_beyond_it() {
        for d_r in [0.46, 0.5, 0.7, 0.9, 1.0] {
            for d_v in [d_r, d_r + 0.01, d_r + 0.2] {
                let (p, e) = at(d_v, d_r);
                assert_eq!((p.value, p.d1, e), (0.0, 0.0, 0.0), "{d_v} / {d_r}");
            }
            // R nearer the surface than the reference and beyond: the thesis's push.
            let d_v = d_r - 0.08;
            assert_eq!(
                at(d_v, d_r).0,
                ObstaclePush::thesis(&push().push(alpha(d_v)), 0.0)
            );
        }
    }

    #[test]
    fn a_reference_too_near_the_surface_keeps_the_thesis_push() {
        for d_r in [0.31, 0.35, 0.38] {
            for d_v in [0.31, d_r, 0.6, 0.9] {
                let beta = push().push(alpha(d_v));
                assert_eq!(at(d_v, d_r), (ObstaclePush::thesis(&beta, 0.0), 0.0));
            }
        }
        // Between s + R and s + 2R, part of the push is left at the reference.
        let beta = push().push(alpha(0.42));
        let (p, _) = at(0.42, 0.42);
        assert!(p.d1 < 0.0 && p.d1 > beta.d1, "{} vs {}", p.d1, beta.d1);
    }

    #[test]
    fn it_pushes_no_more_than_the_thesis_and_only_outside_the_safety_radius() {
        for i in 0..80 {
            let d_r = 0.3 + 0.01 * i as f64;
            for k in 1..130 {
                // From inside the safety radius (0.3 m) to beyond the zone.
                let d_v = 0.2 + 0.01 * k as f64;
                let beta = push().push(alpha(d_v));
                let (p, e) = at(d_v, d_r);
                assert!(p.d1 <= 0.0, "pulls at {d_v} / {d_r}: {}", p.d1);
                assert!(e >= 0.0, "away from the reference at {d_v} / {d_r}: {e}");
                assert!(
                    (0.0..=beta.value).contains(&p.value),
                    "β̃ {} vs β {} at {d_v} / {d_r}",
                    p.value,
                    beta.value
                );
                if d_v <= 0.3 || d_v <= d_r - 0.08 || d_r <= 0.38 {
                    assert_eq!((p, e), (ObstaclePush::thesis(&beta, 0.0), 0.0));
                }
            }
        }
    }

    const POST: Cylinder = Cylinder {
        centre_m: [1.0, -2.0],
        radius_m: 0.8,
        height_m: 3.0,
    };

    fn field_with(obstacle_yield: Option<ObstacleYield>) -> Avoidance {
        Avoidance::LeaderFollower(LeaderFollowerAvoidance {
            pairs: push(),
            pull: false,
            pull_partners: Vec::new(),
            obstacles: vec![POST],
            circulation: 1.0,
            obstacle_yield,
        })
    }

    fn moving(position: Vector3<f64>, velocity: Vector3<f64>) -> ReferencePoint {
        ReferencePoint {
            position,
            velocity,
            acceleration: Vector3::zeros(),
            heading: 0.0,
            heading_rate: 0.0,
            heading_acceleration: 0.0,
        }
    }

    /// A point `d` m out from the post's side wall at bearing `phi`, mid-height.
    fn beside(d: f64, phi: f64) -> Vector3<f64> {
        let e = Vector3::new(phi.cos(), phi.sin(), 0.0);
        Vector3::new(POST.centre_m[0], POST.centre_m[1], -1.5) + (POST.radius_m + d) * e
    }

    #[test]
    fn the_field_is_the_gradient_of_its_potential_and_its_rate_is_exact() {
        let a = field_with(Some(yielding()));
        let (v, rv) = (
            Vector3::new(0.3, -0.25, 0.1),
            Vector3::new(-0.2, 0.15, 0.05),
        );
        let mut exercised = 0;
        // Vehicles in the fading shell, nearer and farther, beside and off the ball's
        // edge; references in the coming-in band and beyond.
        for (d_v, d_r, phi_r, lift) in [
            (0.45, 0.5, 0.1, 0.0),
            (0.40, 0.45, 0.05, 0.1),
            (0.43, 0.44, -0.3, 0.0),
            (0.8, 0.85, 0.2, 0.3),
            (0.6, 0.62, 0.9, 0.0),
            (0.95, 1.0, 0.0, -0.2),
        ] {
            let (p0, r0) = (
                beside(d_v, 0.0),
                beside(d_r, phi_r) + Vector3::new(0.0, 0.0, lift),
            );
            let state = |t: f64| a.field(&(p0 + t * v), &v, &moving(r0 + t * rv, rv), &[]);
            let now = state(0.0);
            let h = 1e-7;
            let rate = (state(h).push - state(-h).push) / (2.0 * h);
            assert!(
                (rate - now.rate).norm() <= 1e-5 * now.rate.norm().max(1.0),
                "at {d_v} / {d_r}: rate {} vs {rate}",
                now.rate
            );
            // Ω's avoidance part is ∇_p of the potential, with the circulation (⟂ ∇β̃)
            // taken out: compare along the wall's normal and the vertical.
            let r = moving(r0, rv);
            let potential = |p: Vector3<f64>| a.field(&p, &v, &r, &[]).potential;
            let normal = Vector3::new(1.0, 0.0, 0.0);
            for e in [normal, Vector3::z()] {
                let slope = (potential(p0 + h * e) - potential(p0 - h * e)) / (2.0 * h);
                assert!(
                    (slope - now.push.dot(&e)).abs() <= 1e-5 * now.push.norm().max(1.0),
                    "at {d_v} / {d_r} along {e}: ∂V {slope} vs A {}",
                    now.push.dot(&e)
                );
            }
            if now.potential != push().push(alpha(d_v)).value {
                exercised += 1;
            }
        }
        assert!(exercised >= 5, "the yield acted at {exercised} points");
    }

    #[test]
    fn far_from_its_reference_or_without_the_option_the_push_is_the_thesis() {
        let (p, v) = (beside(0.5, 0.0), Vector3::new(0.2, 0.1, 0.0));
        let thesis = field_with(None);
        // Beyond twice the zone's depth (1.489 m) from the reference, and with the
        // reference on the far side of the post.
        for r in [
            beside(0.6, 1.6),
            beside(0.6, 3.0),
            beside(0.5, 0.0) + Vector3::new(0.0, 1.6, 0.0),
        ] {
            let r = moving(r, Vector3::new(0.0, 0.3, 0.0));
            assert_eq!(
                field_with(Some(yielding())).field(&p, &v, &r, &[]),
                thesis.field(&p, &v, &r, &[])
            );
        }
    }
}
