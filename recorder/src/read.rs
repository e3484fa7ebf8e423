//! Reading a recording back as swarm's own types: [`Recording::open`] loads a `run.mcap`
//! into the run's scenario and every frame, command (applied and sent), telemetry sample, beacon, truth
//! sample, safety measurement, link count and event, for `swarm report`, `swarm verify`
//! and `swarm replay`. [`inspect`](super::inspect()) is the file-level check; this is the
//! content.
//!
//! Each channel is decoded by its message encoding, so a file keeps opening when the
//! encoding of a topic changes: `protobuf` through the [`proto`](super::proto) types,
//! `json` as recordings of earlier versions wrote it. Numbers come back exactly as
//! recorded (protobuf doubles are the bits; serde_json writes the shortest decimal that
//! parses back to the same `f64`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use swarm_schemas::Scenario;
use swarm_schemas::channel::Channel;
use swarm_schemas::summary::LinkCounts;
use swarm_schemas::wire::{
    Beacon, Command, CommandKind, LeaderLink, SentCommand, Telemetry, VehicleState, VehicleTruth,
};

use super::bounded::{Message, MessagesError, messages};
use super::{RUN_METADATA, is_finished, proto};

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read {file}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error(
        "{file} is unfinished (its writer was killed): run `swarm recover {file}` first, \
         which rebuilds it from its intact chunks"
    )]
    Unfinished { file: String },
    #[error("{file} is not an MCAP file (it does not begin with the MCAP magic)")]
    NotMcap { file: String },
    #[error("{file} is not a readable MCAP file")]
    Mcap {
        file: String,
        source: mcap::McapError,
    },
    #[error("{file} has no `{RUN_METADATA}` metadata record: it was not recorded by swarm")]
    NoRunMetadata { file: String },
    #[error("{file}: the `{RUN_METADATA}` record lacks `{key}`")]
    MissingKey { file: String, key: &'static str },
    #[error("{file}: the recorded scenario does not parse: {message}")]
    Scenario { file: String, message: String },
    #[error("{file}: message {index} on {topic} ({encoding}) does not decode: {message}")]
    Decode {
        file: String,
        topic: String,
        encoding: String,
        index: u64,
        message: String,
    },
}

/// What the `swarm.run` metadata record says about the run.
#[derive(Debug, Clone)]
pub struct RecordedRun {
    pub run_id: String,
    /// `in-process`, `lockstep` or `realtime`.
    pub clock: String,
    /// Version of swarm that recorded it.
    pub swarm_version: String,
    pub seed: u64,
    /// The scenario exactly as the processes ran it (overrides merged).
    pub scenario: Scenario,
    /// `/telemetry`, `/command` and `/command_sent` hold the ticks that are multiples of
    /// it: 1 (every tick) in recordings made before the topics were sampled.
    pub sample_every: u64,
}

/// One `/frame`: every vehicle's state at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedFrame {
    pub tick: u64,
    pub sim_time_ns: u64,
    /// In vehicle order.
    pub states: Vec<VehicleState>,
}

/// A message with the simulated time it was logged at (for `/command`: when the world
/// applied it; for `/beacon`: when it was delivered).
#[derive(Debug, Clone, PartialEq)]
pub struct Timed<T> {
    pub time_ns: u64,
    pub message: T,
}

/// One `/truth` sample: the world truth of every vehicle at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedTruth {
    pub tick: u64,
    pub vehicles: Vec<VehicleTruth>,
}

/// One `/safety` measurement.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct RecordedSafety {
    pub tick: u64,
    /// `None` with fewer than two vehicles.
    pub min_distance_m: Option<f64>,
    pub pair: Option<[u32; 2]>,
    pub new_collisions: u64,
}

/// One `/metrics` sample (module `swarm_metrics`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedMetrics {
    pub tick: u64,
    pub order: Option<f64>,
    pub components: u32,
    pub algebraic_connectivity: Option<f64>,
    pub nearest_neighbour_mean_m: Option<f64>,
}

/// One vehicle's counts on one channel of the network layer, as `/comm` holds them.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RecordedLinkCounts {
    pub vehicle: u32,
    /// `command`, `beacon`, `own_state` or `neighbour_state`.
    pub channel: String,
    #[serde(flatten)]
    pub counts: LinkCounts,
    pub age_mean_ms: f64,
    pub age_max_ms: f64,
}

