//! The comparison of a replayed agent's commands with the recorded ones, tick by tick and
//! bit for bit: plain data in, counts, the first divergence and the largest difference
//! per field out.

use swarm_schemas::wire::{Command, CommandKind};

/// A number of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandField {
    Thrust,
    /// Component 0, 1 or 2 of the command's vector: torque, force, rates, velocity or
    /// position, by kind.
    Vector(usize),
    /// Component 0 to 3 ([η, q1, q2, q3]) of an attitude setpoint.
    Attitude(usize),
    /// The heading of a velocity or position setpoint.
    Yaw,
}

impl CommandField {
    /// Every number, in the order compared.
    pub const ALL: [CommandField; 9] = [
        CommandField::Thrust,
        CommandField::Vector(0),
        CommandField::Vector(1),
        CommandField::Vector(2),
        CommandField::Attitude(0),
        CommandField::Attitude(1),
        CommandField::Attitude(2),
        CommandField::Attitude(3),
        CommandField::Yaw,
    ];

    fn of(self, command: &Command) -> f64 {
        match self {
            CommandField::Thrust => command.thrust,
            CommandField::Vector(k) => command.vector[k],
            CommandField::Attitude(k) => command.attitude[k],
            CommandField::Yaw => command.yaw,
        }
    }

    /// The field's unit in a command of `kind` (empty for a quaternion's component), or
    /// `None` if commands of that kind leave it unused.
    pub fn unit(self, kind: CommandKind) -> Option<&'static str> {
        match (self, kind) {
            (
                CommandField::Thrust,
                CommandKind::THRUST_TORQUE
                | CommandKind::THRUST_ATTITUDE
                | CommandKind::THRUST_RATES,
            ) => Some("N"),
            (CommandField::Vector(_), CommandKind::THRUST_TORQUE) => Some("N m"),
            (CommandField::Vector(_), CommandKind::FORCE) => Some("N"),
            (CommandField::Vector(_), CommandKind::THRUST_RATES) => Some("rad/s"),
            (CommandField::Vector(_), CommandKind::VELOCITY) => Some("m/s"),
            (CommandField::Vector(_), CommandKind::POSITION) => Some("m"),
            (CommandField::Attitude(_), CommandKind::THRUST_ATTITUDE) => Some(""),
            (CommandField::Yaw, CommandKind::VELOCITY | CommandKind::POSITION) => Some("rad"),
            _ => None,
        }
    }
}

impl std::fmt::Display for CommandField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CommandField::Thrust => f.write_str("thrust"),
            CommandField::Vector(k) => write!(f, "vector.{}", ["x", "y", "z"][*k]),
            CommandField::Attitude(k) => write!(f, "attitude.{}", ["w", "x", "y", "z"][*k]),
            CommandField::Yaw => f.write_str("yaw"),
        }
    }
}

/// What differs in a command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandMismatch {
    Kind {
        recorded: CommandKind,
        replayed: CommandKind,
    },
    Value {
        field: CommandField,
        recorded: f64,
        replayed: f64,
    },
}

/// The first tick whose command differs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandDivergence {
    pub tick: u64,
    pub mismatch: CommandMismatch,
}

/// What the comparison found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CommandComparison {
    /// Ticks with both a replayed and a recorded command.
    pub compared: u64,
    /// Replayed ticks without a recorded command: lost or still in flight on a command
    /// link, refused by the world, or not answered in time.
    pub unrecorded: u64,
    /// Ticks of the first and the last compared command.
    pub ticks: Option<(u64, u64)>,
    pub first: Option<CommandDivergence>,
    /// Largest absolute difference per field, in [`CommandField::ALL`]'s order.
    pub largest: [f64; 9],
    /// The kind of the first compared recorded command: which fields the report shows.
    pub kind: Option<CommandKind>,
}

impl CommandComparison {
    /// Compares the command replayed for `tick` with the recorded one, if there is one.
    pub fn observe(&mut self, tick: u64, replayed: &Command, recorded: Option<&Command>) {
        let Some(recorded) = recorded else {
            self.unrecorded += 1;
            return;
        };
        self.compared += 1;
        self.kind.get_or_insert(recorded.kind);
        self.ticks = Some((self.ticks.map_or(tick, |(first, _)| first), tick));
        let mut mismatch = (recorded.kind != replayed.kind).then_some(CommandMismatch::Kind {
            recorded: recorded.kind,
            replayed: replayed.kind,
        });
        for (k, field) in CommandField::ALL.into_iter().enumerate() {
            let (a, b) = (field.of(recorded), field.of(replayed));
            self.largest[k] = self.largest[k].max((a - b).abs());
            if a.to_bits() != b.to_bits() {
                mismatch.get_or_insert(CommandMismatch::Value {
                    field,
                    recorded: a,
                    replayed: b,
                });
            }
        }
        if self.first.is_none() {
            self.first = mismatch.map(|mismatch| CommandDivergence { tick, mismatch });
        }
    }

    pub fn identical(&self) -> bool {
        self.first.is_none()
    }
}

/// A command kind's name, as `/command` writes it.
pub fn kind_name(kind: CommandKind) -> &'static str {
    kind.name().unwrap_or("unknown")
}

#[cfg(test)]
mod tests;
