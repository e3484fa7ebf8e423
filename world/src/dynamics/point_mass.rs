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
mod tests {
    use super::*;
    use crate::integrator::rk4_step;

    #[test]
    fn constant_force_gives_the_exact_parabola() {
        let (mass, h, steps) = (0.5, 1e-3, 3_000);
        let force = Vector3::new(0.4, -0.2, -1.0);
        let start = PointMassState {
            position: Vector3::new(1.0, 2.0, -3.0),
            velocity: Vector3::new(0.5, 0.0, -0.25),
        };
        let mut state = start;
        for k in 0..steps {
            state = rk4_step(&state, k as f64 * h, h, |_, x| {
                rates(x, &force, mass, &Vector3::zeros())
            });
        }
        let t = steps as f64 * h;
        let a = force / mass;
        let position = start.position + start.velocity * t + a * (0.5 * t * t);
        let velocity = start.velocity + a * t;
        // Only rounding separates RK4 from the parabola; observed 5e-13.
        assert!((state.position - position).norm() < 1e-11);
        assert!((state.velocity - velocity).norm() < 1e-11);
    }
}
