//! Turns what a run observed into its `summary.json`: final tracking errors against each
//! vehicle's reference, the safety record, the crashes and each agent's outcome. Shared
//! by the in-process and the multi-process runtimes, so both report the same way.

use swarm_measure::tracking::tracking_error;
use swarm_schemas::Scenario;
use swarm_schemas::channel::Channel;
use swarm_schemas::summary::{
    self, AgentOutcome, ChannelStats, CommStats, ErrorStats, FinalState, MaxStat, NetworkStats,
    Outcome, Percentiles, Summary, SwarmMetrics, VehicleChannel,
};
use swarm_schemas::wire::{
    AgentLinkStats, Crash, CrashCause, FrameHeader, LatencyStats, LinkStats, VehicleState,
    WorldEvent, WorldStats,
};

use swarm_measure::safety::SafetyMonitor;

/// Everything a summary is made of.
pub struct RunRecord<'a> {
    pub scenario: &'a Scenario,
    /// `in-process`, `lockstep` or `realtime`.
    pub clock: &'a str,
    /// The last frame received and its header.
    pub last_header: FrameHeader,
    pub last_frame: &'a [VehicleState],
    pub safety: &'a SafetyMonitor,
    /// The swarm metrics; `None` before the first frame.
    pub metrics: Option<SwarmMetrics>,
    pub frames_recorded: u64,
    pub frames_lost: u64,
    pub commands_rejected: u64,
    pub comm: Option<CommStats>,
    /// The world's counts; the network's part is reported for scenarios with `[comm]`.
    pub world_stats: Option<WorldStats>,
    /// The newest per-vehicle link counts (runs with `[comm]`).
    pub links: &'a [AgentLinkStats],
    /// Every vehicle's first crash, as the world reported them.
    pub crashes: &'a [Crash],
    /// Every vehicle's first non-finite number (`NOT_FINITE` events of the world).
    pub non_finite: &'a [WorldEvent],
    /// Per vehicle: `completed` or what happened to its agent.
    pub outcomes: Vec<Outcome>,
    pub wall_time_s: f64,
}

/// The summary of a run.
pub fn summarise(record: RunRecord<'_>) -> Summary {
    let scenario = record.scenario;
    let time_s = record.last_header.sim_time_ns as f64 * 1e-9;
    // A run that ended before its first frame (interrupted or failed in start-up) still
    // accounts for every vehicle: each is where it started.
    let starts: Vec<VehicleState>;
    let last_frame = if record.last_frame.is_empty() {
        starts = swarm_world::World::new(scenario).frame().collect();
        &starts
    } else {
        record.last_frame
    };
    let errors: Vec<(f64, f64)> = last_frame
        .iter()
        .map(|s| tracking_error(scenario, time_s, last_frame, s))
        .collect();
    let closest = record.safety.closest();
    let states = scenario.comm.as_ref().is_some_and(|c| c.models_states());
    let agents = last_frame
        .iter()
        .zip(&errors)
        .zip(record.outcomes)
        .map(|((s, &(position, heading)), outcome)| AgentOutcome {
            id: s.id,
            outcome: outcome_of(s, outcome, record.crashes, record.non_finite),
            final_position_error_m: position,
            final_heading_error_rad: heading,
            restarts: Vec::new(),
            final_state: FinalState {
                position: s.position,
                velocity: s.velocity,
                attitude: s.attitude,
                angular_velocity: s.angular_velocity,
            },
        })
        .collect();
    let positions = errors.iter().map(|e| e.0);
    Summary {
        scenario: scenario.name.clone(),
        controller: controller_name(scenario),
        vehicles: scenario.fleet.count,
        seed: scenario.seed,
        clock: record.clock.to_owned(),
        sim_time_s: time_s,
        wall_time_s: record.wall_time_s,
        ticks: record.last_header.tick,
        min_inter_agent_distance_m: closest.map(|c| c.distance),
        min_distance_time_s: closest.map(|c| c.time_s),
        min_distance_pair: closest.map(|c| c.pair),
        min_obstacle_distance_m: record.safety.min_obstacle_distance(),
        leader_range: record.safety.leader_range(),
        safety_radius_m: scenario.avoidance.safety_radius_m,
        collisions: record.safety.collisions(),
        crashes: record.crashes.iter().map(crash).collect(),
        final_position_error_m: ErrorStats {
            max: positions.clone().fold(0.0, max_or_nan),
            mean: positions.sum::<f64>() / errors.len().max(1) as f64,
        },
        final_heading_error_rad: MaxStat {
            max: errors.iter().map(|e| e.1).fold(0.0, max_or_nan),
        },
        frames_recorded: record.frames_recorded,
        frames_lost: record.frames_lost,
        commands_rejected: record.commands_rejected,
        uplinks_refused: 0,
        comm: record.comm,
        failure: None,
        network: record
            .world_stats
            .filter(|_| scenario.comm.is_some())
            .map(|w| NetworkStats {
                command: channel(&w.command_link),
                beacon: channel(&w.beacon_link),
                own_state: states.then(|| channel(&w.own_state_link)),
                neighbour_state: states.then(|| channel(&w.neighbour_state_link)),
                failsafes: w.failsafes,
                vehicles: record
                    .links
                    .iter()
                    .filter(|l| l.counts.sent > 0)
                    .map(vehicle_channel)
                    .collect(),
            }),
        metrics: record.metrics,
        agents,
    }
}

