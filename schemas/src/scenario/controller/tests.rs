use super::ControllerSpec;
use crate::scenario::Scenario;
use crate::scenario::fixtures::*;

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
    let [x, y, _] = s.reference.formation.offset(0, 9, s.seed);
    assert_eq!((x, y), (0.0, 5.0));
}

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
