use std::f64::consts::FRAC_PI_2;

use swarm_schemas::Scenario;
use swarm_schemas::scenario::{PointMassParams, StartLayout, VehicleModel};
use swarm_schemas::wire::{Command, Crash};

use super::*;
use crate::{GRAVITY_M_S2, World};

/// c1-goal's quadrotor (0.35 kg, Ix = 15.67e-3 kg m²; 1 ms physics, 2 ms control)
/// alone at `start`, under `rule`.
fn world(start: [f64; 3], rule: CrashRule, model: Option<VehicleModel>) -> World {
    let text = include_str!("../../../scenarios/c1-goal.toml");
    let mut scenario = Scenario::parse(text, "c1-goal.toml").expect("c1-goal is valid");
    scenario.fleet.count = 1;
    scenario.fleet.start = StartLayout::Positions {
        positions_m: vec![start],
    };
    scenario.fleet.model = model.unwrap_or(scenario.fleet.model);
    scenario.crash = Some(rule);
    World::new(&scenario)
}

/// Steps `world` for up to `seconds`; the crash, once a step reports it.
fn first_crash(world: &mut World, seconds: f64) -> Option<Crash> {
    for _ in 0..(seconds / 0.002).round() as u64 {
        world.step();
        if let Some(crash) = world.new_crashes().next() {
            return Some(*crash);
        }
    }
    None
}

const RULE: CrashRule = CrashRule {
    landing_speed_m_s: 1.0,
    bounds_m: 100.0,
};

