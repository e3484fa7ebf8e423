//! `[timing]`: how long a run lasts and how often the world and the controllers step.

use serde::{Deserialize, Serialize};

/// Durations and rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Simulated time to run.
    pub duration_s: f64,
    /// RK4 step of the world; at most 1 ms.
    pub physics_step_s: f64,
    /// Period of every agent's controller; a whole multiple of `physics_step_s`.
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
