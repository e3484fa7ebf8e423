use super::Truth;
use crate::scenario::fixtures::*;
use crate::scenario::{Scenario, Signal};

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
