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
    /// A number of the command (thrust, vector, a setpoint's attitude or yaw) is NaN or
    /// infinite.
    NotFinite {
        id: u32,
        thrust: f64,
        vector: [f64; 3],
        attitude: [f64; 4],
        yaw: f64,
    },
    /// An attitude setpoint of zero length, which names no rotation.
    NoRotation { id: u32, attitude: [f64; 4] },
}

impl CommandRejected {
    /// The vehicle id the command named.
    pub fn id(&self) -> u32 {
        match *self {
            CommandRejected::UnknownVehicle { id, .. }
            | CommandRejected::WrongKind { id, .. }
            | CommandRejected::NotFinite { id, .. }
            | CommandRejected::NoRotation { id, .. } => id,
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
            CommandRejected::WrongKind { id, kind, expected } => {
                let takes = match expected {
                    CommandKind::THRUST_TORQUE => {
                        "thrust-torque commands or a setpoint (thrust-attitude, thrust-rates, velocity, position)"
                    }
                    _ => "force commands",
                };
                write!(
                    f,
                    "vehicle {id}: its model takes {takes}, not {}",
                    KindName(kind)
                )
            }
            CommandRejected::NotFinite {
                id,
                thrust,
                vector,
                attitude,
                yaw,
            } => {
                write!(
                    f,
                    "vehicle {id}: command has non-finite numbers (thrust {thrust}, vector {vector:?}"
                )?;
                // A setpoint's fields, when they are what is wrong or in use.
                if attitude != [1.0, 0.0, 0.0, 0.0] {
                    write!(f, ", attitude {attitude:?}")?;
                }
                if yaw != 0.0 {
                    write!(f, ", yaw {yaw}")?;
                }
                f.write_str(")")
            }
            CommandRejected::NoRotation { id, attitude } => write!(
                f,
                "vehicle {id}: attitude setpoint {attitude:?} has zero length and names no rotation"
            ),
        }
    }
}

impl std::error::Error for CommandRejected {}

/// A command kind as a user reads it.
struct KindName(CommandKind);

impl fmt::Display for KindName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0.name() {
            Some(name) => f.write_str(&name.replace('_', "-")),
            None => write!(f, "unknown kind {}", self.0.0),
        }
    }
}

#[cfg(test)]
mod tests;
