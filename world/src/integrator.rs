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
mod tests;
