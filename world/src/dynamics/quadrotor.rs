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
mod tests {
    use nalgebra::{Matrix3, Vector4};
    use proptest::prelude::*;

    use super::*;
    use crate::integrator::rk4_step;

    const NO_DISTURBANCE: Vector3<f64> = Vector3::new(0.0, 0.0, 0.0);

    fn body() -> RigidBody {
        RigidBody {
            mass: 0.35,
            inertia: Vector3::new(0.0023, 0.0031, 0.0047),
        }
    }

    fn skew(x: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
    }

    /// Integrates `seconds` of (2.9) with a constant input.
    fn simulate(
        mut state: QuadrotorState,
        input: &ThrustTorque,
        body: &RigidBody,
        h: f64,
        steps: usize,
    ) -> QuadrotorState {
        for k in 0..steps {
            state = rk4_step(&state, k as f64 * h, h, |_, x| {
                rates(x, input, body, &NO_DISTURBANCE, &NO_DISTURBANCE)
            });
        }
        state
    }

    #[test]
    fn attitude_rotation_is_thesis_body_to_earth_matrix() {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(0.3, -0.5, 0.7, 0.2));
        let (eta, v) = (q.w, q.imag());
        let thesis = Matrix3::identity() * (eta * eta - v.dot(&v))
            + v * v.transpose() * 2.0
            + skew(&v) * (2.0 * eta);
        assert!((q.to_rotation_matrix().matrix() - thesis).norm() < 1e-15);
    }

    #[test]
    fn attitude_rate_is_thesis_kq_times_omega() {
        let state = QuadrotorState {
            attitude: UnitQuaternion::from_quaternion(Quaternion::new(0.9, 0.1, -0.3, 0.2)),
            angular_velocity: Vector3::new(0.4, -1.1, 2.3),
            ..QuadrotorState::at_rest(Vector3::zeros())
        };
        let r = rates(
            &state,
            &ThrustTorque::default(),
            &body(),
            &NO_DISTURBANCE,
            &NO_DISTURBANCE,
        );
        // K_Q(Q) of (2.8): ½ [−qᵀ; ηI + S(q)].
        let (eta, q, w) = (
            state.attitude.w,
            state.attitude.imag(),
            state.angular_velocity,
        );
        let scalar = -0.5 * q.dot(&w);
        let vector = (Matrix3::identity() * eta + skew(&q)) * w * 0.5;
        let expected = Vector4::new(vector.x, vector.y, vector.z, scalar);
        assert!((r.attitude.coords - expected).norm() < 1e-15);
    }

    #[test]
    fn torque_free_motion_conserves_momentum_and_energy() {
        let body = body();
        let start = QuadrotorState {
            angular_velocity: Vector3::new(3.0, 0.2, -1.5),
            ..QuadrotorState::at_rest(Vector3::zeros())
        };
        let momentum = |s: &QuadrotorState| {
            // Angular momentum in the earth frame is constant, not only its norm.
            s.attitude * body.inertia.component_mul(&s.angular_velocity)
        };
        let energy = |s: &QuadrotorState| {
            0.5 * s
                .angular_velocity
                .dot(&body.inertia.component_mul(&s.angular_velocity))
        };
        let end = simulate(start, &ThrustTorque::default(), &body, 1e-3, 10_000);

        let momentum_error = (momentum(&end) - momentum(&start)).norm() / momentum(&start).norm();
        let energy_error = (energy(&end) - energy(&start)).abs() / energy(&start);
        // Observed 3.5e-13 and 2e-15 with h = 1 ms over 10 s.
        assert!(momentum_error < 1e-10, "momentum drift {momentum_error:e}");
        assert!(energy_error < 1e-10, "energy drift {energy_error:e}");
        assert!((end.attitude.quaternion().norm() - 1.0).abs() < 1e-12);
        assert!(
            end.angular_velocity.y.abs() > 0.1,
            "the body did not tumble"
        );
    }

    #[test]
    fn hover_thrust_holds_position() {
        let body = body();
        let start = QuadrotorState::at_rest(Vector3::new(1.0, -2.0, -5.0));
        let hover = ThrustTorque {
            thrust: body.mass * GRAVITY_M_S2,
            torque: Vector3::zeros(),
        };
        let end = simulate(start, &hover, &body, 1e-3, 10_000);
        assert!((end.position - start.position).norm() < 1e-9);
    }

    #[test]
    fn thrust_pushes_along_negative_body_z() {
        let pitched = QuadrotorState {
            attitude: UnitQuaternion::from_euler_angles(0.0, 0.3, 0.0),
            ..QuadrotorState::at_rest(Vector3::zeros())
        };
        let body = body();
        let input = ThrustTorque {
            thrust: 2.0,
            torque: Vector3::zeros(),
        };
        let r = rates(&pitched, &input, &body, &NO_DISTURBANCE, &NO_DISTURBANCE);
        // Nose up (positive pitch in FRD) tilts the thrust backwards: towards −x (south).
        let expected = Vector3::new(-0.3f64.sin(), 0.0, -0.3f64.cos()) * (2.0 / body.mass)
            + Vector3::z() * GRAVITY_M_S2;
        assert!((r.acceleration - expected).norm() < 1e-12);
    }

    proptest! {
        #[test]
        fn attitude_stays_unit_under_random_rates_and_torques(
            omega in prop::array::uniform3(-20.0f64..20.0),
            torque in prop::array::uniform3(-0.05f64..0.05),
        ) {
            let start = QuadrotorState {
                angular_velocity: Vector3::from(omega),
                ..QuadrotorState::at_rest(Vector3::zeros())
            };
            let input = ThrustTorque { thrust: 3.0, torque: Vector3::from(torque) };
            let end = simulate(start, &input, &body(), 1e-3, 500);
            prop_assert!((end.attitude.quaternion().norm() - 1.0).abs() < 1e-12);
        }
    }
}
