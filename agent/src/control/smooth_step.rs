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
mod tests;
