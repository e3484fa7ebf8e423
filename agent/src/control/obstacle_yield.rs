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
//! reference's depth in the zone (c5-obstacles-goal: six vehicles 0.09–0.38 m off).
//!
//! The term. With α = ½ d_v², ρ = ½ d_r² (the reference's own distance to the same
//! obstacle, measured like the vehicle's), σ = ½‖p_e‖², D = e − s the push zone's depth
//! (s the safety radius, e the zone's edge) and smooth steps h of Lemma 2.1, the push
//! β′_o p_io of Ω becomes
//!   (1 − y) β′_o p_io,   y = W(d_r) · h(d_v − d_r; −R, 0) · b(σ),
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
//! The force yields, not the potential: scaling β_o itself by (1 − y) would make the
//! push fall from β′ to 0 and the potential from β to 0 over R, with a curvature of order
//! β h″/R² that the sampled loop (F carries k1 Ȧ, the curvature times v) does not hold at
//! 500 Hz with k1 = 2: with the formation of c5-obstacles-goal on the grid of obstacle
//! seed 1, a vehicle wedged between two cylinders and driven into a shell at 1 m/s was
//! thrown out at 200 m/s, 0.18 m from a surface (R = 0.1 m). Scaling β′ leaves a
//! curvature of order β′ h′/R, a few times the thesis's own at that depth; the same run
//! keeps every vehicle 0.41 m or more from a surface (R = 0.1 to 0.14 m).
//!
//! What it keeps. (i) The thesis's push wherever the vehicle is within the safety radius
//! of a surface: y > 0 needs W > 0, so d_r > s + R, and h > 0, so d_v > d_r − R > s.
//! (ii) A push, never a pull, and never more than the thesis's: 0 ≤ 1 − y ≤ 1, so the
//! term is (1 − y) times the thesis's, along p_io, away from the surface. (iii) The
//! reference as equilibrium: at p = p_d with W = 1, y = 1 and the obstacle drops out of Ω;
//! with W < 1 (s + R < d_r < s + 2R) a push (1 − W) β′ is left, and within s + R the
//! thesis's whole push.
//!
//! What it does to the Lyapunov argument. The yielded part Y_o = −y β′_o p_io is not a
//! gradient (y depends on p through σ as well as α), so V1 and V2 of (4.173), (4.178)
//! stay the thesis's, with β_o, and Y = Σ_o Y_o enters Ω like the circulation's C
//! (module `circulation`): with Ω = p_e + A + Y throughout (α_v = −k1 Ω + ṗ_d,
//! F = −k2 v_e + α̇_v − Ω) and ∇_p V1 = Ω − Y,
//!   V̇2 = −Σ (k1‖Ω‖² + k2‖v_e‖²) + Σ Aᵀ ṗ_d + Σ (k1 Ω − v_e)ᵀ Y.
//! The last term is the work the yield does against the barrier, trading it for the
//! tracking error: it vanishes within the safety radius, wherever the vehicle is more
//! than R nearer the surface than its reference, beyond 2D from the reference and for
//! references within s + R of a surface, and ‖Y_o‖ ≤ ‖β′_o p_io‖ with d_v > s where it
//! acts, so it is bounded; near the surface V2 bounds β_o as in the thesis. Where every
//! reference is clear of every push zone (W h b = 0 on the way there) the loop is the
//! thesis's. The law keeps Ω̇ exact, the reference's motion included:
//!   d/dt [(1 − y) β′] = (1 − y) β″ α̇ − β′ (y_α α̇ + y_ρ ρ̇ + y_σ σ̇),
//! with ρ̇ = p_roᵀ ṗ_d (p_ro the reference's distance vector: ∇ρ = p_ro as for p_io),
//! σ̇ = p_eᵀ ṗ_e, and y's derivatives from g(d_v, d_r) = W(d_r) h(d_v − d_r) by
//! d = √(2α): y_α = b W h′ / d_v, y_ρ = b (W′ h − W h′) / d_r, y_σ = g b′.
//!
//! The circulation follows the push it turns: C_o is built on (1 − y) β′, so it too
//! vanishes at the reference and stays at most κ times the push.

use super::avoidance::Potential;
use super::smooth_step::smooth_step;

/// One obstacle's term of A, β′ p_io with the thesis's β or the yielding (1 − y) β′: the
/// potential β (the vehicle's share of V1), the weight of p_io and its rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstaclePush {
    pub value: f64,
    /// β′, or (1 − y) β′; negative pushes away from the surface.
    pub d1: f64,
    /// Its rate, with the reference's motion.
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

    /// The yielding push for the thesis's `beta` at `at`; `None` where y vanishes with
    /// its derivatives (the vehicle more than R nearer the surface than its reference or
    /// beyond the ball, or the reference within s + R of the surface): there the push is
    /// the thesis's.
    pub fn push(&self, beta: &Potential, at: &Clearances) -> Option<ObstaclePush> {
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
        let (g, b) = (w.value * h.value, ball.complement);
        // 1 − y = (1 − W) + W (1 − h) + W h (1 − b): exact where all three are 1.
        let keep = w.complement + w.value * h.complement + g * ball.value;
        let y_a = b * w.value * h.d1 / d_v;
        let y_p = b * (w.d1 * h.value - w.value * h.d1) / d_r;
        let y_s = -g * ball.d1;
        Some(ObstaclePush {
            value: beta.value,
            d1: keep * beta.d1,
            d1_rate: keep * beta.d2 * at.vehicle_rate
                - beta.d1 * (y_a * at.vehicle_rate + y_p * at.reference_rate + y_s * at.error_rate),
        })
    }
}

#[cfg(test)]
mod tests;
