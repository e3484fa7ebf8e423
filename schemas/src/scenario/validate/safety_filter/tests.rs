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

const DELAY_AWARE: &str = "\n[safety_filter.delay_aware]\nmax_age_s = 0.2\n";
const LATE_STATES: &str =
    "\n[comm]\nneighbour_timeout_s = 0.2\n[comm.neighbour_state]\nlatency_s = 0.09\n";

#[test]
fn the_delay_aware_barrier_takes_its_bounds_from_the_scenario() {
    let command =
        "[comm.command]\nlatency_s = 0.004\njitter = { kind = \"uniform\", width_s = 0.002 }\n";
    let text = format!("{C1_GOAL}{FILTER}{DELAY_AWARE}{LATE_STATES}{command}");
    let s = Scenario::parse(&text, "test.toml").unwrap();
    let bounds = s.delay_bounds().unwrap();
    // g sin 0.698, the acceleration the shipped limits give in every direction.
    assert!(
        (bounds.acceleration_m_s2 - 6.3048).abs() < 1e-3,
        "{bounds:?}"
    );
    assert!((bounds.command_delay_s - 0.006).abs() < 1e-15);
    assert_eq!(bounds.hold_s, s.timing.control_period_s);
    assert_eq!(bounds.max_age_s, 0.2);
    let plain = Scenario::parse(&format!("{C1_GOAL}{FILTER}"), "test.toml").unwrap();
    assert_eq!(plain.delay_bounds(), None);
}

#[test]
fn the_delay_aware_barrier_refuses_what_its_guarantee_cannot_cover() {
    let keys =
        |text: String| -> Vec<String> { problems(&text).into_iter().map(|p| p.key).collect() };
    // A neighbour forgotten before max_age_s.
    let short = LATE_STATES.replace("0.2", "0.1");
    assert_eq!(
        keys(format!("{C1_GOAL}{FILTER}{DELAY_AWARE}{short}")),
        ["comm.neighbour_timeout_s"]
    );
    // Commands that may never arrive.
    let lossy = "[comm.command]\nloss = 0.1\n";
    assert_eq!(
        keys(format!(
            "{C1_GOAL}{FILTER}{DELAY_AWARE}{LATE_STATES}{lossy}"
        )),
        ["comm.command"]
    );
    // A bound below what each vehicle brakes with.
    let weak = DELAY_AWARE.replace("0.2\n", "0.2\nacceleration_m_s2 = 2.0\n");
    assert_eq!(
        keys(format!("{C1_GOAL}{FILTER}{weak}")),
        ["safety_filter.delay_aware.acceleration_m_s2"]
    );
    // Estimated velocities.
    let c2 = keys(format!("{C2_SINE}{FILTER}{DELAY_AWARE}"));
    assert!(
        c2.contains(&"safety_filter.delay_aware".to_owned()),
        "{c2:?}"
    );
    // The negative control: the same with everything in bounds passes.
    assert!(
        Scenario::parse(
            &format!("{C1_GOAL}{FILTER}{DELAY_AWARE}{LATE_STATES}"),
            "ok.toml"
        )
        .is_ok()
    );
}
