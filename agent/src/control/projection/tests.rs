use super::*;
use proptest::prelude::*;

#[test]
fn passes_updates_away_from_the_bounds() {
    assert_eq!(project(2.0, -3.0, 1.0, f64::INFINITY), -3.0);
    assert_eq!(project(0.5, 3.0, 1.0, f64::INFINITY), 3.0);
    assert_eq!(project(0.5, -3.0, 1.0, f64::INFINITY), 0.0);
    assert_eq!(project(5.5, 3.0, 1.0, 5.0), 0.0);
    assert_eq!(project(5.5, -3.0, 1.0, 5.0), -3.0);
}

proptest! {
    #[test]
    fn projection_keeps_estimate_between_its_bounds(
        initial in 0.0..5.0f64,
        lower in 0.01..2.0f64,
        width in 0.1..4.0f64,
        updates in proptest::collection::vec(-100.0..100.0f64, 1..200),
        dt in 1e-4..1e-1f64,
    ) {
        let upper = lower + width;
        let mut estimate = ProjectedEstimate::new(initial, lower, upper);
        for u in updates {
            let before = estimate.value;
            estimate.update(u, dt);
            prop_assert!(estimate.value >= lower && estimate.value <= upper);
            // |proj(τ)| ≤ |τ| (2.20): a step never moves farther than the raw update.
            prop_assert!((estimate.value - before).abs() <= dt * u.abs() + 1e-12);
        }
    }
}
