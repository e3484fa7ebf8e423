//! What an event on `/events` and `/log` carries besides its text: its [`Level`] and, for
//! scripts, its structured form [`EventKind`].

use foxglove::schemas::log;

use super::proto;

/// Severity of an event; on `/log` as Foxglove's INFO, WARNING and ERROR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Info,
    Warning,
    Error,
}

impl Level {
    pub(super) fn foxglove(self) -> log::Level {
        match self {
            Level::Info => log::Level::Info,
            Level::Warning => log::Level::Warning,
            Level::Error => log::Level::Error,
        }
    }

    pub(super) fn proto(self) -> proto::Level {
        match self {
            Level::Info => proto::Level::Info,
            Level::Warning => proto::Level::Warning,
            Level::Error => proto::Level::Error,
        }
    }
}

/// The structured form of an event, for scripts: the oneof `kind` on `/events`.
#[derive(Debug, Clone, PartialEq)]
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

impl From<&EventKind> for proto::event::Kind {
    fn from(kind: &EventKind) -> Self {
        use proto::event::Kind;
        match *kind {
            EventKind::Collision { pair, distance_m } => Kind::Collision(proto::Collision {
                pair: pair.to_vec(),
                distance_m,
            }),
            EventKind::DeadlineMiss { agent, tick } => {
                Kind::DeadlineMiss(proto::DeadlineMiss { agent, tick })
            }
            EventKind::AgentExit {
                agent,
                code,
                signal,
            } => Kind::AgentExit(proto::AgentExit {
                agent,
                code,
                signal,
            }),
            EventKind::CommandRejected { agent, tick } => {
                Kind::CommandRejected(proto::CommandRejected { agent, tick })
            }
            EventKind::Crash {
                agent,
                cause,
                tick,
                speed_m_s,
                position_m,
            } => Kind::Crash(proto::Crash {
                agent,
                cause: proto::CrashCause::from_name(cause) as i32,
                tick,
                speed_m_s,
                position_m: position_m.to_vec(),
            }),
        }
    }
}
