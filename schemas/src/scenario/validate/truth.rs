//! `[truth]`: finite disturbances and noise, and a mass and inertia that stay positive.

use super::Checker;
use crate::scenario::{Truth, Variation};

/// Finite signals and noise, and a mass and inertia that stay positive for every t.
pub(super) fn check_truth(c: &mut Checker, t: &Truth) {
    for (axis, signal) in t.velocity_disturbance.iter().enumerate() {
        c.signal(&format!("truth.velocity_disturbance.{axis}"), signal);
    }
    for (axis, signal) in t.angular_disturbance.iter().enumerate() {
        c.signal(&format!("truth.angular_disturbance.{axis}"), signal);
    }
    if let Some(noise) = &t.noise {
        for (name, amplitudes) in [("velocity", &noise.velocity), ("angular", &noise.angular)] {
            let key = format!("truth.noise.{name}");
            if c.vector(&key, amplitudes) && amplitudes.iter().any(|a| *a < 0.0) {
                c.fail(key, format!("amplitudes must be >= 0, got {amplitudes:?}"));
            }
        }
        c.positive("truth.noise.period_s", noise.period_s);
    }
    check_variation(c, "truth.mass", &t.mass);
    check_variation(c, "truth.inertia", &t.inertia);
}

fn check_variation(c: &mut Checker, key: &str, v: &Variation) {
    let amplitude_key = format!("{key}.relative_amplitude");
    if c.finite(&amplitude_key, v.relative_amplitude) && v.relative_amplitude.abs() >= 1.0 {
        c.fail(
            amplitude_key,
            format!(
                "must lie in (-1, 1) so the parameter stays positive, got {}",
                v.relative_amplitude
            ),
        );
    }
    c.finite(&format!("{key}.frequency_rad_s"), v.frequency_rad_s);
    c.finite(&format!("{key}.phase_rad"), v.phase_rad);
    if let Some(at) = v.step_at_s {
        c.finite(&format!("{key}.step_at_s"), at);
    }
    c.positive(&format!("{key}.step_factor"), v.step_factor);
}

#[cfg(test)]
mod tests {
    use crate::scenario::fixtures::*;

    #[test]
    fn truth_that_could_make_mass_or_inertia_non_positive_is_rejected() {
        let p = problems(&with_truth(
            "mass = { relative_amplitude = 1.0, frequency_rad_s = 0.5 }\ninertia = { step_at_s = 10.0, step_factor = 0.0 }",
        ));
        let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(
            keys,
            ["truth.mass.relative_amplitude", "truth.inertia.step_factor"]
        );
        assert!(p[0].message.contains("positive"), "{}", p[0].message);
    }

    #[test]
    fn truth_noise_needs_a_positive_period_and_non_negative_amplitudes() {
        let p = problems(&with_truth(
            "noise = { velocity = [0.1, -0.1, 0.0], period_s = 0.0 }",
        ));
        let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(keys, ["truth.noise.velocity", "truth.noise.period_s"]);
        let p = problems(&with_truth(
            "angular_disturbance = [{ offset = nan }, {}, {}]",
        ));
        assert_eq!(p[0].key, "truth.angular_disturbance.0.offset");
    }
}
