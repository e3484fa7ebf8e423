//! `[expect]`: the claims a run of the scenario must meet, which the test suite checks.

use serde::{Deserialize, Serialize};

/// The claims a run of this scenario must meet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// Largest final distance of any vehicle from its reference, m: in [1e-6, 1000].
    pub final_position_error_m: f64,
    /// Largest final heading error, rad: in [1e-6, π].
    pub final_heading_error_rad: f64,
    /// The most time any follower may spend, in all, farther from its leader than the
    /// sensing radius (leader–follower scenarios), s: in [0, 86 400]; 0 unless the file
    /// documents why.
    #[serde(default)]
    pub leader_out_of_range_s: f64,
    /// A comparison scenario that shows where the thesis's law fails: some pair must come
    /// inside the safety radius (the suite checks that it does; the same file with
    /// `[safety_filter]` keeps every pair apart). Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub safety_violation: bool,
}
