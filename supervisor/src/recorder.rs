//! The MCAP recording of a run, `DIR/run.mcap`: every frame, command, telemetry sample,
//! safety measurement and event, as JSON with JSON Schemas, so that Foxglove and any MCAP
//! reader open it without swarm's code; and [`inspect()`], which reads one back.
//!
//! # Channels
//! | topic        | schema                     | written                                   |
//! |--------------|----------------------------|-------------------------------------------|
//! | `/frame`     | `swarm.Frame`              | every frame: tick, sim time, every state  |
//! | `/tf`        | `foxglove.FrameTransforms` | every frame: `world_enu`→`world`→`vehicle_<id>` |
//! | `/safety`    | `swarm.Safety`             | every frame: closest pair, new collisions |
//! | `/command`   | `swarm.Command`            | every command                             |
//! | `/telemetry` | `swarm.Telemetry`          | every telemetry sample                    |
//! | `/events`    | `swarm.Event`              | every event                               |
//! | `/log`       | `foxglove.Log`             | the same events, for Foxglove's Log panel |
//! | `/scene`     | `foxglove.SceneUpdate`     | once at the start (vehicles); obstacles   |
//! | `/truth`     | `swarm.Truth`              | every frame, with a `[truth]` table       |
//! | `/beacon`    | `swarm.Beacon`             | every leader beacon (leader–follower)     |
//!
//! The metadata record `swarm.run` holds the run id, clock, version, seed, fleet size,
//! start time, the frame conventions and the scenario as TOML and as JSON.
//!
//! # Frames
//! Every number in `/frame` is as simulated: earth frame NED (z down), body FRD,
//! quaternions scalar first. For Foxglove's z-up 3D view, `/tf` puts a root frame
//! [`ENU_FRAME`] (x east, y north, z up) above the NED [`WORLD_FRAME`], so the swarm is
//! upright in the display frame `world_enu`, which the 3D panel picks by default; each
//! vehicle's frame `vehicle_<id>` hangs from `world` with its simulated pose.
//!
//! # Time
//! `log_time` and `publish_time` are the simulated time in nanoseconds, and never decrease
//! through the file: the recorder keeps the last time it wrote and a message given an
//! earlier time is written at that last time (the time inside the message, e.g. the
//! `timestamp` of a `/log` entry, stays the one given). Readers that play messages in
//! log-time order then see them in the order they were recorded.
//!
//! # Ending
//! [`Recorder::finish`] writes the summary section (statistics, indexes) and flushes the
//! file. A recorder dropped without it — a panic, an early return — finishes the file
//! from `Drop`, ignoring errors, so a run that ends abnormally still leaves a complete,
//! indexed file. Only a process killed outright (SIGKILL, abort) leaves a file without a
//! summary; its chunks written so far remain readable by a streaming reader.
//!
//! Each record method encodes into one reused buffer; after the first frame nothing is
//! allocated per message by the recorder itself.

mod foxglove;
mod inspect;
mod messages;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::panic::Location;
use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{Beacon, Command, FrameHeader, Telemetry, VehicleState};

use crate::proximity::ClosestPair;

pub use foxglove::{ENU_FRAME, WORLD_FRAME};
pub use inspect::{FrameTicks, Inspection, SummaryCounts, TopicInspection, inspect};

/// The world truth of one vehicle at one instant, for `/truth`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct VehicleTruth {
    pub id: u32,
    /// d_v, m/s².
    pub velocity_disturbance: [f64; 3],
    /// d_ω, rad/s².
    pub angular_disturbance: [f64; 3],
    pub mass_kg: f64,
    pub inertia_kg_m2: [f64; 3],
}

/// Name of the metadata record that describes the run.
pub const RUN_METADATA: &str = "swarm.run";

/// A channel of the recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    Frame,
    Tf,
    Safety,
    Command,
    Telemetry,
    Events,
    Log,
    Scene,
    Truth,
    Beacon,
}

