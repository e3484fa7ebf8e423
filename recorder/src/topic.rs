//! The channels of a recording, [`Topic`]: each one's MCAP topic, schema name and
//! protobuf descriptor, in the order the file declares them; and [`TopicSet`], which of
//! them a run records.

use foxglove::Encode;
use foxglove::schemas::{FrameTransforms, Log, SceneUpdate};

use super::descriptor;

/// A channel of the recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    Frame,
    Tf,
    Safety,
    Metrics,
    Command,
    CommandSent,
    Telemetry,
    Events,
    Log,
    Scene,
    Truth,
    Beacon,
    Comm,
}

impl Topic {
    /// Every channel, in the order the file declares them.
    pub const ALL: [Topic; 13] = [
        Topic::Frame,
        Topic::Tf,
        Topic::Safety,
        Topic::Metrics,
        Topic::Command,
        Topic::CommandSent,
        Topic::Telemetry,
        Topic::Events,
        Topic::Log,
        Topic::Scene,
        Topic::Truth,
        Topic::Beacon,
        Topic::Comm,
    ];

    /// The MCAP topic, e.g. `/frame`.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Frame => "/frame",
            Topic::Tf => "/tf",
            Topic::Safety => "/safety",
            Topic::Metrics => "/metrics",
            Topic::Command => "/command",
            Topic::CommandSent => "/command_sent",
            Topic::Telemetry => "/telemetry",
            Topic::Events => "/events",
            Topic::Log => "/log",
            Topic::Scene => "/scene",
            Topic::Truth => "/truth",
            Topic::Beacon => "/beacon",
            Topic::Comm => "/comm",
        }
    }

    /// The name of its schema, e.g. `swarm.Frame`.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Frame => "swarm.Frame",
            Topic::Tf => "foxglove.FrameTransforms",
            Topic::Safety => "swarm.Safety",
            Topic::Metrics => "swarm.Metrics",
            Topic::Command => "swarm.Command",
            Topic::CommandSent => "swarm.SentCommand",
            Topic::Telemetry => "swarm.Telemetry",
            Topic::Events => "swarm.Event",
            Topic::Log => "foxglove.Log",
            Topic::Scene => "foxglove.SceneUpdate",
            Topic::Truth => "swarm.Truth",
            Topic::Beacon => "swarm.Beacon",
            Topic::Comm => "swarm.Comm",
        }
    }

    /// The encoding of its schema and of its messages: every channel is `protobuf`.
    pub const ENCODING: &'static str = "protobuf";

    /// Its schema data: a serialized `FileDescriptorSet` that defines
    /// [`Topic::schema_name`] — Foxglove's own for `foxglove.*`, swarm's
    /// `swarm/recording.proto` for `swarm.*`.
    pub fn schema(self) -> Vec<u8> {
        let foxglove = |schema: Option<foxglove::Schema>| {
            schema
                .expect("foxglove's messages have a schema")
                .data
                .into_owned()
        };
        match self {
            Topic::Tf => foxglove(FrameTransforms::get_schema()),
            Topic::Log => foxglove(Log::get_schema()),
            Topic::Scene => foxglove(SceneUpdate::get_schema()),
            _ => descriptor::file_descriptor_set(),
        }
    }

    /// The topic named `name`, with or without its leading `/`.
    pub fn from_name(name: &str) -> Option<Topic> {
        let name = name.strip_prefix('/').unwrap_or(name);
        Topic::ALL.into_iter().find(|t| &t.name()[1..] == name)
    }

    pub(super) fn index(self) -> usize {
        self as usize
    }
}

/// Which channels a run records (`swarm run --record`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicSet {
    recorded: [bool; Topic::ALL.len()],
}

impl TopicSet {
    /// Every channel.
    pub const ALL: TopicSet = TopicSet {
        recorded: [true; Topic::ALL.len()],
    };
    /// None: no file at all.
    pub const NONE: TopicSet = TopicSet {
        recorded: [false; Topic::ALL.len()],
    };

    /// Whether `topic` is recorded.
    pub fn contains(&self, topic: Topic) -> bool {
        self.recorded[topic.index()]
    }

    /// Whether no channel is recorded.
    pub fn is_empty(&self) -> bool {
        *self == TopicSet::NONE
    }

    /// Parses `all`, `none` or a comma-separated list of topics (`/frame,tf`).
    pub fn parse(text: &str) -> Result<TopicSet, String> {
        match text.trim() {
            "all" => return Ok(TopicSet::ALL),
            "none" => return Ok(TopicSet::NONE),
            _ => {}
        }
        let mut set = TopicSet::NONE;
        for name in text.split(',').map(str::trim) {
            let Some(topic) = Topic::from_name(name) else {
                let known: Vec<&str> = Topic::ALL.iter().map(|t| t.name()).collect();
                return Err(format!(
                    "unknown topic `{name}`: the topics are {} (or `all`, `none`)",
                    known.join(", ")
                ));
            };
            set.recorded[topic.index()] = true;
        }
        Ok(set)
    }
}

impl Default for TopicSet {
    fn default() -> Self {
        TopicSet::ALL
    }
}
