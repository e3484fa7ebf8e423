//! The channels of a recording, [`Topic`]: each one's MCAP topic, schema name and JSON
//! Schema, in the order the file declares them.

use super::{foxglove, messages};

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
    Comm,
}

impl Topic {
    /// Every channel, in the order the file declares them.
    pub const ALL: [Topic; 11] = [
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
        Topic::Comm,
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
            Topic::Comm => "/comm",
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
            Topic::Comm => "swarm.Comm",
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
            Topic::Comm => messages::comm_schema(),
        }
    }

    pub(super) fn index(self) -> usize {
        self as usize
    }
}