/// One `/comm` message: every vehicle's counts so far.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RecordedComm {
    pub tick: u64,
    pub links: Vec<RecordedLinkCounts>,
}

/// One `/events` entry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct RecordedEvent {
    /// `debug`, `info`, `warning`, `error`.
    pub level: String,
    pub source: String,
    pub message: String,
    /// The event's structured form, when it has one, as JSON tagged by `type` (e.g.
    /// `{"type": "crash", "agent": 4, "cause": "ground_impact", ...}`), whatever the
    /// file's encoding.
    pub kind: Option<serde_json::Value>,
}

/// A recording, loaded.
#[derive(Debug, Clone)]
pub struct Recording {
    pub run: RecordedRun,
    /// Every other metadata record, by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub frames: Vec<RecordedFrame>,
    /// As the world applied them, at the time it did.
    pub commands: Vec<Timed<Command>>,
    /// As the agents sent them, with what became of each, at the time the world took
    /// them in (runs with `[comm]`; empty for recordings made before the topic was).
    pub commands_sent: Vec<Timed<SentCommand>>,
    pub telemetry: Vec<Timed<Telemetry>>,
    /// As delivered, one per follower; each beacon's `sim_time_ns` is its delivery time.
    pub beacons: Vec<Timed<Beacon>>,
    pub truth: Vec<RecordedTruth>,
    pub safety: Vec<RecordedSafety>,
    /// Empty for recordings made before the topic was.
    pub metrics: Vec<RecordedMetrics>,
    pub comm: Vec<Timed<RecordedComm>>,
    pub events: Vec<Timed<RecordedEvent>>,
}

