//! Pairwise collision-avoidance potentials of §4.1.1 and §4.5: the one-sided β of (4.3)
//! and the two-sided β of (4.120) that also pulls neighbours back near the sensing edge.
//!
//! Everywhere α = ½‖p_ij‖² (the thesis mixes ‖·‖² and ½‖·‖²; DESIGN.md), so ∂α/∂p_i = p_ij
//! and the avoidance force on vehicle i is −β′ p_ij. Radii come in metres and are turned
//! into α units once, here.

use super::smooth_step::smooth_step;

/// β(α) with its first two derivatives in α.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Potential {
    pub value: f64,
    /// β′ = ∂β/∂α; negative pushes apart, positive pulls together.
    pub d1: f64,
    /// β″ = ∂²β/∂α².
    pub d2: f64,
}

impl Potential {
    const ZERO: Potential = Potential {
        value: 0.0,
        d1: 0.0,
        d2: 0.0,
    };
}

/// α = ½‖p‖² for a separation of `distance` metres.
pub fn alpha_of_distance(distance: f64) -> f64 {
    0.5 * distance * distance
}

/// The one-sided β = (1 − h(α, a, b))/α, which satisfies Definition 4.1 with α* = b.
/// Thesis (4.3)–(4.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairwiseAvoidance {
    /// a of (4.4) in α units: below it β = 1/α exactly.
    pub a: f64,
    /// b of (4.4) in α units: above it β vanishes with all derivatives.
    pub b: f64,
}

impl PairwiseAvoidance {
    /// From the inner and outer radii in metres (inner < outer).
    pub fn from_radii(inner_m: f64, outer_m: f64) -> Self {
        PairwiseAvoidance {
            a: alpha_of_distance(inner_m),
            b: alpha_of_distance(outer_m),
        }
    }

    /// β, β′, β″ at α > 0. Thesis (4.3).
    pub fn potential(&self, alpha: f64) -> Potential {
        if alpha >= self.b {
            return Potential::ZERO;
        }
        let step = smooth_step(alpha, self.a, self.b);
        let (g, h1, h2) = (step.complement, step.d1, step.d2);
        // β = g/α; β′ = g′/α − g/α²; β″ = g″/α − 2g′/α² + 2g/α³, with g′ = −h′, g″ = −h″.
        let inv = 1.0 / alpha;
        Potential {
            value: g * inv,
            d1: (-h1 - g * inv) * inv,
            d2: (-h2 + 2.0 * (h1 + g * inv) * inv) * inv,
        }
    }
}

/// The two-sided β: a push near the safety distance and a pull near the edge of the
/// sensing range, zero in between. Thesis (4.120), (4.169), with the pull fixed as below.
///
/// The thesis writes β = k_β [1 − h(α, α^S, α^S + δ) ± h(α, α^R − δ, α^R)]/α, and (4.120)
/// and (4.169) disagree on the sign. Neither sign makes the pull attract over the whole
/// pull zone: with "+", ∂/∂α (h/α) = h′/α − h/α² turns negative as h → 1, so the pull
/// repels just inside α^R; with "−" it repels from the start. We keep the push term as
/// printed and use k_β·h(α, α^R − δ, α^R)/α^R for the pull: its derivative k_β h′/α^R is
/// positive throughout (α^R − δ, α^R) and zero at the edge, so the pull force attracts
/// and fades out smoothly where the neighbour leaves the sensing range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoSidedAvoidance {
    /// α^S: the safety distance in α units.
    pub safety: f64,
    /// α^R: the sensing distance in α units.
    pub sensing: f64,
    /// δ: width of the push and the pull zones in α units.
    pub delta: f64,
    /// k_β: overall weight.
    pub gain: f64,
}

impl TwoSidedAvoidance {
    /// From distances in metres; the zones are the α-intervals (α^S, α^S + δ) and
    /// (α^R − δ, α^R). Requires α^S + δ ≤ α^R − δ.
    pub fn new(safety_m: f64, sensing_m: f64, delta: f64, gain: f64) -> Self {
        TwoSidedAvoidance {
            safety: alpha_of_distance(safety_m),
            sensing: alpha_of_distance(sensing_m),
            delta,
            gain,
        }
    }

    /// β, β′, β″ at α > 0. Thesis (4.120), pull term as documented on the type.
    pub fn potential(&self, alpha: f64) -> Potential {
        let push = self.unweighted_push(alpha);
        let pull = smooth_step(alpha, self.sensing - self.delta, self.sensing);
        let k = self.gain;
        Potential {
            value: k * (push.value + pull.value / self.sensing),
            d1: k * (push.d1 + pull.d1 / self.sensing),
            d2: k * (push.d2 + pull.d2 / self.sensing),
        }
    }

    /// k_β (1 − h(α, α^S, α^S + δ))/α: the push alone. Thesis (4.169) without its pull
    /// term.
    pub fn push(&self, alpha: f64) -> Potential {
        let p = self.unweighted_push(alpha);
        let k = self.gain;
        Potential {
            value: k * p.value,
            d1: k * p.d1,
            d2: k * p.d2,
        }
    }

    fn unweighted_push(&self, alpha: f64) -> Potential {
        PairwiseAvoidance {
            a: self.safety,
            b: self.safety + self.delta,
        }
        .potential(alpha)
    }
}

#[cfg(test)]
mod tests;
