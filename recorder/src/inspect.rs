//! Reading a recording back: [`inspect`] streams every record of the file and, as an
//! independent second opinion, reads its summary section. The end-to-end tests compare the
//! two; a future `swarm inspect` prints them.
//!
//! The stream goes through the file once with bounded memory (one chunk at a time), checks
//! every chunk's and the data section's CRC and the end magic, links every message to its
//! channel and schema as the mcap crate's own readers do, and decodes every message by its
//! channel's message encoding: `protobuf` as the message its schema names (swarm's and
//! Foxglove's types; a schema this version does not know, as well-formed protobuf), `json`
//! (recordings of earlier versions) as JSON.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Read, Seek};
use std::path::Path;

use foxglove::schemas::{FrameTransforms, Log, SceneUpdate};

use crate::bounded::{chunk_records, chunk_size_limit, record_length_limit};
use mcap::McapError;
use mcap::read::ChannelAccumulator;
use mcap::records::{Record, op};
use mcap::sans_io::{
    LinearReadEvent, LinearReader, LinearReaderOptions, SummaryReadEvent, SummaryReader,
    SummaryReaderOptions,
};
use prost::Message;
use serde::Deserialize;

use super::{RUN_METADATA, RecordError, Topic, proto};

/// What a recording holds, as streamed from its data section, plus what its summary says.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Inspection {
    /// Per topic, from streaming every message.
    pub topics: BTreeMap<String, TopicInspection>,
    /// Messages on all topics.
    pub messages: u64,
    /// Whether no message's log time is earlier than the one before it in the file.
    pub log_time_non_decreasing: bool,
    /// Whether every message's publish time equals its log time.
    pub publish_time_is_log_time: bool,
    /// Earliest and latest log time in the file, ns; `None` without messages.
    pub log_time_range_ns: Option<(u64, u64)>,
    /// The ticks of the `/frame` messages.
    pub frames: FrameTicks,
    /// Every metadata record, by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// What the summary section's statistics say; `None` for a file without one.
    pub summary: Option<SummaryCounts>,
}

/// One topic's messages, as streamed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TopicInspection {
    pub messages: u64,
    /// Name of the channel's schema, e.g. `swarm.Frame`.
    pub schema: String,
    /// Encoding of the schema: `protobuf` (`jsonschema` in earlier versions).
    pub schema_encoding: String,
    /// Encoding of the messages: `protobuf` (`json` in earlier versions).
    pub message_encoding: String,
    /// Messages that do not decode by the channel's encoding and schema (for `/frame`:
    /// also one without a tick), and every message of an encoding not known here.
    pub undecodable: u64,
}

/// The ticks of the `/frame` messages in file order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FrameTicks {
    pub count: u64,
    pub first: Option<u64>,
    pub last: Option<u64>,
    /// Whether each tick from `first` to `last` appears exactly once, in order (every
    /// frame's tick is the previous one's plus one). True without frames.
    pub consecutive: bool,
}

/// The summary section's statistics record, with channel ids resolved to topics.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SummaryCounts {
    pub messages: u64,
    /// Messages per topic; a topic with no message may be absent.
    pub topics: BTreeMap<String, u64>,
    pub metadata_records: u32,
    pub chunks: u32,
    pub message_start_time_ns: u64,
    pub message_end_time_ns: u64,
}

impl Inspection {
    /// Messages streamed on `topic` (0 for a topic the file does not have).
    pub fn count(&self, topic: Topic) -> u64 {
        self.topics.get(topic.name()).map_or(0, |t| t.messages)
    }

    /// The `swarm.run` metadata record.
    pub fn run_metadata(&self) -> Option<&BTreeMap<String, String>> {
        self.metadata.get(RUN_METADATA)
    }

    /// Messages per topic from the stream, without empty topics.
    pub fn streamed_counts(&self) -> BTreeMap<String, u64> {
        self.topics
            .iter()
            .filter(|(_, t)| t.messages > 0)
            .map(|(name, t)| (name.clone(), t.messages))
            .collect()
    }

