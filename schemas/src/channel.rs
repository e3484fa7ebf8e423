//! The channels of the network layer, named and numbered once: what a link carries. The
//! scenario's `[comm]` tables, the command line's `--links`, the wire's link counts
//! ([`AgentLinkStats::channel`](crate::wire::AgentLinkStats::channel) holds the number),
//! the summary and the recording's `/comm` all use these.

use serde::{Deserialize, Serialize};

/// A channel of the network layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum Channel {
    /// Agent i's commands to its vehicle.
    Command = 0,
    /// A group leader's beacons to each of its followers.
    Beacon = 1,
    /// Vehicle i's measured state to agent i.
    OwnState = 2,
    /// Vehicle j's state to agent i.
    NeighbourState = 3,
}

impl Channel {
    /// Every channel, in the order of their numbers.
    pub const ALL: [Channel; 4] = [
        Channel::Command,
        Channel::Beacon,
        Channel::OwnState,
        Channel::NeighbourState,
    ];

    /// Its name: its table under `[comm]`, its word on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Command => "command",
            Channel::Beacon => "beacon",
            Channel::OwnState => "own_state",
            Channel::NeighbourState => "neighbour_state",
        }
    }

    /// The channel named `name`.
    pub fn from_name(name: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Its number on the wire and in recordings.
    pub fn number(self) -> u32 {
        self as u32
    }

    /// The channel numbered `number`.
    pub fn from_number(number: u32) -> Option<Channel> {
        Channel::ALL.get(number as usize).copied()
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests;
