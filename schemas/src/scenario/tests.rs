//! Loading the shipped scenarios, and the messages a user gets for broken ones.

use super::*;

const C1_GOAL: &str = include_str!("../../../scenarios/c1-goal.toml");

fn problems(text: &str) -> Vec<Problem> {
    match Scenario::parse(text, "test.toml") {
        Err(ScenarioError::Invalid { problems, .. }) => problems,
        other => panic!("expected an invalid scenario, got {other:?}"),
    }
}

fn parse_message(text: &str) -> String {
    match Scenario::parse(text, "test.toml") {
        Err(e @ ScenarioError::Parse { .. }) => e.to_string(),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn shipped_scenarios_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                path.file_stem().unwrap().to_str(),
                Some(s.name.as_str()),
                "file named after its scenario"
            );
            loaded += 1;
        }
    }
    assert!(loaded >= 2);
}

#[test]
fn c1_goal_reads_the_thesis_values() {
    let s = Scenario::parse(C1_GOAL, "c1-goal.toml").unwrap();
    assert_eq!(s.fleet.count, 12);
    assert_eq!(s.timing.substeps(), 2);
    assert_eq!(s.timing.ticks(), 15_000);
    assert_eq!(s.start_positions()[5], [1.5, 1.5, 0.0]);
    let [x, y, _] = s.reference.formation.offset(3, 12);
    assert!((x - 5.0).abs() < 1e-12 && y.abs() < 1e-12);
}

#[test]
fn non_positive_mass_is_located() {
    let text = C1_GOAL.replace("mass_kg = 0.35", "mass_kg = -0.35");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.model.mass_kg");
    let line = text.lines().position(|l| l.starts_with("mass_kg")).unwrap() + 1;
    assert_eq!(p[0].location, Some((line, 11)));
    assert!(p[0].message.contains("> 0"));
}

#[test]
fn radii_out_of_order_are_rejected() {
    let text = C1_GOAL.replace("outer_radius_m = 2.236", "outer_radius_m = 0.5");
    let keys: Vec<String> = problems(&text).into_iter().map(|p| p.key).collect();
    assert_eq!(keys, ["avoidance.inner_radius_m"]);
    let text = C1_GOAL.replace("radius_m = 5.0", "radius_m = 2.0");
    let p = problems(&text);
    assert_eq!(p[0].key, "avoidance.outer_radius_m");
    assert!(p[0].message.contains("sensing"));
}

#[test]
fn unknown_controller_names_the_line() {
    let text = C1_GOAL.replace("kind = \"c1\"", "kind = \"c9\"");
    let message = parse_message(&text);
    let line = text.lines().position(|l| l.contains("\"c9\"")).unwrap() + 1;
    assert!(message.contains(&format!("line {line}")), "{message}");
    assert!(message.contains("c9"), "{message}");
}

#[test]
fn empty_fleet_is_rejected() {
    let text = C1_GOAL.replace("count = 12", "count = 0");
    assert_eq!(problems(&text)[0].key, "fleet.count");
}

#[test]
fn nan_is_rejected() {
    let text = C1_GOAL.replace("k2 = 2.0", "k2 = nan");
    let p = problems(&text);
    assert_eq!(p[0].key, "controller.k2");
    assert!(p[0].message.contains("finite"));
}

#[test]
fn misspelt_key_is_a_located_parse_error() {
    let text = C1_GOAL.replace("arm_length_m", "arm_lenght_m");
    let message = parse_message(&text);
    assert!(
        message.contains("arm_lenght_m") && message.contains("line"),
        "{message}"
    );
}

#[test]
fn physics_step_must_divide_control_period() {
    let text = C1_GOAL.replace("control_period_s = 0.002", "control_period_s = 0.0025");
    assert_eq!(problems(&text)[0].key, "timing.control_period_s");
    let text = C1_GOAL.replace("physics_step_s = 0.001", "physics_step_s = 0.002");
    assert_eq!(problems(&text)[0].key, "timing.physics_step_s");
}

