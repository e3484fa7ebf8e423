use super::*;
use proptest::prelude::*;

#[test]
fn is_zero_below_a_and_one_above_b() {
    for x in [-10.0, 0.0, 0.99, 1.0] {
        let h = smooth_step(x, 1.0, 3.0);
        assert_eq!((h.value, h.complement, h.d1, h.d2), (0.0, 1.0, 0.0, 0.0));
    }
    for x in [3.0, 3.01, 100.0] {
        let h = smooth_step(x, 1.0, 3.0);
        assert_eq!((h.value, h.complement, h.d1, h.d2), (1.0, 0.0, 0.0, 0.0));
    }
    let mid = smooth_step(2.0, 1.0, 3.0);
    assert!(
        (mid.value - 0.5).abs() < 1e-15,
        "symmetric about the midpoint"
    );
    assert!((mid.value + mid.complement - 1.0).abs() < 1e-15);
}

#[test]
fn derivatives_match_finite_differences() {
    let (a, b) = (0.08, 2.5);
    let e = 1e-6;
    for i in 1..200 {
        let x = a + (b - a) * i as f64 / 200.0;
        let SmoothStep { d1, d2, .. } = smooth_step(x, a, b);
        let fd1 = (smooth_step(x + e, a, b).value - smooth_step(x - e, a, b).value) / (2.0 * e);
        let fd2 = (smooth_step(x + e, a, b).d1 - smooth_step(x - e, a, b).d1) / (2.0 * e);
        assert!(
            (d1 - fd1).abs() < 1e-6 * (1.0 + d1.abs()),
            "h′ at {x}: {d1} vs {fd1}"
        );
        assert!(
            (d2 - fd2).abs() < 1e-5 * (1.0 + d2.abs()),
            "h″ at {x}: {d2} vs {fd2}"
        );
    }
}

#[test]
fn is_smooth_at_the_ends() {
    // Every derivative vanishes at a and b, so the values just inside are tiny.
    let h = smooth_step(1.0 + 1e-3, 1.0, 3.0);
    assert!(h.value < 1e-100 && h.d1 < 1e-100 && h.d2.abs() < 1e-100);
    let h = smooth_step(3.0 - 1e-3, 1.0, 3.0);
    assert!(h.complement < 1e-100 && h.d1 < 1e-100 && h.d2.abs() < 1e-100);
}

proptest! {
    #[test]
    fn strictly_increasing_between_a_and_b(a in -5.0..5.0f64, width in 0.1..10.0f64, s in 0.02..0.98f64, ds in 0.001..0.02f64) {
        let b = a + width;
        let (x0, x1) = (a + s * width, a + (s + ds).min(0.98) * width);
        let (h0, h1) = (smooth_step(x0, a, b), smooth_step(x1, a, b));
        // Near b, h itself rounds to 1; its complement keeps the strict inequality.
        prop_assert!(h0.value > 0.0 && h0.complement > 0.0);
        prop_assert!(h0.d1 > 0.0);
        prop_assert!(x1 <= x0 || (h1.value >= h0.value && (h1.value > h0.value || h1.complement < h0.complement)));
    }
}
