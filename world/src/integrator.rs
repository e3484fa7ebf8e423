//! The classical fourth-order Runge–Kutta step every vehicle state is advanced with.

use std::ops::{Add, Mul};

/// A state RK4 can advance: its rate is a vector space, and the state moves along a rate.
pub trait Integrable: Copy {
    /// dx/dt.
    type Rate: Copy + Add<Output = Self::Rate> + Mul<f64, Output = Self::Rate>;

    /// `self + h·rate`, projected back onto the state's manifold where it has one (unit
    /// quaternions are renormalised here).
    fn advanced(&self, rate: &Self::Rate, h: f64) -> Self;
}

/// One RK4 step of length `h` from `(t, state)`; `rate(t, x)` is evaluated at the four
/// stage times t, t + h/2, t + h/2, t + h, so time-varying inputs are sampled there.
pub fn rk4_step<S: Integrable>(
    state: &S,
    t: f64,
    h: f64,
    mut rate: impl FnMut(f64, &S) -> S::Rate,
) -> S {
    let half = 0.5 * h;
    let k1 = rate(t, state);
    let k2 = rate(t + half, &state.advanced(&k1, half));
    let k3 = rate(t + half, &state.advanced(&k2, half));
    let k4 = rate(t + h, &state.advanced(&k3, h));
    let mean = (k1 + (k2 + k3) * 2.0 + k4) * (1.0 / 6.0);
    state.advanced(&mean, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    impl Integrable for f64 {
        type Rate = f64;

        fn advanced(&self, rate: &f64, h: f64) -> f64 {
            self + rate * h
        }
    }

    #[test]
    fn rk4_is_exact_for_a_cubic_in_time() {
        // ẋ = 3t² + 2t + 1 from x(1) = 0: x(t) = t³ + t² + t − 3.
        let x = rk4_step(&0.0, 1.0, 0.5, |t, _| 3.0 * t * t + 2.0 * t + 1.0);
        let exact = 1.5f64.powi(3) + 1.5f64.powi(2) + 1.5 - 3.0;
        assert!((x - exact).abs() < 1e-15);
    }

    #[test]
    fn rk4_error_shrinks_with_the_fourth_power_of_the_step() {
        // ẋ = x from x(0) = 1 over one unit of time; exact e.
        let error = |steps: u32| {
            let h = 1.0 / f64::from(steps);
            let x = (0..steps).fold(1.0, |x, k| rk4_step(&x, f64::from(k) * h, h, |_, x| *x));
            (x - std::f64::consts::E).abs()
        };
        let ratio = error(20) / error(40);
        assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
    }
}
