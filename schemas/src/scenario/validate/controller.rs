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

/// `[controller.attitude] sends = "thrust_attitude"` only for laws whose rotational step
/// estimates nothing from the torque it computes: the vehicle's onboard loop decides the
/// torque, so an adaptive law's Ĵ⁻¹, ĉ, d̂_ω (c3, c4, ch3_quaternion) or Controller 2's
/// d̂_ω observer would be fed a torque never applied.
fn check_sends(c: &mut Checker, s: &Scenario) {
    let Some(attitude) = s.controller.attitude() else {
        return;
    };
    let estimates_from_torque = matches!(
        s.controller,
        ControllerSpec::C2(_)
            | ControllerSpec::C3(_)
            | ControllerSpec::C4(_)
            | ControllerSpec::Ch3Quaternion(_)
    );
    if attitude.sends == crate::scenario::Sends::ThrustAttitude && estimates_from_torque {
        c.fail(
            "controller.attitude.sends",
            format!(
                "\"thrust_attitude\" is not for {}: its attitude law estimates from the torque it computes, and the vehicle's onboard loop would apply another (hint: c1, c5 or ch3_euler)",
                s.controller.name()
            ),
        );
    }
}

pub(super) fn check_controller(c: &mut Checker, s: &Scenario) {
    check_sends(c, s);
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
mod tests;
