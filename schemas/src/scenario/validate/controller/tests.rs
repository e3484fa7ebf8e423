use crate::scenario::Scenario;
use crate::scenario::fixtures::*;

#[test]
fn nan_is_rejected() {
    let text = C1_GOAL.replace("k2 = 2.0", "k2 = nan");
    let p = problems(&text);
    assert_eq!(p[0].key, "controller.k2");
    assert!(p[0].message.contains("finite"));
}

#[test]
fn takeoff_times_are_in_range_and_located() {
    use crate::scenario::ControllerSpec;
    let table = "\n[controller.takeoff]\nclimb_s = 3.0\nhorizontal_from_s = 2.0\nhorizontal_s = 6.0\n\
                     \n[controller.takeoff.attitude]\nk3 = 30.0\nk4 = 15.0\nfade_s = 2.0\n";
    let text = format!("{C3_SINE}{table}");
    let s = Scenario::parse(&text, "t.toml").expect("a take-off in range");
    let ControllerSpec::C3(g) = s.controller else {
        panic!("c3-sine runs c3");
    };
    assert_eq!(g.takeoff.map(|t| t.end_s()), Some(8.0));
    assert_eq!(g.takeoff.map(|t| t.over_s()), Some(10.0));
    for (from, to, key) in [
        (
            "climb_s = 3.0",
            "climb_s = 0.0",
            "controller.takeoff.climb_s",
        ),
        (
            "horizontal_from_s = 2.0",
            "horizontal_from_s = -1.0",
            "controller.takeoff.horizontal_from_s",
        ),
        (
            "horizontal_s = 6.0",
            "horizontal_s = nan",
            "controller.takeoff.horizontal_s",
        ),
        ("k3 = 30.0", "k3 = 0.0", "controller.takeoff.attitude.k3"),
        ("k4 = 15.0", "k4 = 1000.0", "controller.takeoff.attitude.k4"),
        (
            "fade_s = 2.0",
            "fade_s = 0.0",
            "controller.takeoff.attitude.fade_s",
        ),
    ] {
        let bad = text.replace(from, to);
        let p = problems(&bad);
        assert_eq!(p.len(), 1, "{to}: {p:?}");
        assert_eq!(p[0].key, key);
        let line = bad.lines().position(|l| l == to).unwrap() + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line), "{to}");
    }
}

#[test]
fn c2_observer_bandwidths_must_suit_the_control_period() {
    let text = C2_SINE.replace(
        "velocity_bandwidth_rad_s = 20.0",
        "velocity_bandwidth_rad_s = 300.0",
    );
    let p = problems(&text);
    assert_eq!(p[0].key, "controller.observer.velocity_bandwidth_rad_s");
    assert!(
        p[0].message.contains("control_period_s"),
        "{}",
        p[0].message
    );
    let line = text.lines().position(|l| l.contains("300.0")).unwrap() + 1;
    assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
    let text = C2_SINE.replace(
        "angular_disturbance_gain_1_s = 20.0",
        "angular_disturbance_gain_1_s = -1.0",
    );
    assert_eq!(
        problems(&text)[0].key,
        "controller.observer.angular_disturbance_gain_1_s"
    );
}

#[test]
fn chapter_3_trackers_fly_one_vehicle() {
    let text = CH3_TRACK
        .replace("count = 1", "count = 2")
        .replace(
            "positions_m = [[0.0, 0.0, 0.0]]",
            "positions_m = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]",
        )
        .replace(
            "offsets_m = [[0.0, 0.0, 0.0]]",
            "offsets_m = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]",
        );
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.count");
    assert!(p[0].message.contains("ch3_euler"), "{}", p[0].message);
}

