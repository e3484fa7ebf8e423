use nalgebra::Vector3;
use swarm_schemas::scenario::Cylinder;

use super::*;
use crate::control::avoidance::TwoSidedAvoidance;
use crate::control::neighbourhood::{Avoidance, LeaderFollowerAvoidance};
use crate::reference::ReferencePoint;

/// c5-obstacles-goal's push zone (safety 0.3 m, δ = 0.5: out to 1.044 m) and a yield
/// of 0.08 m: none for references within 0.38 m of a surface, all of it from 0.46 m,
/// in a ball of 0.744 m round the reference, none beyond 1.489 m.
fn push() -> TwoSidedAvoidance {
    TwoSidedAvoidance::new(0.3, 10.0, 0.5, 1.0)
}

fn yielding() -> ObstacleYield {
    ObstacleYield::new(0.08, 0.3, 1.09_f64.sqrt())
}

fn alpha(d: f64) -> f64 {
    0.5 * d * d
}

/// The push for a vehicle at `d_v` and a reference at `d_r` (m) on the same normal,
/// at rest.
fn at(d_v: f64, d_r: f64) -> ObstaclePush {
    let beta = push().push(alpha(d_v));
    let clearances = Clearances {
        vehicle: alpha(d_v),
        vehicle_rate: 0.0,
        reference: alpha(d_r),
        reference_rate: 0.0,
        error: alpha(d_v - d_r),
        error_rate: 0.0,
    };
    yielding()
        .push(&beta, &clearances)
        .unwrap_or_else(|| ObstaclePush::thesis(&beta, 0.0))
}

#[test]
fn the_reference_is_an_equilibrium_and_nothing_pushes_beyond_it() {
    for d_r in [0.46, 0.5, 0.7, 0.9, 1.0] {
        for d_v in [d_r, d_r + 0.01, d_r + 0.2] {
            assert_eq!(at(d_v, d_r).d1, 0.0, "{d_v} / {d_r}");
        }
        // R nearer the surface than the reference and beyond: the thesis's push.
        let d_v = d_r - 0.08;
        assert_eq!(
            at(d_v, d_r),
            ObstaclePush::thesis(&push().push(alpha(d_v)), 0.0)
        );
    }
}

#[test]
fn a_reference_too_near_the_surface_keeps_the_thesis_push() {
    for d_r in [0.31, 0.35, 0.38] {
        for d_v in [0.31, d_r, 0.6, 0.9] {
            let beta = push().push(alpha(d_v));
            assert_eq!(at(d_v, d_r), ObstaclePush::thesis(&beta, 0.0));
        }
    }
    // Between s + R and s + 2R, part of the push is left at the reference.
    let beta = push().push(alpha(0.42));
    let p = at(0.42, 0.42);
    assert!(p.d1 < 0.0 && p.d1 > beta.d1, "{} vs {}", p.d1, beta.d1);
}

#[test]
fn it_pushes_no_more_than_the_thesis_and_only_outside_the_safety_radius() {
    for i in 0..80 {
        let d_r = 0.3 + 0.01 * i as f64;
        for k in 1..130 {
            // From inside the safety radius (0.3 m) to beyond the zone.
            let d_v = 0.2 + 0.01 * k as f64;
            let beta = push().push(alpha(d_v));
            let p = at(d_v, d_r);
            assert!(
                beta.d1 <= p.d1 && p.d1 <= 0.0,
                "at {d_v} / {d_r}: {} vs the thesis's {}",
                p.d1,
                beta.d1
            );
            assert_eq!(p.value, beta.value, "V1 keeps the thesis's β");
            if d_v <= 0.3 || d_v <= d_r - 0.08 || d_r <= 0.38 {
                assert_eq!(p, ObstaclePush::thesis(&beta, 0.0), "at {d_v} / {d_r}");
            }
        }
    }
}

const POST: Cylinder = Cylinder {
    centre_m: [1.0, -2.0],
    radius_m: 0.8,
    height_m: 3.0,
};

fn field_with(obstacle_yield: Option<ObstacleYield>, circulation: f64) -> Avoidance {
    Avoidance::LeaderFollower(LeaderFollowerAvoidance {
        pairs: push(),
        pull: false,
        pull_partners: Vec::new(),
        obstacles: vec![POST],
        circulation,
        obstacle_yield,
    })
}

