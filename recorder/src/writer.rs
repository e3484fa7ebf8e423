//! The [`Recorder`], which writes one run's `run.mcap` as its [`RecordOptions`] say. See the [`recorder`](super) doc for channels, time and ending.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::panic::Location;
use std::path::Path;
use std::time::Instant;

use mcap::records::MessageHeader;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{
    AgentLinkStats, Beacon, Command, FrameHeader, SentCommand, Telemetry, VehicleState,
};

use super::metadata::{Sampling, run_metadata};
use super::options::{FLUSH_PERIOD, RecordCounts, RecordOptions, ticks_between};
use super::{
    EventKind, Level, RecordError, RunMetadata, Topic, VehicleTruth, VerticalCylinder, foxglove,
    proto,
};
use crate::live::{ChannelIndex, LiveServer};
use swarm_measure::proximity::ClosestPair;
use swarm_measure::swarm_metrics::MetricsSample;

/// Uncompressed bytes after which a chunk is closed and written: a lockstep run records
/// megabytes a second, so this bound, not [`FLUSH_PERIOD`], ends most chunks there.
const CHUNK_SIZE: u64 = 1 << 20;
/// zstd level 1 rather than the default 3: measured on a 12-vehicle run, it compresses
/// in half the time and the file is 2 % larger (protobuf doubles leave little for a
/// stronger level to find).
const ZSTD_LEVEL: u32 = 1;

type McapWriter = mcap::Writer<BufWriter<File>>;

/// The file and what has been written to it; `writer` is `None` once finished, or from
/// the start when nothing is recorded.
struct Sink {
    /// `None` when no topic is recorded, or once the file refused bytes.
    writer: Option<McapWriter>,
    /// Whether a write failed (a full disk, mostly): the writer is gone, and nothing more
    /// goes to the file, so the run can end, and say why, without a second error.
    stopped: bool,
    file: String,
    /// Per topic, its channel id if it is recorded.
    channels: [Option<u16>; Topic::ALL.len()],
    counts: RecordCounts,
    /// Last log time written; no message goes before it.
    last_time_ns: u64,
    buf: Vec<u8>,
    live: Option<Live>,
}

/// The live view a recorder also publishes on, with its own clock: what it sends never
/// changes the times written to the file.
struct Live {
    server: LiveServer,
    /// Per topic, its channel on the server.
    channels: [Option<ChannelIndex>; Topic::ALL.len()],
    last_time_ns: u64,
}

/// One message of each kind, overwritten for each message written, so that after the
/// first frame their vectors and strings have the capacity they need.
#[derive(Default)]
struct Reused {
    frame: proto::Frame,
    tf: foxglove::Transforms,
    safety: proto::Safety,
    metrics: proto::Metrics,
    command: proto::Command,
    command_sent: proto::SentCommand,
    telemetry: proto::Telemetry,
    beacon: proto::Beacon,
    truth: proto::Truth,
    comm: proto::Comm,
    event: proto::Event,
    log: ::foxglove::schemas::Log,
}

/// Writes one run's `run.mcap`. See the [`recorder`](super) doc for channels, time and
/// ending.
pub struct Recorder {
    sink: Sink,
    reused: Reused,
    /// Simulated time between two `/tf` messages, ns (at least 1).
    tf_period_ns: u64,
    /// Every how many ticks `/telemetry`, `/command` and `/command_sent` are kept.
    sample_every: u64,
    /// Every how many ticks `/safety` is kept (besides collisions and the final frame).
    safety_every: u64,
    /// The time from which the next frame gets a `/tf` message.
    next_tf_ns: u64,
    /// When the file last got everything recorded until then.
    flushed_at: Instant,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("file", &self.sink.file)
            .field("counts", &self.sink.counts)
            .field("last_time_ns", &self.sink.last_time_ns)
            .finish_non_exhaustive()
    }
}

