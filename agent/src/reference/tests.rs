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
            ((c.heading_rate - a.heading_rate) / (2.0 * h) - b.heading_acceleration).abs() < 1e-7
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
            jitter_m: 0.0,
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
            jitter_m: 0.0,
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
