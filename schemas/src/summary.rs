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
    /// Closest approach of any two vehicles over the run (`None` for a single vehicle),
    /// when it happened and between whom.
    pub min_inter_agent_distance_m: Option<f64>,
    pub min_distance_time_s: Option<f64>,
    pub min_distance_pair: Option<[u32; 2]>,
    /// `None` for a scenario without obstacles.
    pub min_obstacle_distance_m: Option<f64>,
    /// How far the followers strayed from their leaders; `None` without groups.
    pub leader_range: Option<LeaderRange>,
    pub safety_radius_m: f64,
    /// Times a pair of vehicles came closer than the safety radius.
    pub collisions: u64,
    /// Every vehicle's first crash (the world's `[crash]` rule), in the order they
    /// happened; absent when none crashed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub crashes: Vec<Crash>,
    pub final_position_error_m: ErrorStats,
    pub final_heading_error_rad: MaxStat,
    /// Frames the supervisor received, the final one included.
    pub frames_recorded: u64,
    /// Frames missing from the tick sequence the supervisor received (0: it saw them all).
    pub frames_lost: u64,
    /// Commands the world refused (NaN or infinity, wrong kind, unknown vehicle).
    pub commands_rejected: u64,
    /// Runs over Zenoh: messages the gateway refused because they claimed a vehicle whose
    /// key they did not carry (a stranger, or another vehicle's agent); absent when 0.
    #[serde(default, skip_serializing_if = "is_zero_count")]
    pub uplinks_refused: u64,
    /// Timing of the links between world and agents; `None` in-process, where there are
    /// none.
    pub comm: Option<CommStats>,
    /// Why the run ended before its end (the world died or fell silent, or the
    /// supervisor could not go on); absent for a run that reached its final frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// What the modelled links did (scenarios with `[comm]`); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<NetworkStats>,
    /// The fleet's order, sensing graph and safety margin over the run; absent for a run
    /// that ended before its first frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics: Option<SwarmMetrics>,
    pub agents: Vec<AgentOutcome>,
}

/// The swarm metrics of a run: what swarm papers report beside the tracking errors.
/// Sampled at `rate_hz` of simulated time (the `/metrics` topic), except the safety
/// margin, which is taken from every frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SwarmMetrics {
    pub rate_hz: f64,
    pub samples: u64,
    pub order: OrderStats,
    pub sensing_graph: GraphStats,
    /// Mean over the samples of the fleet's mean nearest-neighbour distance, m; `None`
    /// for a single vehicle.
    pub nearest_neighbour_mean_m: Option<f64>,
    /// The closest pair's distance less the safety radius, over every frame; `None` for a
    /// single vehicle.
    pub safety_margin_m: Option<MarginStats>,
}

/// Velocity alignment, ‖Σ vᵢ‖ / Σ ‖vᵢ‖: 1 when every vehicle flies the same way, near 0
/// when their velocities cancel. Taken only while the fleet moves (mean speed at least
/// 0.05 m/s), since a hovering fleet's velocities are noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrderStats {
    /// Mean over the samples in which the fleet moved; `None` if it never did.
    pub mean: Option<f64>,
    /// The last such sample's.
    pub last: Option<f64>,
    /// Share of the samples in which the fleet moved.
    pub moving_fraction: f64,
}

/// The sensing graph: an edge between two vehicles within the sensing radius of each
/// other.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraphStats {
    /// Connected components: the most at any sample, and at the last.
    pub components_max: u32,
    pub components_final: u32,
    /// Share of the samples in which the graph was connected (one component).
    pub connected_fraction: f64,
    /// λ₂ of the graph Laplacian (0 when disconnected, larger the better knit): the least
    /// over the samples and the last. `None` for a single vehicle or a fleet larger than
    /// the eigenvalue computation is done for (100 vehicles).
    pub algebraic_connectivity_min: Option<f64>,
    pub algebraic_connectivity_final: Option<f64>,
}

/// A distribution's least value, 5th percentile and median, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MarginStats {
    pub min: f64,
    pub p5: f64,
    pub p50: f64,
}

/// How and where a vehicle crashed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Crash {
    pub vehicle: u32,
    /// `ground_impact` (faster than the landing speed), `tipped` (past 90°) or
    /// `out_of_bounds`.
    pub cause: String,
    /// End of the physics step that found it, and the first frame that shows it.
    pub time_s: f64,
    pub tick: u64,
    /// For a ground impact, the downward speed at contact; otherwise the vehicle's speed.
    pub speed_m_s: f64,
    /// Where it was then (NED); for a ground impact, where it hit.
    pub position_m: [f64; 3],
}

/// The network layer's channels over a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetworkStats {
    pub command: ChannelStats,
    pub beacon: ChannelStats,
    /// The state channels, when the scenario models them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own_state: Option<ChannelStats>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_state: Option<ChannelStats>,
    /// Times the `[comm.failsafe]` acted on a vehicle.
    pub failsafes: u64,
    /// Per vehicle and channel that carried anything for it: its commands, the beacons
    /// and states addressed to it.
    #[serde(default)]
    pub vehicles: Vec<VehicleChannel>,
}

pub use crate::wire::LinkCounts;