impl Recorder {
    /// Creates (or truncates) `path`, writes the schemas and channels of the recorded
    /// topics, the `swarm.run` metadata and the vehicles' `/scene` entities (at time 0),
    /// and flushes them. With no topic to record, no file is created and every record
    /// method does nothing.
    pub fn create(
        path: &Path,
        scenario: &Scenario,
        metadata: &RunMetadata,
        options: &RecordOptions,
    ) -> Result<Recorder, RecordError> {
        let file = path.display().to_string();
        let period_s = scenario.timing.control_period_s;
        let mut recorder = Recorder {
            sink: Sink {
                writer: None,
                stopped: false,
                file: file.clone(),
                channels: [None; Topic::ALL.len()],
                counts: RecordCounts::default(),
                last_time_ns: 0,
                buf: Vec::with_capacity(4096),
                live: options.live.clone().map(|server| Live {
                    channels: Topic::ALL.map(|t| server.channel(t.name())),
                    server,
                    last_time_ns: 0,
                }),
            },
            reused: Reused::default(),
            tf_period_ns: ((1e9 / options.tf_rate_hz).round() as u64).max(1),
            sample_every: ticks_between(options.sample_rate_hz, period_s),
            safety_every: ticks_between(options.safety_rate_hz, period_s),
            next_tf_ns: 0,
            flushed_at: Instant::now(),
        };
        if options.topics.is_empty() {
            recorder.scene(metadata)?;
            return Ok(recorder);
        }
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
        let options_mcap = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .compression_threads(0)
            .chunk_size(Some(CHUNK_SIZE));
        let mut writer = options_mcap
            .create(BufWriter::with_capacity(1 << 16, out))
            .map_err(write_err(&file))?;

        for topic in Topic::ALL
            .into_iter()
            .filter(|&t| options.topics.contains(t))
        {
            let schema_id = writer
                .add_schema(topic.schema_name(), Topic::ENCODING, &topic.schema())
                .map_err(write_err(&file))?;
            let channel = writer
                .add_channel(schema_id, topic.name(), Topic::ENCODING, &BTreeMap::new())
                .map_err(write_err(&file))?;
            recorder.sink.channels[topic.index()] = Some(channel);
        }

        let sampling = Sampling {
            sample_every: recorder.sample_every,
            safety_every: recorder.safety_every,
            tf_rate_hz: options.tf_rate_hz,
        };
        let record =
            run_metadata(scenario, metadata, sampling).map_err(|source| RecordError::Scenario {
                file: file.clone(),
                source,
            })?;
        writer.write_metadata(&record).map_err(write_err(&file))?;
        recorder.sink.writer = Some(writer);

        recorder.scene(metadata)?;
        recorder.flush()?;
        Ok(recorder)
    }

    /// The vehicles' `/scene` entities, at time 0.
    fn scene(&mut self, metadata: &RunMetadata) -> Result<(), RecordError> {
        if self.sink.wants(Topic::Scene) {
            let ids = 0..u32::try_from(metadata.vehicles).unwrap_or(u32::MAX);
            let scene = foxglove::vehicles_scene(foxglove::time(0), ids);
            self.sink.write(Topic::Scene, 0, &scene)?;
        }
        Ok(())
    }

    /// Records a frame: `/frame` with every state, and `/tf` with every vehicle's pose
    /// at the `/tf` rate.
    pub fn frame(
        &mut self,
        header: &FrameHeader,
        states: &[VehicleState],
    ) -> Result<(), RecordError> {
        let time = header.sim_time_ns;
        if self.sink.wants(Topic::Frame) {
            self.reused.frame.set(header, states);
            self.sink.write(Topic::Frame, time, &self.reused.frame)?;
        }
        if self.sink.wants(Topic::Tf) && (time >= self.next_tf_ns || header.is_final()) {
            let tf = self.reused.tf.set(time, states);
            self.sink.write(Topic::Tf, time, tf)?;
            // On a grid of the period, so that a lost frame does not shift the rest.
            self.next_tf_ns = (time / self.tf_period_ns + 1).saturating_mul(self.tf_period_ns);
        }
        Ok(())
    }

    /// Records an agent's command on `/command`, as the world applied it at `sim_time_ns`,
    /// if its tick is one the sample rate keeps.
    pub fn command(&mut self, sim_time_ns: u64, c: &Command) -> Result<(), RecordError> {
        if !self.sampled(c.tick) {
            return Ok(());
        }
        let m = &mut self.reused.command;
        self.sink
            .write_reused(Topic::Command, sim_time_ns, m, |m| m.set(c))
    }

    /// Records on `/command_sent` a command as its agent sent it and the world took it in,
    /// with what became of it, at the time it was taken in, if its tick is one the sample
    /// rate keeps.
    pub fn command_sent(&mut self, s: &SentCommand) -> Result<(), RecordError> {
        if !self.sampled(s.command.tick) {
            return Ok(());
        }
        let m = &mut self.reused.command_sent;
        self.sink
            .write_reused(Topic::CommandSent, s.sent_time_ns, m, |m| m.set(s))
    }