    /// Whether the file has a summary whose statistics agree with the stream: the same
    /// message count per topic and in total, as many metadata records, and the same first
    /// and last log time.
    pub fn summary_agrees(&self) -> bool {
        let Some(summary) = &self.summary else {
            return false;
        };
        let listed: BTreeMap<String, u64> = summary
            .topics
            .iter()
            .filter(|(_, n)| **n > 0)
            .map(|(name, n)| (name.clone(), *n))
            .collect();
        listed == self.streamed_counts()
            && summary.messages == self.messages
            && summary.metadata_records as usize == self.metadata.len()
            && self.log_time_range_ns.unwrap_or((0, 0))
                == (summary.message_start_time_ns, summary.message_end_time_ns)
    }

    /// Undecodable messages on all topics.
    pub fn undecodable(&self) -> u64 {
        self.topics.values().map(|t| t.undecodable).sum()
    }
}

/// Reads the recording at `path`: streams every record, then reads the summary section.
/// A file that is truncated, fails a CRC or is not MCAP is an error.
pub fn inspect(path: &Path) -> Result<Inspection, RecordError> {
    let file = path.display().to_string();
    let open_err = |source| RecordError::Open {
        file: file.clone(),
        source,
    };
    let read_err = |source| RecordError::Read {
        file: file.clone(),
        source,
    };
    let mut source = File::open(path).map_err(open_err)?;
    let len = source.metadata().map_err(open_err)?.len();
    let mut inspection = stream(&mut source, len).map_err(read_err)?;
    inspection.summary = summary(&mut source).map_err(read_err)?;
    Ok(inspection)
}

#[derive(Deserialize)]
struct Tick {
    tick: u64,
}

/// Decodes one message of a channel: `Ok(Some(tick))` for a frame, `Err` if it does not
/// decode.
type Check = fn(&[u8]) -> Result<Option<u64>, ()>;

fn decodes<M: Message + Default>(data: &[u8]) -> Result<Option<u64>, ()> {
    M::decode(data).map(|_| None).map_err(drop)
}

/// How the messages of channel `topic` with schema `schema` and message encoding
/// `encoding` are decoded.
fn check_for(topic: &str, schema: &str, encoding: &str) -> Check {
    let frame = topic == Topic::Frame.name();
    match encoding {
        "protobuf" => match schema {
            "swarm.Frame" if frame => {
                |d| proto::Frame::decode(d).map(|f| Some(f.tick)).map_err(drop)
            }
            "swarm.Frame" => decodes::<proto::Frame>,
            "swarm.Command" => decodes::<proto::Command>,
            "swarm.Telemetry" => decodes::<proto::Telemetry>,
            "swarm.Safety" => decodes::<proto::Safety>,
            "swarm.Event" => decodes::<proto::Event>,
            "swarm.Truth" => decodes::<proto::Truth>,
            "swarm.Beacon" => decodes::<proto::Beacon>,
            "swarm.Comm" => decodes::<proto::Comm>,
            "foxglove.FrameTransforms" => decodes::<FrameTransforms>,
            "foxglove.Log" => decodes::<Log>,
            "foxglove.SceneUpdate" => decodes::<SceneUpdate>,
            // Not known here: at least every field must be well formed.
            _ => decodes::<()>,
        },
        "json" if frame => |d| {
            serde_json::from_slice::<Tick>(d)
                .map(|t| Some(t.tick))
                .map_err(drop)
        },
        "json" => |d| {
            serde_json::from_slice::<serde::de::IgnoredAny>(d)
                .map(|_| None)
                .map_err(drop)
        },
        _ => |_| Err(()),
    }
}

