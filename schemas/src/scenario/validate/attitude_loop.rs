//! `[controller.attitude]`: positive gains, thrust limits that allow hovering and
//! descending, and a command filter the control period can integrate.

use super::{Checker, GRAVITY};
use crate::scenario::{AttitudeLoop, Scenario};

/// `[controller.attitude]`: positive gains k3, k4, thrust limits that allow hovering and
/// descending, a command filter the control period can integrate.
pub(super) fn check_attitude_loop(c: &mut Checker, s: &Scenario, a: &AttitudeLoop) {
    c.positive("controller.attitude.k3", a.k3);
    c.positive("controller.attitude.k4", a.k4);
    let l = &a.limits;
    let min_key = "controller.attitude.limits.min_vertical_m_s2";
    let max_key = "controller.attitude.limits.max_m_s2";
    let min_ok = c.positive(min_key, l.min_vertical_m_s2);
    let max_ok = c.positive(max_key, l.max_m_s2);
    if min_ok && l.min_vertical_m_s2 >= GRAVITY {
        c.fail(
            min_key,
            format!("must be below g = {GRAVITY} m/s² or the vehicle cannot descend"),
        );
    }
    if max_ok && l.max_m_s2 <= GRAVITY {
        c.fail(
            max_key,
            format!("must exceed g = {GRAVITY} m/s² or the vehicle cannot hover"),
        );
    }
    let tilt_key = "controller.attitude.limits.max_tilt_rad";
    if c.positive(tilt_key, l.max_tilt_rad) && l.max_tilt_rad >= std::f64::consts::FRAC_PI_2 {
        c.fail(tilt_key, "must be below π/2");
    }
    let f = &a.attitude_filter;
    c.discrete_rate(
        "controller.attitude.attitude_filter.natural_frequency_rad_s",
        f.natural_frequency_rad_s,
        s,
    );
    c.positive("controller.attitude.attitude_filter.damping", f.damping);
}

#[cfg(test)]
mod tests {
    use crate::scenario::fixtures::*;

    #[test]
    fn attitude_loop_problems_are_located_in_its_table() {
        let text = C1_GOAL.replace("k3 = 5.0", "k3 = -5.0");
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "controller.attitude.k3");
        let line = text.lines().position(|l| l == "k3 = -5.0").unwrap() + 1;
        assert_eq!(p[0].location, Some((line, 6)));
        let text = C1_GOAL.replace("max_m_s2 = 19.62", "max_m_s2 = 9.0");
        let p = problems(&text);
        assert_eq!(p[0].key, "controller.attitude.limits.max_m_s2");
        assert!(p[0].message.contains("hover"), "{p:?}");
        let line = text.lines().position(|l| l == "max_m_s2 = 9.0").unwrap() + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
    }
}
