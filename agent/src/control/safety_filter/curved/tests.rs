//! Tests of module `curved`: Newton's step finds the projection where two of the
//! delay-aware cones meet (brute force), refuses a wrong guess, and the whole projection
//! with such cones is the nearest point.

use proptest::prelude::*;

use super::super::MAX_CYCLES;
use super::super::reachable::Cap;
use super::super::tests::{brute_force_agrees, projection};
use super::*;

fn cap(axis: Vector3<f64>, phi: f64, offset: f64) -> Set {
    let (sin, cos) = phi.sin_cos();
    Set::Cap(Cap {
        axis: axis.normalize(),
        cos,
        sin,
        offset,
    })
}

/// Two cones pushing along axes 57° apart, of cap half-angle 0.5 rad, and a ball, with
/// the demand away from both: the answer lies where the cones meet, and Dykstra is still
/// 1e-4 from it after 50 cycles.
fn two_cones() -> ([Set; 3], Vector3<f64>) {
    let sets = [
        cap(Vector3::x(), 0.5, 1.0),
        cap(Vector3::new(1f64.cos(), 1f64.sin(), 0.0), 0.5, 0.2),
        Set::Ball {
            centre: Vector3::zeros(),
            radius: 10.0,
        },
    ];
    (sets, Vector3::new(-3.0, -2.0, 1.0))
}

/// Dykstra's iterate and increments after `cycles` cycles.
fn dykstra(sets: &[Set], x0: &Vector3<f64>, cycles: usize) -> (Vector3<f64>, Vec<Vector3<f64>>) {
    let mut x = *x0;
    let mut increments = vec![Vector3::zeros(); sets.len()];
    for _ in 0..cycles {
        for (set, increment) in sets.iter().zip(&mut increments) {
            let y = x + *increment;
            x = set.project(&y);
            *increment = y - x;
        }
    }
    (x, increments)
}

#[test]
fn newton_finds_where_two_cones_meet_from_dykstras_iterate() {
    let (sets, x0) = two_cones();
    let (x, increments) = dykstra(&sets, &x0, 50);
    let tolerance = 1e-11 * (1.0 + x.norm());
    // Dykstra is not there yet after 50 cycles: the negative control of the step.
    assert!(!brute_force_agrees(&sets, &x0, &x, 3), "{x}");
    let y = exact_projection(&sets, &increments, &x0, &x, tolerance).expect("found");
    assert!(brute_force_agrees(&sets, &x0, &y, 3), "{x0} → {y}");
    // Both cones active, the ball not.
    assert!(sets[0].violation(&y).abs() <= tolerance && sets[1].violation(&y).abs() <= tolerance);
    assert!(sets[2].violation(&y) < -1.0);
}

#[test]
fn a_wrong_guess_is_refused() {
    let (sets, x0) = two_cones();
    let (x, mut increments) = dykstra(&sets, &x0, 50);
    let tolerance = 1e-11 * (1.0 + x.norm());
    // Only the ball marked: its point (or none) is not the projection.
    increments[0] = Vector3::zeros();
    increments[1] = Vector3::zeros();
    increments[2] = Vector3::x();
    assert_eq!(
        exact_projection(&sets, &increments, &x0, &x, tolerance),
        None
    );
    // One cone marked: the point on it alone leaves the other violated.
    let (_, mut increments) = dykstra(&sets, &x0, 50);
    increments[1] = Vector3::zeros();
    assert_eq!(
        exact_projection(&sets, &increments, &x0, &x, tolerance),
        None
    );
}

#[test]
fn cones_that_do_not_meet_have_no_projection() {
    // Opposite axes, both demanding a positive component: empty intersection.
    let sets = [cap(Vector3::x(), 0.3, 1.0), cap(-Vector3::x(), 0.3, 1.0)];
    let x0 = Vector3::new(0.0, 1.0, 0.0);
    let (x, increments) = dykstra(&sets, &x0, 200);
    assert_eq!(exact_projection(&sets, &increments, &x0, &x, 1e-11), None);
    let (_, converged) = projection(&sets).project(&x0, MAX_CYCLES).unwrap();
    assert!(!converged);
}

fn unit() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("a direction", |(x, y, z)| x * x + y * y + z * z > 1e-2)
        .prop_map(|(x, y, z)| Vector3::new(x, y, z).normalize())
}

proptest! {
    /// Two or three delay-aware cones through the neighbourhood of a known feasible
    /// point, with the acceleration ball: a converged projection (Newton's or Dykstra's)
    /// is feasible and no sampled feasible point is nearer.
    #[test]
    fn projection_with_cones_is_feasible_and_nearest(
        axes in prop::collection::vec(unit(), 2..4),
        angles in prop::collection::vec(0.05..1.2f64, 3),
        slack in prop::collection::vec(0.0..1.0f64, 3),
        inside in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        x0 in (-12.0..12.0f64, -12.0..12.0f64, -12.0..12.0f64),
        seed in any::<u64>(),
    ) {
        let inside = Vector3::new(inside.0, inside.1, inside.2);
        let x0 = Vector3::new(x0.0, x0.1, x0.2);
        // Each cone's offset puts `inside` within it by `slack`.
        let mut sets: Vec<Set> = axes
            .iter()
            .zip(&angles)
            .zip(&slack)
            .map(|((axis, phi), s)| {
                let Set::Cap(c) = cap(*axis, *phi, 0.0) else { unreachable!() };
                let margin = c.cos * axis.dot(&inside)
                    - c.sin * (inside - axis * axis.dot(&inside)).norm();
                cap(*axis, *phi, margin - s)
            })
            .collect();
        sets.push(Set::Ball { centre: Vector3::zeros(), radius: 6.0 });
        match projection(&sets).project(&x0, MAX_CYCLES) {
            None => prop_assert!(sets.iter().all(|s| s.violation(&x0) <= 0.0)),
            Some((x, converged)) => {
                prop_assert!(converged, "{x0} → {x}");
                prop_assert!(brute_force_agrees(&sets, &x0, &x, seed), "{x0} → {x}");
            }
        }
    }
}
