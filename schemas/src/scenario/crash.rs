//! `[crash]`: when the world counts a vehicle as crashed. Optional, and so is each key;
//! absent, the defaults below.
//!
//! ```toml
//! [crash]
//! landing_speed_m_s = 1.0   # touching the ground faster than this is a crash
//! bounds_m = 1000.0         # |north|, |east| and altitude beyond this: left the world
//! ```
//!
//! A vehicle also crashes when it tips past 90° (its thrust axis points below the
//! horizon); that limit is not a setting.

use serde::{Deserialize, Serialize};

/// The limits of a safe flight that a scenario may set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CrashRule {
    /// Fastest downward speed at which a vehicle may touch the ground, m/s; faster is a
    /// crash. In [0.1, 20] ([`CrashRule::LANDING_SPEEDS_M_S`]); default 1 m/s.
    pub landing_speed_m_s: f64,
    /// Half-width of the world, m: a vehicle farther than this from the origin north or
    /// east, or higher than this, has left it. In [1, 10 000]; default 1 km. Every start
    /// must be inside, the default bounds' too.
    pub bounds_m: f64,
}

impl CrashRule {
    /// Landing speeds a scenario may set, m/s. The floor stays well above what a vehicle
    /// resting on the ground gains towards it in one physics step (g × 1 ms ≈ 0.01 m/s),
    /// which the ground takes from it again every step.
    pub const LANDING_SPEEDS_M_S: std::ops::RangeInclusive<f64> = 0.1..=20.0;
}

impl Default for CrashRule {
    fn default() -> Self {
        CrashRule {
            landing_speed_m_s: 1.0,
            bounds_m: 1000.0,
        }
    }
}
