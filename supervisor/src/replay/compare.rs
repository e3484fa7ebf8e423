//! The comparison of a replayed agent's commands with the recorded ones, tick by tick and
//! bit for bit: plain data in, counts, the first divergence and the largest difference
//! per field out.

use swarm_schemas::wire::{Command, CommandKind};

/// A number of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandField {
    Thrust,
    /// Component 0, 1 or 2 of the torque (thrust and torque) or force (point masses).
    Vector(usize),
}

impl CommandField {
    /// Every number, in the order compared.
    pub const ALL: [CommandField; 4] = [
        CommandField::Thrust,
        CommandField::Vector(0),
        CommandField::Vector(1),
        CommandField::Vector(2),
    ];

    fn of(self, command: &Command) -> f64 {
        match self {
            CommandField::Thrust => command.thrust,
            CommandField::Vector(k) => command.vector[k],
        }
    }
}

impl std::fmt::Display for CommandField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CommandField::Thrust => f.write_str("thrust"),
            CommandField::Vector(k) => write!(f, "vector.{}", ["x", "y", "z"][*k]),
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
    pub largest: [f64; 4],
}

impl CommandComparison {
    /// Compares the command replayed for `tick` with the recorded one, if there is one.
    pub fn observe(&mut self, tick: u64, replayed: &Command, recorded: Option<&Command>) {
        let Some(recorded) = recorded else {
            self.unrecorded += 1;
            return;
        };
        self.compared += 1;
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
    match kind {
        CommandKind::THRUST_TORQUE => "thrust_torque",
        CommandKind::FORCE => "force",
        _ => "unknown",
    }
}

#[cfg(test)]
mod tests;
