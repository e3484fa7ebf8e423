//! Conversions between the wire's [`VehicleState`] (plain arrays, quaternion scalar
//! first) and the nalgebra states the dynamics integrate.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use swarm_schemas::wire::VehicleState;

use crate::dynamics::point_mass::PointMassState;
use crate::dynamics::quadrotor::QuadrotorState;

/// `[η, q1, q2, q3]`.
pub fn attitude_to_wire(attitude: &UnitQuaternion<f64>) -> [f64; 4] {
    [attitude.w, attitude.i, attitude.j, attitude.k]
}

/// The unit quaternion nearest `[η, q1, q2, q3]`; the wire value must not be zero.
pub fn attitude_from_wire(attitude: &[f64; 4]) -> UnitQuaternion<f64> {
    let [w, i, j, k] = *attitude;
    UnitQuaternion::from_quaternion(Quaternion::new(w, i, j, k))
}

impl QuadrotorState {
    /// The wire form of this state, as vehicle `id`.
    pub fn to_wire(&self, id: u32) -> VehicleState {
        VehicleState {
            position: self.position.into(),
            velocity: self.velocity.into(),
            attitude: attitude_to_wire(&self.attitude),
            angular_velocity: self.angular_velocity.into(),
            id,
            _reserved: 0,
        }
    }

    /// The state a wire frame entry describes.
    pub fn from_wire(state: &VehicleState) -> QuadrotorState {
        QuadrotorState {
            position: Vector3::from(state.position),
            velocity: Vector3::from(state.velocity),
            attitude: attitude_from_wire(&state.attitude),
            angular_velocity: Vector3::from(state.angular_velocity),
        }
    }
}

impl PointMassState {
    /// The wire form of this state, as vehicle `id`: level, heading north, not rotating.
    pub fn to_wire(&self, id: u32) -> VehicleState {
        VehicleState {
            position: self.position.into(),
            velocity: self.velocity.into(),
            attitude: attitude_to_wire(&UnitQuaternion::identity()),
            angular_velocity: [0.0; 3],
            id,
            _reserved: 0,
        }
    }
}

#[cfg(test)]
mod tests;
