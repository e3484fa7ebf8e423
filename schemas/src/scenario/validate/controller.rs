//! `[controller]`: each law on the vehicles it drives, with gains in range, its observers
//! or adaptation, and the attitude loop a quadrotor law needs.

use super::adaptation::{check_c3_adaptation, check_ch3_adaptation};
use super::attitude_loop::{check_attitude_loop, check_thrust_limits};
use super::leader_follower::check_leader_follower;
use super::range::GAIN_1_S;
use super::{Checker, Range};
use crate::scenario::{
    AttitudeLoop, C5Gains, ControllerSpec, Scenario, Se3Gains, Takeoff, VehicleModel,
};

/// Controller 2's observer bandwidths and gain, rad/s or 1/s; the control period bounds
/// them further.
const OBSERVER_RATE: Range = Range::new(0.01, 1e3, "rad/s");
/// How long a take-off's climb or horizontal blend lasts.
const TAKEOFF_S: Range = Range::new(0.01, 600.0, "s");
/// When a take-off's horizontal blend starts.
const TAKEOFF_START_S: Range = Range::new(0.0, 600.0, "s");
/// se3's k_x, N/m.
const SE3_K_X: Range = Range::new(1e-3, 1e3, "N/m");
/// se3's k_v, N s/m.
const SE3_K_V: Range = Range::new(1e-3, 1e3, "N s/m");
/// se3's k_R, N m/rad.
const SE3_K_R: Range = Range::new(1e-4, 100.0, "N m/rad");
/// se3's k_Ω, N m s/rad; k_Ω / min diag(J) is further bounded by the control period.
const SE3_K_OMEGA: Range = Range::new(1e-4, 100.0, "N m s/rad");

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
            if let Some(t) = &g.takeoff {
                check_takeoff(c, t);
            }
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
        ControllerSpec::Se3(g) => check_se3(c, s, g),
    }
    if s.controller.leader_follower() {
        check_leader_follower(c, s);
    }
}

