//! `[safety_filter]`: numbers in range, a braking deceleration the vehicles have in every
//! direction, an acceleration bound exactly on point masses, and only on the laws that
//! avoid neighbours; with `delay_aware`, the bounds its guarantee rests on.

use super::{Checker, Range};
use crate::scenario::comm::{ChannelName, Jitter};
use crate::scenario::{ControllerSpec, DelayAwareSpec, SafetyFilterSpec, Scenario, VehicleModel};

/// `safety_filter.braking_m_s2`; the vehicle's limits bound it further.
const BRAKING_M_S2: Range = Range::new(0.01, 100.0, "m/s²");
/// `safety_filter.rate_1_s`.
const RATE_1_S: Range = Range::new(0.01, 1e3, "1/s");
/// `safety_filter.margin_m`.
const MARGIN_M: Range = Range::new(0.0, 10.0, "m");
/// `safety_filter.max_acceleration_m_s2` and `safety_filter.delay_aware.acceleration_m_s2`.
const MAX_ACCELERATION_M_S2: Range = Range::new(0.01, 1e3, "m/s²");
/// `safety_filter.delay_aware.max_age_s`.
const MAX_AGE_S: Range = Range::new(0.0, 10.0, "s");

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
    if let Some(delay) = &f.delay_aware {
        check_delay_aware(c, s, f, delay);
    }
}

/// `[safety_filter.delay_aware]`: a bounded age and acceleration, measured velocities, a
/// neighbour timeout that keeps every state the guarantee covers, and a command link whose
/// delay is bounded (every command delivered, within its latency and a uniform jitter).
fn check_delay_aware(c: &mut Checker, s: &Scenario, f: &SafetyFilterSpec, d: &DelayAwareSpec) {
    let key = "safety_filter.delay_aware";
    c.range(&format!("{key}.max_age_s"), d.max_age_s, MAX_AGE_S);
    if let Some(a) = d.acceleration_m_s2 {
        let at = format!("{key}.acceleration_m_s2");
        if c.range(&at, a, MAX_ACCELERATION_M_S2) && 2.0 * a < f.braking_m_s2 {
            c.fail(
                at,
                format!(
                    "({a} m/s²) must be at least half of safety_filter.braking_m_s2 ({} m/s²): each vehicle brakes with half of it, inside its own bound",
                    f.braking_m_s2
                ),
            );
        }
    }
    if !s.controller.measures_linear_velocity() {
        c.fail(
            key,
            format!(
                "needs measured velocities to bound where a neighbour can be; {} estimates them",
                s.controller.name()
            ),
        );
    }
    let Some(comm) = &s.comm else { return };
    if comm.models_states() && comm.neighbour_timeout_s() < d.max_age_s {
        c.fail(
            "comm.neighbour_timeout_s",
            format!(
                "({} s) must be at least safety_filter.delay_aware.max_age_s ({} s): a neighbour whose state the guarantee covers must not be forgotten",
                comm.neighbour_timeout_s(),
                d.max_age_s
            ),
        );
    }
    if let Some(link) = &comm.command {
        let unbounded = link.loss > 0.0
            || link.burst.is_some()
            || link.rate_hz.is_some()
            || matches!(link.jitter, Some(j) if !matches!(j, Jitter::Uniform { .. }));
        if unbounded {
            c.fail(
                "comm.command",
                "must deliver every command within a bounded delay for safety_filter.delay_aware (a latency and a uniform jitter; no loss, burst, rate limit or unbounded jitter): a command that does not arrive leaves the last one in force for as long as it likes",
            );
        }
    }
    let on_commands =
        |channel: ChannelName| matches!(channel, ChannelName::All | ChannelName::Command);
    if comm
        .overrides
        .iter()
        .any(|o| on_commands(o.selector().channel))
        || comm.blackouts.iter().any(|b| on_commands(b.channel))
    {
        c.fail(
            "comm.command",
            "may not have overrides or blackouts with safety_filter.delay_aware: the command delay the barrier allows for is the channel's own",
        );
    }
}

#[cfg(test)]
mod tests;
