//! `[safety_filter]`: numbers in range, a braking deceleration the vehicles have in every
//! direction, an acceleration bound exactly on point masses, and only on the laws that
//! avoid neighbours.

use super::{Checker, Range};
use crate::scenario::{ControllerSpec, SafetyFilterSpec, Scenario, VehicleModel};

/// `safety_filter.braking_m_s2`; the vehicle's limits bound it further.
const BRAKING_M_S2: Range = Range::new(0.01, 100.0, "m/s²");
/// `safety_filter.rate_1_s`.
const RATE_1_S: Range = Range::new(0.01, 1e3, "1/s");
/// `safety_filter.margin_m`.
const MARGIN_M: Range = Range::new(0.0, 10.0, "m");
/// `safety_filter.max_acceleration_m_s2`.
const MAX_ACCELERATION_M_S2: Range = Range::new(0.01, 1e3, "m/s²");

pub(super) fn check_safety_filter(c: &mut Checker, s: &Scenario, f: &SafetyFilterSpec) {
    if matches!(
        s.controller,
        ControllerSpec::Ch3Euler(_) | ControllerSpec::Ch3Quaternion(_)
    ) {
        c.fail(
            "safety_filter",
            format!(
                "is for the formation laws c1–c5 and se3; {} steers one vehicle with no neighbours to keep apart from",
                s.controller.name()
            ),
        );
        return;
    }
    c.range("safety_filter.rate_1_s", f.rate_1_s, RATE_1_S);
    if c.range("safety_filter.margin_m", f.margin_m, MARGIN_M) {
        let barrier = s.avoidance.safety_radius_m + f.margin_m;
        if barrier >= s.sensing.radius_m {
            c.fail(
                "safety_filter.margin_m",
                format!(
                    "puts the barrier's distance, safety_radius_m + margin_m = {barrier} m, at or beyond sensing.radius_m ({} m): a neighbour must be seen before it is that close",
                    s.sensing.radius_m
                ),
            );
        }
    }
    let key = "safety_filter.max_acceleration_m_s2";
    let available = match (&s.fleet.model, f.max_acceleration_m_s2) {
        (VehicleModel::PointMass(_), Some(a)) => {
            c.range(key, a, MAX_ACCELERATION_M_S2).then_some((a, key))
        }
        (VehicleModel::PointMass(_), None) => {
            c.fail(
                key,
                "is required on point-mass fleets: the bound on ‖F‖ the filter keeps and brakes within",
            );
            None
        }
        (VehicleModel::Quadrotor(_), Some(_)) => {
            c.fail(
                key,
                "is for point masses; a quadrotor's bound is its controller's thrust limits (controller.attitude.limits, or controller.limits for se3)",
            );
            None
        }
        (VehicleModel::Quadrotor(_), None) => s
            .controller
            .thrust_limits()
            .map(|(l, key)| (l.guaranteed_acceleration_m_s2(), key)),
    };
    if c.range("safety_filter.braking_m_s2", f.braking_m_s2, BRAKING_M_S2)
        && let Some((available, from)) = available
        && f.braking_m_s2 > 2.0 * available
    {
        c.fail(
            "safety_filter.braking_m_s2",
            format!(
                "({} m/s²) must be at most twice the acceleration each vehicle has in every direction, 2 × {available:.4} m/s² from {from}: each vehicle of a pair brakes with half",
                f.braking_m_s2
            ),
        );
    }
}

#[cfg(test)]
mod tests;