impl Topic {
    /// Every channel, in the order the file declares them.
    pub const ALL: [Topic; 10] = [
        Topic::Frame,
        Topic::Tf,
        Topic::Safety,
        Topic::Command,
        Topic::Telemetry,
        Topic::Events,
        Topic::Log,
        Topic::Scene,
        Topic::Truth,
        Topic::Beacon,
    ];

    /// The MCAP topic, e.g. `/frame`.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Frame => "/frame",
            Topic::Tf => "/tf",
            Topic::Safety => "/safety",
            Topic::Command => "/command",
            Topic::Telemetry => "/telemetry",
            Topic::Events => "/events",
            Topic::Log => "/log",
            Topic::Scene => "/scene",
            Topic::Truth => "/truth",
            Topic::Beacon => "/beacon",
        }
    }

    /// The name of its schema, e.g. `swarm.Frame`.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Frame => "swarm.Frame",
            Topic::Tf => "foxglove.FrameTransforms",
            Topic::Safety => "swarm.Safety",
            Topic::Command => "swarm.Command",
            Topic::Telemetry => "swarm.Telemetry",
            Topic::Events => "swarm.Event",
            Topic::Log => "foxglove.Log",
            Topic::Scene => "foxglove.SceneUpdate",
            Topic::Truth => "swarm.Truth",
            Topic::Beacon => "swarm.Beacon",
        }
    }

    /// Its JSON Schema.
    pub fn schema(self) -> serde_json::Value {
        match self {
            Topic::Frame => messages::frame_schema(),
            Topic::Tf => foxglove::frame_transforms_schema(),
            Topic::Safety => messages::safety_schema(),
            Topic::Command => messages::command_schema(),
            Topic::Telemetry => messages::telemetry_schema(),
            Topic::Events => messages::event_schema(),
            Topic::Log => foxglove::log_schema(),
            Topic::Scene => foxglove::scene_update_schema(),
            Topic::Truth => messages::truth_schema(),
            Topic::Beacon => messages::beacon_schema(),
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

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

/// Severity of an event; on `/log` as Foxglove's INFO (2), WARNING (3) and ERROR (4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Info,
    Warning,
    Error,
}

impl Level {
    fn foxglove(self) -> u8 {
        match self {
            Level::Info => 2,
            Level::Warning => 3,
            Level::Error => 4,
        }
    }
}

/// The structured form of an event, for scripts: `kind` on `/events`, tagged by `type`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum EventKind {
    /// Two vehicles came inside the safety radius.
    Collision { pair: [u32; 2], distance_m: f64 },
    /// An agent's command did not arrive before the deadline.
    DeadlineMiss { agent: u32, tick: u64 },
    /// An agent process ended, with its exit code or the signal that killed it.
    AgentExit {
        agent: u32,
        code: Option<i32>,
        signal: Option<i32>,
    },
    /// The world refused a command holding NaN or infinity.
    CommandRejected { agent: u32, tick: u64 },
}

/// A vertical cylinder obstacle as drawn on `/scene`: standing on the ground (z = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalCylinder {
    /// North and east of its axis, m.
    pub centre_m: [f64; 2],
    pub radius_m: f64,
    pub height_m: f64,
}

/// Messages written per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordCounts {
    counts: [u64; Topic::ALL.len()],
}

impl RecordCounts {
    /// Messages written on `topic`.
    pub fn get(&self, topic: Topic) -> u64 {
        self.counts[topic.index()]
    }

