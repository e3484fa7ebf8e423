//! The reference each vehicle tracks in the virtual structure: p_di = p_0d(t) + L_i and
//! ψ_d(t) (thesis (4.36), (4.37)), with exact derivatives. L_i may rotate and scale in
//! time (`reference.motion`), which also gives the leaders' references
//! p_Ldi = p_d + L_LdLi(t) of thesis §4.6 (Control Objective 4.5); the followers' are in
//! [`crate::reference_follower`].

use nalgebra::Vector3;
use swarm_schemas::scenario::{FormationMotion, PathSpec, Reference, Signal};

/// The reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub acceleration: Vector3<f64>,
    pub heading: f64,
    pub heading_rate: f64,
    pub heading_acceleration: f64,
}

/// One vehicle's reference: the formation's path shifted by its offset L_i.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceTrajectory {
    path: PathSpec,
    heading: Signal,
    /// L⁰_i, moved by `motion`.
    offset: [f64; 3],
    motion: FormationMotion,
}

/// A signal's value and first two derivatives at `t`.
fn signal_at(s: &Signal, t: f64) -> [f64; 3] {
    s.sines
        .iter()
        .fold([s.offset + s.rate * t, s.rate, 0.0], |[v, d1, d2], sine| {
            let (sin, cos) = (sine.frequency_rad_s * t + sine.phase_rad).sin_cos();
            let (a, w) = (sine.amplitude, sine.frequency_rad_s);
            [v + a * sin, d1 + a * w * cos, d2 - a * w * w * sin]
        })
}

impl ReferenceTrajectory {
    /// The reference of vehicle `index` in a fleet of `count`; for leader–follower
    /// groups, of the leader of group `index` among `count` groups; `seed` the
    /// scenario's (random formations).
    pub fn for_vehicle(reference: &Reference, index: usize, count: usize, seed: u64) -> Self {
        ReferenceTrajectory {
            path: reference.path.clone(),
            heading: reference.heading.clone(),
            offset: reference.formation.offset(index, count, seed),
            motion: reference.motion.clone(),
        }
    }

    /// p_di, ṗ_di, p̈_di and ψ_d with two derivatives at time `t`. Thesis (4.36), (4.37).
    pub fn at(&self, t: f64) -> ReferencePoint {
        let [heading, heading_rate, heading_acceleration] = signal_at(&self.heading, t);
        let (position, velocity, acceleration) = match &self.path {
            PathSpec::Goal { point_m } => {
                (Vector3::from(*point_m), Vector3::zeros(), Vector3::zeros())
            }
            PathSpec::Helix {
                centre_m,
                radius_m: r,
                angular_rate_rad_s: w,
                phase_rad,
                climb_rate_m_s: c,
            } => {
                let (s, co) = (w * t + phase_rad).sin_cos();
                (
                    Vector3::from(*centre_m) + Vector3::new(r * s, r * co, -c * t),
                    Vector3::new(r * w * co, -r * w * s, -c),
                    Vector3::new(-r * w * w * s, -r * w * w * co, 0.0),
                )
            }
            PathSpec::Axes { x, y, z } => {
                let (x, y, z) = (signal_at(x, t), signal_at(y, t), signal_at(z, t));
                (
                    Vector3::new(x[0], y[0], z[0]),
                    Vector3::new(x[1], y[1], z[1]),
                    Vector3::new(x[2], y[2], z[2]),
                )
            }
        };
        let [l, dl, ddl] = self.motion.offset_at(self.offset, t).map(Vector3::from);
        ReferencePoint {
            position: position + l,
            velocity: velocity + dl,
            acceleration: acceleration + ddl,
            heading,
            heading_rate,
            heading_acceleration,
        }
    }
}

#[cfg(test)]
mod tests;
