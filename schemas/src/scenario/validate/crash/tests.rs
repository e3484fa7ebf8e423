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