    /// Messages written on all channels.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Every channel with its count, in [`Topic::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Topic, u64)> + '_ {
        Topic::ALL.iter().map(|&t| (t, self.get(t)))
    }
}

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created.
    #[error("cannot create recording {file}")]
    Create {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed, mostly because the disk refused bytes.
    #[error("cannot write recording {file}")]
    Write {
        file: String,
        #[source]
        source: mcap::McapError,
    },
    /// The file's last bytes could not be flushed to the disk.
    #[error("cannot flush recording {file}")]
    Flush {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// A message could not be encoded as JSON.
    #[error("cannot encode a {topic} message for recording {file}")]
    Encode {
        file: String,
        topic: &'static str,
        #[source]
        source: serde_json::Error,
    },
    /// The scenario could not be written as TOML into the metadata.
    #[error("cannot write the scenario as TOML into recording {file}")]
    Scenario {
        file: String,
        #[source]
        source: toml::ser::Error,
    },
    /// The file could not be opened or read.
    #[error("cannot read recording {file}")]
    Open {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The file is not a complete, valid MCAP file.
    #[error("recording {file} is damaged")]
    Read {
        file: String,
        #[source]
        source: mcap::McapError,
    },
}

type McapWriter = mcap::Writer<BufWriter<File>>;

/// Writes one run's `run.mcap`. See the module doc for channels, time and ending.
pub struct Recorder {
    /// `None` once finished.
    writer: Option<McapWriter>,
    file: String,
    channels: [u16; Topic::ALL.len()],
    counts: RecordCounts,
    /// Last log time written; no message goes before it.
    last_time_ns: u64,
    buf: Vec<u8>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("file", &self.file)
            .field("counts", &self.counts)
            .field("last_time_ns", &self.last_time_ns)
            .finish_non_exhaustive()
    }
}

impl Recorder {
    /// Creates (or truncates) `path` and writes the schemas, channels, the `swarm.run`
    /// metadata and the vehicles' `/scene` entities (at time 0).
    pub fn create(
        path: &Path,
        scenario: &Scenario,
        metadata: &RunMetadata,
    ) -> Result<Recorder, RecordError> {
        let file = path.display().to_string();
        let out = File::create(path).map_err(|source| RecordError::Create {
            file: file.clone(),
            source,
        })?;
        let write_err = |file: &str| {
            let file = file.to_owned();
            move |source| RecordError::Write { file, source }
        };
        // Compress on the calling thread: the machines have two cores and the world and
        // agents need them more than the recorder needs a zstd thread pool.
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0);
        let mut writer = options
            .create(BufWriter::with_capacity(1 << 16, out))
            .map_err(write_err(&file))?;

        let mut channels = [0; Topic::ALL.len()];
        for topic in Topic::ALL {
            let schema = serde_json::to_vec(&topic.schema()).expect("a JSON value encodes");
            let schema_id = writer
                .add_schema(topic.schema_name(), "jsonschema", &schema)
                .map_err(write_err(&file))?;
            channels[topic.index()] = writer
                .add_channel(schema_id, topic.name(), "json", &BTreeMap::new())
                .map_err(write_err(&file))?;
        }

        let record = run_metadata(scenario, metadata).map_err(|source| RecordError::Scenario {
            file: file.clone(),
            source,
        })?;
        writer.write_metadata(&record).map_err(write_err(&file))?;

        let mut recorder = Recorder {
            writer: Some(writer),
            file,
            channels,
            counts: RecordCounts::default(),
            last_time_ns: 0,
            buf: Vec::with_capacity(4096),
        };
        let ids = 0..u32::try_from(metadata.vehicles).unwrap_or(u32::MAX);
        let scene = foxglove::vehicles_scene(foxglove::Time::from_ns(0), ids);
        recorder.write(Topic::Scene, 0, &scene)?;
        Ok(recorder)
    }

    /// Records a frame: `/frame` with every state and `/tf` with every vehicle's pose.
    pub fn frame(
        &mut self,
        header: &FrameHeader,
        states: &[VehicleState],
    ) -> Result<(), RecordError> {
        let message = messages::FrameMessage {
            tick: header.tick,
            sim_time_ns: header.sim_time_ns,
            vehicles: states,
        };
        self.write(Topic::Frame, header.sim_time_ns, &message)?;
        let tf = foxglove::FrameTransforms {
            timestamp: foxglove::Time::from_ns(header.sim_time_ns),
            states,
        };
        self.write(Topic::Tf, header.sim_time_ns, &tf)
    }

    /// Records an agent's command on `/command`.
    pub fn command(&mut self, sim_time_ns: u64, c: &Command) -> Result<(), RecordError> {
        self.write(
            Topic::Command,
            sim_time_ns,
            &messages::CommandMessage::from(c),
        )
    }

    /// Records a group leader's beacon on `/beacon`.
    pub fn beacon(&mut self, b: &Beacon) -> Result<(), RecordError> {
        self.write(
            Topic::Beacon,
            b.sim_time_ns,
            &messages::BeaconMessage::from(b),
        )
    }

    /// Records an agent's telemetry on `/telemetry`.
    pub fn telemetry(&mut self, sim_time_ns: u64, t: &Telemetry) -> Result<(), RecordError> {
        self.write(
            Topic::Telemetry,
            sim_time_ns,
            &messages::TelemetryMessage::from(t),
        )
    }

    /// Records the safety measurement of a frame on `/safety`: its closest pair (`None`
    /// with fewer than two vehicles) and how many pairs newly came inside the safety radius.
    pub fn safety(
        &mut self,
        header: &FrameHeader,
        closest: Option<ClosestPair>,
        new_collisions: u64,
    ) -> Result<(), RecordError> {
        let message = messages::SafetyMessage {
            tick: header.tick,
            min_distance_m: closest.map(|c| c.distance),
            pair: closest.map(|c| c.pair),
            new_collisions,
        };
        self.write(Topic::Safety, header.sim_time_ns, &message)
    }

    /// Records an event on `/events` and `/log`. `source` says who reports it
    /// (`supervisor`, `world`, `agent-3`); the `/log` entry's file and line are the caller's.
    #[track_caller]
    pub fn event(
        &mut self,
        sim_time_ns: u64,
        level: Level,
        source: &str,
        message: &str,
    ) -> Result<(), RecordError> {
        self.write_event(
            sim_time_ns,
            level,
            source,
            message,
            None,
            Location::caller(),
        )
    }

    /// Like [`Recorder::event`], with the event's structured form.
    #[track_caller]
    pub fn event_with_kind(
        &mut self,
        sim_time_ns: u64,
        level: Level,
        source: &str,
        message: &str,
        kind: &EventKind,
    ) -> Result<(), RecordError> {
        let caller = Location::caller();
        self.write_event(sim_time_ns, level, source, message, Some(kind), caller)
    }

    /// Adds obstacles to `/scene`, drawn in frame `world` and kept for the whole run.
    pub fn obstacles<'a>(
        &mut self,
        sim_time_ns: u64,
        obstacles: impl IntoIterator<Item = &'a VerticalCylinder>,
    ) -> Result<(), RecordError> {
        let timestamp = foxglove::Time::from_ns(sim_time_ns);
        let scene = foxglove::obstacles_scene(timestamp, obstacles.into_iter());
        self.write(Topic::Scene, sim_time_ns, &scene)
    }

    /// Ends the current chunk and flushes it to the file, so that everything recorded so
    /// far survives even a process that is killed outright.
    /// Records on `/truth` what the world's truth model says at a frame: the disturbances,
    /// masses and inertias the agents must estimate (scenarios with `[truth]` only).
    pub fn truth(
        &mut self,
        header: &FrameHeader,
        vehicles: &[VehicleTruth],
    ) -> Result<(), RecordError> {
        let message = messages::TruthMessage {
            tick: header.tick,
            vehicles,
        };
        self.write(Topic::Truth, header.sim_time_ns, &message)
    }

    pub fn flush(&mut self) -> Result<(), RecordError> {
        let writer = self.writer.as_mut().expect("not finished");
        writer.flush().map_err(|source| RecordError::Write {
            file: self.file.clone(),
            source,
        })
    }

    /// Messages written so far, per channel.
    pub fn counts(&self) -> RecordCounts {
        self.counts
    }

    /// Writes the summary section and footer, flushes the file and returns the messages
    /// written per channel.
    pub fn finish(mut self) -> Result<RecordCounts, RecordError> {
        let mut writer = self.writer.take().expect("not finished");
        writer.finish().map_err(|source| RecordError::Write {
            file: self.file.clone(),
            source,
        })?;
        writer
            .into_inner()
            .flush()
            .map_err(|source| RecordError::Flush {
                file: self.file.clone(),
                source,
            })?;
        Ok(self.counts)
    }

    fn write_event(
        &mut self,
        sim_time_ns: u64,
        level: Level,
        source: &str,
        message: &str,
        kind: Option<&EventKind>,
        caller: &Location<'_>,
    ) -> Result<(), RecordError> {
        let event = messages::EventMessage {
            level,
            source,
            message,
            kind,
        };
        self.write(Topic::Events, sim_time_ns, &event)?;
        let log = foxglove::Log {
            timestamp: foxglove::Time::from_ns(sim_time_ns),
            level: level.foxglove(),
            message,
            name: source,
            file: caller.file(),
            line: caller.line(),
        };
        self.write(Topic::Log, sim_time_ns, &log)
    }

    /// Encodes `message` into the reused buffer and writes it on `topic` at `time_ns`,
    /// clamped to the last time written.
    fn write(
        &mut self,
        topic: Topic,
        time_ns: u64,
        message: &impl Serialize,
    ) -> Result<(), RecordError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message).map_err(|source| RecordError::Encode {
            file: self.file.clone(),
            topic: topic.name(),
            source,
        })?;
        self.last_time_ns = self.last_time_ns.max(time_ns);
        let count = &mut self.counts.counts[topic.index()];
        let header = MessageHeader {
            channel_id: self.channels[topic.index()],
            // MCAP sequence numbers are 32 bits and may wrap.
            sequence: *count as u32,
            log_time: self.last_time_ns,
            publish_time: self.last_time_ns,
        };
        let writer = self.writer.as_mut().expect("not finished");
        writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|source| RecordError::Write {
                file: self.file.clone(),
                source,
            })?;
        *count += 1;
        Ok(())
    }
}

