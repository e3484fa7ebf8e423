//! `[safety_filter]`: the option, open to every formation law, that keeps the safety
//! radius with the acceleration the vehicle really has (the thesis's avoidance proof
//! assumes unbounded acceleration; DESIGN.md). The filter itself is module
//! `safety_filter` of the agent crate, which has the derivation.

use serde::{Deserialize, Serialize};

use super::comm::Jitter;
use super::{Scenario, ThrustLimits};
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
    /// `[safety_filter.delay_aware]`: keep the barrier over everything a neighbour could
    /// have done since its state was measured and until the command acts. Absent: the
    /// barrier on the perceived states as they are (exact with perfect links).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_aware: Option<DelayAwareSpec>,
}

/// `[safety_filter.delay_aware]`: the delay-aware barrier (module `safety_filter` of the
/// agent crate derives it). Every vehicle's acceleration is bounded by
/// `acceleration_m_s2` — its own filter keeps it there, and it assumes the same of its
/// neighbours — so a state τ old puts the vehicle anywhere within ½Aτ² of where it was
/// headed and its velocity within Aτ of the one measured; the barrier holds for all of
/// those, over the command's delay too.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DelayAwareSpec {
    /// The oldest neighbour or own state the guarantee covers, s: in [0, 10]. With state
    /// channels, `comm.neighbour_timeout_s` must be at least this, so that no neighbour
    /// whose state is younger is forgotten. An older state is still used, as the same
    /// reachable set over its real age (the vehicle brakes away from everywhere the
    /// neighbour could be), without the guarantee.
    pub max_age_s: f64,
    /// A, the bound on every vehicle's acceleration ‖a‖, m/s²: in [0.01, 1000]. Default:
    /// the acceleration the vehicle has in every direction (quadrotors:
    /// [`ThrustLimits::guaranteed_acceleration_m_s2`]; point masses:
    /// `max_acceleration_m_s2`). Larger: more agile, but the reachable sets grow with A
    /// and the pairs keep further apart.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_m_s2: Option<f64>,
}

/// What the delay-aware barrier of a validated scenario works with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayBounds {
    /// The oldest state the guarantee covers, s.
    pub max_age_s: f64,
    /// A, m/s².
    pub acceleration_m_s2: f64,
    /// The longest a command takes from the agent to the vehicle, s: the command link's
    /// latency and jitter width (0 with a perfect link).
    pub command_delay_s: f64,
    /// How long a command stays in force, s: the control period.
    pub hold_s: f64,
}

impl Scenario {
    /// The delay-aware barrier's bounds, if `[safety_filter.delay_aware]` is given, on a
    /// validated scenario.
    pub fn delay_bounds(&self) -> Option<DelayBounds> {
        let filter = self.safety_filter?;
        let spec = filter.delay_aware?;
        let available = match (
            filter.max_acceleration_m_s2,
            self.controller.thrust_limits(),
        ) {
            (Some(a), _) => a,
            (None, Some((limits, _))) => limits.guaranteed_acceleration_m_s2(),
            (None, None) => return None,
        };
        let command = self.comm.as_ref().and_then(|c| c.command.as_ref());
        let command_delay_s = command.map_or(0.0, |link| {
            link.latency_s
                + match link.jitter {
                    Some(Jitter::Uniform { width_s }) => width_s,
                    _ => 0.0,
                }
        });
        Some(DelayBounds {
            max_age_s: spec.max_age_s,
            acceleration_m_s2: spec.acceleration_m_s2.unwrap_or(available),
            command_delay_s,
            hold_s: self.timing.control_period_s,
        })
    }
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
