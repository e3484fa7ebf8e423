//! Rigid-body motion of one quadrotor: its state and the rate function of thesis (2.9)
//! with the disturbances of (4.81).
//!
//! Frames as in thesis §2.1: earth NED (z down, gravity along +e3), body FRD. The
//! attitude Q is the body-to-earth rotation, so the thesis's R_Qᵀ(Q) e3 of (2.8) is
//! `attitude * e3`: the body z axis seen from the earth, along which the rotors push
//! with −T.

use std::ops::{Add, Mul};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::integrator::Integrable;

/// Gravitational acceleration g of thesis (2.9), m/s².
pub use swarm_schemas::GRAVITY_M_S2;

/// Position, velocity, attitude and angular velocity of one quadrotor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadrotorState {
    /// Earth-frame (NED) position p, m.
    pub position: Vector3<f64>,
    /// Earth-frame velocity v, m/s.
    pub velocity: Vector3<f64>,
    /// Body-to-earth attitude Q.
    pub attitude: UnitQuaternion<f64>,
    /// Body-frame angular velocity ω, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl QuadrotorState {
    /// At rest and level, heading north, at `position`.
    pub fn at_rest(position: Vector3<f64>) -> QuadrotorState {
        QuadrotorState {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// Time derivative of a [`QuadrotorState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadrotorRates {
    /// ṗ, m/s.
    pub velocity: Vector3<f64>,
    /// v̇, m/s².
    pub acceleration: Vector3<f64>,
    /// Q̇, not a unit quaternion.
    pub attitude: Quaternion<f64>,
    /// ω̇, rad/s².
    pub angular_acceleration: Vector3<f64>,
}

/// The actuator input of Thesis (2.9): total thrust T (N, along −z of the body) and body
/// torque τ (N m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ThrustTorque {
    pub thrust: f64,
    pub torque: Vector3<f64>,
}

/// Mass m (kg) and principal moments of inertia diag(J) (kg m²) at one instant; both may
/// vary in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    pub mass: f64,
    pub inertia: Vector3<f64>,
}

/// Thesis (2.9), with the disturbances of (4.81):
/// ṗ = v; v̇ = g e3 − (T/m) R_Qᵀ(Q) e3 + d_v; Q̇ = ½ Q ⊙ [0, ω];
/// ω̇ = J⁻¹(τ − ω × Jω) + d_ω.
///
/// d_ω enters as an angular acceleration as in (4.81) (J d_ω as a torque); (4.38) adds
/// it as a torque instead, which is the same disturbance scaled by J⁻¹.
pub fn rates(
    state: &QuadrotorState,
    input: &ThrustTorque,
    body: &RigidBody,
    d_v: &Vector3<f64>,
    d_omega: &Vector3<f64>,
) -> QuadrotorRates {
    let thrust_axis = state.attitude * Vector3::z();
    let acceleration = Vector3::z() * GRAVITY_M_S2 - thrust_axis * (input.thrust / body.mass) + d_v;

    let omega = state.angular_velocity;
    let attitude = state.attitude.quaternion() * Quaternion::from_imag(omega) * 0.5;

    let momentum = body.inertia.component_mul(&omega);
    let angular_acceleration =
        (input.torque - omega.cross(&momentum)).component_div(&body.inertia) + d_omega;

    QuadrotorRates {
        velocity: state.velocity,
        acceleration,
        attitude,
        angular_acceleration,
    }
}

impl Add for QuadrotorRates {
    type Output = QuadrotorRates;

    fn add(self, other: QuadrotorRates) -> QuadrotorRates {
        QuadrotorRates {
            velocity: self.velocity + other.velocity,
            acceleration: self.acceleration + other.acceleration,
            attitude: self.attitude + other.attitude,
            angular_acceleration: self.angular_acceleration + other.angular_acceleration,
        }
    }
}

impl Mul<f64> for QuadrotorRates {
    type Output = QuadrotorRates;

    fn mul(self, factor: f64) -> QuadrotorRates {
        QuadrotorRates {
            velocity: self.velocity * factor,
            acceleration: self.acceleration * factor,
            attitude: self.attitude * factor,
            angular_acceleration: self.angular_acceleration * factor,
        }
    }
}

impl Integrable for QuadrotorState {
    type Rate = QuadrotorRates;

    /// Moves along `rate` and renormalises Q. Projecting Q back onto the unit sphere is
    /// the same as integrating the extension Q̇ = ½ (Q/‖Q‖) ⊙ [0, ω] of (2.9) off the
    /// sphere, whose exact solutions from a unit Q are those of (2.9); so RK4 keeps its
    /// order even though every stage is normalised.
    fn advanced(&self, rate: &QuadrotorRates, h: f64) -> QuadrotorState {
        QuadrotorState {
            position: self.position + rate.velocity * h,
            velocity: self.velocity + rate.acceleration * h,
            attitude: UnitQuaternion::new_normalize(self.attitude.quaternion() + rate.attitude * h),
            angular_velocity: self.angular_velocity + rate.angular_acceleration * h,
        }
    }
}

#[cfg(test)]
mod tests;
