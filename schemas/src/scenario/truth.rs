//! `[truth]`: world truth the agents never see — disturbances, noise, varying mass and
//! inertia.

use serde::{Deserialize, Serialize};

use super::Signal;

/// World truth the agents never see: the disturbances d_v, d_ω of thesis (4.38)/(4.81)
/// and the departure of the true mass and inertia from the nominal ones of
/// `fleet.model`. The world integrates it (module `truth` of the world crate); the
/// supervisor may evaluate the same model to log it next to the agents' estimates.
///
/// For vehicle i at time t:
///   d_v(t) = signal(t) + noise_v(t),  d_ω(t) = signal(t) + noise_ω(t),
///   m(t) = m0·mass.scale(t),  J(t) = J0·inertia.scale(t) (every axis alike).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// d_v per earth axis (NED), m/s², added to v̇ as in (4.38): offset and amplitudes in
    /// [-100, 100] m/s², rate in [-10, 10] m/s³, frequencies in [0, 1000] rad/s, phases in
    /// [-10, 10] rad.
    #[serde(default)]
    pub velocity_disturbance: [Signal; 3],
    /// d_ω per body axis, rad/s²: ω̇ = J⁻¹(τ − ω × Jω) + d_ω, as (4.81) writes it
    /// (J ω̇ = … + J d_ω). (4.38) adds d_ω to J ω̇ instead, i.e. as a torque; the
    /// scenario files say which reading they take. Offset and amplitudes in [-1000, 1000]
    /// rad/s², rate in [-100, 100] rad/s³, frequencies in [0, 1000] rad/s, phases in
    /// [-10, 10] rad.
    #[serde(default)]
    pub angular_disturbance: [Signal; 3],
    /// Adds a phase drawn from U(0, 2π) to every sine term of both disturbances, one draw
    /// per vehicle and term, from the scenario seed: the "+ rand" of (4.80).
    #[serde(default)]
    pub random_phases: bool,
    /// Uniform noise on top of the signals, held piecewise constant.
    #[serde(default)]
    pub noise: Option<Noise>,
    /// How the true mass departs from `fleet.model.mass_kg`.
    #[serde(default)]
    pub mass: Variation,
    /// How the true inertia departs from `fleet.model.inertia_kg_m2`.
    #[serde(default)]
    pub inertia: Variation,
}

/// Noise added to the disturbances: each component is drawn from U(−a, a) with its own
/// amplitude a, independently per vehicle, axis and hold period, and held for
/// `period_s` (period k covers [k·period_s, (k+1)·period_s)). It is zero-mean: a
/// one-sided noise such as 0.1·rand with rand ~ U(0, 1) is written as offset 0.05 in the
/// signal plus amplitude 0.05 here.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// Amplitudes on d_v, m/s²: each in [0, 100].
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Amplitudes on d_ω, rad/s²: each in [0, 1000].
    #[serde(default)]
    pub angular: [f64; 3],
    /// How long each draw is held, s: in [1e-6, 3600].
    pub period_s: f64,
}

/// A positive scale on a nominal parameter:
/// `scale(t) = (1 + relative_amplitude·sin(frequency_rad_s·t + phase_rad)) ·
/// (step_factor if t ≥ step_at_s else 1)`.
///
/// Relative, not additive as (4.114) prints (m0 + sin(0.5 s) is negative for
/// m0 = 0.35 kg; DESIGN.md): |relative_amplitude| < 1 and step_factor > 0 keep the scale
/// positive for every t. The default is 1 throughout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    /// In [-0.99, 0.99]. Default 0.
    #[serde(default)]
    pub relative_amplitude: f64,
    /// rad/s: in [0, 1000]. Default 0.
    #[serde(default)]
    pub frequency_rad_s: f64,
    /// rad: in [-10, 10]. Default 0.
    #[serde(default)]
    pub phase_rad: f64,
    /// Time of a step change, s: in [0, 86 400]; none if absent.
    #[serde(default)]
    pub step_at_s: Option<f64>,
    /// Factor applied from `step_at_s` on (2 doubles the parameter): in [0.01, 100].
    #[serde(default = "Variation::no_step")]
    pub step_factor: f64,
}

impl Variation {
    fn no_step() -> f64 {
        1.0
    }

    /// The scale at time `t`.
    pub fn scale(&self, t: f64) -> f64 {
        let wave =
            1.0 + self.relative_amplitude * (self.frequency_rad_s * t + self.phase_rad).sin();
        match self.step_at_s {
            Some(at) if t >= at => wave * self.step_factor,
            _ => wave,
        }
    }
}

impl Default for Variation {
    /// No variation: scale 1 at every t.
    fn default() -> Variation {
        Variation {
            relative_amplitude: 0.0,
            frequency_rad_s: 0.0,
            phase_rad: 0.0,
            step_at_s: None,
            step_factor: 1.0,
        }
    }
}

#[cfg(test)]
mod tests;
