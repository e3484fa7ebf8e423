//! A formation controller written outside swarm, flown on every vehicle of a run by
//! `swarm run scenarios/c1-goal-external.toml` (after `cargo build --release -p
//! swarm-agent-sdk --example formation`).
//!
//! The law is the usual cascade of a quadrotor autopilot, not the thesis's:
//! - position: a = a_d − k_d (v − v_d − u), u = −(k_p / k_d)(p − p_d) capped at
//!   `MAX_SPEED_M_S` (a PD law that approaches at a bounded speed), its horizontal part
//!   clipped at `MAX_HORIZONTAL_M_S2`; then, unclipped, for each neighbour closer than
//!   `REPULSION_M`, (k_r (1/d − 1/r) + k_c · closing speed) along p_ij / d;
//! - thrust: the body z axis (down, FRD) along F = g e3 − a (NED, z down; the upward
//!   part kept at least 0.3 g so the vehicle never pushes itself down), T = m ‖F‖;
//! - attitude: the geometric error on SO(3), e_R = ½ vee(R_dᵀR − RᵀR_d), e_ω = ω, and
//!   τ = J(−k_R e_R − k_ω e_ω) + ω × Jω: each axis a second-order loop of natural
//!   frequency √k_R and damping k_ω / (2√k_R).

use std::process::ExitCode;

use swarm_agent_sdk::nalgebra::{Matrix3, Rotation3, Vector3};
use swarm_agent_sdk::{
    Command, Controller, FormationReference, GRAVITY_M_S2, Perception, Step, Telemetry, Vehicle,
};

/// Position loop: ω_n ≈ 1.2 rad/s, ζ ≈ 0.9.
const K_P: f64 = 1.5;
const K_D: f64 = 2.2;
/// Attitude loop: ω_n = 12 rad/s, ζ = 0.9.
const K_R: f64 = 144.0;
const K_OMEGA: f64 = 21.6;
/// Neighbours closer than this push the vehicle away, m.
const REPULSION_M: f64 = 1.4;
const K_REPULSION: f64 = 6.0;
const K_CLOSING: f64 = 3.0;
const MAX_SPEED_M_S: f64 = 2.0;
const MAX_HORIZONTAL_M_S2: f64 = 4.0;
const MIN_UP_M_S2: f64 = 0.3 * GRAVITY_M_S2;

struct Formation {
    id: u32,
    mass_kg: f64,
    inertia: Vector3<f64>,
    reference: FormationReference,
}

impl Formation {
    fn new(vehicle: &Vehicle) -> Formation {
        let params = vehicle.quadrotor().expect("a quadrotor fleet");
        Formation {
            id: vehicle.id,
            mass_kg: params.mass_kg,
            inertia: Vector3::from(params.inertia_kg_m2),
            reference: vehicle.reference(),
        }
    }
}

/// The skew-symmetric matrix's vector.
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}

/// The attitude whose body z axis lies along `force` and whose x axis points as near
/// heading `psi` as that allows.
fn attitude_along(force: &Vector3<f64>, psi: f64) -> Rotation3<f64> {
    let z = force.normalize();
    let heading = Vector3::new(psi.cos(), psi.sin(), 0.0);
    let y = z.cross(&heading).normalize();
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[y.cross(&z), y, z]))
}

impl Controller for Formation {
    fn step(&mut self, p: &Perception) -> Step {
        let own = &p.own;
        let r = self.reference.at(p);
        let velocity = own.velocity.unwrap_or_else(Vector3::zeros);
        let position_error = own.position - r.position;
        let velocity_error = velocity - r.velocity;
        // Towards the reference at most `MAX_SPEED_M_S` faster than it moves.
        let mut towards = -(K_P / K_D) * position_error;
        if towards.norm() > MAX_SPEED_M_S {
            towards *= MAX_SPEED_M_S / towards.norm();
        }
        let mut a = r.acceleration - K_D * (velocity - r.velocity - towards);
        let horizontal = a.xy().norm();
        if horizontal > MAX_HORIZONTAL_M_S2 {
            let scale = MAX_HORIZONTAL_M_S2 / horizontal;
            a.x *= scale;
            a.y *= scale;
        }
        // After the clip, so that tracking never outweighs it: apart along p_ij, harder
        // the closer and the faster the pair closes in.
        for n in &p.neighbours {
            let d = n.relative_position.norm();
            if d > 1e-6 && d < REPULSION_M {
                let away = n.relative_position / d;
                let closing = n
                    .relative_velocity
                    .map_or(0.0, |v| (-v.dot(&away)).max(0.0));
                a += (K_REPULSION * (1.0 / d - 1.0 / REPULSION_M) + K_CLOSING * closing) * away;
            }
        }
        let mut force = Vector3::new(0.0, 0.0, GRAVITY_M_S2) - a;
        force.z = force.z.max(MIN_UP_M_S2);
        let thrust = self.mass_kg * force.norm();

        let attitude = own.attitude.to_rotation_matrix();
        let desired = attitude_along(&force, r.heading);
        let (rd, rm) = (desired.matrix(), attitude.matrix());
        let e_r = 0.5 * vee(&(rd.transpose() * rm - rm.transpose() * rd));
        let w = own.angular_velocity;
        let jw = self.inertia.component_mul(&w);
        let torque = self.inertia.component_mul(&(-K_R * e_r - K_OMEGA * w)) + w.cross(&jw);

        let command = Command::thrust_torque(self.id, p.tick, thrust, torque.into());
        let telemetry = Telemetry {
            id: self.id,
            tick: p.tick,
            position_error: position_error.into(),
            velocity_error: velocity_error.into(),
            demanded_force: (self.mass_kg * force).into(),
            neighbours: p.neighbours.len() as u32,
            ..Telemetry::default()
        };
        Step {
            command,
            telemetry,
            beacon: None,
        }
    }
}

fn main() -> ExitCode {
    swarm_agent_sdk::fly(Formation::new)
}