impl Recording {
    /// Loads `path` whole. A file whose writer was killed is refused with the advice to
    /// recover it first.
    pub fn open(path: &Path) -> Result<Recording, ReadError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
            file: file.clone(),
            source,
        })?;
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(ReadError::NotMcap { file });
        }
        if !is_finished(path).map_err(|source| ReadError::Io {
            file: file.clone(),
            source,
        })? {
            return Err(ReadError::Unfinished { file });
        }
        let mcap_err = |source| ReadError::Mcap {
            file: file.clone(),
            source,
        };
        let mut metadata = read_metadata(&bytes).map_err(mcap_err)?;
        let run = recorded_run(&file, metadata.remove(RUN_METADATA))?;
        let mut recording = Recording {
            run,
            metadata,
            frames: Vec::new(),
            commands: Vec::new(),
            commands_sent: Vec::new(),
            telemetry: Vec::new(),
            beacons: Vec::new(),
            truth: Vec::new(),
            safety: Vec::new(),
            metrics: Vec::new(),
            comm: Vec::new(),
            events: Vec::new(),
        };
        let mut index: BTreeMap<String, u64> = BTreeMap::new();
        // Every length bounded by the file (module `bounded`): a damaged recording is an
        // error, never an allocation of what a corrupted field claims.
        let read = messages(&bytes, |message| {
            let n = index.entry(message.topic.to_owned()).or_default();
            *n += 1;
            recording.push(&message).map_err(|text| ReadError::Decode {
                file: file.clone(),
                topic: message.topic.to_owned(),
                encoding: message.encoding.to_owned(),
                index: *n - 1,
                message: text,
            })
        });
        match read {
            Ok(()) => {}
            Err(MessagesError::Mcap(source)) => return Err(mcap_err(source)),
            Err(MessagesError::Message(error)) => return Err(error),
        }
        Ok(recording)
    }

    /// The vehicles in the recorded scenario.
    pub fn vehicles(&self) -> usize {
        self.run.scenario.fleet.count
    }

    /// Decodes one message of `topic` by its encoding and keeps it; topics the reader has
    /// no use for (`/tf`, `/log`, `/scene`: views of what the others hold) are skipped.
    fn push(&mut self, m: &Message<'_>) -> Result<(), String> {
        match (m.topic, m.encoding) {
            ("/tf" | "/log" | "/scene", _) => Ok(()),
            (_, "protobuf") => self.push_protobuf(m.topic, m.log_time, m.data),
            _ => self.push_json(m.topic, m.encoding, m.log_time, m.data),
        }
    }

    /// [`Recording::push`] for a protobuf message.
    fn push_protobuf(&mut self, topic: &str, time_ns: u64, data: &[u8]) -> Result<(), String> {
        use prost::Message;
        fn decode<M: Message + Default>(data: &[u8]) -> Result<M, String> {
            M::decode(data).map_err(|e| e.to_string())
        }
        /// The wire value of a message whose protobuf form is `M`.
        fn wire<M, T>(data: &[u8]) -> Result<T, String>
        where
            M: Message + Default,
            T: for<'m> TryFrom<&'m M, Error = proto::WrongLength>,
        {
            T::try_from(&decode::<M>(data)?).map_err(|e| e.to_string())
        }
        let wrong = |e: proto::WrongLength| e.to_string();
        match topic {
            "/frame" => {
                let f = decode::<proto::Frame>(data)?;
                self.frames.push(RecordedFrame {
                    tick: f.tick,
                    sim_time_ns: f.sim_time_ns,
                    states: f.states().map_err(wrong)?,
                });
            }
            "/command" => {
                let c: Command = wire::<proto::Command, _>(data)?;
                self.commands.push(timed(time_ns, c));
            }
            "/command_sent" => {
                let s: SentCommand = wire::<proto::SentCommand, _>(data)?;
                self.commands_sent.push(timed(time_ns, s));
            }
            "/telemetry" => {
                let t: Telemetry = wire::<proto::Telemetry, _>(data)?;
                self.telemetry.push(timed(time_ns, t));
            }
            "/beacon" => {
                let mut beacon: Beacon = wire::<proto::Beacon, _>(data)?;
                beacon.sim_time_ns = time_ns;
                self.beacons.push(timed(time_ns, beacon));
            }
            "/truth" => {
                let t = decode::<proto::Truth>(data)?;
                let vehicles = t.vehicles.iter().map(VehicleTruth::try_from);
                self.truth.push(RecordedTruth {
                    tick: t.tick,
                    vehicles: vehicles.collect::<Result<_, _>>().map_err(wrong)?,
                });
            }
            "/safety" => {
                let m = decode::<proto::Safety>(data)?;
                let pair = match m.pair[..] {
                    [] => None,
                    [a, b] => Some([a, b]),
                    ref other => return Err(format!("a pair of {} ids", other.len())),
                };
                self.safety.push(RecordedSafety {
                    tick: m.tick,
                    min_distance_m: m.min_distance_m,
                    pair,
                    new_collisions: m.new_collisions,
                });
            }
            "/metrics" => {
                let m = decode::<proto::Metrics>(data)?;
                self.metrics.push(RecordedMetrics {
                    tick: m.tick,
                    order: m.order,
                    components: m.components,
                    algebraic_connectivity: m.algebraic_connectivity,
                    nearest_neighbour_mean_m: m.nearest_neighbour_mean_m,
                });
            }
            "/comm" => {
                let m = decode::<proto::Comm>(data)?;
                let links = m.links.iter().map(|l| RecordedLinkCounts {
                    vehicle: l.vehicle,
                    channel: u32::try_from(l.channel)
                        .ok()
                        .and_then(Channel::from_number)
                        .map_or("unknown", Channel::name)
                        .to_owned(),
                    counts: l.counts(),
                    age_mean_ms: l.age_mean_ms,
                    age_max_ms: l.age_max_ms,
                });
                let comm = RecordedComm {
                    tick: m.tick,
                    links: links.collect(),
                };
                self.comm.push(timed(time_ns, comm));
            }
            "/events" => {
                let e = decode::<proto::Event>(data)?;
                let level = match proto::Level::try_from(e.level) {
                    Ok(proto::Level::Info) => "info",
                    Ok(proto::Level::Warning) => "warning",
                    Ok(proto::Level::Error) => "error",
                    Err(_) => "unknown",
                };
                let event = RecordedEvent {
                    level: level.to_owned(),
                    source: e.source,
                    message: e.message,
                    kind: e.kind.as_ref().map(kind_json),
                };
                self.events.push(timed(time_ns, event));
            }
            _ => {}
        }
        Ok(())
    }

    /// [`Recording::push`] for a message of an earlier version's JSON (or an unknown
    /// encoding, which is refused).
    fn push_json(
        &mut self,
        topic: &str,
        encoding: &str,
        time_ns: u64,
        data: &[u8],
    ) -> Result<(), String> {
        match topic {
            "/frame" => self
                .frames
                .push(decode::<json::Frame>(encoding, data)?.into()),
            "/command" => self.commands.push(timed(
                time_ns,
                decode::<json::Command>(encoding, data)?.try_into()?,
            )),
            "/telemetry" => self.telemetry.push(timed(
                time_ns,
                decode::<json::Telemetry>(encoding, data)?.try_into()?,
            )),
            "/beacon" => {
                let mut beacon: Beacon = decode::<json::Beacon>(encoding, data)?.into();
                beacon.sim_time_ns = time_ns;
                self.beacons.push(timed(time_ns, beacon));
            }
            "/truth" => self
                .truth
                .push(decode::<json::Truth>(encoding, data)?.into()),
            "/safety" => self.safety.push(decode(encoding, data)?),
            "/comm" => self.comm.push(timed(time_ns, decode(encoding, data)?)),
            "/events" => self.events.push(timed(time_ns, decode(encoding, data)?)),
            _ => {}
        }
        Ok(())
    }
}

