//! The flight controller on board a quadrotor: it turns a setpoint command into the
//! thrust and torque the rigid body gets, at every physics step, as an autopilot does
//! between a ground station's radio and its motors. A vehicle commanded by thrust and
//! torque never runs it. Gains and limits are the scenario's `[fleet.model.onboard]`
//! ([`Onboard`]); the loop knows the vehicle's nominal mass and inertia, not the world's
//! perturbed truth.
//!
//! Frames as in (2.9): earth NED, body FRD, Q body to earth, v̇ = g e3 − (T/m) R_Q e3,
//! Q̇ = ½ Q ⊙ [0, ω], J ω̇ = τ − ω × Jω. The loops nest, each the textbook cascade of an
//! autopilot (P on attitude, P on rates, P–P on position and velocity); the argument
//! that each closes:
//!
//! - **Rates** (`thrust_rates`, and the innermost loop of all): τ = J k_ω (ω_c − ω) + ω × Jω
//!   turns the body's dynamics into ω̇ = k_ω (ω_c − ω): every rate error decays as
//!   e^(−k_ω t) for the nominal body. The discrete loop holds τ over a physics step h;
//!   with k_ω h ≤ 0.5 (validated) the sampled error shrinks by 1 − k_ω h per step.
//! - **Attitude** (`thrust_attitude`): with Q_e = Q_d⁻¹ ⊙ Q, taken with η_e ≥ 0 (the
//!   shortest rotation, so the loop never unwinds), and Q_d held, Q̇_e = ½ Q_e ⊙ [0, ω],
//!   so η̇_e = −½ q_eᵀω. V = 2(1 − η_e) ≥ 0 is zero only at Q_e = 1 and V̇ = q_eᵀω. The
//!   rate setpoint ω_c = −s k_q q_e, with s ∈ (0, 1] the factor that keeps ‖ω_c‖ ≤
//!   `max_rate_rad_s`, gives V̇ = −s k_q ‖q_e‖² ≤ 0 when the rate loop tracks it; with
//!   k_ω several times k_q (defaults 50 and 8) the rate loop is the fast one of the
//!   cascade. Q_d carries no rate, so a moving setpoint is followed with a lag of about
//!   1/k_q.
//! - **Velocity** (`velocity`): the acceleration a_c = k_v (v_d − v) asks the thrust for
//!   the specific force f = g e3 − a_c, since (T/m) R_Q e3 = f gives v̇ = a_c. f is kept
//!   along the upright body z axis, down in NED (f₃ ≥ 0.1 g, so the thrust keeps pushing
//!   up), within `max_tilt_rad` of the vertical (its
//!   horizontal part scaled down) and below `max_thrust_to_weight` g (the whole of it
//!   scaled, so the tilt stays); then T = m‖f‖ and Q_d is the attitude whose body z axis
//!   is f/‖f‖ with heading ψ_d (the horizontal direction [cos ψ_d, sin ψ_d, 0] in the
//!   body's x–z plane, ahead of it: level, exactly the heading ψ_d), held by the
//!   attitude loop.
//! - **Position** (`position`): v_c = k_p (p_d − p), at most `max_speed_m_s`, into the
//!   velocity loop. Unsaturated, each axis is p̈ = k_v (k_p (p_d − p) − ṗ), the
//!   characteristic polynomial s² + k_v s + k_v k_p: critically damped at k_v = 4 k_p
//!   (the defaults, 4 and 1).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use swarm_schemas::GRAVITY_M_S2;
use swarm_schemas::scenario::Onboard;
use swarm_schemas::wire::{Command, CommandKind};

use crate::dynamics::quadrotor::{QuadrotorState, RigidBody, ThrustTorque};

/// The least downward component of the specific force the velocity loop asks for, as a
/// fraction of g: the thrust keeps pushing up even while the vehicle is asked to fall.
const MIN_VERTICAL_G: f64 = 0.1;

/// A setpoint the onboard loop holds until the next command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setpoint {
    /// Thrust T (N) and attitude Q_d.
    Attitude {
        thrust: f64,
        attitude: UnitQuaternion<f64>,
    },
    /// Thrust T (N) and body rates ω_d (rad/s).
    Rates { thrust: f64, rates: Vector3<f64> },
    /// Earth-frame velocity v_d (m/s) and heading ψ_d (rad).
    Velocity { velocity: Vector3<f64>, yaw: f64 },
    /// Earth-frame position p_d (m) and heading ψ_d (rad).
    Position { position: Vector3<f64>, yaw: f64 },
}

