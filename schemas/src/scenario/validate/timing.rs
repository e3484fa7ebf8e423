//! `[timing]`: positive durations, a physics step the integrator is trusted with, and a
//! control period that is a whole number of physics steps.

use super::Checker;
use crate::scenario::Scenario;

/// Largest physics step the integrator is trusted with.
pub const MAX_PHYSICS_STEP_S: f64 = 1e-3;

pub(super) fn check_timing(c: &mut Checker, s: &Scenario) {
    let t = &s.timing;
    c.positive("timing.duration_s", t.duration_s);
    if c.positive("timing.physics_step_s", t.physics_step_s)
        && t.physics_step_s > MAX_PHYSICS_STEP_S
    {
        c.fail(
            "timing.physics_step_s",
            format!(
                "must be at most {MAX_PHYSICS_STEP_S} s, got {}",
                t.physics_step_s
            ),
        );
    }
    if c.positive("timing.control_period_s", t.control_period_s) && t.physics_step_s > 0.0 {
        let ratio = t.control_period_s / t.physics_step_s;
        if ratio < 0.5 || (ratio - ratio.round()).abs() > 1e-6 {
            c.fail(
                "timing.control_period_s",
                format!(
                    "must be a whole multiple of physics_step_s ({} s), got {} s",
                    t.physics_step_s, t.control_period_s
                ),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::fixtures::*;

    #[test]
    fn physics_step_must_divide_control_period() {
        let text = C1_GOAL.replace("control_period_s = 0.002", "control_period_s = 0.0025");
        assert_eq!(problems(&text)[0].key, "timing.control_period_s");
        let text = C1_GOAL.replace("physics_step_s = 0.001", "physics_step_s = 0.002");
        assert_eq!(problems(&text)[0].key, "timing.physics_step_s");
    }
}
