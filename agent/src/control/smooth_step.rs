//! The smooth step of Lemma 2.1, with the derivatives the avoidance terms need.

/// f(τ) = e^(−1/τ) for τ > 0, else 0, with f′ and f″.
fn bump(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let f = (-1.0 / tau).exp();
    let t2 = tau * tau;
    (f, f / t2, f * (1.0 - 2.0 * tau) / (t2 * t2))
}

/// h with 1 − h (computed directly, so it keeps its precision near x = b) and the first
/// two derivatives of h in x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothStep {
    pub value: f64,
    pub complement: f64,
    pub d1: f64,
    pub d2: f64,
}

/// h(x, a, b) of Lemma 2.1. Thesis (2.16).
///
/// h = f(τ)/(f(τ) + f(1 − τ)) with τ = (x − a)/(b − a): 0 for x ≤ a, 1 for x ≥ b, strictly
/// increasing and C∞ in between. Requires a < b.
pub fn smooth_step(x: f64, a: f64, b: f64) -> SmoothStep {
    debug_assert!(a < b, "smooth step needs a < b");
    let width = b - a;
    let tau = (x - a) / width;
    if tau <= 0.0 {
        return SmoothStep {
            value: 0.0,
            complement: 1.0,
            d1: 0.0,
            d2: 0.0,
        };
    }
    if tau >= 1.0 {
        return SmoothStep {
            value: 1.0,
            complement: 0.0,
            d1: 0.0,
            d2: 0.0,
        };
    }
    let (u, u1, u2) = bump(tau);
    // w(τ) = f(1 − τ): dw/dτ = −f′(1 − τ), d²w/dτ² = f″(1 − τ).
    let (w, w1, w2) = bump(1.0 - tau);
    let s = u + w;
    // h_τ = (u′w + u f′(1−τ))/s²; numerator N, its derivative N′ = u″w − u f″(1−τ).
    let n = u1 * w + u * w1;
    let dn = u2 * w - u * w2;
    let ds = u1 - w1;
    let h_tau = n / (s * s);
    let h_tautau = dn / (s * s) - 2.0 * n * ds / (s * s * s);
    SmoothStep {
        value: u / s,
        complement: w / s,
        d1: h_tau / width,
        d2: h_tautau / (width * width),
    }
}

#[cfg(test)]
mod tests {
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
}
