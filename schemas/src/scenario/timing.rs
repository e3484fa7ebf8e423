//! `[timing]`: how long a run lasts and how often the world and the controllers step.

use serde::{Deserialize, Serialize};

/// Durations and rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Simulated time to run, s: in [0.001, 86 400] and at least one control period.
    pub duration_s: f64,
    /// RK4 step of the world, s: in [1e-6, 0.001].
    pub physics_step_s: f64,
    /// Period of every agent's controller, s: in [1e-4, 1], a whole multiple of
    /// `physics_step_s`.
    pub control_period_s: f64,
}

impl Timing {
    /// Physics steps per control period.
    pub fn substeps(&self) -> u32 {
        (self.control_period_s / self.physics_step_s).round() as u32
    }

    /// Control ticks in the whole run.
    pub fn ticks(&self) -> u64 {
        (self.duration_s / self.control_period_s).round() as u64
    }
}
