use super::*;

#[test]
fn tracks_a_ramp_with_its_derivatives() {
    let mut filter = CommandFilter::new(40.0, 1.0);
    let dt = 0.002;
    let mut out = Filtered::default();
    for k in 0..2000 {
        out = filter.update(0.5 * k as f64 * dt, dt);
    }
    // Lag of a critically damped filter on a ramp of slope r: 2ζr/ω_n.
    let t = 1999.0 * dt;
    assert!((out.rate - 0.5).abs() < 1e-6);
    assert!(out.acceleration.abs() < 1e-6);
    assert!((0.5 * t - out.value - 2.0 * 0.5 / 40.0).abs() < 2e-3);
}

#[test]
fn first_sample_starts_at_rest() {
    let mut filter = CommandFilter::new(10.0, 0.7);
    assert_eq!(
        filter.update(3.0, 0.01),
        Filtered {
            value: 3.0,
            rate: 0.0,
            acceleration: 0.0
        }
    );
}
