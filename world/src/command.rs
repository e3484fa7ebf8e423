//! Why the world refuses a command. A refused command never reaches the state; the
//! vehicle keeps its last accepted one.

use std::fmt;

use swarm_schemas::wire::CommandKind;

/// The reason a command was not applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandRejected {
    /// The id names no vehicle of this world.
    UnknownVehicle { id: u32, vehicle_count: usize },
    /// The vehicle's model takes another kind of command.
    WrongKind {
        id: u32,
        kind: CommandKind,
        expected: CommandKind,
    },
    /// The thrust or a vector component is NaN or infinite.
    NotFinite {
        id: u32,
        thrust: f64,
        vector: [f64; 3],
    },
}

impl CommandRejected {
    /// The vehicle id the command named.
    pub fn id(&self) -> u32 {
        match *self {
            CommandRejected::UnknownVehicle { id, .. }
            | CommandRejected::WrongKind { id, .. }
            | CommandRejected::NotFinite { id, .. } => id,
        }
    }
}

impl fmt::Display for CommandRejected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            CommandRejected::UnknownVehicle { id, vehicle_count } => write!(
                f,
                "vehicle {id}: no such vehicle, the world has {vehicle_count} (ids 0 to {})",
                vehicle_count.saturating_sub(1)
            ),
            CommandRejected::WrongKind { id, kind, expected } => write!(
                f,
                "vehicle {id}: its model takes {} commands, not {}",
                KindName(expected),
                KindName(kind)
            ),
            CommandRejected::NotFinite { id, thrust, vector } => write!(
                f,
                "vehicle {id}: command has non-finite numbers (thrust {thrust}, vector {vector:?})"
            ),
        }
    }
}

impl std::error::Error for CommandRejected {}

/// A command kind as a user reads it.
struct KindName(CommandKind);

impl fmt::Display for KindName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            CommandKind::THRUST_TORQUE => f.write_str("thrust-torque"),
            CommandKind::FORCE => f.write_str("force"),
            CommandKind(other) => write!(f, "unknown kind {other}"),
        }
    }
}

#[cfg(test)]
mod tests;
