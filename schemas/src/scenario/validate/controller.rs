//! `[controller]`: each law on the vehicles it drives, with gains in range, its observers
//! or adaptation, and the attitude loop a quadrotor law needs.

use super::adaptation::{check_c3_adaptation, check_ch3_adaptation};
use super::attitude_loop::check_attitude_loop;
use super::leader_follower::check_leader_follower;
use super::{Checker, Range};
use crate::scenario::{AttitudeLoop, C5Gains, ControllerSpec, Scenario, VehicleModel};

/// Every gain k1, k2 (and k3, k4 of the attitude loop), 1/s.
pub(super) const GAIN_1_S: Range = Range::new(1e-3, 100.0, "1/s");
/// Controller 2's observer bandwidths and gain, rad/s or 1/s; the control period bounds
/// them further.
const OBSERVER_RATE: Range = Range::new(0.01, 1e3, "rad/s");

pub(super) fn check_controller(c: &mut Checker, s: &Scenario) {
    match &s.controller {
        ControllerSpec::C1(g) => check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude),
        ControllerSpec::C2(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            let o = &g.observer;
            for (key, rate) in [
                ("velocity_bandwidth_rad_s", o.velocity_bandwidth_rad_s),
                ("neighbour_bandwidth_rad_s", o.neighbour_bandwidth_rad_s),
                (
                    "angular_disturbance_gain_1_s",
                    o.angular_disturbance_gain_1_s,
                ),
            ] {
                c.discrete_rate(
                    &format!("controller.observer.{key}"),
                    rate,
                    OBSERVER_RATE,
                    s,
                );
            }
        }
        ControllerSpec::C3(g) | ControllerSpec::C4(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            check_c3_adaptation(c, s, &g.adaptation);
        }
        ControllerSpec::C5(g) => check_c5(c, s, g),
        ControllerSpec::Ch3Euler(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            check_single_vehicle(c, s);
        }
        ControllerSpec::Ch3Quaternion(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            check_single_vehicle(c, s);
            check_ch3_adaptation(c, s, &g.adaptation);
        }
    }
    if s.controller.leader_follower() {
        check_leader_follower(c, s);
    }
}

/// Controller 5: point masses, or quadrotors with an attitude loop.
fn check_c5(c: &mut Checker, s: &Scenario, g: &C5Gains) {
    match (&s.fleet.model, &g.attitude) {
        (VehicleModel::PointMass(_), None) => {}
        (VehicleModel::PointMass(_), Some(_)) => c.fail(
            "controller.attitude",
            "is for quadrotors; point-mass vehicles (4.164) take the force law directly",
        ),
        (VehicleModel::Quadrotor(_), Some(a)) => check_attitude_loop(c, s, a),
        (VehicleModel::Quadrotor(_), None) => c.fail(
            "controller.attitude",
            "is required for c5 on quadrotors: k3, k4, limits and attitude_filter of the attitude loop under the force law",
        ),
    }
    c.range("controller.k1", g.k1, GAIN_1_S);
    c.range("controller.k2", g.k2, GAIN_1_S);
}

/// The chapter 3 trackers steer one vehicle and have no avoidance term.
fn check_single_vehicle(c: &mut Checker, s: &Scenario) {
    if s.fleet.count != 1 {
        c.fail(
            "fleet.count",
            format!(
                "must be 1 for {}: the chapter 3 trackers have no collision avoidance, got {}",
                s.controller.name(),
                s.fleet.count
            ),
        );
    }
}

/// What every quadrotor law shares: a quadrotor fleet, positive gains k1, k2 and a valid
/// attitude loop.
fn check_quadrotor_law(c: &mut Checker, s: &Scenario, k1: f64, k2: f64, attitude: &AttitudeLoop) {
    if !matches!(s.fleet.model, VehicleModel::Quadrotor(_)) {
        c.fail(
            "controller.kind",
            format!(
                "{} drives quadrotors; fleet.model.kind is not quadrotor",
                s.controller.name()
            ),
        );
    }
    c.range("controller.k1", k1, GAIN_1_S);
    c.range("controller.k2", k2, GAIN_1_S);
    check_attitude_loop(c, s, attitude);
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;
    use crate::scenario::fixtures::*;

    #[test]
    fn nan_is_rejected() {
        let text = C1_GOAL.replace("k2 = 2.0", "k2 = nan");
        let p = problems(&text);
        assert_eq!(p[0].key, "controller.k2");
        assert!(p[0].message.contains("finite"));
    }

    #[test]
    fn c2_observer_bandwidths_must_suit_the_control_period() {
        let text = C2_SINE.replace(
            "velocity_bandwidth_rad_s = 20.0",
            "velocity_bandwidth_rad_s = 300.0",
        );
        let p = problems(&text);
        assert_eq!(p[0].key, "controller.observer.velocity_bandwidth_rad_s");
        assert!(
            p[0].message.contains("control_period_s"),
            "{}",
            p[0].message
        );
        let line = text.lines().position(|l| l.contains("300.0")).unwrap() + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
        let text = C2_SINE.replace(
            "angular_disturbance_gain_1_s = 20.0",
            "angular_disturbance_gain_1_s = -1.0",
        );
        assert_eq!(
            problems(&text)[0].key,
            "controller.observer.angular_disturbance_gain_1_s"
        );
    }

    #[test]
    fn chapter_3_trackers_fly_one_vehicle() {
        let text = CH3_TRACK
            .replace("count = 1", "count = 2")
            .replace(
                "positions_m = [[0.0, 0.0, 0.0]]",
                "positions_m = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]",
            )
            .replace(
                "offsets_m = [[0.0, 0.0, 0.0]]",
                "offsets_m = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]",
            );
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "fleet.count");
        assert!(p[0].message.contains("ch3_euler"), "{}", p[0].message);
    }

    #[test]
    fn c5_needs_an_attitude_loop_on_quadrotors_only() {
        let quadrotors = C5_GOAL.replace(
            "kind = \"point_mass\"\nmass_kg = 0.35",
            "kind = \"quadrotor\"\nmass_kg = 0.35\ninertia_kg_m2 = [15.67e-3, 15.67e-3, 28.34e-3]\n\
             arm_length_m = 0.15\nthrust_coefficient = 192.32e-7\ndrag_coefficient = 4.003e-7",
        );
        let keys: Vec<String> = problems(&quadrotors).into_iter().map(|p| p.key).collect();
        assert_eq!(keys, ["controller.attitude"]);
        let attitude = "\n[controller.attitude]\nk3 = 5.0\nk4 = 2.0\n\
            limits = { min_vertical_m_s2 = 2.943, max_tilt_rad = 0.698, max_m_s2 = 19.62 }\n\
            attitude_filter = { natural_frequency_rad_s = 40.0, damping = 1.0 }\n";
        let with_loop = quadrotors.replace("\n[avoidance]", &format!("{attitude}\n[avoidance]"));
        Scenario::parse(&with_loop, "test.toml").expect("c5 on quadrotors with an attitude loop");
        let bad_loop = with_loop.replace("k4 = 2.0", "k4 = -2.0");
        let keys: Vec<String> = problems(&bad_loop).into_iter().map(|p| p.key).collect();
        assert_eq!(keys, ["controller.attitude.k4"]);
        let on_point_masses = C5_GOAL.replace("\n[avoidance]", &format!("{attitude}\n[avoidance]"));
        let keys: Vec<String> = problems(&on_point_masses)
            .into_iter()
            .map(|p| p.key)
            .collect();
        assert_eq!(keys, ["controller.attitude"]);
    }
}
