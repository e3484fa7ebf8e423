//! `[fleet.model.onboard]`: the flight controller on board every quadrotor, which turns a
//! setpoint command (thrust + attitude, thrust + body rates, velocity, position) into
//! torque at the physics rate, as an autopilot does between a ground station's radio and
//! its motors. Its laws and their derivation are the world crate's `onboard` module.
//! Absent, a quadrotor still has one, with the defaults below; a vehicle commanded by
//! thrust and torque never runs it.

use serde::{Deserialize, Serialize};

/// Gains and limits of the onboard loops (world module `onboard`). Each field may be
/// left out for its default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Onboard {
    /// k_q of the attitude loop ω_c = −k_q q_e (Q_e = Q_d⁻¹ ⊙ Q, η_e ≥ 0): the rate, 1/s,
    /// at which a small attitude error closes. Default 8; in [0.001, 100].
    pub attitude_gain_1_s: f64,
    /// k_ω of the rate loop τ = J k_ω (ω_c − ω) + ω × Jω: the rate, 1/s, at which a
    /// body-rate error closes. Default 50; in [0.001, 1000] and, times the physics step,
    /// at most 0.5 so the discrete loop follows the continuous one.
    pub rate_gain_1_s: f64,
    /// The largest body rate the attitude loop asks for, rad/s: in [0.1, 100]. Default 10.
    pub max_rate_rad_s: f64,
    /// k_p of the position loop v_c = k_p (p_d − p): 1/s. Default 1; in [0.001, 100].
    pub position_gain_1_s: f64,
    /// k_v of the velocity loop a_c = k_v (v_c − v): 1/s. Default 4 (with k_p = 1 the
    /// position loop is critically damped, k_v = 4 k_p); in [0.001, 100].
    pub velocity_gain_1_s: f64,
    /// The largest speed the position loop asks for, m/s: in [0.01, 100]. Default 3.
    pub max_speed_m_s: f64,
    /// The largest tilt of the thrust axis the velocity and position loops ask for, rad:
    /// in [0.01, 1.5]. Default 0.6 (34°).
    pub max_tilt_rad: f64,
    /// The most thrust the velocity and position loops ask for, as a multiple of the
    /// weight: in [1.01, 10]. Default 2.
    pub max_thrust_to_weight: f64,
}

impl Default for Onboard {
    fn default() -> Self {
        Onboard {
            attitude_gain_1_s: 8.0,
            rate_gain_1_s: 50.0,
            max_rate_rad_s: 10.0,
            position_gain_1_s: 1.0,
            velocity_gain_1_s: 4.0,
            max_speed_m_s: 3.0,
            max_tilt_rad: 0.6,
            max_thrust_to_weight: 2.0,
        }
    }
}
