//! The projection operator of (2.19), which keeps an adaptive estimate away from zero.

/// proj(τ) of (2.19) for the lower bound ς_m: the update τ passes unless θ̂ is already at
/// or below the bound and τ would push it further down. Thesis (2.19).
pub fn project(estimate: f64, update: f64, lower: f64) -> f64 {
    // Z = ς_m − θ̂ and ∂Z/∂θ̂ = −1, so "Z > 0 and Z_θ̂ τ > 0" is "θ̂ < ς_m and τ < 0".
    if estimate < lower && update < 0.0 {
        0.0
    } else {
        update
    }
}

/// An estimate θ̂ ≥ ς_m integrated in discrete time with the projected update law.
///
/// In continuous time (2.19) alone keeps θ̂ ≥ ς_m. One explicit Euler step from just above
/// the bound can still cross it, so the step is also clamped at ς_m: the discrete-time
/// counterpart of the same operator, and what (2.20) promises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectedEstimate {
    pub value: f64,
    pub lower: f64,
}

impl ProjectedEstimate {
    /// Starts at `initial`, raised to `lower` if below it.
    pub fn new(initial: f64, lower: f64) -> Self {
        ProjectedEstimate {
            value: initial.max(lower),
            lower,
        }
    }

    /// θ̂ ← θ̂ + dt·proj(τ), never below ς_m.
    pub fn update(&mut self, update: f64, dt: f64) {
        let rate = project(self.value, update, self.lower);
        self.value = (self.value + dt * rate).max(self.lower);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn passes_updates_away_from_the_bound() {
        assert_eq!(project(2.0, -3.0, 1.0), -3.0);
        assert_eq!(project(0.5, 3.0, 1.0), 3.0);
        assert_eq!(project(0.5, -3.0, 1.0), 0.0);
    }

    proptest! {
        #[test]
        fn projection_keeps_estimate_above_bound(
            initial in 0.0..5.0f64,
            lower in 0.01..2.0f64,
            updates in proptest::collection::vec(-100.0..100.0f64, 1..200),
            dt in 1e-4..1e-1f64,
        ) {
            let mut estimate = ProjectedEstimate::new(initial, lower);
            for u in updates {
                let before = estimate.value;
                estimate.update(u, dt);
                prop_assert!(estimate.value >= lower);
                // |proj(τ)| ≤ |τ| (2.20): a step never moves farther than the raw update.
                prop_assert!((estimate.value - before).abs() <= dt * u.abs() + 1e-12);
            }
        }
    }
}
