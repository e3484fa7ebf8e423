use crate::scenario::fixtures::*;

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
fn two_sided_zones_must_not_overlap() {
    let text = C5_GOAL.replace("delta_m2 = 0.5", "delta_m2 = 30.0");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "avoidance.two_sided.delta_m2");
    assert!(p[0].message.contains("overlap"), "{p:?}");
}

#[test]
fn obstacle_circulation_out_of_range_is_located() {
    let text = C5_GOAL.replace(
        "avoidance_gain = 1.0",
        "avoidance_gain = 1.0\nobstacle_circulation = -0.5",
    );
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "avoidance.two_sided.obstacle_circulation");
    let line = text
        .lines()
        .position(|l| l == "obstacle_circulation = -0.5")
        .unwrap()
        + 1;
    assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
    let fine = C5_GOAL.replace(
        "avoidance_gain = 1.0",
        "avoidance_gain = 1.0\nobstacle_circulation = 10.0",
    );
    assert!(crate::Scenario::parse(&fine, "c5-goal.toml").is_ok());
}

#[test]
fn obstacle_yield_beyond_half_the_push_zone_is_located() {
    // c5-goal's zone: safety 0.3 m, δ = 0.5 m², edge √1.09 = 1.044 m; at most 0.372 m.
    let with = |r: &str| {
        C5_GOAL.replace(
            "avoidance_gain = 1.0",
            &format!("avoidance_gain = 1.0\nobstacle_yield_m = {r}"),
        )
    };
    for (bad, says) in [
        ("0.38", "half the push zone"),
        ("0.0", " in ["),
        ("-0.1", " in ["),
    ] {
        let text = with(bad);
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{bad}: {p:?}");
        assert_eq!(p[0].key, "avoidance.two_sided.obstacle_yield_m");
        assert!(p[0].message.contains(says), "{p:?}");
        let line = text
            .lines()
            .position(|l| l == format!("obstacle_yield_m = {bad}"))
            .unwrap()
            + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
    }
    let fine = crate::Scenario::parse(&with("0.37"), "c5-goal.toml").expect("in range");
    assert_eq!(
        fine.avoidance.two_sided.unwrap().obstacle_yield_m,
        Some(0.37)
    );
    let absent = crate::Scenario::parse(C5_GOAL, "c5-goal.toml").unwrap();
    assert_eq!(absent.avoidance.two_sided.unwrap().obstacle_yield_m, None);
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