impl Drop for Recorder {
    /// Finishes a recorder that was not finished (a panic, an early return), ignoring
    /// errors: the file then still has its summary and footer. The `BufWriter` flushes as
    /// the writer drops.
    fn drop(&mut self) {
        if let Some(mut writer) = self.writer.take() {
            let _ = writer.finish();
        }
    }
}

/// The `swarm.run` metadata record.
fn run_metadata(scenario: &Scenario, run: &RunMetadata) -> Result<Metadata, toml::ser::Error> {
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
        ("start_time", rfc3339(since_epoch)),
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
    ];
    Ok(Metadata {
        name: RUN_METADATA.to_owned(),
        metadata: entries.map(|(k, v)| (k.to_owned(), v)).into(),
    })
}

/// `since_epoch` as an RFC 3339 UTC time with milliseconds, e.g.
/// `2023-11-14T22:13:20.000Z`.
fn rfc3339(since_epoch: std::time::Duration) -> String {
    let secs = since_epoch.as_secs();
    let (days, day_secs) = (secs / 86_400, secs % 86_400);
    let (year, month, day) = civil_date(days);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{:03}Z",
        day_secs / 3600,
        day_secs / 60 % 60,
        day_secs % 60,
        since_epoch.subsec_millis()
    )
}

/// The proleptic Gregorian date `days` after 1970-01-01. Counts in 400-year eras of
/// 146 097 days, starting each year on 1 March so that the leap day ends it.
fn civil_date(days: u64) -> (u64, u64, u64) {
    // Days since 0000-03-01.
    let z = days + 719_468;
    let era = z / 146_097;
    let day_of_era = z % 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    // Month counted from March = 0.
    let m = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * m + 2) / 5 + 1;
    let month = if m < 10 { m + 3 } else { m - 9 };
    let year = era * 400 + year_of_era + u64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests;
