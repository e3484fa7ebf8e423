//! The [`Recorder`], which writes one run's `run.mcap`, and the [`RecordCounts`] of what it
//! wrote. See the [`recorder`](super) doc for channels, time and ending.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::panic::Location;
use std::path::Path;
use std::time::{Duration, Instant};

use mcap::records::MessageHeader;
use serde::Serialize;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{Beacon, Command, FrameHeader, Telemetry, VehicleState};

use super::metadata::run_metadata;
use super::{
    EventKind, Level, RecordError, RunMetadata, Topic, VehicleTruth, VerticalCylinder, foxglove,
    messages,
};
use crate::proximity::ClosestPair;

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

type McapWriter = mcap::Writer<BufWriter<File>>;

/// Longest wall time between two flushes of [`Recorder::flush_if_due`]: what a process
/// killed outright loses at most, besides the messages still on their way to it.
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// Uncompressed bytes after which a chunk is closed and written: a lockstep run records
/// tens of megabytes a second, so this bound, not [`FLUSH_PERIOD`], ends most chunks there.
const CHUNK_SIZE: u64 = 1 << 20;

/// Writes one run's `run.mcap`. See the [`recorder`](super) doc for channels, time and
/// ending.
pub struct Recorder {
    /// `None` once finished.
    writer: Option<McapWriter>,
    file: String,
    channels: [u16; Topic::ALL.len()],
    counts: RecordCounts,
    /// Last log time written; no message goes before it.
    last_time_ns: u64,
    /// When the file last got everything recorded until then.
    flushed_at: Instant,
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
    /// Creates (or truncates) `path`, writes the schemas, channels, the `swarm.run`
    /// metadata and the vehicles' `/scene` entities (at time 0), and flushes them.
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
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE));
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
            flushed_at: Instant::now(),
            buf: Vec::with_capacity(4096),
        };
        let ids = 0..u32::try_from(metadata.vehicles).unwrap_or(u32::MAX);
        let scene = foxglove::vehicles_scene(foxglove::Time::from_ns(0), ids);
        recorder.write(Topic::Scene, 0, &scene)?;
        recorder.flush()?;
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

    /// Records a group leader's beacon on `/beacon`, as delivered at `sim_time_ns`.
    pub fn beacon(&mut self, sim_time_ns: u64, b: &Beacon) -> Result<(), RecordError> {
        self.write(
            Topic::Beacon,
            sim_time_ns,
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

    /// Records what the links did for each vehicle so far on `/comm`.
    pub fn comm(
        &mut self,
        header: &FrameHeader,
        links: &[swarm_schemas::wire::AgentLinkStats],
    ) -> Result<(), RecordError> {
        let message = messages::CommMessage {
            tick: header.tick,
            links: links.iter().map(messages::LinkCounts::from).collect(),
        };
        self.write(Topic::Comm, header.sim_time_ns, &message)
    }

    /// Ends the current chunk and flushes it to the file, so that everything recorded so
    /// far survives even a process that is killed outright.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        let writer = self.writer.as_mut().expect("not finished");
        writer.flush().map_err(|source| RecordError::Write {
            file: self.file.clone(),
            source,
        })?;
        self.flushed_at = Instant::now();
        Ok(())
    }

    /// [`Recorder::flush`] if the last flush is [`FLUSH_PERIOD`] ago or more. Called as
    /// often as the caller likes, it bounds what a kill of the process loses.
    pub fn flush_if_due(&mut self) -> Result<(), RecordError> {
        if self.flushed_at.elapsed() >= FLUSH_PERIOD {
            self.flush()?;
        }
        Ok(())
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