#[test]
fn overlapping_starts_are_rejected() {
    let text = C1_GOAL.replace("spacing_m = 1.5", "spacing_m = 0.2");
    let p = problems(&text);
    assert!(
        p.iter()
            .any(|p| p.key == "fleet.start" && p.message.contains("safety radius")),
        "{p:?}"
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = C1_GOAL
        .replace("k1 = 1.0", "k1 = 0.0")
        .replace("mass_kg = 0.35", "mass_kg = 0.0");
    assert_eq!(problems(&text).len(), 2);
}

/// c1-goal with a `[truth]` table appended.
fn with_truth(truth: &str) -> String {
    format!("{C1_GOAL}\n[truth]\n{truth}\n")
}

#[test]
fn truth_defaults_to_the_nominal_world() {
    let s = Scenario::parse(C1_GOAL, "c1-goal.toml").unwrap();
    assert_eq!(s.truth, None);
    let s = Scenario::parse(&with_truth(""), "test.toml").unwrap();
    let truth = s.truth.unwrap();
    assert_eq!(truth, Truth::default());
    assert_eq!(truth.mass.scale(123.0), 1.0);
}

#[test]
fn truth_reads_disturbances_noise_and_variations() {
    let s = Scenario::parse(
        &with_truth(
            r#"random_phases = true
velocity_disturbance = [
  { offset = 0.5, sines = [{ amplitude = 0.2, frequency_rad_s = 0.5 }] },
  { offset = 1.0 },
  { offset = 1.5 },
]
noise = { velocity = [0.1, 0.1, 0.1], period_s = 0.01 }
mass = { step_at_s = 10.0, step_factor = 2.0 }
inertia = { relative_amplitude = 0.3, frequency_rad_s = 0.25 }"#,
        ),
        "test.toml",
    )
    .unwrap();
    let truth = s.truth.unwrap();
    assert!(truth.random_phases);
    assert_eq!(truth.velocity_disturbance[0].value(0.0), 0.5);
    assert_eq!(truth.angular_disturbance[2], Signal::default());
    assert_eq!(truth.noise.unwrap().angular, [0.0; 3]);
    assert_eq!((truth.mass.scale(9.99), truth.mass.scale(10.0)), (1.0, 2.0));
    let peak = truth.inertia.scale(std::f64::consts::PI / 0.5);
    assert!((peak - 1.3).abs() < 1e-12);
}

#[test]
fn truth_that_could_make_mass_or_inertia_non_positive_is_rejected() {
    let p = problems(&with_truth(
        "mass = { relative_amplitude = 1.0, frequency_rad_s = 0.5 }\ninertia = { step_at_s = 10.0, step_factor = 0.0 }",
    ));
    let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(
        keys,
        ["truth.mass.relative_amplitude", "truth.inertia.step_factor"]
    );
    assert!(p[0].message.contains("positive"), "{}", p[0].message);
}

#[test]
fn truth_noise_needs_a_positive_period_and_non_negative_amplitudes() {
    let p = problems(&with_truth(
        "noise = { velocity = [0.1, -0.1, 0.0], period_s = 0.0 }",
    ));
    let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(keys, ["truth.noise.velocity", "truth.noise.period_s"]);
    let p = problems(&with_truth(
        "angular_disturbance = [{ offset = nan }, {}, {}]",
    ));
    assert_eq!(p[0].key, "truth.angular_disturbance.0.offset");
}

const C2_SINE: &str = include_str!("../../../scenarios/c2-sine.toml");

#[test]
fn c2_sine_reads_the_thesis_values() {
    let s = Scenario::parse(C2_SINE, "c2-sine.toml").unwrap();
    assert_eq!((s.fleet.count, s.timing.ticks()), (9, 20_000));
    let ControllerSpec::C2(g) = s.controller else {
        panic!("c2-sine runs controller 2, got {:?}", s.controller)
    };
    assert_eq!(
        (g.k1, g.k2, g.attitude.k3, g.attitude.k4),
        (1.0, 2.0, 5.0, 2.0)
    );
    assert!(!s.controller.measures_linear_velocity());
    let truth = s.truth.expect("c2-sine has a truth table");
    assert!(!truth.random_phases);
    // (4.79) at s = 0.5 t = 1: d_v y = 1 + 0.2 cos(2s), d_ω z = 1.5 + 0.2 sin(2.5 s).
    let t = 2.0;
    assert!((truth.velocity_disturbance[1].value(t) - (1.0 + 0.2 * 2.0f64.cos())).abs() < 1e-15);
    assert!((truth.angular_disturbance[2].value(t) - (1.5 + 0.2 * 2.5f64.sin())).abs() < 1e-15);
    let [x, y, _] = s.reference.formation.offset(0, 9);
    assert_eq!((x, y), (0.0, 5.0));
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

const C3_SINE: &str = include_str!("../../../scenarios/c3-sine.toml");
const CH3_ADAPTIVE: &str = include_str!("../../../scenarios/ch3-adaptive.toml");
const CH3_TRACK: &str = include_str!("../../../scenarios/ch3-track.toml");

#[test]
fn c3_sine_reads_the_thesis_values() {
    let s = Scenario::parse(C3_SINE, "c3-sine.toml").unwrap();
    let ControllerSpec::C3(g) = &s.controller else {
        panic!("c3-sine runs {}", s.controller.name());
    };
    assert_eq!(
        (g.k1, g.k2, g.attitude.k3, g.attitude.k4),
        (1.0, 2.0, 5.0, 2.0)
    );
    assert_eq!(s.start_positions()[2], [3.0, 0.0, 0.0]);
    let truth = s.truth.unwrap();
    // (4.114) read as relative: m = m0 (1 + 0.3 sin(0.25 t)), at most 1.3 m0.
    let peak = truth.mass.scale(std::f64::consts::PI / 0.5);
    assert!((peak - 1.3).abs() < 1e-12);
    assert!(g.adaptation.max_mass_kg >= 1.3 * 0.35);
}

#[test]
fn chapter_3_trackers_read_their_kinds() {
    let s = Scenario::parse(CH3_TRACK, "ch3-track.toml").unwrap();
    assert!(matches!(s.controller, ControllerSpec::Ch3Euler(_)));
    assert_eq!(s.controller.name(), "ch3_euler");
    let s = Scenario::parse(CH3_ADAPTIVE, "ch3-adaptive.toml").unwrap();
    assert_eq!(s.controller.name(), "ch3_quaternion");
    let truth = s.truth.unwrap();
    assert_eq!((truth.mass.scale(9.9), truth.mass.scale(10.0)), (1.0, 2.0));
}

#[test]
fn projection_bounds_must_cover_the_nominal_and_true_parameters() {
    // Controller 3 bounds 1/m̂ from below by 1/max_mass_kg: the largest true mass of
    // c3-sine is 1.3 × 0.35 = 0.455 kg.
    let text = C3_SINE.replace("max_mass_kg = 0.6", "max_mass_kg = 0.4");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "controller.adaptation.max_mass_kg");
    assert!(p[0].message.contains("0.455"), "{}", p[0].message);
    // The §3.2 tracker bounds m̂ from below: the smallest mass of ch3-adaptive is 1 kg.
    let text = CH3_ADAPTIVE.replace("min_mass_kg = 0.5", "min_mass_kg = 1.5");
    assert_eq!(problems(&text)[0].key, "controller.adaptation.min_mass_kg");
    let text = C3_SINE.replace(
        "max_inertia_kg_m2 = [23.5e-3, 23.5e-3, 42.5e-3]",
        "max_inertia_kg_m2 = [23.5e-3, 0.0, 42.5e-3]",
    );
    assert_eq!(
        problems(&text)[0].key,
        "controller.adaptation.max_inertia_kg_m2.1"
    );
}

#[test]
fn adaptation_rates_must_be_non_negative() {
    let text = C3_SINE.replace("inverse_mass_rate = 3.0", "inverse_mass_rate = -3.0");
    assert_eq!(
        problems(&text)[0].key,
        "controller.adaptation.inverse_mass_rate"
    );
    let text = C3_SINE.replace("gyroscopic_rate = 0.5", "gyroscopic_rate = 0.0");
    assert!(
        Scenario::parse(&text, "test.toml").is_ok(),
        "0 freezes an estimate"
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

/// c1-goal as three leader–follower groups of one leader and three followers, with the
/// followers on a triangle of radius 3 m and two kinds of obstacle.
fn grouped() -> String {
    let text = C1_GOAL.replace(
        "[fleet]\n",
        "[fleet]\ngroups = [\n  { leader = 0, followers = [1, 2, 3] },\n  \
         { leader = 4, followers = [5, 6, 7] },\n  { leader = 8, followers = [9, 10, 11] },\n]\n",
    );
    format!(
        "{text}
[reference.motion]
rotation_rad = {{ rate = 0.1 }}

[reference.followers.formation]
kind = \"ellipse\"
semi_x_m = 3.0
semi_y_m = 3.0

[reference.followers.motion]
rotation_rad = {{ rate = -0.2 }}
scale = {{ offset = 1.0, rate = 0.01 }}

[[obstacles]]
kind = \"cylinder\"
centre_m = [20.0, 20.0]
radius_m = 0.5
height_m = 4.0

[[obstacles]]
kind = \"grid\"
rows = 6
columns = 6
spacing_m = 2.5
origin_m = [30.0, 0.0]
max_radius_m = 1.0
max_height_m = 6.0
seed = 3
"
    )
}

/// Parses without validating, for the parts validation does not change.
fn unvalidated(text: &str) -> Scenario {
    toml::from_str(text).unwrap()
}

#[test]
fn groups_and_obstacles_parse_into_roles_and_cylinders() {
    let s = unvalidated(&grouped());
    assert_eq!(s.fleet.groups.len(), 3);
    assert_eq!(s.fleet.groups[1].followers, [5, 6, 7]);
    assert_eq!(s.role(4), Some((1, Role::Leader)));
    assert_eq!(s.role(10), Some((2, Role::Follower(1))));
    assert_eq!(s.reference.motion.rotation_rad.rate, 0.1);
    assert_eq!(s.reference.motion.scale.offset, 1.0, "scale defaults to 1");
    let followers = s.reference.followers.as_ref().unwrap();
    assert_eq!(followers.motion.scale.rate, 0.01);
    let cylinders = s.cylinders();
    assert_eq!(cylinders.len(), 37);
    assert_eq!(cylinders[0].centre_m, [20.0, 20.0]);
    assert_eq!(cylinders[1].centre_m, [30.0, 0.0]);
    assert_eq!(
        cylinders,
        unvalidated(&grouped()).cylinders(),
        "same file, same draw"
    );
}

#[test]
fn scenarios_without_groups_or_obstacles_keep_their_meaning() {
    let s = Scenario::parse(C1_GOAL, "c1-goal.toml").unwrap();
    assert!(s.fleet.groups.is_empty() && s.obstacles.is_empty());
    assert_eq!(s.role(0), None);
    assert_eq!(s.reference.motion, FormationMotion::default());
}

#[test]
fn a_consistent_grouped_scenario_is_refused_only_for_its_controller() {
    let p = problems(&grouped());
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.groups");
    assert!(p[0].message.contains("`c1`"), "{p:?}");
}

/// Problems of `text` other than the controller's refusal of groups.
fn group_problems(text: &str) -> Vec<Problem> {
    problems(text)
        .into_iter()
        .filter(|p| !p.message.contains("leader–follower mode"))
        .collect()
}

#[test]
fn a_vehicle_in_two_groups_is_located() {
    let text = grouped().replace("followers = [5, 6, 7]", "followers = [5, 6, 3]");
    let p = group_problems(&text);
    let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(
        keys,
        ["fleet.groups.1.followers.2", "fleet.groups"],
        "{p:?}"
    );
    assert!(p[0].message.contains("already in group 0"), "{p:?}");
    assert!(p[1].message.contains("vehicle 7"), "{p:?}");
    let line = text.lines().position(|l| l.contains("[5, 6, 3]")).unwrap() + 1;
    assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
}

#[test]
fn a_missing_vehicle_or_follower_table_is_reported() {
    let text = grouped().replace("followers = [9, 10, 11]", "followers = [9, 10, 12]");
    let p = group_problems(&text);
    assert_eq!(p[0].key, "fleet.groups.2.followers.2");
    assert!(p[0].message.contains("does not exist"), "{p:?}");
    let cut = grouped();
    let start = cut.find("[reference.followers.formation]").unwrap();
    let end = cut.find("[[obstacles]]").unwrap();
    let text = format!("{}{}", &cut[..start], &cut[end..]);
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference");
    assert!(p[0].message.contains("reference.followers"));
}

#[test]
fn group_offsets_count_groups_and_followers() {
    let text = grouped().replace(
        "[reference.followers.formation]\nkind = \"ellipse\"\nsemi_x_m = 3.0\nsemi_y_m = 3.0",
        "[reference.followers.formation]\nkind = \"offsets\"\noffsets_m = [[0.0, 3.0, 0.0], [2.6, -1.5, 0.0]]",
    );
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference.followers.formation.offsets_m");
    assert!(p[0].message.contains("group 0 has 3 followers"), "{p:?}");
    // A group's own formation replaces the shared one, and must fit that group.
    let text = grouped().replace(
        "followers = [9, 10, 11]",
        "followers = [9, 10, 11], formation = { kind = \"offsets\", offsets_m = [[0.0, 3.0, 0.0]] }",
    );
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.groups.2.formation.offsets_m");
    assert!(p[0].message.contains("group 2 has 3 followers"), "{p:?}");
}

#[test]
fn a_scale_reaching_zero_is_rejected() {
    // c1-goal lasts 30 s: 1 − 0.05·30 < 0.
    let text = grouped().replace("rate = 0.01", "rate = -0.05");
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference.followers.motion.scale");
    assert!(p[0].message.contains("> 0"), "{p:?}");
}

#[test]
fn followers_without_groups_are_rejected() {
    let text = format!(
        "{C1_GOAL}\n[reference.followers.formation]\nkind = \"ellipse\"\nsemi_x_m = 1.0\nsemi_y_m = 1.0\n"
    );
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "reference.followers");
}

#[test]
fn impossible_obstacles_are_located() {
    let text = grouped().replace("radius_m = 0.5", "radius_m = -0.5");
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "obstacles.0.radius_m");
    let line = text.lines().position(|l| l == "radius_m = -0.5").unwrap() + 1;
    assert_eq!(p[0].location, Some((line, 12)));
    let text = grouped().replace("max_radius_m = 1.0", "max_radius_m = 1.3");
    let p = group_problems(&text);
    assert_eq!(p[0].key, "obstacles.1.max_radius_m");
    assert!(p[0].message.contains("touch"), "{p:?}");
}

#[test]
fn a_start_inside_an_obstacle_or_its_safety_radius_is_rejected() {
    // Vehicle 5 starts at [1.5, 1.5, 0], on the ground inside this cylinder's footprint.
    let text = grouped().replace("centre_m = [20.0, 20.0]", "centre_m = [1.6, 1.4]");
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "obstacles");
    assert!(
        p[0].message.contains("vehicle 5 starts inside cylinder 0"),
        "{p:?}"
    );
    // 0.2 m from the surface, inside the 0.3 m safety radius.
    let text = grouped().replace("centre_m = [20.0, 20.0]", "centre_m = [2.2, 1.5]");
    let p = group_problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].message
            .contains("vehicle 5 starts 0.200 m from cylinder 0, inside the safety radius"),
        "{p:?}"
    );
}

