//! `[truth]`: disturbances and noise in range, and a mass and inertia that stay positive.

use super::{Checker, PHASE_RAD, Range, SignalRanges};
use crate::scenario::{Truth, Variation};

/// Frequency of any sine of the truth, rad/s.
const FREQUENCY_RAD_S: Range = Range::new(0.0, 1e3, "rad/s");
/// `truth.velocity_disturbance`: up to 10 g.
const VELOCITY_DISTURBANCE: SignalRanges = SignalRanges {
    offset: Range::symmetric(100.0, "m/s²"),
    rate: Range::symmetric(10.0, "m/s³"),
    amplitude: Range::symmetric(100.0, "m/s²"),
    frequency: FREQUENCY_RAD_S,
};
/// `truth.angular_disturbance`.
const ANGULAR_DISTURBANCE: SignalRanges = SignalRanges {
    offset: Range::symmetric(1e3, "rad/s²"),
    rate: Range::symmetric(100.0, "rad/s³"),
    amplitude: Range::symmetric(1e3, "rad/s²"),
    frequency: FREQUENCY_RAD_S,
};
/// `truth.noise.velocity`, each amplitude.
const VELOCITY_NOISE_M_S2: Range = Range::new(0.0, 100.0, "m/s²");
/// `truth.noise.angular`, each amplitude.
const ANGULAR_NOISE_RAD_S2: Range = Range::new(0.0, 1e3, "rad/s²");
/// `truth.noise.period_s`.
const NOISE_PERIOD_S: Range = Range::new(1e-6, 3600.0, "s");
/// `relative_amplitude` of a variation: the parameter stays positive.
const RELATIVE_AMPLITUDE: Range = Range::new(-0.99, 0.99, "");
/// `step_at_s` of a variation.
const STEP_AT_S: Range = Range::new(0.0, 86_400.0, "s");
/// `step_factor` of a variation.
const STEP_FACTOR: Range = Range::new(0.01, 100.0, "");

/// Disturbances and noise in range, and a mass and inertia that stay positive for
/// every t.
pub(super) fn check_truth(c: &mut Checker, t: &Truth) {
    for (axis, signal) in t.velocity_disturbance.iter().enumerate() {
        let key = format!("truth.velocity_disturbance.{axis}");
        c.signal(&key, signal, &VELOCITY_DISTURBANCE);
    }
    for (axis, signal) in t.angular_disturbance.iter().enumerate() {
        let key = format!("truth.angular_disturbance.{axis}");
        c.signal(&key, signal, &ANGULAR_DISTURBANCE);
    }
    if let Some(noise) = &t.noise {
        c.components("truth.noise.velocity", &noise.velocity, VELOCITY_NOISE_M_S2);
        c.components("truth.noise.angular", &noise.angular, ANGULAR_NOISE_RAD_S2);
        c.range("truth.noise.period_s", noise.period_s, NOISE_PERIOD_S);
    }
    check_variation(c, "truth.mass", &t.mass);
    check_variation(c, "truth.inertia", &t.inertia);
}

fn check_variation(c: &mut Checker, key: &str, v: &Variation) {
    c.range(
        &format!("{key}.relative_amplitude"),
        v.relative_amplitude,
        RELATIVE_AMPLITUDE,
    );
    c.range(
        &format!("{key}.frequency_rad_s"),
        v.frequency_rad_s,
        FREQUENCY_RAD_S,
    );
    c.range(&format!("{key}.phase_rad"), v.phase_rad, PHASE_RAD);
    if let Some(at) = v.step_at_s {
        c.range(&format!("{key}.step_at_s"), at, STEP_AT_S);
    }
    c.range(&format!("{key}.step_factor"), v.step_factor, STEP_FACTOR);
}

#[cfg(test)]
mod tests;
