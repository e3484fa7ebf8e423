//! The `swarm.run` metadata record of a recording: who made the run, when, with which
//! clock and seed, the frame conventions, which ticks the sampled topics keep, and the
//! scenario as TOML and as JSON.

use std::time::{SystemTime, UNIX_EPOCH};

use mcap::records::Metadata;
use swarm_schemas::Scenario;

/// Name of the metadata record that describes the run.
pub const RUN_METADATA: &str = "swarm.run";

/// What the `swarm.run` metadata record says about the run, besides the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMetadata {
    /// The run id that every service name of the run carries.
    pub run_id: String,
    /// `in-process`, `lockstep` or `realtime`.
    pub clock: String,
    /// Version of swarm that made the recording.
    pub swarm_version: String,
    pub seed: u64,
    pub vehicles: usize,
    /// Wall-clock start of the run.
    pub start_time: SystemTime,
}

impl RunMetadata {
    /// A run of `scenario` starting now, recorded by this version of swarm.
    pub fn new(run_id: impl Into<String>, clock: impl Into<String>, scenario: &Scenario) -> Self {
        RunMetadata {
            run_id: run_id.into(),
            clock: clock.into(),
            swarm_version: env!("CARGO_PKG_VERSION").to_owned(),
            seed: scenario.seed,
            vehicles: scenario.fleet.count,
            start_time: SystemTime::now(),
        }
    }
}

/// Which ticks the sampled topics of a recording keep (the recorder's options).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Sampling {
    /// `/telemetry`, `/command`, `/command_sent`: the ticks that are multiples of it.
    pub sample_every: u64,
    /// `/safety`: the ticks that are multiples of it, besides collisions and the end.
    pub safety_every: u64,
    pub tf_rate_hz: f64,
}

/// The `swarm.run` metadata record. `start_time` is RFC 3339 in UTC with milliseconds, e.g.
/// `2023-11-14T22:13:20.250Z`; a start before 1970 is written as 1970.
pub(super) fn run_metadata(
    scenario: &Scenario,
    run: &RunMetadata,
    sampling: Sampling,
) -> Result<Metadata, toml::ser::Error> {
    let since_epoch = run
        .start_time
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    let entries = [
        ("run_id", run.run_id.clone()),
        ("clock", run.clock.clone()),
        ("swarm_version", run.swarm_version.clone()),
        ("seed", run.seed.to_string()),
        ("vehicles", run.vehicles.to_string()),
        (
            "start_time",
            humantime::format_rfc3339_millis(UNIX_EPOCH + since_epoch).to_string(),
        ),
        ("start_time_unix_ns", since_epoch.as_nanos().to_string()),
        ("scenario_name", scenario.name.clone()),
        ("controller", scenario.controller.name().to_owned()),
        ("scenario_toml", toml::to_string(scenario)?),
        (
            "scenario_json",
            serde_json::to_string(scenario).expect("a scenario encodes as JSON"),
        ),
        (
            "frames",
            "world: earth frame NED (x north, y east, z down), the frame of every number in \
             /frame; world_enu: the same origin with x east, y north, z up, the root of /tf, \
             for z-up 3D views; vehicle_<id>: body frame FRD"
                .to_owned(),
        ),
        (
            "quaternions",
            "/frame attitude: body-to-earth [w, x, y, z], scalar first; foxglove messages: \
             {x, y, z, w}"
                .to_owned(),
        ),
        (
            "time",
            "log_time = publish_time = simulated time in ns, never decreasing: a message \
             given an earlier time than the last one written is written at the last time"
                .to_owned(),
        ),
        ("sample_every_ticks", sampling.sample_every.to_string()),
        ("safety_every_ticks", sampling.safety_every.to_string()),
        ("tf_rate_hz", sampling.tf_rate_hz.to_string()),
        (
            "sampling",
            "/frame has every frame; /telemetry, /command and /command_sent keep the \
             messages answering a tick that is a multiple of sample_every_ticks (1: every \
             tick); /safety the frames whose tick is a multiple of safety_every_ticks, those \
             with a new collision and the final one; /tf tf_rate_hz messages per simulated \
             second and the final frame"
                .to_owned(),
        ),
    ];
    Ok(Metadata {
        name: RUN_METADATA.to_owned(),
        metadata: entries.map(|(k, v)| (k.to_owned(), v)).into(),
    })
}

#[cfg(test)]
mod tests;