impl Setpoint {
    /// The setpoint a finite command of a setpoint kind holds; `None` for thrust and
    /// torque, force, an unknown kind, or an attitude of zero length, which names no
    /// rotation.
    pub fn of(command: &Command) -> Option<Setpoint> {
        let vector = Vector3::from(command.vector);
        Some(match command.kind {
            CommandKind::THRUST_ATTITUDE => {
                // Scaled by its largest component first, so no finite quaternion
                // overflows the norm.
                let largest = command.attitude.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                if !(largest > 0.0 && largest.is_finite()) {
                    return None;
                }
                let [w, x, y, z] = command.attitude.map(|c| c / largest);
                Setpoint::Attitude {
                    thrust: command.thrust,
                    attitude: UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z)),
                }
            }
            CommandKind::THRUST_RATES => Setpoint::Rates {
                thrust: command.thrust,
                rates: vector,
            },
            CommandKind::VELOCITY => Setpoint::Velocity {
                velocity: vector,
                yaw: command.yaw,
            },
            CommandKind::POSITION => Setpoint::Position {
                position: vector,
                yaw: command.yaw,
            },
            _ => return None,
        })
    }
}

/// One vehicle's onboard loops: the gains and limits, and the nominal body they assume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnboardLoop {
    pub gains: Onboard,
    pub body: RigidBody,
}

impl OnboardLoop {
    /// The thrust and torque for holding `setpoint` from `state` (module doc).
    pub fn thrust_torque(&self, setpoint: &Setpoint, state: &QuadrotorState) -> ThrustTorque {
        match *setpoint {
            Setpoint::Rates { thrust, rates } => ThrustTorque {
                thrust,
                torque: self.rate_torque(&rates, state),
            },
            Setpoint::Attitude { thrust, attitude } => ThrustTorque {
                thrust,
                torque: self.attitude_torque(&attitude, state),
            },
            Setpoint::Velocity { velocity, yaw } => self.velocity_command(&velocity, yaw, state),
            Setpoint::Position { position, yaw } => {
                let g = &self.gains;
                let velocity = clamp_norm(
                    (position - state.position) * g.position_gain_1_s,
                    g.max_speed_m_s,
                );
                self.velocity_command(&velocity, yaw, state)
            }
        }
    }

    /// τ = J k_ω (ω_c − ω) + ω × Jω.
    fn rate_torque(&self, rates: &Vector3<f64>, state: &QuadrotorState) -> Vector3<f64> {
        let omega = state.angular_velocity;
        let inertia = self.body.inertia;
        let momentum = inertia.component_mul(&omega);
        inertia.component_mul(&((rates - omega) * self.gains.rate_gain_1_s))
            + omega.cross(&momentum)
    }

    /// ω_c = −s k_q q_e into the rate loop.
    fn attitude_torque(
        &self,
        attitude: &UnitQuaternion<f64>,
        state: &QuadrotorState,
    ) -> Vector3<f64> {
        let error = attitude.inverse() * state.attitude;
        let q = if error.w < 0.0 {
            -error.imag()
        } else {
            error.imag()
        };
        let g = &self.gains;
        let rates = clamp_norm(-q * g.attitude_gain_1_s, g.max_rate_rad_s);
        self.rate_torque(&rates, state)
    }

    /// a_c = k_v (v_d − v), f = g e3 − a_c bounded, T = m‖f‖, Q_d from f and ψ_d.
    fn velocity_command(
        &self,
        velocity: &Vector3<f64>,
        yaw: f64,
        state: &QuadrotorState,
    ) -> ThrustTorque {
        let g = &self.gains;
        let acceleration = (velocity - state.velocity) * g.velocity_gain_1_s;
        let force = bounded_force(
            &(Vector3::z() * GRAVITY_M_S2 - acceleration),
            g.max_tilt_rad,
            g.max_thrust_to_weight * GRAVITY_M_S2,
        );
        let attitude = attitude_of(&force, yaw);
        ThrustTorque {
            thrust: self.body.mass * force.norm(),
            torque: self.attitude_torque(&attitude, state),
        }
    }
}

/// `v` scaled down to length `max` if longer.
fn clamp_norm(v: Vector3<f64>, max: f64) -> Vector3<f64> {
    let norm = v.norm();
    if norm > max { v * (max / norm) } else { v }
}

/// The specific force `f` (NED, m/s²) with f₃ ≥ 0.1 g, its tilt from +e3 at most
/// `max_tilt`, and its length at most `max_norm`.
pub fn bounded_force(f: &Vector3<f64>, max_tilt: f64, max_norm: f64) -> Vector3<f64> {
    let vertical = f.z.max(MIN_VERTICAL_G * GRAVITY_M_S2);
    let horizontal = clamp_norm(Vector3::new(f.x, f.y, 0.0), vertical * max_tilt.tan());
    clamp_norm(horizontal + Vector3::z() * vertical, max_norm)
}

/// The attitude whose body z axis points along `f` (f₃ > 0) with heading `yaw`: b3 =
/// f/‖f‖, b2 = b3 × [cos ψ, sin ψ, 0] normalised, b1 = b2 × b3, R = [b1 b2 b3].
pub fn attitude_of(f: &Vector3<f64>, yaw: f64) -> UnitQuaternion<f64> {
    let b3 = f.normalize();
    let heading = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
    let b2 = b3.cross(&heading).normalize();
    let b1 = b2.cross(&b3);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[b1, b2, b3]));
    UnitQuaternion::from_rotation_matrix(&rotation)
}

#[cfg(test)]
mod tests;