/// The take-off phase's times, s.
fn check_takeoff(c: &mut Checker, t: &Takeoff) {
    c.range("controller.takeoff.climb_s", t.climb_s, TAKEOFF_S);
    c.range(
        "controller.takeoff.horizontal_from_s",
        t.horizontal_from_s,
        TAKEOFF_START_S,
    );
    c.range("controller.takeoff.horizontal_s", t.horizontal_s, TAKEOFF_S);
    if let Some(a) = &t.attitude {
        c.range("controller.takeoff.attitude.k3", a.k3, GAIN_1_S);
        c.range("controller.takeoff.attitude.k4", a.k4, GAIN_1_S);
        c.range("controller.takeoff.attitude.fade_s", a.fade_s, TAKEOFF_S);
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

/// The SE(3) controller: quadrotors, gains in range, a body-rate damping the control
/// period can apply, and its thrust limits.
fn check_se3(c: &mut Checker, s: &Scenario, g: &Se3Gains) {
    c.range("controller.k_x", g.k_x, SE3_K_X);
    c.range("controller.k_v", g.k_v, SE3_K_V);
    c.range("controller.k_r", g.k_r, SE3_K_R);
    match &s.fleet.model {
        VehicleModel::Quadrotor(q) => {
            let smallest = q
                .inertia_kg_m2
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let product = g.k_omega / smallest * s.timing.control_period_s;
            if c.range("controller.k_omega", g.k_omega, SE3_K_OMEGA)
                && smallest > 0.0
                && product > 0.5
            {
                c.fail(
                    "controller.k_omega",
                    format!(
                        "divided by the smallest principal moment ({smallest} kg m²) and times control_period_s must be at most 0.5 for the sampled rate loop not to overshoot, got {product}"
                    ),
                );
            }
        }
        VehicleModel::PointMass(_) => {
            c.range("controller.k_omega", g.k_omega, SE3_K_OMEGA);
            c.fail(
                "controller.kind",
                "se3 drives quadrotors; fleet.model.kind is not quadrotor",
            );
        }
    }
    check_thrust_limits(c, "controller.limits", &g.limits);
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
    fn takeoff_times_are_in_range_and_located() {
        use crate::scenario::ControllerSpec;
        let table = "\n[controller.takeoff]\nclimb_s = 3.0\nhorizontal_from_s = 2.0\nhorizontal_s = 6.0\n\
                     \n[controller.takeoff.attitude]\nk3 = 30.0\nk4 = 15.0\nfade_s = 2.0\n";
        let text = format!("{C3_SINE}{table}");
        let s = Scenario::parse(&text, "t.toml").expect("a take-off in range");
        let ControllerSpec::C3(g) = s.controller else {
            panic!("c3-sine runs c3");
        };
        assert_eq!(g.takeoff.map(|t| t.end_s()), Some(8.0));
        assert_eq!(g.takeoff.map(|t| t.over_s()), Some(10.0));
        for (from, to, key) in [
            (
                "climb_s = 3.0",
                "climb_s = 0.0",
                "controller.takeoff.climb_s",
            ),
            (
                "horizontal_from_s = 2.0",
                "horizontal_from_s = -1.0",
                "controller.takeoff.horizontal_from_s",
            ),
            (
                "horizontal_s = 6.0",
                "horizontal_s = nan",
                "controller.takeoff.horizontal_s",
            ),
            ("k3 = 30.0", "k3 = 0.0", "controller.takeoff.attitude.k3"),
            ("k4 = 15.0", "k4 = 1000.0", "controller.takeoff.attitude.k4"),
            (
                "fade_s = 2.0",
                "fade_s = 0.0",
                "controller.takeoff.attitude.fade_s",
            ),
        ] {
            let bad = text.replace(from, to);
            let p = problems(&bad);
            assert_eq!(p.len(), 1, "{to}: {p:?}");
            assert_eq!(p[0].key, key);
            let line = bad.lines().position(|l| l == to).unwrap() + 1;
            assert_eq!(p[0].location.map(|(l, _)| l), Some(line), "{to}");
        }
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
    fn se3_reads_its_gains_and_refuses_them_out_of_range() {
        use crate::scenario::ControllerSpec;
        let s = Scenario::parse(SE3_GOAL, "se3-goal.toml").unwrap();
        let ControllerSpec::Se3(g) = s.controller else {
            panic!("se3-goal runs {}", s.controller.name());
        };
        assert_eq!((g.k_x, g.k_v, g.k_r, g.k_omega), (1.05, 1.05, 6.4, 0.64));
        assert_eq!(s.controller.name(), "se3");
        assert!(s.controller.attitude().is_none());
        assert_eq!(s.controller.thrust_limits().unwrap().1, "controller.limits");
        for (from, to, key) in [
            ("k_x = 1.05", "k_x = 0.0", "controller.k_x"),
            ("k_v = 1.05", "k_v = 2000.0", "controller.k_v"),
            ("k_r = 6.4", "k_r = nan", "controller.k_r"),
            ("k_omega = 0.64", "k_omega = -0.64", "controller.k_omega"),
            (
                "max_tilt_rad = 0.698",
                "max_tilt_rad = 1.6",
                "controller.limits.max_tilt_rad",
            ),
        ] {
            let p = problems(&SE3_GOAL.replace(from, to));
            assert_eq!(p.len(), 1, "{to}: {p:?}");
            assert_eq!(p[0].key, key);
            let line = SE3_GOAL.lines().position(|l| l == from).unwrap() + 1;
            assert_eq!(p[0].location.map(|(l, _)| l), Some(line), "{to}");
        }
        // k_Ω / J_x × 2 ms = 12 / 0.01567 × 0.002 = 1.5: a rate damping the sampled loop
        // cannot apply.
        let p = problems(&SE3_GOAL.replace("k_omega = 0.64", "k_omega = 12.0"));
        assert_eq!(p[0].key, "controller.k_omega");
        assert!(
            p[0].message.contains("control_period_s"),
            "{}",
            p[0].message
        );
    }

    #[test]
    fn se3_safety_filter_is_bounded_by_its_own_limits() {
        let filter = "\n[safety_filter]\nbraking_m_s2 = 13.0\nrate_1_s = 5.0\nmargin_m = 0.2\n";
        let p = problems(&format!("{SE3_GOAL}{filter}"));
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "safety_filter.braking_m_s2");
        assert!(
            p[0].message.contains("controller.limits"),
            "{}",
            p[0].message
        );
        Scenario::parse(
            &format!("{SE3_GOAL}{}", filter.replace("13.0", "6.3")),
            "t.toml",
        )
        .expect("a braking within the limits");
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
