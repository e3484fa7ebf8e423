//! `[timing]`: positive durations, a physics step the integrator is trusted with, and a
//! control period that is a whole number of physics steps.

use super::{Checker, Range};
use crate::scenario::Scenario;

/// Largest physics step the integrator is trusted with.
pub const MAX_PHYSICS_STEP_S: f64 = 1e-3;

/// `timing.duration_s`: up to a day, and at least one control period.
const DURATION_S: Range = Range::new(1e-3, 86_400.0, "s");
/// `timing.physics_step_s`.
const PHYSICS_STEP_S: Range = Range::new(1e-6, MAX_PHYSICS_STEP_S, "s");
/// `timing.control_period_s`: 10 kHz to 1 Hz.
const CONTROL_PERIOD_S: Range = Range::new(1e-4, 1.0, "s");

pub(super) fn check_timing(c: &mut Checker, s: &Scenario) {
    let t = &s.timing;
    let step_ok = c.range("timing.physics_step_s", t.physics_step_s, PHYSICS_STEP_S);
    let period_ok = c.range(
        "timing.control_period_s",
        t.control_period_s,
        CONTROL_PERIOD_S,
    );
    if step_ok && period_ok {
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
    if c.range("timing.duration_s", t.duration_s, DURATION_S)
        && period_ok
        && t.duration_s < t.control_period_s
    {
        c.fail(
            "timing.duration_s",
            format!(
                "must be at least one control period ({} s), got {} s",
                t.control_period_s, t.duration_s
            ),
        );
    }
}

#[cfg(test)]
mod tests;
