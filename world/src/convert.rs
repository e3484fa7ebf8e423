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
mod tests {
    use super::*;

    #[test]
    fn quadrotor_state_round_trips_through_the_wire() {
        let state = QuadrotorState {
            position: Vector3::new(1.0, -2.0, -3.0),
            velocity: Vector3::new(0.1, 0.2, -0.3),
            attitude: UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
            angular_velocity: Vector3::new(-0.5, 0.25, 2.0),
        };
        let wire = state.to_wire(7);
        assert_eq!(wire.id, 7);
        let back = QuadrotorState::from_wire(&wire);
        assert_eq!(back.position, state.position);
        assert_eq!(back.velocity, state.velocity);
        assert_eq!(back.angular_velocity, state.angular_velocity);
        assert!((back.attitude.coords - state.attitude.coords).norm() < 1e-15);
    }

    #[test]
    fn wire_attitude_is_scalar_first() {
        let quarter_yaw = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let [eta, q1, q2, q3] = attitude_to_wire(&quarter_yaw);
        let half = std::f64::consts::FRAC_1_SQRT_2;
        assert!((eta - half).abs() < 1e-15 && (q3 - half).abs() < 1e-15);
        assert_eq!((q1, q2), (0.0, 0.0));
    }
}
