use crate::scenario::fixtures::*;

#[test]
fn physics_step_must_divide_control_period() {
    let text = C1_GOAL.replace("control_period_s = 0.002", "control_period_s = 0.0025");
    assert_eq!(problems(&text)[0].key, "timing.control_period_s");
    let text = C1_GOAL.replace("physics_step_s = 0.001", "physics_step_s = 0.002");
    assert_eq!(problems(&text)[0].key, "timing.physics_step_s");
}

#[test]
fn a_run_shorter_than_one_control_period_is_rejected() {
    let text = C1_GOAL.replace("duration_s = 30.0", "duration_s = 0.001");
    let p = problems(&text);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].key, "timing.duration_s");
    assert!(p[0].message.contains("one control period"), "{p:?}");
}