/// What one channel's links did for one vehicle over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleChannel {
    pub vehicle: u32,
    /// `command`, `beacon`, `own_state` or `neighbour_state`.
    pub channel: String,
    #[serde(flatten)]
    pub counts: LinkCounts,
    /// Mean and largest age when the messages took effect, ns.
    pub age_mean_ns: u64,
    pub age_max_ns: u64,
}

/// One channel: what was handed to it and what became of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelStats {
    #[serde(flatten)]
    pub counts: LinkCounts,
    /// Age when it took effect (simulated time since it was sent), ns. A command takes
    /// effect at the first control tick at or after its arrival.
    pub age_ns: Percentiles,
}

/// The followers' distances from their leaders over a run (true positions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LeaderRange {
    /// Widest follower–leader distance, and the follower.
    pub widest_m: f64,
    pub widest_follower: u32,
    /// The most time one follower spent, in all, farther from its leader than the
    /// sensing radius, and that follower (`None` if none ever was).
    pub out_of_range_s: f64,
    pub out_of_range_follower: Option<u32>,
}

/// How the commands travelled from the agents to the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommStats {
    /// Wall time the world took from frame 0 to the final frame: the run without the
    /// processes' start-up and shutdown.
    pub stepping_wall_time_s: f64,
    pub commands_applied: u64,
    /// Commands that arrived after the world had moved past the frame they answer.
    pub commands_late: u64,
    /// Agent-periods without a new command.
    pub commands_missing: u64,
    /// Ticks on which the world stopped waiting for an agent (lockstep).
    pub deadline_misses: u64,
    /// A lockstep run with deadline misses: the world went on without the agents it
    /// stopped waiting for (their vehicles' motors cut), so the run depends on the
    /// machine's timing and does not repeat bit for bit.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub lockstep_broken: bool,
    /// Lockstep: wall time from publishing a frame to holding every command of its tick.
    /// Realtime: age of each applied command (simulated time since its frame).
    pub latency_kind: String,
    pub latency_ns: Percentiles,
    /// Realtime: how well the world kept its own clock (absent in lockstep).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realtime: Option<RealtimeTiming>,
}

/// How well the realtime world kept its clock: a command can only be as timely as the
/// frame it answers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RealtimeTiming {
    /// Per frame: wall time from its due time to its publication.
    pub frame_lateness_ns: Percentiles,
    /// Frames the world published after the next one was due: it fell a period behind.
    pub overruns: u64,
    /// Of `commands_missing`, those of a frame published more than half a period late,
    /// which left the agent less than half its period: the world's delay, not the
    /// agent's.
    pub commands_missing_late_frame: u64,
}

/// A latency distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    pub count: u64,
    pub p50: u64,
    pub p99: u64,
    pub max: u64,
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
    pub outcome: Outcome,
    pub final_position_error_m: f64,
    pub final_heading_error_rad: f64,
    /// Final state: position, velocity, attitude, angular velocity.
    pub final_state: FinalState,
    /// Each time its agent died and `--restart-agents` started it again, in order; absent
    /// when it never did. `outcome` is then the last process's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub restarts: Vec<Restart>,
}

/// How one vehicle's agent ended. In `summary.json` it is the words it always was:
/// `completed`, or what went wrong (`interrupted`, `killed by SIGKILL`, `crashed at
/// 1.234 s: hit the ground at 4.10 m/s`, `diverged: …`, `lost: …`, several joined by `; `).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// It flew to the final frame, and its vehicle neither crashed nor diverged.
    Completed,
    /// Anything else, in words.
    Failed(String),
}

impl Outcome {
    /// The word of [`Outcome::Completed`].
    pub const COMPLETED: &'static str = "completed";

    /// Whether the agent completed the run.
    pub fn is_completed(&self) -> bool {
        matches!(self, Outcome::Completed)
    }

    /// The outcome in words, as `summary.json` holds it.
    pub fn as_str(&self) -> &str {
        match self {
            Outcome::Completed => Outcome::COMPLETED,
            Outcome::Failed(why) => why,
        }
    }

    /// The outcome `words` say: `completed` is [`Outcome::Completed`], anything else a
    /// failure.
    pub fn from_words(words: &str) -> Outcome {
        match words {
            Outcome::COMPLETED => Outcome::Completed,
            other => Outcome::Failed(other.to_owned()),
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Outcome {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Outcome {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        String::deserialize(deserializer).map(|words| Outcome::from_words(&words))
    }
}

/// An agent process that died and was started again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Restart {
    /// How the dead process ended, e.g. `killed by SIGKILL`.
    pub exit: String,
    /// Simulated time of the newest frame when the supervisor saw it end, s.
    pub at_s: f64,
    /// Simulated time its vehicle went without a command: from the last one the world
    /// applied from the dead process to the first from the new one, s. `None`: the new
    /// process never commanded it.
    pub downtime_s: Option<f64>,
}

/// A vehicle's last state, written exactly so runs can be compared bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalState {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub attitude: [f64; 4],
    pub angular_velocity: [f64; 3],
}

/// Whether a count is 0 (a field then left out of the JSON).
fn is_zero_count(n: &u64) -> bool {
    *n == 0
}
