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
mod tests {
    use crate::scenario::fixtures::*;
    use crate::scenario::{CrashRule, Scenario};

    #[test]
    fn absent_table_is_the_default_rule_and_keys_default_one_by_one() {
        let s = Scenario::parse(C1_GOAL, "c1-goal.toml").unwrap();
        assert_eq!(s.crash, None);
        let text = format!("{C1_GOAL}\n[crash]\nlanding_speed_m_s = 2.5\n");
        let rule = Scenario::parse(&text, "test.toml").unwrap().crash.unwrap();
        assert_eq!(rule.landing_speed_m_s, 2.5);
        assert_eq!(rule.bounds_m, CrashRule::default().bounds_m);
    }

    #[test]
    fn landing_speed_out_of_range_is_located() {
        for bad in ["0.0", "0.05", "25.0", "nan"] {
            let text = format!("{C1_GOAL}\n[crash]\nlanding_speed_m_s = {bad}\n");
            let p = problems(&text);
            assert_eq!(p.len(), 1, "{p:?}");
            assert_eq!(p[0].key, "crash.landing_speed_m_s");
            let line = text.lines().count();
            assert_eq!(p[0].location, Some((line, 21)), "{bad}");
        }
    }

    #[test]
    fn bounds_must_hold_every_start() {
        // c1-goal's grid reaches 4.5 m east.
        let text = format!("{C1_GOAL}\n[crash]\nbounds_m = 4.0\n");
        let p = problems(&text);
        assert_eq!(p[0].key, "crash.bounds_m");
        assert!(p[0].message.contains("vehicle 3 starts outside"), "{p:?}");
        let text = format!("{C1_GOAL}\n[crash]\nbounds_m = -1.0\n");
        assert!(problems(&text)[0].message.contains("[1, 10000] m"));
    }
}