const C5_GOAL: &str = include_str!("../../../scenarios/c5-goal.toml");

#[test]
fn c5_goal_reads_the_thesis_groups() {
    let s = Scenario::parse(C5_GOAL, "c5-goal.toml").unwrap();
    assert_eq!(s.fleet.count, 16);
    assert_eq!(s.fleet.groups.len(), 4);
    // Group i stands in column x = 1.5 i, its leader at y = 0 (4.191).
    for (i, group) in s.fleet.groups.iter().enumerate() {
        assert_eq!(
            s.start_positions()[group.leader],
            [1.5 * i as f64, 0.0, 0.0]
        );
        for (j, &f) in group.followers.iter().enumerate() {
            assert_eq!(s.role(f), Some((i, Role::Follower(j))));
            assert_eq!(s.start_positions()[f][0], 1.5 * i as f64);
        }
    }
}

#[test]
fn c5_needs_an_attitude_loop_on_quadrotors_only_and_separate_zones() {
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
    let text = C5_GOAL.replace("delta_m2 = 0.5", "delta_m2 = 30.0");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "avoidance.two_sided.delta_m2");
    assert!(p[0].message.contains("overlap"), "{p:?}");
}

const C4_ONE_LEADER: &str = include_str!("../../../scenarios/c4-one-leader.toml");