fn timed<T>(time_ns: u64, message: T) -> Timed<T> {
    Timed { time_ns, message }
}

/// An event's structured form as the JSON recordings wrote it, tagged by `type`.
fn kind_json(kind: &proto::event::Kind) -> serde_json::Value {
    use proto::event::Kind;
    use serde_json::json;
    match kind {
        Kind::Collision(c) => {
            json!({ "type": "collision", "pair": c.pair, "distance_m": c.distance_m })
        }
        Kind::DeadlineMiss(d) => {
            json!({ "type": "deadline_miss", "agent": d.agent, "tick": d.tick })
        }
        Kind::AgentExit(a) => json!({
            "type": "agent_exit", "agent": a.agent, "code": a.code, "signal": a.signal,
        }),
        Kind::CommandRejected(c) => {
            json!({ "type": "command_rejected", "agent": c.agent, "tick": c.tick })
        }
        Kind::Crash(c) => {
            let cause = match proto::CrashCause::try_from(c.cause) {
                Ok(proto::CrashCause::GroundImpact) => "ground_impact",
                Ok(proto::CrashCause::Tipped) => "tipped",
                Ok(proto::CrashCause::OutOfBounds) => "out_of_bounds",
                _ => "unknown",
            };
            json!({
                "type": "crash", "agent": c.agent, "cause": cause, "tick": c.tick,
                "speed_m_s": c.speed_m_s, "position_m": c.position_m,
            })
        }
    }
}

/// Decodes one message by its channel's encoding.
fn decode<T: for<'de> Deserialize<'de>>(encoding: &str, data: &[u8]) -> Result<T, String> {
    match encoding {
        "json" => serde_json::from_slice(data).map_err(|e| e.to_string()),
        other => Err(format!("unknown message encoding `{other}`")),
    }
}

/// Every metadata record of the file, through its summary section's metadata index.
fn read_metadata(
    bytes: &[u8],
) -> Result<BTreeMap<String, BTreeMap<String, String>>, mcap::McapError> {
    let mut records = BTreeMap::new();
    if let Some(summary) = mcap::Summary::read(bytes)? {
        for index in &summary.metadata_indexes {
            let record = mcap::read::metadata(bytes, index)?;
            records.insert(record.name, record.metadata);
        }
    }
    Ok(records)
}

fn recorded_run(
    file: &str,
    record: Option<BTreeMap<String, String>>,
) -> Result<RecordedRun, ReadError> {
    let mut record = record.ok_or_else(|| ReadError::NoRunMetadata {
        file: file.to_owned(),
    })?;
    let sample_every = match record.remove("sample_every_ticks") {
        None => 1,
        Some(n) => n
            .parse()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| ReadError::Scenario {
                file: file.to_owned(),
                message: format!("sample_every_ticks `{n}` is not a positive number"),
            })?,
    };
    let mut take = |key: &'static str| {
        record.remove(key).ok_or_else(|| ReadError::MissingKey {
            file: file.to_owned(),
            key,
        })
    };
    let toml = take("scenario_toml")?;
    let scenario = Scenario::parse(&toml, &format!("{file} (recorded scenario)")).map_err(|e| {
        ReadError::Scenario {
            file: file.to_owned(),
            message: e.to_string(),
        }
    })?;
    let seed = take("seed")?;
    Ok(RecordedRun {
        run_id: take("run_id")?,
        clock: take("clock")?,
        swarm_version: take("swarm_version")?,
        seed: seed.parse().map_err(|_| ReadError::Scenario {
            file: file.to_owned(),
            message: format!("seed `{seed}` is not a number"),
        })?,
        scenario,
        sample_every,
    })
}

mod json;
