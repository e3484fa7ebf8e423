use crate::scenario::fixtures::*;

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
    assert!(p[0].message.contains("[-0.99, 0.99]"), "{}", p[0].message);
}

#[test]
fn truth_noise_needs_a_positive_period_and_non_negative_amplitudes() {
    let p = problems(&with_truth(
        "noise = { velocity = [0.1, -0.1, 0.0], period_s = 0.0 }",
    ));
    let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(keys, ["truth.noise.velocity.1", "truth.noise.period_s"]);
    let p = problems(&with_truth(
        "angular_disturbance = [{ offset = nan }, {}, {}]",
    ));
    assert_eq!(p[0].key, "truth.angular_disturbance.0.offset");
}
