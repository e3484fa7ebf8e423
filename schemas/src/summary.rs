//! `summary.json`: the machine-readable result of one run.

use serde::{Deserialize, Serialize};

/// Result of one run of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub scenario: String,
    pub controller: String,
    pub vehicles: usize,
    pub seed: u64,
    /// `in-process`, `lockstep` or `realtime`.
    pub clock: String,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub ticks: u64,
    pub min_inter_agent_distance_m: f64,
    pub min_distance_time_s: f64,
    pub min_distance_pair: [u32; 2],
    /// `None` for a scenario without obstacles.
    pub min_obstacle_distance_m: Option<f64>,
    pub safety_radius_m: f64,
    /// Times a pair of vehicles came closer than the safety radius.
    pub collisions: u64,
    pub final_position_error_m: ErrorStats,
    pub final_heading_error_rad: MaxStat,
    /// Commands the world refused because they held NaN or infinity.
    pub commands_rejected: u64,
    pub agents: Vec<AgentOutcome>,
}

/// Maximum and mean over vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    pub max: f64,
    pub mean: f64,
}

/// Maximum over vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MaxStat {
    pub max: f64,
}

/// How one agent ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentOutcome {
    pub id: u32,
    /// `completed`, or what went wrong.
    pub outcome: String,
    pub final_position_error_m: f64,
    pub final_heading_error_rad: f64,
    /// Final state: position, velocity, attitude, angular velocity.
    pub final_state: FinalState,
}

/// A vehicle's last state, written exactly so runs can be compared bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalState {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub attitude: [f64; 4],
    pub angular_velocity: [f64; 3],
}