fn tilt(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

#[test]
fn tipped_is_past_90_degrees_of_tilt_whatever_the_axis_and_heading() {
    let just = 1e-6;
    for yaw in [0.0, 1.0, -2.5] {
        assert!(!tipped(&tilt(0.0, 0.0, yaw)));
        assert!(!tipped(&tilt(FRAC_PI_2 - just, 0.0, yaw)));
        assert!(tipped(&tilt(FRAC_PI_2 + just, 0.0, yaw)));
        assert!(!tipped(&tilt(0.0, -(FRAC_PI_2 - just), yaw)));
        assert!(tipped(&tilt(0.0, -(FRAC_PI_2 + just), yaw)));
        assert!(tipped(&tilt(std::f64::consts::PI, 0.0, yaw)), "upside down");
    }
    // Against the thrust axis itself, over a spread of attitudes.
    for k in 0..500 {
        let k = f64::from(k);
        let q = tilt(0.37 * k, 0.11 * k, 0.05 * k);
        assert_eq!(tipped(&q), (q * Vector3::z()).z < 0.0, "{q:?}");
    }
}

#[test]
fn a_hard_landing_is_a_crash_a_gentle_one_is_not() {
    let (p, v, level) = (Vector3::zeros(), Vector3::zeros(), tilt(0.0, 0.0, 0.0));
    assert_eq!(judge(&RULE, 0.9, &p, &v, Some(&level)), None);
    assert_eq!(
        judge(&RULE, 4.1, &p, &v, Some(&level)),
        Some((CrashCause::GROUND_IMPACT, 4.1))
    );
    assert_eq!(
        judge(&RULE, 4.1, &p, &v, None).unwrap().0,
        CrashCause::GROUND_IMPACT
    );
}

#[test]
fn tipping_or_leaving_the_bounds_is_a_crash_at_the_vehicle_s_speed() {
    let v = Vector3::new(3.0, 0.0, 4.0);
    let aloft = Vector3::new(99.0, -99.0, -99.0);
    let flipped = tilt(2.0, 0.0, 0.0);
    assert_eq!(
        judge(&RULE, 0.0, &aloft, &v, Some(&tilt(0.5, 0.5, 0.0))),
        None
    );
    assert_eq!(
        judge(&RULE, 0.0, &aloft, &v, Some(&flipped)),
        Some((CrashCause::TIPPED, 5.0))
    );
    assert_eq!(
        judge(&RULE, 0.0, &aloft, &v, None),
        None,
        "a point mass never tips"
    );
    for out in [[100.5, 0.0, -1.0], [0.0, -100.5, -1.0], [0.0, 0.0, -100.5]] {
        let out = Vector3::from(out);
        assert_eq!(
            judge(&RULE, 0.0, &out, &v, None),
            Some((CrashCause::OUT_OF_BOUNDS, 5.0))
        );
    }
}

#[test]
fn a_vehicle_dropped_from_10_m_crashes_at_free_fall_speed() {
    let mut w = world([1.0, 2.0, -10.0], CrashRule::default(), None);
    let crash = first_crash(&mut w, 3.0).expect("it hits the ground");
    // No drag: v = √(2 g h) at t = √(2 h / g), found at the end of that physics step.
    let (speed, at) = (
        (2.0 * GRAVITY_M_S2 * 10.0).sqrt(),
        (20.0 / GRAVITY_M_S2).sqrt(),
    );
    let found_at = crash.sim_time_ns as f64 * 1e-9;
    assert_eq!(crash.cause, CrashCause::GROUND_IMPACT);
    assert!(
        (crash.speed_m_s - speed).abs() < GRAVITY_M_S2 * 1e-3,
        "{crash:?}"
    );
    assert!(found_at >= at && found_at < at + 1e-3, "{found_at} s");
    assert_eq!(crash.position, [1.0, 2.0, 0.0]);
    assert_eq!(crash.tick, w.tick());
    assert!(crash.sim_time_ns <= w.sim_time_ns());
    // Reported once; the vehicle lies on the ground.
    for _ in 0..100 {
        w.step();
        assert_eq!(w.new_crashes().count(), 0);
    }
    assert_eq!(w.frame().next().unwrap().position, [1.0, 2.0, 0.0]);
}

#[test]
fn a_touch_down_below_the_landing_speed_is_no_crash_and_above_it_is() {
    // Dropped from h, a vehicle lands at √(2 g h): 0.89 m/s from 4 cm, 1.08 m/s from 6 cm.
    let mut gentle = world([0.0, 0.0, -0.04], CrashRule::default(), None);
    assert_eq!(first_crash(&mut gentle, 2.0), None);
    let mut hard = world([0.0, 0.0, -0.06], CrashRule::default(), None);
    let crash = first_crash(&mut hard, 2.0).expect("1.08 m/s is too fast");
    assert!((crash.speed_m_s - 1.085).abs() < 0.01, "{crash:?}");
    let lenient = CrashRule {
        landing_speed_m_s: 1.2,
        ..CrashRule::default()
    };
    assert_eq!(
        first_crash(&mut world([0.0, 0.0, -0.06], lenient, None), 2.0),
        None
    );
}

#[test]
fn hovering_or_resting_on_the_ground_is_no_crash() {
    let mut aloft = world([0.0, 0.0, -5.0], CrashRule::default(), None);
    let hover = Command::thrust_torque(0, 0, 0.35 * GRAVITY_M_S2, [0.0; 3]);
    aloft.apply(&hover).unwrap();
    assert_eq!(first_crash(&mut aloft, 5.0), None);
    let mut grounded = world([0.0, 0.0, 0.0], CrashRule::default(), None);
    assert_eq!(first_crash(&mut grounded, 5.0), None);
}

#[test]
fn rolling_over_in_flight_is_a_crash_at_90_degrees() {
    // A constant roll torque τ tilts the vehicle by ½ (τ/Ix) t², 90° at t = √(π Ix/τ).
    let (torque, ix) = (0.01, 15.67e-3);
    let mut w = world([0.0, 0.0, -50.0], CrashRule::default(), None);
    let command = Command::thrust_torque(0, 0, 0.35 * GRAVITY_M_S2, [torque, 0.0, 0.0]);
    w.apply(&command).unwrap();
    let crash = first_crash(&mut w, 5.0).expect("it rolls over");
    let at = (std::f64::consts::PI * ix / torque).sqrt();
    let found_at = crash.sim_time_ns as f64 * 1e-9;
    assert_eq!(crash.cause, CrashCause::TIPPED);
    assert!(
        found_at >= at && found_at < at + 1e-3,
        "{found_at} s, not {at} s"
    );
    assert!(
        crash.position[2] < -45.0,
        "in the air: {:?}",
        crash.position
    );
}

#[test]
fn a_point_mass_leaving_the_bounds_is_a_crash() {
    let rule = CrashRule {
        bounds_m: 5.0,
        ..CrashRule::default()
    };
    let model = VehicleModel::PointMass(PointMassParams { mass_kg: 1.0 });
    let mut w = world([0.0, 0.0, -1.0], rule, Some(model));
    // 2 m/s² north (the double integrator of (4.164) has no gravity): x = t², past
    // 5 m at √5 s.
    w.apply(&Command::force(0, 0, [2.0, 0.0, 0.0])).unwrap();
    let crash = first_crash(&mut w, 5.0).expect("it leaves the world");
    assert_eq!(crash.cause, CrashCause::OUT_OF_BOUNDS);
    assert!(
        crash.position[0] > 5.0 && crash.position[0] < 5.01,
        "{crash:?}"
    );
    assert!(
        (crash.speed_m_s - 2.0 * 5f64.sqrt()).abs() < 0.01,
        "{crash:?}"
    );
}
