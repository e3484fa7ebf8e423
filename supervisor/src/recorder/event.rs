//! What an event on `/events` and `/log` carries besides its text: its [`Level`] and, for
//! scripts, its structured form [`EventKind`].

use serde::Serialize;

/// Severity of an event; on `/log` as Foxglove's INFO (2), WARNING (3) and ERROR (4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Info,
    Warning,
    Error,
}

impl Level {
    pub(super) fn foxglove(self) -> u8 {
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
    /// A vehicle crashed (the scenario's `[crash]` rule): `cause` is `ground_impact`,
    /// `tipped` or `out_of_bounds`; `tick` is the first frame that shows it.
    Crash {
        agent: u32,
        cause: &'static str,
        tick: u64,
        speed_m_s: f64,
        position_m: [f64; 3],
    },
}
