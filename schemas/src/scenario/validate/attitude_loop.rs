//! `[controller.attitude]`: gains in range, thrust limits that allow hovering and
//! descending, and a command filter the control period can integrate.

use super::range::GAIN_1_S;
use super::{Checker, GRAVITY, Range};
use crate::scenario::{AttitudeLoop, Scenario, ThrustLimits};

/// `limits.min_vertical_m_s2`: below g, or the vehicle cannot descend.
const MIN_VERTICAL_M_S2: Range = Range::new(0.01, 9.8, "m/s²");
/// `limits.max_tilt_rad`: below π/2.
const MAX_TILT_RAD: Range = Range::new(0.01, 1.5, "rad");
/// `limits.max_m_s2`: about 20 g at most; above g is checked apart.
const MAX_M_S2: Range = Range::new(0.01, 200.0, "m/s²");
/// `attitude_filter.natural_frequency_rad_s`; the control period bounds it further.
const FILTER_FREQUENCY_RAD_S: Range = Range::new(0.1, 1e3, "rad/s");
/// `attitude_filter.damping`.
const FILTER_DAMPING: Range = Range::new(0.1, 10.0, "");

/// `[controller.attitude]`: gains in range, thrust limits that allow hovering and
/// descending, a command filter the control period can integrate.
pub(super) fn check_attitude_loop(c: &mut Checker, s: &Scenario, a: &AttitudeLoop) {
    c.range("controller.attitude.k3", a.k3, GAIN_1_S);
    c.range("controller.attitude.k4", a.k4, GAIN_1_S);
    check_thrust_limits(c, "controller.attitude.limits", &a.limits);
    let f = &a.attitude_filter;
    c.discrete_rate(
        "controller.attitude.attitude_filter.natural_frequency_rad_s",
        f.natural_frequency_rad_s,
        FILTER_FREQUENCY_RAD_S,
        s,
    );
    c.range(
        "controller.attitude.attitude_filter.damping",
        f.damping,
        FILTER_DAMPING,
    );
}

/// The bounds on F written under `key`: a floor below g, a tilt below π/2, a norm above
/// g. Shared with se3's `[controller.limits]`.
pub(super) fn check_thrust_limits(c: &mut Checker, key: &str, l: &ThrustLimits) {
    c.range(
        &format!("{key}.min_vertical_m_s2"),
        l.min_vertical_m_s2,
        MIN_VERTICAL_M_S2,
    );
    let max_key = format!("{key}.max_m_s2");
    if c.range(&max_key, l.max_m_s2, MAX_M_S2) && l.max_m_s2 <= GRAVITY {
        c.fail(
            max_key,
            format!("must exceed g = {GRAVITY} m/s² or the vehicle cannot hover"),
        );
    }
    c.range(&format!("{key}.max_tilt_rad"), l.max_tilt_rad, MAX_TILT_RAD);
}

#[cfg(test)]
mod tests;