    /// Records a group leader's beacon on `/beacon`, as delivered at `sim_time_ns`.
    pub fn beacon(&mut self, sim_time_ns: u64, b: &Beacon) -> Result<(), RecordError> {
        let m = &mut self.reused.beacon;
        self.sink
            .write_reused(Topic::Beacon, sim_time_ns, m, |m| m.set(b))
    }

    /// Records an agent's telemetry on `/telemetry`, if its tick is one the sample rate
    /// keeps.
    pub fn telemetry(&mut self, sim_time_ns: u64, t: &Telemetry) -> Result<(), RecordError> {
        if !self.sampled(t.tick) {
            return Ok(());
        }
        let m = &mut self.reused.telemetry;
        self.sink
            .write_reused(Topic::Telemetry, sim_time_ns, m, |m| m.set(t))
    }

    /// Records the safety measurement of a frame on `/safety`: its closest pair (`None`
    /// with fewer than two vehicles) and how many pairs newly came inside the safety
    /// radius; at the safety rate, and whenever a pair newly came inside, and at the final
    /// frame.
    pub fn safety(
        &mut self,
        header: &FrameHeader,
        closest: Option<ClosestPair>,
        new_collisions: u64,
    ) -> Result<(), RecordError> {
        let kept = header.tick.is_multiple_of(self.safety_every)
            || new_collisions > 0
            || header.is_final();
        if !kept || !self.sink.wants(Topic::Safety) {
            return Ok(());
        }
        let m = &mut self.reused.safety;
        m.tick = header.tick;
        m.min_distance_m = closest.map(|c| c.distance);
        m.pair.clear();
        m.pair.extend(closest.iter().flat_map(|c| c.pair));
        m.new_collisions = new_collisions;
        self.sink.write(Topic::Safety, header.sim_time_ns, m)
    }

    /// Records a sample of the swarm metrics on `/metrics`.
    pub fn metrics(&mut self, sim_time_ns: u64, sample: &MetricsSample) -> Result<(), RecordError> {
        let m = &mut self.reused.metrics;
        self.sink
            .write_reused(Topic::Metrics, sim_time_ns, m, |m| m.set(sample))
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
        if !self.sink.wants(Topic::Scene) {
            return Ok(());
        }
        let timestamp = foxglove::time(sim_time_ns);
        let scene = foxglove::obstacles_scene(timestamp, obstacles.into_iter());
        self.sink.write(Topic::Scene, sim_time_ns, &scene)
    }

    /// Records on `/truth` what the world's truth model says at a frame: the disturbances,
    /// masses and inertias the agents must estimate (scenarios with `[truth]` only).
    pub fn truth(
        &mut self,
        header: &FrameHeader,
        vehicles: &[VehicleTruth],
    ) -> Result<(), RecordError> {
        let m = &mut self.reused.truth;
        self.sink
            .write_reused(Topic::Truth, header.sim_time_ns, m, |m| {
                m.set(header, vehicles)
            })
    }

    /// Records what the links did for each vehicle so far on `/comm`.
    pub fn comm(
        &mut self,
        header: &FrameHeader,
        links: &[AgentLinkStats],
    ) -> Result<(), RecordError> {
        let m = &mut self.reused.comm;
        self.sink
            .write_reused(Topic::Comm, header.sim_time_ns, m, |m| m.set(header, links))
    }

    /// Whether a message answering `tick` is kept on the sampled topics.
    fn sampled(&self, tick: u64) -> bool {
        tick.is_multiple_of(self.sample_every)
    }

