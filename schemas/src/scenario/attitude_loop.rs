//! `[controller.attitude]`: the cascade under a quadrotor force law — thrust limits,
//! attitude command filter, attitude gains k3, k4 — that every quadrotor law shares.

use serde::{Deserialize, Serialize};

/// The cascade under a quadrotor force law, `[controller.attitude]`: the bounds on the
/// specific force F, the command filter on the extracted attitude, and the attitude
/// gains. Controllers 1–4 and the §3.2 tracker run the quaternion loop (4.25)–(4.32) (or
/// its variants (4.67)–(4.74), (4.101)–(4.109), (3.42)–(3.44)); the §3.1 tracker runs the
/// Euler-angle loop (3.20)–(3.29) with the same two gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeLoop {
    /// k3 > 0 of the virtual control α_ω = −k3 Gᵀq_e + R(Q_e)ᵀω_d (4.29), (4.71),
    /// (4.105), (4.152), (3.44), or α_ω = W(η)(−k3 η_e + α̇_η) (3.24): the rate, 1/s, at
    /// which the attitude error closes. Thesis 5 (1 in §3.1.3 and §4.5.3). In
    /// [0.001, 100].
    pub k3: f64,
    /// k4 > 0 of the torque τ = J(−k4 ω_e + α̇_ω − Gᵀq_e) + ω × Jω (4.32), (4.74),
    /// (4.108), (4.155), (3.44), (3.29): the rate, 1/s, at which the body-rate error
    /// closes. Thesis 2 (1 in §3.1.3 and §4.5.3). In [0.001, 100].
    pub k4: f64,
    /// `[controller.attitude.limits]`: the set F is kept in; the thesis has none.
    pub limits: ThrustLimits,
    /// `[controller.attitude.attitude_filter]`: the filter ω_d and its rate come from.
    pub attitude_filter: CommandFilterSpec,
    /// What the cascade sends the vehicle: `thrust_torque` (the default, the thesis's
    /// cascade whole) or `thrust_attitude`, T and Q_d for the vehicle's onboard loop
    /// (`[fleet.model.onboard]`) to turn into torque at the physics rate.
    #[serde(default, skip_serializing_if = "Sends::is_thrust_torque")]
    pub sends: Sends,
}

/// What a quadrotor law's cascade sends the vehicle (`[controller.attitude] sends`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sends {
    /// T and the law's own torque τ: the thesis's cascade, the command link carries
    /// torques.
    #[default]
    ThrustTorque,
    /// T and the extracted, filtered Q_d; the law's torque is computed for the telemetry
    /// but the vehicle's onboard attitude loop decides the torque it gets. Only for laws
    /// that estimate nothing from their torque (c1, c5, ch3_euler; validated).
    ThrustAttitude,
}

impl Sends {
    /// Whether this is the default.
    pub fn is_thrust_torque(&self) -> bool {
        *self == Sends::ThrustTorque
    }
}

/// Bounds on the commanded specific force F, which (4.21) leaves unbounded although rotors
/// only push (DESIGN.md: the thesis's own climb asks for F3 < 0): the admissible set K of
/// module `thrust_limits` of the agent crate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustLimits {
    /// f_min, the least upward component F3, m/s²: in [0.01, 9.8] (below g), so thrust
    /// stays positive
    /// and the vehicle can still descend; 0.3 g = 2.943 in the shipped files.
    pub min_vertical_m_s2: f64,
    /// θ_max, the largest tilt of the thrust axis from vertical, rad: in [0.01, 1.5]
    /// (below π/2);
    /// 0.698 (40°) in the shipped files, 1.0 for the §3.1 figure-eight.
    pub max_tilt_rad: f64,
    /// f_max, the largest ‖F‖ = T/m, m/s²: in [0.01, 200] and above g or the vehicle
    /// cannot hover; 2 g in
    /// the shipped files (3 g for the figure-eight).
    pub max_m_s2: f64,
}

/// Second-order filter ẍ_c = ω_n²(x − x_c) − 2ζω_n ẋ_c on the extracted roll and pitch,
/// which gives the attitude reference its exact first and second derivatives (for ω_d of
/// (2.18) and its rate) instead of differencing it. (The agent crate's `CommandFilter` is
/// the filter itself.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandFilterSpec {
    /// ω_n, rad/s: in [0.1, 1000], with ω_n × control period ≤ 0.5 for the discrete
    /// filter to follow
    /// the continuous one; 40–100 in the shipped files. Its lag, about 2ζ/ω_n, is a
    /// tracking error the attitude loop does not remove.
    pub natural_frequency_rad_s: f64,
    /// ζ: in [0.1, 10]; 1 (critically damped, no overshoot) in the shipped files.
    pub damping: f64,
}
