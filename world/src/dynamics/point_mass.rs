//! The second-order vehicle of Controller 5: a double integrator, thesis (4.164).

use std::ops::{Add, Mul};

use nalgebra::Vector3;

use crate::integrator::Integrable;

/// Position and velocity of one point-mass vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassState {
    /// Earth-frame (NED) position, m.
    pub position: Vector3<f64>,
    /// Earth-frame velocity, m/s.
    pub velocity: Vector3<f64>,
}

impl PointMassState {
    /// At rest at `position`.
    pub fn at_rest(position: Vector3<f64>) -> PointMassState {
        PointMassState {
            position,
            velocity: Vector3::zeros(),
        }
    }
}

/// Time derivative of a [`PointMassState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassRates {
    /// ṗ, m/s.
    pub velocity: Vector3<f64>,
    /// v̇, m/s².
    pub acceleration: Vector3<f64>,
}

/// Thesis (4.164): ṗ = v, v̇ = F, here with F = force/m + d_v.
///
/// The thesis's F is the acceleration itself and (4.164) has no gravity term, so none is
/// added: the commanded force is the net force. The wire carries newtons, hence the
/// division by the (possibly time-varying) mass; with m = 1 kg and d_v = 0 this is
/// (4.164) exactly. d_v is the translational disturbance of (4.38), for symmetry with
/// the quadrotor.
pub fn rates(
    state: &PointMassState,
    force: &Vector3<f64>,
    mass: f64,
    d_v: &Vector3<f64>,
) -> PointMassRates {
    PointMassRates {
        velocity: state.velocity,
        acceleration: force / mass + d_v,
    }
}

impl Add for PointMassRates {
    type Output = PointMassRates;

    fn add(self, other: PointMassRates) -> PointMassRates {
        PointMassRates {
            velocity: self.velocity + other.velocity,
            acceleration: self.acceleration + other.acceleration,
        }
    }
}

impl Mul<f64> for PointMassRates {
    type Output = PointMassRates;

    fn mul(self, factor: f64) -> PointMassRates {
        PointMassRates {
            velocity: self.velocity * factor,
            acceleration: self.acceleration * factor,
        }
    }
}

impl Integrable for PointMassState {
    type Rate = PointMassRates;

    fn advanced(&self, rate: &PointMassRates, h: f64) -> PointMassState {
        PointMassState {
            position: self.position + rate.velocity * h,
            velocity: self.velocity + rate.acceleration * h,
        }
    }
}

#[cfg(test)]
mod tests;
