//! `[crash]`: a landing speed and bounds in range, and bounds (the default ones
//! without the table) that hold every start.

use super::{Checker, Range};
use crate::scenario::{CrashRule, Scenario};

/// `crash.landing_speed_m_s`.
const LANDING_SPEED_M_S: Range = Range::new(
    *CrashRule::LANDING_SPEEDS_M_S.start(),
    *CrashRule::LANDING_SPEEDS_M_S.end(),
    "m/s",
);
/// `crash.bounds_m`.
const BOUNDS_M: Range = Range::new(1.0, 1e4, "m");

/// The scenario's `[crash]` table if it has one, and every start inside the bounds, the
/// default ones too.
pub(super) fn check_crash(c: &mut Checker, s: &Scenario) {
    let (key, rule) = match &s.crash {
        Some(rule) => {
            c.range(
                "crash.landing_speed_m_s",
                rule.landing_speed_m_s,
                LANDING_SPEED_M_S,
            );
            if !c.range("crash.bounds_m", rule.bounds_m, BOUNDS_M) {
                return;
            }
            ("crash.bounds_m", *rule)
        }
        None => ("fleet.start", CrashRule::default()),
    };
    // The fleet's own check reports a layout too short for the fleet, or out of range.
    if c.problems.iter().any(|p| p.key.starts_with("fleet.start")) {
        return;
    }
    let b = rule.bounds_m;
    let starts = s.fleet.start.positions(s.fleet.count, s.seed);
    let outside = starts
        .iter()
        .flatten()
        .enumerate()
        .find(|(_, p)| p[0].abs() > b || p[1].abs() > b || -p[2] > b);
    if let Some((i, p)) = outside {
        c.fail(
            key,
            format!("vehicle {i} starts outside the crash bounds of {b} m, at {p:?}"),
        );
    }
}

#[cfg(test)]
mod tests;
