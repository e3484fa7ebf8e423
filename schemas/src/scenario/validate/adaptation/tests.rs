use crate::scenario::Scenario;
use crate::scenario::fixtures::*;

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