/// How vehicle `s` ended: a crash first, then what its agent's `outcome` says unless it
/// completed. A number that turned NaN or infinite, in a command or the state, is a
/// failure whatever the agent did.
fn outcome_of(
    s: &VehicleState,
    outcome: Outcome,
    crashes: &[Crash],
    non_finite: &[WorldEvent],
) -> Outcome {
    let outcome = match non_finite.iter().find(|e| e.agent == s.id) {
        Some(e) => Outcome::Failed(diverged(e)),
        None if !is_finite(s) => Outcome::Failed("diverged: its state is not finite".to_owned()),
        None => outcome,
    };
    match (crashes.iter().find(|c| c.id == s.id), outcome) {
        (None, outcome) => outcome,
        (Some(c), Outcome::Completed) => Outcome::Failed(crash_outcome(c)),
        (Some(c), Outcome::Failed(why)) => Outcome::Failed(format!("{}; {why}", crash_outcome(c))),
    }
}

/// A crash as an agent's outcome, e.g. `crashed at 1.234 s: hit the ground at 4.10 m/s`.
pub fn crash_outcome(c: &Crash) -> String {
    let at = c.sim_time_ns as f64 * 1e-9;
    let [x, y, z] = c.position;
    let what = match c.cause {
        CrashCause::GROUND_IMPACT => format!("hit the ground at {:.2} m/s", c.speed_m_s),
        CrashCause::TIPPED => format!("tipped past 90° at {:.2} m/s", c.speed_m_s),
        CrashCause::OUT_OF_BOUNDS => {
            format!("left the world's bounds at [{x:.1}, {y:.1}, {z:.1}] m")
        }
        CrashCause(other) => format!("cause {other}, unknown to this version"),
    };
    format!("crashed at {at:.3} s: {what}")
}

/// A `NOT_FINITE` event as an outcome, e.g. `diverged: command thrust not finite at tick
/// 57 (t = 0.114 s), refused by the world`.
pub fn diverged(e: &WorldEvent) -> String {
    let field = e.not_finite_field();
    let refused = if field.starts_with("command") {
        ", refused by the world"
    } else {
        ""
    };
    format!(
        "diverged: {field} not finite at tick {} (t = {:.3} s){refused}",
        e.tick,
        e.sim_time_ns as f64 * 1e-9
    )
}

fn crash(c: &Crash) -> summary::Crash {
    summary::Crash {
        vehicle: c.id,
        cause: c.cause.name().to_owned(),
        time_s: c.sim_time_ns as f64 * 1e-9,
        tick: c.tick,
        speed_m_s: c.speed_m_s,
        position_m: c.position,
    }
}

/// The larger of `a` and `b`, or NaN if either is: a diverged vehicle must not vanish
/// from the worst error (`f64::max` ignores NaN).
fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

fn is_finite(s: &VehicleState) -> bool {
    let [p, v, w] = [s.position, s.velocity, s.angular_velocity];
    p.iter()
        .chain(&v)
        .chain(&w)
        .chain(&s.attitude)
        .all(|x| x.is_finite())
}

/// A latency distribution in the summary's form.
pub fn percentiles(l: &LatencyStats) -> Percentiles {
    Percentiles {
        count: l.count,
        p50: l.p50_ns,
        p99: l.p99_ns,
        max: l.max_ns,
    }
}

/// What flew the vehicles: the scenario's law, `external` where `[external]` names every
/// vehicle, or both, e.g. `c4 and external (9 of 12)`.
fn controller_name(scenario: &Scenario) -> String {
    let law = scenario.controller.name();
    let count = scenario.fleet.count;
    match &scenario.external {
        None => law.to_owned(),
        Some(e) if e.vehicles.is_empty() || e.vehicles.len() == count => "external".to_owned(),
        Some(e) => format!("{law} and external ({} of {count})", e.vehicles.len()),
    }
}

fn vehicle_channel(l: &AgentLinkStats) -> VehicleChannel {
    VehicleChannel {
        vehicle: l.vehicle,
        channel: Channel::from_number(l.channel)
            .map_or_else(|| format!("channel {}", l.channel), |c| c.name().to_owned()),
        counts: l.counts,
        age_mean_ns: l.age_mean_ns,
        age_max_ns: l.age_max_ns,
    }
}

fn channel(l: &LinkStats) -> ChannelStats {
    ChannelStats {
        counts: l.counts,
        age_ns: percentiles(&l.age),
    }
}

#[cfg(test)]
mod tests;