#[test]
fn se3_reads_its_gains_and_refuses_them_out_of_range() {
    use crate::scenario::ControllerSpec;
    let s = Scenario::parse(SE3_GOAL, "se3-goal.toml").unwrap();
    let ControllerSpec::Se3(g) = s.controller else {
        panic!("se3-goal runs {}", s.controller.name());
    };
    assert_eq!((g.k_x, g.k_v, g.k_r, g.k_omega), (1.05, 1.05, 6.4, 0.64));
    assert_eq!(s.controller.name(), "se3");
    assert!(s.controller.attitude().is_none());
    assert_eq!(s.controller.thrust_limits().unwrap().1, "controller.limits");
    for (from, to, key) in [
        ("k_x = 1.05", "k_x = 0.0", "controller.k_x"),
        ("k_v = 1.05", "k_v = 2000.0", "controller.k_v"),
        ("k_r = 6.4", "k_r = nan", "controller.k_r"),
        ("k_omega = 0.64", "k_omega = -0.64", "controller.k_omega"),
        (
            "max_tilt_rad = 0.698",
            "max_tilt_rad = 1.6",
            "controller.limits.max_tilt_rad",
        ),
    ] {
        let p = problems(&SE3_GOAL.replace(from, to));
        assert_eq!(p.len(), 1, "{to}: {p:?}");
        assert_eq!(p[0].key, key);
        let line = SE3_GOAL.lines().position(|l| l == from).unwrap() + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line), "{to}");
    }
    // k_Ω / J_x × 2 ms = 12 / 0.01567 × 0.002 = 1.5: a rate damping the sampled loop
    // cannot apply.
    let p = problems(&SE3_GOAL.replace("k_omega = 0.64", "k_omega = 12.0"));
    assert_eq!(p[0].key, "controller.k_omega");
    assert!(
        p[0].message.contains("control_period_s"),
        "{}",
        p[0].message
    );
}

#[test]
fn se3_safety_filter_is_bounded_by_its_own_limits() {
    let filter = "\n[safety_filter]\nbraking_m_s2 = 13.0\nrate_1_s = 5.0\nmargin_m = 0.2\n";
    let p = problems(&format!("{SE3_GOAL}{filter}"));
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "safety_filter.braking_m_s2");
    assert!(
        p[0].message.contains("controller.limits"),
        "{}",
        p[0].message
    );
    Scenario::parse(
        &format!("{SE3_GOAL}{}", filter.replace("13.0", "6.3")),
        "t.toml",
    )
    .expect("a braking within the limits");
}

#[test]
fn c5_needs_an_attitude_loop_on_quadrotors_only() {
    let quadrotors = C5_GOAL.replace(
        "kind = \"point_mass\"\nmass_kg = 0.35",
        "kind = \"quadrotor\"\nmass_kg = 0.35\ninertia_kg_m2 = [15.67e-3, 15.67e-3, 28.34e-3]\n\
             arm_length_m = 0.15\nthrust_coefficient = 192.32e-7\ndrag_coefficient = 4.003e-7",
    );
    let keys: Vec<String> = problems(&quadrotors).into_iter().map(|p| p.key).collect();
    assert_eq!(keys, ["controller.attitude"]);
    let attitude = "\n[controller.attitude]\nk3 = 5.0\nk4 = 2.0\n\
            limits = { min_vertical_m_s2 = 2.943, max_tilt_rad = 0.698, max_m_s2 = 19.62 }\n\
            attitude_filter = { natural_frequency_rad_s = 40.0, damping = 1.0 }\n";
    let with_loop = quadrotors.replace("\n[avoidance]", &format!("{attitude}\n[avoidance]"));
    Scenario::parse(&with_loop, "test.toml").expect("c5 on quadrotors with an attitude loop");
    let bad_loop = with_loop.replace("k4 = 2.0", "k4 = -2.0");
    let keys: Vec<String> = problems(&bad_loop).into_iter().map(|p| p.key).collect();
    assert_eq!(keys, ["controller.attitude.k4"]);
    let on_point_masses = C5_GOAL.replace("\n[avoidance]", &format!("{attitude}\n[avoidance]"));
    let keys: Vec<String> = problems(&on_point_masses)
        .into_iter()
        .map(|p| p.key)
        .collect();
    assert_eq!(keys, ["controller.attitude"]);
}

#[test]
fn attitude_setpoints_are_for_laws_that_estimate_nothing_from_their_torque() {
    let sends =
        |text: &str| text.replacen("k4 = 2.0\n", "k4 = 2.0\nsends = \"thrust_attitude\"\n", 1);
    let c1 = sends(C1_GOAL);
    assert_ne!(c1, C1_GOAL, "the fixture has the line");
    Scenario::parse(&c1, "t.toml").expect("c1 sends attitude setpoints");
    let c3 = sends(C3_SINE);
    assert_ne!(c3, C3_SINE, "the fixture has the line");
    let p = problems(&c3);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "controller.attitude.sends");
    assert!(
        p[0].message.contains("c3") && p[0].message.contains("hint"),
        "{p:?}"
    );
}
