use super::*;
use crate::control::avoidance::TwoSidedAvoidance;
use crate::control::neighbourhood::obstacle_offset;

const POST: Cylinder = Cylinder {
    centre_m: [1.0, -2.0],
    radius_m: 0.8,
    height_m: 3.0,
};

fn push() -> TwoSidedAvoidance {
    TwoSidedAvoidance::new(0.3, 10.0, 0.5, 1.0)
}

/// The circulation at `p` moving at `v`, reference at `r` moving at `rv`.
fn at(p: Vector3<f64>, v: Vector3<f64>, r: Vector3<f64>, rv: Vector3<f64>) -> Circulation {
    let (p_io, jacobian) = obstacle_offset(&POST, &p).expect("outside the post");
    let beta = push().push(0.5 * p_io.norm_squared());
    let bearings = Bearings {
        position: &p,
        velocity: &v,
        reference: &r,
        reference_velocity: &rv,
    };
    circulation(
        1.5,
        &POST,
        (beta.d1, beta.d2 * p_io.dot(&v)),
        &p_io,
        &(jacobian * v),
        &bearings,
    )
}

/// A sweep of points round the post, beside its wall, above its top and beyond its
/// rim, from 0.05 m off the surface to beyond the push zone, with references at
/// every bearing.
fn points() -> impl Iterator<Item = (Vector3<f64>, Vector3<f64>)> {
    (0..24).flat_map(|k| {
        let phi = k as f64 * std::f64::consts::TAU / 24.0 + 0.1;
        (0..12).flat_map(move |i| {
            let d = 0.05 + 0.1 * i as f64;
            let e = Vector3::new(phi.cos(), phi.sin(), 0.0);
            let c = Vector3::new(POST.centre_m[0], POST.centre_m[1], 0.0);
            let side = c + (POST.radius_m + d) * e - Vector3::new(0.0, 0.0, 1.5);
            let top = c + 0.3 * e - Vector3::new(0.0, 0.0, POST.height_m + d);
            let rim =
                c + (POST.radius_m + 0.7 * d) * e - Vector3::new(0.0, 0.0, POST.height_m + 0.7 * d);
            let reference = c + 4.0 * Vector3::new((phi + 2.5).cos(), (phi + 2.5).sin(), 0.0)
                - Vector3::new(0.0, 0.0, 1.5);
            [side, top, rim].map(move |p| (p, reference))
        })
    })
}

#[test]
fn the_circulation_is_orthogonal_to_the_push_and_at_most_kappa_times_it() {
    let v = Vector3::zeros();
    for (p, r) in points() {
        let (p_io, _) = obstacle_offset(&POST, &p).unwrap();
        let beta = push().push(0.5 * p_io.norm_squared());
        let c = at(p, v, r, v).term;
        let push = beta.d1 * p_io;
        assert!(
            c.dot(&push).abs() <= 1e-12 * (1.0 + c.norm() * push.norm()),
            "at {p}: C {c} · push {push}"
        );
        assert!(c.norm() <= 1.5 * push.norm() * (1.0 + 1e-12), "at {p}");
        assert_eq!(c.z, 0.0, "horizontal");
    }
}

#[test]
fn the_circulation_vanishes_outside_the_push_zone() {
    // The zone ends where α = α^S + δ: √(0.09 + 1) = 1.044 m from the surface.
    let edge = (2.0 * (0.5 * 0.3_f64.powi(2) + 0.5)).sqrt();
    let r = Vector3::new(6.0, -2.0, -1.5);
    let v = Vector3::new(0.3, -0.2, 0.1);
    for d in [edge, edge + 1e-9, 1.5, 5.0] {
        for phi in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0] {
            let e = Vector3::new(f64::cos(phi), f64::sin(phi), 0.0);
            let p = Vector3::new(1.0, -2.0, -1.5) + (POST.radius_m + d) * e;
            let c = at(p, v, r, -v);
            assert_eq!(c.term, Vector3::zeros(), "d = {d}, φ = {phi}");
            assert_eq!(c.rate, Vector3::zeros(), "d = {d}, φ = {phi}");
        }
    }
    // Just inside, it acts.
    let p = Vector3::new(1.0 - POST.radius_m - 0.9, -2.0, -1.5);
    assert!(at(p, v, r, -v).term.norm() > 0.0);
}

#[test]
fn it_turns_the_vehicle_towards_the_side_its_reference_lies_on() {
    // The vehicle south of the post, the reference north of it and a little east or
    // west: −C (the sense of α_v) points east or west accordingly.
    let p = Vector3::new(1.0 - POST.radius_m - 0.5, -2.0, -1.5);
    let v = Vector3::zeros();
    for (east, sign) in [(0.3, 1.0), (-0.3, -1.0)] {
        let r = Vector3::new(5.0, -2.0 + east, -1.5);
        let c = at(p, v, r, v).term;
        assert!(-c.y * sign > 0.0, "reference east {east}: C {c}");
        assert!(c.x.abs() < 1e-12);
    }
    // Straight behind, it still acts, in the positive sense (north towards east: from
    // the south, west).
    let c = at(p, v, Vector3::new(5.0, -2.0, -1.5), v).term;
    assert!(-c.y < 0.0, "{c}");
    // At the vehicle's own bearing it does not.
    let c = at(p, v, Vector3::new(-1.0, -2.0, -1.5), v).term;
    assert_eq!(c.norm(), 0.0, "{c}");
}

#[test]
fn its_rate_is_the_derivative_of_the_term() {
    let v = Vector3::new(0.2, 0.35, -0.1);
    let rv = Vector3::new(-0.3, 0.1, 0.0);
    for (p0, r0) in points().step_by(7) {
        let state = |t: f64| at(p0 + t * v, v, r0 + t * rv, rv);
        let now = state(0.0);
        let h = 1e-6;
        let numeric = (state(h).term - state(-h).term) / (2.0 * h);
        assert!(
            (numeric - now.rate).norm() <= 1e-5 * now.rate.norm().max(1.0),
            "at {p0}: Ċ {} vs {numeric}",
            now.rate
        );
    }
}
