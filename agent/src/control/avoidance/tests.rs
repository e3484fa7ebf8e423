use super::*;

fn c1() -> PairwiseAvoidance {
    PairwiseAvoidance::from_radii(0.632, 2.236)
}

fn numeric(f: impl Fn(f64) -> f64, x: f64) -> f64 {
    let e = 1e-7 * x.max(1e-3);
    (f(x + e) - f(x - e)) / (2.0 * e)
}

#[test]
fn one_sided_beta_satisfies_definition_4_1() {
    let beta = c1();
    // (1) zero with both derivatives from α* = b on.
    for alpha in [beta.b, beta.b * 1.001, 10.0 * beta.b] {
        assert_eq!(beta.potential(alpha), Potential::ZERO);
    }
    // (2) positive and strictly decreasing below b (up to 0.99 b: closer to b the true
    // value, below e^(−100), underflows).
    let mut previous = f64::INFINITY;
    for i in 1..990 {
        let alpha = beta.b * i as f64 / 1000.0;
        let p = beta.potential(alpha);
        assert!(p.value > 0.0 && p.d1 < 0.0, "at α = {alpha}: {p:?}");
        assert!(p.value < previous);
        previous = p.value;
    }
    // (3) unbounded as α → 0. The thesis writes β″ → −∞, but β = 1/α near 0 gives
    // β″ = 2/α³ → +∞; (1) likewise says β′ < 0 on all of ℝ where it means (0, α*).
    let p = beta.potential(1e-9);
    assert!(p.value > 1e8 && p.d1 < -1e16 && p.d2 > 1e24);
}

#[test]
fn one_sided_derivatives_match_finite_differences() {
    let beta = c1();
    for i in 1..400 {
        let alpha = beta.b * 1.2 * i as f64 / 400.0;
        let p = beta.potential(alpha);
        let d1 = numeric(|x| beta.potential(x).value, alpha);
        let d2 = numeric(|x| beta.potential(x).d1, alpha);
        assert!(
            (p.d1 - d1).abs() <= 1e-5 * (1.0 + p.d1.abs()),
            "β′ at {alpha}: {} vs {d1}",
            p.d1
        );
        assert!(
            (p.d2 - d2).abs() <= 1e-4 * (1.0 + p.d2.abs()),
            "β″ at {alpha}: {} vs {d2}",
            p.d2
        );
    }
}

#[test]
fn two_sided_beta_pushes_pulls_and_is_zero_between() {
    let beta = TwoSidedAvoidance::new(0.4, 3.0, 0.5, 1.0);
    // Inside each zone away from its ends, where h′ would underflow.
    let margin = 0.02 * beta.delta;
    let step = 1e-3;
    let mut alpha = step;
    while alpha < beta.sensing - margin {
        let p = beta.potential(alpha);
        if alpha < beta.safety + beta.delta - margin {
            assert!(p.d1 < 0.0, "push zone repels at α = {alpha}");
        } else if (beta.safety + beta.delta..=beta.sensing - beta.delta).contains(&alpha) {
            assert_eq!((p.value, p.d1), (0.0, 0.0), "quiet zone at α = {alpha}");
        } else if alpha > beta.sensing - beta.delta + margin {
            assert!(p.d1 > 0.0, "pull zone attracts at α = {alpha}");
        }
        alpha += step;
    }
    let edge = beta.potential(beta.sensing);
    assert_eq!(edge.d1, 0.0, "the pull fades out at the sensing edge");
}

#[test]
fn two_sided_derivatives_match_finite_differences() {
    let beta = TwoSidedAvoidance::new(0.4, 3.0, 0.5, 2.0);
    for i in 1..400 {
        let alpha = beta.sensing * i as f64 / 401.0;
        let p = beta.potential(alpha);
        let d1 = numeric(|x| beta.potential(x).value, alpha);
        assert!(
            (p.d1 - d1).abs() <= 1e-5 * (1.0 + p.d1.abs()),
            "β′ at {alpha}"
        );
    }
}