/// One pass over every record of the file, `len` bytes long.
fn stream(source: &mut File, len: u64) -> Result<Inspection, McapError> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(record_length_limit(len))
            .with_validate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true),
    );
    let mut channels = ChannelAccumulator::default();
    // Per channel id: its topic, how its messages decode, and what was seen on it.
    let mut topics: HashMap<u16, (String, Check, TopicInspection)> = HashMap::new();
    let mut out = Inspection {
        log_time_non_decreasing: true,
        publish_time_is_log_time: true,
        frames: FrameTicks {
            consecutive: true,
            ..FrameTicks::default()
        },
        ..Inspection::default()
    };
    let mut last_log_time = None;
    let mut past_data_end = false;
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event? {
            LinearReadEvent::ReadRequest(need) => {
                let read = loop {
                    match source.read(reader.insert(need)) {
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                        result => break result?,
                    }
                };
                reader.notify_read(read);
                continue;
            }
            LinearReadEvent::Record { opcode, data } => (opcode, data),
        };
        // The summary section repeats schemas and channels; the reader still checks it
        // and the footer, but nothing there is counted.
        if past_data_end {
            continue;
        }
        if opcode == op::DATA_END {
            past_data_end = true;
            continue;
        }
        // Chunks are opened here, every length bounded (module `bounded`).
        let records = match mcap::parse_record(opcode, data)? {
            Record::Chunk { header, data } => chunk_records(&header, &data, chunk_size_limit(len))?,
            record => vec![record.into_owned()],
        };
        for record in records {
            match record {
                Record::Schema { header, data } => {
                    channels.add_schema(header, Cow::Owned(data.into_owned()))?
                }
                Record::Channel(channel) => {
                    let id = channel.id;
                    channels.add_channel(channel)?;
                    let channel = channels.get(id).expect("just added");
                    let (schema, schema_encoding) = channel
                        .schema
                        .as_ref()
                        .map(|s| (s.name.clone(), s.encoding.clone()))
                        .unwrap_or_default();
                    let seen = TopicInspection {
                        schema,
                        schema_encoding,
                        message_encoding: channel.message_encoding.clone(),
                        ..TopicInspection::default()
                    };
                    let check = check_for(&channel.topic, &seen.schema, &seen.message_encoding);
                    topics
                        .entry(id)
                        .or_insert_with(|| (channel.topic.clone(), check, seen));
                }
                Record::Metadata(m) => {
                    out.metadata.insert(m.name, m.metadata);
                }
                Record::Message { header, data } => {
                    let (_, check, topic) =
                        topics
                            .get_mut(&header.channel_id)
                            .ok_or(McapError::UnknownChannel(
                                header.sequence,
                                header.channel_id,
                            ))?;
                    topic.messages += 1;
                    match check(&data) {
                        Ok(Some(tick)) => out.frames.push(tick),
                        Ok(None) => {}
                        Err(()) => topic.undecodable += 1,
                    }
                    let t = header.log_time;
                    out.messages += 1;
                    out.publish_time_is_log_time &= header.publish_time == t;
                    out.log_time_non_decreasing &= last_log_time.is_none_or(|last| t >= last);
                    last_log_time = Some(t);
                    out.log_time_range_ns = Some(match out.log_time_range_ns {
                        None => (t, t),
                        Some((min, max)) => (min.min(t), max.max(t)),
                    });
                }
                _ => {}
            }
        }
    }
    for (name, _, seen) in topics.into_values() {
        let entry = out.topics.entry(name).or_insert_with(|| TopicInspection {
            messages: 0,
            undecodable: 0,
            ..seen.clone()
        });
        entry.messages += seen.messages;
        entry.undecodable += seen.undecodable;
    }
    Ok(out)
}

impl FrameTicks {
    fn push(&mut self, tick: u64) {
        if let Some(last) = self.last {
            self.consecutive &= last.checked_add(1) == Some(tick);
        } else {
            self.first = Some(tick);
        }
        self.last = Some(tick);
        self.count += 1;
    }
}

/// The summary section, read through the footer's offsets (not the stream).
fn summary(source: &mut File) -> Result<Option<SummaryCounts>, McapError> {
    let size = source.metadata()?.len();
    let mut reader =
        SummaryReader::new_with_options(SummaryReaderOptions::default().with_file_size(size));
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(need) => {
                let read = source.read(reader.insert(need))?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let at = source.seek(to)?;
                reader.notify_seeked(at);
            }
        }
    }
    let Some(summary) = reader.finish() else {
        return Ok(None);
    };
    let Some(stats) = summary.stats else {
        return Ok(None);
    };
    let mut topics = BTreeMap::new();
    for (id, n) in &stats.channel_message_counts {
        let name = summary
            .channels
            .get(id)
            .map_or_else(|| format!("channel {id}"), |c| c.topic.clone());
        *topics.entry(name).or_insert(0) += n;
    }
    Ok(Some(SummaryCounts {
        messages: stats.message_count,
        topics,
        metadata_records: stats.metadata_count,
        chunks: stats.chunk_count,
        message_start_time_ns: stats.message_start_time,
        message_end_time_ns: stats.message_end_time,
    }))
}
