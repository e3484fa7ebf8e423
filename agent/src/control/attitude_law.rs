//! The types the attitude side of every quadrotor law shares, below the modules that
//! produce and consume them: the attitude reference (Q_d, ω_d, ω̇_d) and the thrust the
//! extraction shapes ([`Shaped`], module `attitude_reference`), the rotational step a law
//! plugs into the cascade ([`AttitudeLaw`], module `cascade`; the thesis's law in module
//! `attitude`), and the heading error.

use nalgebra::{UnitQuaternion, Vector3};

use super::extraction::EulerMotion;
use crate::sensing::OwnState;

/// What the attitude loop tracks: Q_d with the desired frame's body rate and its rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeReference {
    pub attitude: UnitQuaternion<f64>,
    /// ω_d, in the desired frame.
    pub rate: Vector3<f64>,
    /// ω̇_d, in the desired frame.
    pub acceleration: Vector3<f64>,
}

/// The thrust and the attitude reference for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaped {
    /// T = m‖F‖.
    pub thrust: f64,
    /// Filtered roll and pitch with ψ_d, and their first two derivatives.
    pub motion: EulerMotion,
    /// Q_d of those angles, with ω_d and ω̇_d in the desired frame.
    pub attitude: AttitudeReference,
}

/// A quadrotor law's rotational step: the body torque that tracks the attitude reference
/// the cascade extracted.
pub trait AttitudeLaw {
    /// What the law computed besides the torque (its errors, for an update law or a test).
    type Output;

    /// τ for the measured attitude and body rate in `own`, towards `target`.
    fn step(&self, own: &OwnState, target: &Shaped) -> RotationalStep<Self::Output>;
}

/// What a rotational step hands back to the cascade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationalStep<O> {
    /// τ, N m, in the body frame.
    pub torque: Vector3<f64>,
    /// Q_e = Q_d⁻¹ ⊙ Q as the shortest rotation, whose angle the telemetry reports.
    pub error: UnitQuaternion<f64>,
    pub output: O,
}

/// `angle` wrapped into (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped == -PI { PI } else { wrapped }
}

/// ψ − ψ_d, wrapped, for attitude Q with ZYX yaw ψ.
pub fn heading_error(attitude: &UnitQuaternion<f64>, desired_heading: f64) -> f64 {
    wrap_angle(attitude.euler_angles().2 - desired_heading)
}