    /// Ends the current chunk and flushes it to the file, so that everything recorded so
    /// far survives even a process that is killed outright.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        if let Some(writer) = self.sink.writer.as_mut() {
            let flushed = writer.flush();
            self.sink.check(flushed)?;
        }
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
        self.sink.counts
    }

    /// Writes the summary section and footer, flushes the file and returns the messages
    /// written per channel; [`RecordError::Stopped`] if a write failed earlier.
    pub fn finish(mut self) -> Result<RecordCounts, RecordError> {
        if self.sink.stopped {
            return Err(RecordError::Stopped {
                file: self.sink.file.clone(),
            });
        }
        if let Some(mut writer) = self.sink.writer.take() {
            writer.finish().map_err(|source| RecordError::Write {
                file: self.sink.file.clone(),
                source,
            })?;
            writer
                .into_inner()
                .flush()
                .map_err(|source| RecordError::Flush {
                    file: self.sink.file.clone(),
                    source,
                })?;
        }
        Ok(self.sink.counts)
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
        if self.sink.wants(Topic::Events) {
            let event = &mut self.reused.event;
            event.set(level.proto(), source, message, kind.map(Into::into));
            self.sink.write(Topic::Events, sim_time_ns, event)?;
        }
        if self.sink.wants(Topic::Log) {
            let log = &mut self.reused.log;
            log.timestamp = Some(foxglove::time(sim_time_ns));
            log.level = level.foxglove() as i32;
            for (to, from) in [
                (&mut log.message, message),
                (&mut log.name, source),
                (&mut log.file, caller.file()),
            ] {
                to.clear();
                to.push_str(from);
            }
            log.line = caller.line();
            self.sink.write(Topic::Log, sim_time_ns, log)?;
        }
        Ok(())
    }
}

impl Sink {
    /// Whether a message on `topic` goes anywhere: to the file, or to the live view
    /// (which wants it only while a client subscribes to it, `/scene` aside).
    fn wants(&self, topic: Topic) -> bool {
        self.channels[topic.index()].is_some()
            || self.live.as_ref().is_some_and(|live| {
                live.channels[topic.index()].is_some_and(|c| live.server.wants(c))
            })
    }

    /// Where `topic` is wanted, overwrites the reused message `m` with `set` and writes it
    /// on `topic` at `time_ns`; nothing otherwise (not even `set`).
    fn write_reused<M: prost::Message>(
        &mut self,
        topic: Topic,
        time_ns: u64,
        m: &mut M,
        set: impl FnOnce(&mut M),
    ) -> Result<(), RecordError> {
        if !self.wants(topic) {
            return Ok(());
        }
        set(m);
        self.write(topic, time_ns, m)
    }

    /// Encodes `message` into the reused buffer and writes it on `topic` at `time_ns`,
    /// clamped to the last time written, and publishes it on the live view; nothing where
    /// `topic` is not wanted.
    fn write(
        &mut self,
        topic: Topic,
        time_ns: u64,
        message: &impl prost::Message,
    ) -> Result<(), RecordError> {
        let live = self.live.as_mut().and_then(|live| {
            let channel = live.channels[topic.index()].filter(|&c| live.server.wants(c))?;
            Some((live, channel))
        });
        let file = match (self.channels[topic.index()], &mut self.writer) {
            (Some(channel_id), Some(writer)) => Some((channel_id, writer)),
            _ => None,
        };
        if live.is_none() && file.is_none() {
            return Ok(());
        }
        self.buf.clear();
        message
            .encode(&mut self.buf)
            .map_err(|source| RecordError::Encode {
                file: self.file.clone(),
                topic: topic.name(),
                source,
            })?;
        if let Some((live, channel)) = live {
            live.last_time_ns = live.last_time_ns.max(time_ns);
            live.server.publish(channel, live.last_time_ns, &self.buf);
        }
        let Some((channel_id, writer)) = file else {
            return Ok(());
        };
        self.last_time_ns = self.last_time_ns.max(time_ns);
        let header = MessageHeader {
            channel_id,
            // MCAP sequence numbers are 32 bits and may wrap.
            sequence: self.counts.counts[topic.index()] as u32,
            log_time: self.last_time_ns,
            publish_time: self.last_time_ns,
        };
        let written = writer.write_to_known_channel(&header, &self.buf);
        self.check(written)?;
        self.counts.counts[topic.index()] += 1;
        Ok(())
    }

    /// `result` of a write to the file; a failure stops the recording (the first error is
    /// returned, and every later message goes nowhere).
    fn check(&mut self, result: Result<(), mcap::McapError>) -> Result<(), RecordError> {
        result.map_err(|source| {
            // Dropped, the writer tries to finish the file and ignores the error.
            self.writer = None;
            self.stopped = true;
            RecordError::Write {
                file: self.file.clone(),
                source,
            }
        })
    }
}

impl Drop for Recorder {
    /// Finishes a recorder that was not finished (a panic, an early return), ignoring
    /// errors: the file then still has its summary and footer. The `BufWriter` flushes as
    /// the writer drops.
    fn drop(&mut self) {
        if let Some(mut writer) = self.sink.writer.take() {
            let _ = writer.finish();
        }
    }
}
