use nalgebra::Vector3;
use proptest::prelude::*;

use super::*;

fn model(time_constant: f64) -> RotorModel {
    RotorModel {
        thrust_coefficient: 2.9e-6,
        drag_coefficient: 1.1e-7,
        arm_length: 0.17,
        min_speed: 100.0,
        max_speed: 1_200.0,
        time_constant,
    }
}

fn relative_gap(a: &ThrustTorque, b: &ThrustTorque) -> f64 {
    let scale = a.thrust.abs() + a.torque.norm();
    ((a.thrust - b.thrust).abs() + (a.torque - b.torque).norm()) / scale
}

proptest! {
    #[test]
    fn mixer_round_trips_feasible_commands(speeds in prop::array::uniform4(100.0f64..1_200.0)) {
        let model = model(0.0);
        // Any (T, τ) some speeds within the limits produce is feasible.
        let input = model.thrust_torque(&Vector4::from(speeds));
        let back = model.thrust_torque(&model.commanded_speeds(&input));
        prop_assert!(relative_gap(&input, &back) < 1e-9);
    }

    #[test]
    fn commanded_speeds_respect_the_limits(
        thrust in -50.0f64..50.0,
        torque in prop::array::uniform3(-5.0f64..5.0),
    ) {
        let model = model(0.0);
        let input = ThrustTorque { thrust, torque: Vector3::from(torque) };
        let speeds = model.commanded_speeds(&input);
        prop_assert!(speeds.iter().all(|g| (model.min_speed..=model.max_speed).contains(g)));
    }
}

#[test]
fn mixer_splits_torques_onto_the_thesis_rotor_pairs() {
    let model = model(0.0);
    let hover = model.squared_speeds(&ThrustTorque {
        thrust: 4.0,
        torque: Vector3::zeros(),
    });
    let rolled = model.squared_speeds(&ThrustTorque {
        thrust: 4.0,
        torque: Vector3::new(0.1, 0.0, 0.0),
    });
    let change = rolled - hover;
    // Roll is G4² − G2² only; 1 and 3 are untouched.
    assert!(change[3] > 0.0 && change[1] < 0.0);
    assert!(change[0].abs() < 1e-6 && change[2].abs() < 1e-6);
}

#[test]
fn lag_closes_the_gap_by_one_over_e_per_time_constant() {
    let model = model(0.05);
    let (start, target) = (Vector4::repeat(200.0), Vector4::repeat(900.0));
    let after = model.lagged_speeds(&start, &target, 0.05);
    let expected = 900.0 - 700.0 * (-1.0f64).exp();
    assert!((after - Vector4::repeat(expected)).norm() < 1e-9);
    let settled = model.lagged_speeds(&start, &target, 0.5);
    assert!((settled - target).norm() < 700.0 * 1e-4);
}

#[test]
fn lag_in_many_steps_equals_one_step() {
    let mut rotors = Rotors::settled(model(0.03), &ThrustTorque::default());
    let start = rotors.speeds;
    rotors.command(&ThrustTorque {
        thrust: 6.0,
        torque: Vector3::new(0.01, -0.02, 0.001),
    });
    for _ in 0..40 {
        rotors.advance(1e-3);
    }
    let once = rotors.model.lagged_speeds(&start, &rotors.commanded, 0.04);
    assert!((rotors.speeds - once).norm() < 1e-9);
}

#[test]
fn zero_time_constant_follows_the_command_instantly() {
    let mut rotors = Rotors::settled(model(0.0), &ThrustTorque::default());
    let input = ThrustTorque {
        thrust: 5.0,
        torque: Vector3::new(0.02, 0.01, -0.003),
    };
    rotors.command(&input);
    assert!(relative_gap(&input, &rotors.output_after(0.0)) < 1e-9);
}
