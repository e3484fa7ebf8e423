use super::*;
use proptest::prelude::*;

const LIMITS: ThrustLimits = ThrustLimits {
    min_vertical_m_s2: 2.943,
    max_tilt_rad: 0.8,
    max_m_s2: 20.0,
};

fn hover() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, 9.81)
}

#[test]
fn admissible_demand_passes_unchanged() {
    let tracking = Vector3::new(1.0, -2.0, 3.0);
    assert_eq!(limit(&LIMITS, &hover(), &tracking), hover() + tracking);
}

#[test]
fn downward_demand_keeps_positive_thrust() {
    let f = limit(&LIMITS, &hover(), &Vector3::new(0.0, 0.0, -29.0));
    assert!((f.z - LIMITS.min_vertical_m_s2).abs() < 1e-9, "{f}");
}

proptest! {
    #[test]
    fn limited_force_is_admissible_and_keeps_the_avoidance_part(
        ax in -15.0..15.0f64, ay in -15.0..15.0f64, az in -5.0..5.0f64,
        tx in -50.0..50.0f64, ty in -50.0..50.0f64, tz in -50.0..50.0f64,
    ) {
        let base = hover() + Vector3::new(ax, ay, az);
        let tracking = Vector3::new(tx, ty, tz);
        let f = limit(&LIMITS, &base, &tracking);
        prop_assert!(admissible(&LIMITS, &f), "{f}");
        if admissible(&LIMITS, &base) {
            // f = base + s·tracking with s ∈ [0, 1]: the avoidance part is untouched.
            let s = (f - base).dot(&tracking) / tracking.norm_squared().max(1e-300);
            prop_assert!((-1e-9..=1.0 + 1e-9).contains(&s));
            prop_assert!((f - base - tracking * s).norm() < 1e-9 * (1.0 + tracking.norm()));
        }
    }

    #[test]
    fn norm_limited_force_keeps_the_avoidance_part_and_scales_tracking_only(
        ax in -5.0..5.0f64, ay in -5.0..5.0f64, az in -5.0..5.0f64,
        tx in -50.0..50.0f64, ty in -50.0..50.0f64, tz in -50.0..50.0f64,
    ) {
        let (max, base, tracking) = (6.0, Vector3::new(ax, ay, az), Vector3::new(tx, ty, tz));
        let f = limit_norm(max, &base, &tracking);
        prop_assert!(f.norm() <= max * (1.0 + 1e-12), "{f}");
        if base.norm() < max {
            let s = (f - base).dot(&tracking) / tracking.norm_squared().max(1e-300);
            prop_assert!((-1e-9..=1.0 + 1e-9).contains(&s));
            prop_assert!((f - base - tracking * s).norm() < 1e-9 * (1.0 + tracking.norm()));
            // The largest such s: the force is inside, or on the sphere.
            prop_assert!((base + tracking).norm() <= max || (f.norm() - max).abs() < 1e-9);
        }
    }
}
