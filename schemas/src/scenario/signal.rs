//! The scalar signal every reference, heading, formation motion and disturbance of a
//! scenario is written in, with its exact time derivatives.

use serde::{Deserialize, Serialize};

/// A scalar signal `offset + rate·t + Σ amplitude·sin(frequency·t + phase)`, which covers
/// every reference of the thesis and has exact derivatives of every order. The ranges of
/// its numbers depend on what it describes; each use documents them.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Signal {
    #[serde(default)]
    pub offset: f64,
    #[serde(default)]
    pub rate: f64,
    #[serde(default)]
    pub sines: Vec<Sine>,
}

/// One term `amplitude·sin(frequency_rad_s·t + phase_rad)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    pub amplitude: f64,
    pub frequency_rad_s: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

impl Signal {
    /// The value at time `t`, with `phases[k]` added to the phase of sine term k (missing
    /// entries add nothing).
    pub fn value_with_phases(&self, t: f64, phases: &[f64]) -> f64 {
        self.sines
            .iter()
            .enumerate()
            .fold(self.offset + self.rate * t, |v, (k, sine)| {
                let extra = phases.get(k).copied().unwrap_or(0.0);
                v + sine.amplitude * (sine.frequency_rad_s * t + sine.phase_rad + extra).sin()
            })
    }

    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.value_with_phases(t, &[])
    }

    /// The value and its first two time derivatives at `t`, exactly.
    pub fn derivatives(&self, t: f64) -> [f64; 3] {
        self.sines.iter().fold(
            [self.offset + self.rate * t, self.rate, 0.0],
            |[v, d1, d2], sine| {
                let (sin, cos) = (sine.frequency_rad_s * t + sine.phase_rad).sin_cos();
                let (a, w) = (sine.amplitude, sine.frequency_rad_s);
                [v + a * sin, d1 + a * w * cos, d2 - a * w * w * sin]
            },
        )
    }
}
