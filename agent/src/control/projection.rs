//! The projection operator of (2.19), which keeps an adaptive estimate away from zero,
//! and its two-sided form on an interval [ς_lo, ς_hi] known to contain the truth.
//!
//! Why an upper bound too: (2.19) alone keeps V̇ ≤ 0, but only V bounds the estimates, and
//! V starts large when the errors do (a formation 11 m from its reference with k1 = 3
//! demands 33 m/s), and an estimate far off its truth can flip the vehicle
//! (docs/design-notes.md, "Two-sided projection"). Projection onto any convex set that
//! holds the truth keeps the Lyapunov argument (Krstić, Kanellakopoulos, Kokotović 1995,
//! §E): at the upper face θ̂ ≥ ς_hi ≥ θ, θ̃ ≤ 0, and the update it stops is positive, so the
//! dropped term θ̃·τ is ≤ 0, as at the lower face.

/// proj(τ) of (2.19) on [lower, upper]: the update τ passes unless θ̂ is already at or
/// beyond a bound and τ would push it further out. Thesis (2.19) for the lower bound.
pub fn project(estimate: f64, update: f64, lower: f64, upper: f64) -> f64 {
    // Z = ς_m − θ̂ and ∂Z/∂θ̂ = −1, so "Z > 0 and Z_θ̂ τ > 0" is "θ̂ < ς_m and τ < 0".
    if (estimate < lower && update < 0.0) || (estimate > upper && update > 0.0) {
        0.0
    } else {
        update
    }
}

/// An estimate θ̂ ∈ [ς_lo, ς_hi] integrated in discrete time with the projected update law.
///
/// In continuous time (2.19) alone keeps θ̂ in its interval. One explicit Euler step from
/// just inside a bound can still cross it, so the step is also clamped: the discrete-time
/// counterpart of the same operator, and what (2.20) promises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectedEstimate {
    pub value: f64,
    pub lower: f64,
    /// ∞ for the one-sided (2.19).
    pub upper: f64,
}

impl ProjectedEstimate {
    /// Starts at `initial`, moved into [`lower`, `upper`] if outside it.
    pub fn new(initial: f64, lower: f64, upper: f64) -> Self {
        ProjectedEstimate {
            value: initial.clamp(lower, upper),
            lower,
            upper,
        }
    }

    /// θ̂ ← θ̂ + dt·proj(τ), kept in [ς_lo, ς_hi]. Thesis (2.19)–(2.20), in discrete
    /// time.
    pub fn update(&mut self, update: f64, dt: f64) {
        let rate = project(self.value, update, self.lower, self.upper);
        self.value = (self.value + dt * rate).clamp(self.lower, self.upper);
    }

    /// Whether the estimate sits on one of its bounds.
    pub fn at_bound(&self) -> bool {
        self.value == self.lower || self.value == self.upper
    }
}

#[cfg(test)]
mod tests;
