use crate::scenario::Scenario;
use crate::scenario::fixtures::*;

const FILTER: &str = "\n[safety_filter]\nbraking_m_s2 = 6.0\nrate_1_s = 5.0\nmargin_m = 0.2\n";

#[test]
fn a_filter_within_the_thrust_limits_is_accepted() {
    let s = Scenario::parse(&format!("{C1_GOAL}{FILTER}"), "test.toml").unwrap();
    assert_eq!(s.safety_filter.unwrap().braking_m_s2, 6.0);
}

#[test]
fn braking_beyond_the_thrust_limits_is_refused_with_the_bound() {
    let text = format!("{C1_GOAL}{}", FILTER.replace("6.0", "13.0"));
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "safety_filter.braking_m_s2");
    // 2 × g sin 0.698 = 12.61 m/s².
    assert!(p[0].message.contains("2 × 6.3"), "{}", p[0].message);
    let line = text.lines().position(|l| l.contains("13.0")).unwrap() + 1;
    assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
}

#[test]
fn point_masses_need_an_acceleration_bound_and_quadrotors_refuse_one() {
    let p = problems(&format!("{C5_GOAL}{FILTER}"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "safety_filter.max_acceleration_m_s2");
    let bounded = format!("{FILTER}max_acceleration_m_s2 = 2.0\n");
    let p = problems(&format!("{C5_GOAL}{bounded}"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "safety_filter.braking_m_s2");
    let p = problems(&format!("{C1_GOAL}{bounded}"));
    assert_eq!(p[0].key, "safety_filter.max_acceleration_m_s2");
}

#[test]
fn single_vehicle_trackers_and_a_barrier_beyond_sight_are_refused() {
    let p = problems(&format!("{CH3_TRACK}{FILTER}"));
    assert_eq!(p[0].key, "safety_filter");
    let p = problems(&format!("{C1_GOAL}{}", FILTER.replace("0.2", "4.8")));
    assert_eq!(p[0].key, "safety_filter.margin_m");
    assert!(p[0].message.contains("sensing"), "{}", p[0].message);
}
