//! Tests of module `active_set`.

use super::*;

fn plane(normal: Vector3<f64>, offset: f64) -> HalfSpace {
    HalfSpace {
        normal: normal.normalize(),
        offset,
    }
}

const FLOOR: f64 = -1e-12;

#[test]
fn a_plane_and_the_sphere_meet_in_the_circle_point_nearest_the_demand() {
    // x ≤ 1 inside ‖x‖ ≤ 4, demand (10, 10, 0): the circle x = 1, y² + z² = 15.
    let h = plane(Vector3::x(), 1.0);
    let x0 = Vector3::new(10.0, 10.0, 0.0);
    let x = on_sphere([&h], &x0, &Vector3::zeros(), 4.0, FLOOR).unwrap();
    assert!(
        (x - Vector3::new(1.0, 15f64.sqrt(), 0.0)).norm() < 1e-12,
        "{x}"
    );
    let sets = [
        Set::HalfSpace(h),
        Set::Ball {
            centre: Vector3::zeros(),
            radius: 4.0,
        },
    ];
    // With both marked active, the whole step finds it too; with neither, not.
    let marked = [Vector3::x(), Vector3::y()];
    assert_eq!(exact_projection(&sets, &marked, &x0, 1e-11), Some(x));
    assert_eq!(
        exact_projection(&sets, &[Vector3::zeros(); 2], &x0, 1e-11),
        None
    );
}

#[test]
fn an_active_set_with_a_negative_multiplier_is_refused() {
    // Demand inside x ≤ 1 but beyond y ≤ 1: making x ≤ 1 active would pull the demand
    // towards the plane from inside it (λ < 0), which is not the projection.
    let a = plane(Vector3::x(), 1.0);
    let b = plane(Vector3::y(), 1.0);
    let x0 = Vector3::new(-3.0, 5.0, 2.0);
    assert_eq!(on_planes([&a], &x0, FLOOR), None);
    assert_eq!(on_planes([&a, &b], &x0, FLOOR), None);
    assert_eq!(
        on_planes([&b], &x0, FLOOR),
        Some(Vector3::new(-3.0, 1.0, 2.0))
    );
    // Ball active with the demand inside it: μ < 0.
    assert_eq!(
        on_sphere::<0>(
            [],
            &Vector3::new(1.0, 0.0, 0.0),
            &Vector3::zeros(),
            4.0,
            FLOOR
        ),
        None
    );
}

#[test]
fn a_point_that_misses_a_set_is_not_returned() {
    // Three planes whose vertex (2, 2, 2) is outside the ball ‖x‖ ≤ 3: with the
    // demand beyond it, the vertex is KKT for the planes alone but infeasible.
    let planes = [Vector3::x(), Vector3::y(), Vector3::z()].map(|n| plane(n, 2.0));
    let x0 = Vector3::new(5.0, 5.0, 5.0);
    assert_eq!(
        on_planes([&planes[0], &planes[1], &planes[2]], &x0, FLOOR),
        Some(Vector3::new(2.0, 2.0, 2.0))
    );
    let mut sets: Vec<Set> = planes.iter().map(|h| Set::HalfSpace(*h)).collect();
    sets.push(Set::Ball {
        centre: Vector3::zeros(),
        radius: 3.0,
    });
    let x = exact_projection(&sets, &[Vector3::x(); 4], &x0, 1e-11).unwrap();
    // The answer is the ball's point along (1, 1, 1), inside every plane.
    assert!((x - Vector3::repeat(3f64.sqrt())).norm() < 1e-12, "{x}");
}

#[test]
fn dependent_normals_have_no_affine_projection() {
    let a = plane(Vector3::x(), 1.0);
    let b = plane(Vector3::x() * 2.0, 3.0);
    assert_eq!(onto_affine(&[&a, &b], &Vector3::zeros()), None);
}

#[test]
fn a_marked_cone_leaves_the_case_to_dykstra() {
    let sets = [
        Set::HalfSpace(plane(Vector3::x(), 1.0)),
        Set::Cone {
            apex: Vector3::new(0.0, 0.0, 9.81),
            tan: 0.8,
        },
    ];
    let x0 = Vector3::new(5.0, 0.0, 0.0);
    let marked = [Vector3::x(), Vector3::z()];
    assert_eq!(exact_projection(&sets, &marked, &x0, 1e-11), None);
}
