use swarm_schemas::scenario::{Sine, Variation};

use super::*;

fn sine(offset: f64, amplitude: f64, frequency_rad_s: f64) -> Signal {
    Signal {
        offset,
        rate: 0.0,
        sines: vec![Sine {
            amplitude,
            frequency_rad_s,
            phase_rad: 0.0,
        }],
    }
}

/// The disturbances of (4.79)/(4.80), with noise and a varying mass on top.
fn truth(random_phases: bool) -> Truth {
    Truth {
        velocity_disturbance: [
            sine(0.5, 0.2, 0.5),
            sine(1.0, 0.2, 1.0),
            sine(1.5, 0.2, 1.5),
        ],
        angular_disturbance: [sine(0.1, 0.2, 0.25), sine(0.3, 0.2, 0.5), Signal::default()],
        random_phases,
        noise: Some(Noise {
            velocity: [0.1, 0.2, 0.3],
            angular: [0.0, 0.0, 0.05],
            period_s: 0.01,
        }),
        mass: Variation {
            relative_amplitude: 0.3,
            frequency_rad_s: 0.25,
            ..Variation::default()
        },
        inertia: Variation {
            step_at_s: Some(10.0),
            step_factor: 2.0,
            ..Variation::default()
        },
    }
}

fn samples(model: &TruthModel, vehicle: usize) -> Vec<Perturbation> {
    (0..500)
        .map(|k| model.at(vehicle, k as f64 * 0.0137))
        .collect()
}

#[test]
fn same_seed_gives_the_same_truth_and_another_seed_another() {
    let a = TruthModel::from_truth(truth(true), 7, 3);
    let b = TruthModel::from_truth(truth(true), 7, 3);
    let c = TruthModel::from_truth(truth(true), 8, 3);
    assert_eq!(samples(&a, 2), samples(&b, 2));
    assert_ne!(samples(&a, 2), samples(&c, 2));
    assert_ne!(samples(&a, 0), samples(&a, 1), "vehicles differ");
}

#[test]
fn truth_is_a_pure_function_of_time() {
    let model = TruthModel::from_truth(truth(true), 3, 2);
    let times = [5.003, 0.5, 12.0, 5.003, 0.5, 0.504, 12.0, 5.003];
    let first: Vec<_> = times.iter().map(|&t| model.at(1, t)).collect();
    let fresh = TruthModel::from_truth(truth(true), 3, 2);
    for (t, expected) in times.iter().zip(&first).rev() {
        assert_eq!(fresh.at(1, *t), *expected, "t = {t}");
        assert_eq!(model.at(1, *t), *expected, "t = {t}");
    }
}

#[test]
fn noise_is_held_over_its_period_and_bounded() {
    let model = TruthModel::from_truth(truth(false), 3, 1);
    let clean = TruthModel::from_truth(
        Truth {
            noise: None,
            ..truth(false)
        },
        3,
        1,
    );
    let noise = |t: f64| model.at(0, t).d_v - clean.at(0, t).d_v;
    assert!(
        (noise(0.0301) - noise(0.0399)).norm() < 1e-12,
        "held within a period"
    );
    let draws: Vec<_> = (0..2000).map(|k| noise(k as f64 * 0.01 + 0.005)).collect();
    for d in &draws {
        assert!(
            d.x.abs() <= 0.1 && d.y.abs() <= 0.2 && d.z.abs() <= 0.3,
            "{d}"
        );
    }
    let mean = draws.iter().sum::<Vector3<f64>>() / draws.len() as f64;
    assert!(mean.norm() < 0.02, "zero-mean noise, got {mean}");
    assert!(
        draws.windows(2).all(|w| w[0] != w[1]),
        "a new draw per period"
    );
}

#[test]
fn without_random_phases_the_signals_are_the_file_ones() {
    let model = TruthModel::from_truth(
        Truth {
            noise: None,
            ..truth(false)
        },
        3,
        2,
    );
    let p = model.at(1, 2.0);
    assert_eq!(p.d_v.x, 0.5 + 0.2 * 1.0f64.sin());
    assert_eq!(p.d_omega.y, 0.3 + 0.2 * 1.0f64.sin());
    assert_eq!(p.d_omega.z, 0.0);
    assert!(model.phases(1).iter().all(|&phase| phase == 0.0));
}

#[test]
fn random_phases_are_uniform_per_vehicle_and_term() {
    let model = TruthModel::from_truth(truth(true), 11, 200);
    let all: Vec<f64> = (0..200).flat_map(|v| model.phases(v).to_vec()).collect();
    assert_eq!(all.len(), 200 * 5);
    assert!(all.iter().all(|p| (0.0..std::f64::consts::TAU).contains(p)));
    let mean = all.iter().sum::<f64>() / all.len() as f64;
    assert!((mean - std::f64::consts::PI).abs() < 0.2, "mean {mean}");
}

#[test]
fn mass_stays_positive_and_inertia_steps_at_its_time() {
    let model = TruthModel::from_truth(truth(true), 1, 1);
    for k in 0..10_000 {
        let p = model.at(0, k as f64 * 0.01);
        assert!(p.mass_scale >= 0.7 - 1e-12 && p.mass_scale <= 1.3 + 1e-12);
    }
    assert_eq!(model.at(0, 9.999).inertia_scale, Vector3::repeat(1.0));
    assert_eq!(model.at(0, 10.0).inertia_scale, Vector3::repeat(2.0));
}

/// `World::new` integrates the scenario's truth: under hover thrust a constant
/// d_v = 0.3 m/s² along x gives x = ½·0.3·t².
#[test]
fn world_new_applies_the_scenario_truth() {
    use swarm_schemas::scenario::StartLayout;
    use swarm_schemas::wire::Command;

    let text = include_str!("../../../scenarios/c1-goal.toml");
    let mut scenario = Scenario::parse(text, "c1-goal.toml").unwrap();
    scenario.fleet.count = 1;
    scenario.fleet.start = StartLayout::Positions {
        positions_m: vec![[0.0, 0.0, -5.0]],
    };
    let mut truth = Truth::default();
    truth.velocity_disturbance[0].offset = 0.3;
    scenario.truth = Some(truth);
    let mut world = crate::World::new(&scenario);
    let hover = Command::thrust_torque(0, 0, 0.35 * crate::GRAVITY_M_S2, [0.0; 3]);
    world.apply(&hover).unwrap();
    for _ in 0..1000 {
        world.step();
    }
    let t = world.time_s();
    let x = world.frame().next().unwrap().position[0];
    assert!((x - 0.15 * t * t).abs() < 1e-9, "x = {x} at t = {t}");
}

#[test]
fn scenario_without_truth_is_the_nominal_world() {
    let text = include_str!("../../../scenarios/c1-goal.toml");
    let scenario = Scenario::parse(text, "c1-goal.toml").unwrap();
    let model = TruthModel::new(&scenario);
    assert_eq!(model.at(11, 3.0), Perturbation::default());
}
