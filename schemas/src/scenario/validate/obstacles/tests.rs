use crate::scenario::fixtures::*;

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
