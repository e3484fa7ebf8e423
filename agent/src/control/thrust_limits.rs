//! Bounds on the specific force F = (T/m) R_Qᵀ(Q_d) e3 that the translational loop may ask
//! for. Rotors only push, and the thesis's global results hold only while F3 > 0: taken
//! literally, (4.21) asks for F3 ≈ −19 m/s² early in the c1-goal climb and the vehicle
//! flips (DESIGN.md). The set of admissible forces
//!
//!   K = { F : F3 ≥ f_min, ‖(F1, F2)‖ ≤ F3 tan θ_max, ‖F‖ ≤ f_max }
//!
//! is convex. When the demand leaves it, the avoidance part keeps priority: with the
//! demand split as F = g e3 + F_avoid + F_track, we keep g e3 + F_avoid whole and scale
//! F_track by the largest s ∈ [0, 1] that stays inside K (the admissible s form an
//! interval because K is convex). Only when hover plus avoidance alone is inadmissible is
//! that clipped to K.

use nalgebra::Vector3;
use swarm_schemas::scenario::ThrustLimits;

/// Bisection steps for s: 2⁻⁴⁰ of the tracking demand is far below anything physical.
const BISECTION_STEPS: u32 = 40;

/// Whether `f` lies in K (with a rounding margin).
fn admissible(limits: &ThrustLimits, f: &Vector3<f64>) -> bool {
    let horizontal = f.xy().norm();
    let eps = 1e-12 * (1.0 + f.norm());
    f.z >= limits.min_vertical_m_s2 - eps
        && horizontal <= f.z * limits.max_tilt_rad.tan() + eps
        && f.norm() <= limits.max_m_s2 + eps
}

/// The nearest-in-spirit point of K: raise or cap the vertical part first (hover authority
/// before lateral motion), then shorten the horizontal part to the tilt and norm bounds.
pub fn clip(limits: &ThrustLimits, f: &Vector3<f64>) -> Vector3<f64> {
    let z = f.z.clamp(limits.min_vertical_m_s2, limits.max_m_s2);
    let reach =
        (z * limits.max_tilt_rad.tan()).min((limits.max_m_s2.powi(2) - z * z).max(0.0).sqrt());
    let horizontal = f.xy();
    let norm = horizontal.norm();
    let scale = if norm > reach { reach / norm } else { 1.0 };
    Vector3::new(horizontal.x * scale, horizontal.y * scale, z)
}

/// The admissible force for `base` = g e3 + F_avoid (kept) and `tracking` = F_track
/// (scaled down as needed).
pub fn limit(limits: &ThrustLimits, base: &Vector3<f64>, tracking: &Vector3<f64>) -> Vector3<f64> {
    let full = base + tracking;
    if admissible(limits, &full) {
        return full;
    }
    if !admissible(limits, base) {
        return clip(limits, base);
    }
    let (mut inside, mut outside) = (0.0, 1.0);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (inside + outside);
        if admissible(limits, &(base + tracking * mid)) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    base + tracking * inside
}

/// The force for `base` = F_avoid (kept) and `tracking` = F_track (scaled down as
/// needed) inside the ball ‖F‖ ≤ `max`: the same priority for a point mass's bounded
/// acceleration (`[safety_filter].max_acceleration_m_s2`), with s in closed form as the
/// positive root of ‖base + s·tracking‖ = max.
pub fn limit_norm(max: f64, base: &Vector3<f64>, tracking: &Vector3<f64>) -> Vector3<f64> {
    let full = base + tracking;
    if full.norm() <= max {
        return full;
    }
    let reach = base.norm();
    if reach >= max {
        return base * (max / reach);
    }
    // ‖b + s t‖² = max²: t·t s² + 2 b·t s + (b·b − max²) = 0, whose constant is negative,
    // so exactly one root is positive; it is below 1 since ‖b + t‖ > max.
    let (a, half_b, c) = (
        tracking.norm_squared(),
        base.dot(tracking),
        reach * reach - max * max,
    );
    let s = (-half_b + (half_b * half_b - a * c).sqrt()) / a;
    base + tracking * s.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests;
