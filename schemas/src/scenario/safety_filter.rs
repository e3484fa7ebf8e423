//! `[safety_filter]`: the option, open to every formation law, that keeps the safety
//! radius with the acceleration the vehicle really has (the thesis's avoidance proof
//! assumes unbounded acceleration; DESIGN.md). The filter itself is module
//! `safety_filter` of the agent crate, which has the derivation.

use serde::{Deserialize, Serialize};

use super::ThrustLimits;
use crate::GRAVITY_M_S2;

/// `[safety_filter]`: a control-barrier-function filter on each vehicle's commanded
/// acceleration, one braking-distance barrier per perceived neighbour,
/// h = √(2 a_b (‖p_ij‖ − D)) + p_ijᵀv_ij/‖p_ij‖ with D = `avoidance.safety_radius_m` +
/// `margin_m`, each vehicle of a pair taking half of the pair's constraint. Absent: the
/// thesis's law exactly (with the thrust limits of `[controller.attitude.limits]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyFilterSpec {
    /// a_b, the relative deceleration a pair is assumed able to brake with, m/s²: in
    /// [0.01, 100], each vehicle bringing half. At most twice the acceleration the
    /// vehicle has in every direction: on quadrotors
    /// min(g − f_min, f_max − g, g sin θ_max) of the thrust limits (6.31 m/s² for the
    /// shipped 0.3 g, 2 g, 40°), on point masses `max_acceleration_m_s2`. The shipped
    /// files take half of that bound and leave the rest to the inner loop's lag.
    pub braking_m_s2: f64,
    /// γ of the barrier condition ḣ ≥ −γ h, 1/s: in [0.01, 1000]. Small: the filter acts
    /// early and gently; large: late, up to the braking limit. 2–10 in the shipped files.
    pub rate_1_s: f64,
    /// Distance added to the safety radius in the barrier, m: in [0, 10]. It covers
    /// what the barrier's model leaves out: the attitude that has to turn before a
    /// quadrotor's force acts, perception delays.
    pub margin_m: f64,
    /// The bound on a point mass's commanded acceleration ‖F‖, m/s²: in [0.01, 1000];
    /// required on point-mass fleets (the thesis leaves F unbounded, and the filter needs
    /// a bound to be honest), refused on quadrotors, whose bound is their thrust limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceleration_m_s2: Option<f64>,
}

impl ThrustLimits {
    /// The radius of the largest ball of accelerations around hover that the limits
    /// admit, m/s²: the acceleration a quadrotor has in every direction at once,
    /// min(g − f_min, f_max − g, g sin θ_max) (the distances from F = g e3 to the floor,
    /// the norm bound and the tilt cone).
    pub fn guaranteed_acceleration_m_s2(&self) -> f64 {
        (GRAVITY_M_S2 - self.min_vertical_m_s2)
            .min(self.max_m_s2 - GRAVITY_M_S2)
            .min(GRAVITY_M_S2 * self.max_tilt_rad.sin())
    }
}
