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
mod tests {
    use super::*;
    use swarm_schemas::scenario::{FormationSpec, Sine};

    fn check_derivatives(reference: &ReferenceTrajectory) {
        let h = 1e-5;
        for i in 0..40 {
            let t = 0.37 * i as f64;
            let (a, b, c) = (reference.at(t - h), reference.at(t), reference.at(t + h));
            assert!(((c.position - a.position) / (2.0 * h) - b.velocity).norm() < 1e-7);
            assert!(((c.velocity - a.velocity) / (2.0 * h) - b.acceleration).norm() < 1e-7);
            assert!(((c.heading - a.heading) / (2.0 * h) - b.heading_rate).abs() < 1e-7);
            assert!(
                ((c.heading_rate - a.heading_rate) / (2.0 * h) - b.heading_acceleration).abs()
                    < 1e-7
            );
        }
    }

    #[test]
    fn helix_derivatives_are_exact() {
        let spec = Reference {
            path: PathSpec::Helix {
                centre_m: [0.0, 0.0, -5.0],
                radius_m: 3.0,
                angular_rate_rad_s: 0.25,
                phase_rad: 0.0,
                climb_rate_m_s: 0.25,
            },
            heading: Signal {
                rate: 0.5,
                ..Signal::default()
            },
            formation: FormationSpec::Ellipse {
                semi_x_m: 5.0,
                semi_y_m: 5.0,
            },
            motion: Default::default(),
            followers: None,
        };
        let r = ReferenceTrajectory::for_vehicle(&spec, 3, 12, 0);
        check_derivatives(&r);
        // Thesis (4.37) at t = 0 for i = 4 (index 3): L = [5 sin(π/2), 5 cos(π/2), 0].
        let p = r.at(0.0).position;
        assert!((p - Vector3::new(5.0, 3.0, -5.0)).norm() < 1e-12, "{p}");
    }

    #[test]
    fn axis_signals_have_exact_derivatives() {
        let sine = |amplitude, frequency_rad_s, phase_rad| Sine {
            amplitude,
            frequency_rad_s,
            phase_rad,
        };
        let spec = Reference {
            path: PathSpec::Axes {
                x: Signal {
                    offset: 1.0,
                    rate: 0.5,
                    sines: vec![],
                },
                y: Signal {
                    offset: 0.0,
                    rate: 0.0,
                    sines: vec![sine(3.0, 0.25, 0.0), sine(0.2, 2.0, 1.0)],
                },
                z: Signal {
                    offset: -3.0,
                    rate: 0.0,
                    sines: vec![],
                },
            },
            heading: Signal {
                rate: 0.5,
                sines: vec![sine(0.1, 1.0, 0.3)],
                ..Signal::default()
            },
            formation: FormationSpec::Offsets {
                offsets_m: vec![[1.0, 2.0, 3.0]],
            },
            motion: Default::default(),
            followers: None,
        };
        check_derivatives(&ReferenceTrajectory::for_vehicle(&spec, 0, 1, 0));
    }

    #[test]
    fn rotating_scaling_offsets_keep_exact_derivatives() {
        let spec = Reference {
            path: PathSpec::Helix {
                centre_m: [0.0, 0.0, -5.0],
                radius_m: 10.0,
                angular_rate_rad_s: 0.002,
                phase_rad: 0.0,
                climb_rate_m_s: 0.02,
            },
            heading: Signal::default(),
            formation: FormationSpec::Ellipse {
                semi_x_m: 5.0,
                semi_y_m: 5.0,
            },
            motion: FormationMotion {
                rotation_rad: Signal {
                    rate: 0.1,
                    ..Signal::default()
                },
                scale: Signal {
                    offset: 1.0,
                    rate: 0.02,
                    ..Signal::default()
                },
            },
            followers: None,
        };
        let r = ReferenceTrajectory::for_vehicle(&spec, 1, 4, 0);
        check_derivatives(&r);
        // At t = 0 the offset is the fixed one: L = [5 sin(π/2), 5 cos(π/2), 0].
        let p = r.at(0.0).position - Vector3::new(0.0, 10.0, -5.0);
        assert!((p - Vector3::new(5.0, 0.0, 0.0)).norm() < 1e-9, "{p}");
        // After a quarter turn (θ = π/2 at t = 5π s) the offset points east, scaled.
        let t = 5.0 * std::f64::consts::PI;
        let path = ReferenceTrajectory {
            offset: [0.0; 3],
            ..r.clone()
        };
        let l = r.at(t).position - path.at(t).position;
        assert!(
            (l - Vector3::new(0.0, 5.0 * (1.0 + 0.02 * t), 0.0)).norm() < 1e-9,
            "{l}"
        );
    }
}
