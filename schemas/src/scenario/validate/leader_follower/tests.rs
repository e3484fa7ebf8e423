use crate::scenario::Scenario;
use crate::scenario::fixtures::*;

#[test]
fn a_consistent_grouped_scenario_is_refused_only_for_its_controller() {
    let p = problems(&grouped());
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "fleet.groups");
    assert!(p[0].message.contains("`c1`"), "{p:?}");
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