fn moving(position: Vector3<f64>, velocity: Vector3<f64>) -> ReferencePoint {
    ReferencePoint {
        position,
        velocity,
        acceleration: Vector3::zeros(),
        heading: 0.0,
        heading_rate: 0.0,
        heading_acceleration: 0.0,
    }
}

/// A point `d` m out from the post's side wall at bearing `phi`, mid-height.
fn beside(d: f64, phi: f64) -> Vector3<f64> {
    let e = Vector3::new(phi.cos(), phi.sin(), 0.0);
    Vector3::new(POST.centre_m[0], POST.centre_m[1], -1.5) + (POST.radius_m + d) * e
}

/// Vehicles in the fading shell beside the post and references in the coming-in band
/// and beyond, some near the ball's edge: (d_v, d_r, the reference's bearing, its
/// height above the vehicle).
const CASES: [(f64, f64, f64, f64); 7] = [
    (0.45, 0.5, 0.1, 0.0),
    (0.40, 0.45, 0.05, 0.1),
    (0.43, 0.44, -0.3, 0.0),
    (0.8, 0.85, 0.2, 0.3),
    (0.6, 0.62, 0.9, 0.0),
    (0.6, 0.65, 0.5, 0.6),
    (0.95, 1.0, 0.0, -0.2),
];

#[test]
fn its_rate_is_the_derivative_of_the_term() {
    let a = field_with(Some(yielding()), 1.0);
    let (v, rv) = (
        Vector3::new(0.3, -0.25, 0.1),
        Vector3::new(-0.2, 0.15, 0.05),
    );
    for (d_v, d_r, phi_r, lift) in CASES {
        let (p0, r0) = (
            beside(d_v, 0.0),
            beside(d_r, phi_r) - Vector3::new(0.0, 0.0, lift),
        );
        let state = |t: f64| a.field(&(p0 + t * v), &v, &moving(r0 + t * rv, rv), &[]);
        let now = state(0.0);
        let h = 1e-7;
        let rate = (state(h).push - state(-h).push) / (2.0 * h);
        assert!(
            (rate - now.rate).norm() <= 1e-5 * now.rate.norm().max(1.0),
            "at {d_v} / {d_r}: rate {} vs {rate}",
            now.rate
        );
    }
}

#[test]
fn the_yielded_push_is_a_fraction_of_the_thesis_push() {
    let (with, thesis) = (field_with(Some(yielding()), 0.0), field_with(None, 0.0));
    let v = Vector3::new(0.3, -0.25, 0.1);
    let mut yielded = 0;
    for (d_v, d_r, phi_r, lift) in CASES {
        let p = beside(d_v, 0.0);
        let r = moving(beside(d_r, phi_r) - Vector3::new(0.0, 0.0, lift), v);
        let (a, b) = (with.field(&p, &v, &r, &[]), thesis.field(&p, &v, &r, &[]));
        let fraction = a.push.dot(&b.push) / b.push.norm_squared();
        assert!(
            (0.0..=1.0).contains(&fraction),
            "at {d_v} / {d_r}: {fraction}"
        );
        assert!((a.push - fraction * b.push).norm() <= 1e-12 * b.push.norm());
        assert_eq!(a.potential, b.potential);
        if fraction < 0.99 {
            yielded += 1;
        }
    }
    assert!(yielded >= 5, "the yield acted at {yielded} points");
}

#[test]
fn far_from_its_reference_or_without_the_option_the_push_is_the_thesis() {
    let (p, v) = (beside(0.5, 0.0), Vector3::new(0.2, 0.1, 0.0));
    let thesis = field_with(None, 1.0);
    // Beyond twice the zone's depth (1.489 m) from the reference, and with the
    // reference on the far side of the post.
    for r in [
        beside(0.6, 1.6),
        beside(0.6, 3.0),
        beside(0.5, 0.0) + Vector3::new(0.0, 1.6, 0.0),
    ] {
        let r = moving(r, Vector3::new(0.0, 0.3, 0.0));
        assert_eq!(
            field_with(Some(yielding()), 1.0).field(&p, &v, &r, &[]),
            thesis.field(&p, &v, &r, &[])
        );
    }
}