#[test]
fn c4_needs_groups_a_beacon_paced_period_and_bounds_that_hold_the_truth() {
    Scenario::parse(C4_ONE_LEADER, "c4-one-leader.toml").expect("shipped file is valid");
    let keys = |text: &str| -> Vec<String> { problems(text).into_iter().map(|p| p.key).collect() };
    // A follower uses the previous tick's beacon, which must still be fresh.
    let slow = C4_ONE_LEADER.replace("control_period_s = 0.002", "control_period_s = 0.06");
    assert!(keys(&slow).contains(&"timing.control_period_s".to_owned()));
    // The truth's d_v reaches 1.5 + 0.2 on the z axis.
    let tight = C4_ONE_LEADER.replace(
        "max_velocity_disturbance_m_s2 = 3.0",
        "max_velocity_disturbance_m_s2 = 1.6",
    );
    let p = problems(&tight);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(
        p[0].key,
        "controller.adaptation.max_velocity_disturbance_m_s2"
    );
    assert!(p[0].message.contains("1.7"), "{p:?}");
    // The smallest true mass is 0.7·0.35 = 0.245 kg.
    let heavy = C4_ONE_LEADER.replace("min_mass_kg = 0.2", "min_mass_kg = 0.3");
    assert_eq!(keys(&heavy), ["controller.adaptation.min_mass_kg"]);
    let half = C4_ONE_LEADER.replace("min_mass_kg = 0.2\n", "");
    assert_eq!(keys(&half), ["controller.adaptation"]);
    let alone = C4_ONE_LEADER.replace(
        "groups = [{ leader = 0, followers = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12] }]",
        "",
    );
    assert!(keys(&alone).contains(&"fleet.groups".to_owned()));
}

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

#[test]
fn two_sided_avoidance_is_required_by_c4_and_c5_and_refused_by_the_others() {
    let cut = C5_GOAL;
    let start = cut.find("[avoidance.two_sided]").unwrap();
    let end = start + cut[start..].find("\n\n").unwrap();
    let without = format!("{}{}", &cut[..start], &cut[end + 2..]);
    let p = problems(&without);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "avoidance.two_sided");
    assert!(p[0].message.contains("required for c5"), "{p:?}");
    let text = format!("{C1_GOAL}\n[avoidance.two_sided]\ndelta_m2 = 0.5\navoidance_gain = 1.0\n");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "avoidance.two_sided");
    let line = text
        .lines()
        .position(|l| l == "[avoidance.two_sided]")
        .unwrap()
        + 1;
    assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
}
