//! The commands an agent sends and what became of them: the command kinds (actuator
//! commands and the setpoints of a vehicle's onboard loop), the command itself, and the
//! world's records of one as applied and as sent. Re-exported by the `wire` module.

use super::SimTimeNs;

/// What a command asks the vehicle's actuators for. A plain integer rather than a Rust
/// enum: a byte pattern from another process must never be an invalid value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub struct CommandKind(pub u32);

impl CommandKind {
    /// Total thrust T (N) along −z of the body and body torque τ (N m): quadrotors.
    pub const THRUST_TORQUE: CommandKind = CommandKind(0);
    /// Earth-frame force (N): point-mass vehicles.
    pub const FORCE: CommandKind = CommandKind(1);
    /// Total thrust T (N) and an attitude Q_d for the vehicle's onboard attitude loop to
    /// hold: quadrotors (the world's `onboard` module).
    pub const THRUST_ATTITUDE: CommandKind = CommandKind(2);
    /// Total thrust T (N) and body rates ω_d (rad/s) for the onboard rate loop.
    pub const THRUST_RATES: CommandKind = CommandKind(3);
    /// An earth-frame velocity v_d (m/s) and heading ψ_d for the onboard velocity loop.
    pub const VELOCITY: CommandKind = CommandKind(4);
    /// An earth-frame position p_d (m) and heading ψ_d for the onboard position loop.
    pub const POSITION: CommandKind = CommandKind(5);

    /// Every kind, in number order.
    pub const ALL: [CommandKind; 6] = [
        CommandKind::THRUST_TORQUE,
        CommandKind::FORCE,
        CommandKind::THRUST_ATTITUDE,
        CommandKind::THRUST_RATES,
        CommandKind::VELOCITY,
        CommandKind::POSITION,
    ];

    /// The kind's name as a scenario file and the recording write it (`thrust_torque`,
    /// …), `None` for a number no kind has.
    pub fn name(self) -> Option<&'static str> {
        Some(match self {
            CommandKind::THRUST_TORQUE => "thrust_torque",
            CommandKind::FORCE => "force",
            CommandKind::THRUST_ATTITUDE => "thrust_attitude",
            CommandKind::THRUST_RATES => "thrust_rates",
            CommandKind::VELOCITY => "velocity",
            CommandKind::POSITION => "position",
            _ => return None,
        })
    }

    /// Whether a vehicle's onboard loop, not the command itself, decides its torque.
    pub fn is_setpoint(self) -> bool {
        matches!(
            self,
            CommandKind::THRUST_ATTITUDE
                | CommandKind::THRUST_RATES
                | CommandKind::VELOCITY
                | CommandKind::POSITION
        )
    }
}

/// One agent's actuator command for one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Command {
    /// Tick of the frame the command answers.
    pub tick: u64,
    /// T, N, for [`CommandKind::THRUST_TORQUE`], [`CommandKind::THRUST_ATTITUDE`] and
    /// [`CommandKind::THRUST_RATES`]; 0 otherwise.
    pub thrust: f64,
    /// By `kind`: τ (body, N m), the earth-frame force (N), ω_d (body, rad/s), v_d
    /// (earth, m/s) or p_d (earth, m); zero for [`CommandKind::THRUST_ATTITUDE`].
    pub vector: [f64; 3],
    /// Q_d [η, q1, q2, q3] for [`CommandKind::THRUST_ATTITUDE`] (any non-zero length: the
    /// world normalises it); [1, 0, 0, 0] otherwise.
    pub attitude: [f64; 4],
    /// ψ_d, rad, for [`CommandKind::VELOCITY`] and [`CommandKind::POSITION`]; 0 otherwise.
    pub yaw: f64,
    pub id: u32,
    pub kind: CommandKind,
}

impl Command {
    /// The quaternion of no rotation, the `attitude` of every kind but
    /// [`CommandKind::THRUST_ATTITUDE`].
    pub const LEVEL: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

    fn of(kind: CommandKind, id: u32, tick: u64, thrust: f64, vector: [f64; 3]) -> Command {
        Command {
            tick,
            thrust,
            vector,
            attitude: Command::LEVEL,
            yaw: 0.0,
            id,
            kind,
        }
    }

    /// A quadrotor command: thrust T (N) and body torque τ (N m).
    pub fn thrust_torque(id: u32, tick: u64, thrust: f64, torque: [f64; 3]) -> Command {
        Command::of(CommandKind::THRUST_TORQUE, id, tick, thrust, torque)
    }

    /// A point-mass command: an earth-frame force (N).
    pub fn force(id: u32, tick: u64, force: [f64; 3]) -> Command {
        Command::of(CommandKind::FORCE, id, tick, 0.0, force)
    }

    /// A quadrotor setpoint: thrust T (N) and the attitude Q_d [η, q1, q2, q3] the onboard
    /// loop holds.
    pub fn thrust_attitude(id: u32, tick: u64, thrust: f64, attitude: [f64; 4]) -> Command {
        Command {
            attitude,
            ..Command::of(CommandKind::THRUST_ATTITUDE, id, tick, thrust, [0.0; 3])
        }
    }

    /// A quadrotor setpoint: thrust T (N) and the body rates ω_d (rad/s) the onboard loop
    /// holds.
    pub fn thrust_rates(id: u32, tick: u64, thrust: f64, rates: [f64; 3]) -> Command {
        Command::of(CommandKind::THRUST_RATES, id, tick, thrust, rates)
    }

    /// A quadrotor setpoint: the earth-frame velocity v_d (m/s) and heading ψ_d (rad) the
    /// onboard loop holds.
    pub fn velocity(id: u32, tick: u64, velocity: [f64; 3], yaw: f64) -> Command {
        Command {
            yaw,
            ..Command::of(CommandKind::VELOCITY, id, tick, 0.0, velocity)
        }
    }

    /// A quadrotor setpoint: the earth-frame position p_d (m) and heading ψ_d (rad) the
    /// onboard loop flies to and holds.
    pub fn position(id: u32, tick: u64, position: [f64; 3], yaw: f64) -> Command {
        Command {
            yaw,
            ..Command::of(CommandKind::POSITION, id, tick, 0.0, position)
        }
    }

    /// Whether every number in it is finite; the world applies no other.
    pub fn is_finite(&self) -> bool {
        self.thrust.is_finite()
            && self.yaw.is_finite()
            && self.vector.iter().all(|x| x.is_finite())
            && self.attitude.iter().all(|x| x.is_finite())
    }
}

/// A command as the world applied it: when it took effect, for the log.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct AppliedCommand {
    /// Tick of the control period it first acts on.
    pub applied_tick: u64,
    /// Simulated time it was applied at: the tick's start in lockstep, the wall clock's
    /// simulated time in realtime.
    pub applied_time_ns: SimTimeNs,
    pub command: Command,
}

/// What became of a command the world took in ([`SentCommand::fate`]): its link carried
/// or dropped it, or it never reached a link. A plain integer, like [`CommandKind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub struct CommandFate(pub u32);

impl CommandFate {
    /// Its link carries it, due at [`SentCommand::due_time_ns`]; the world applies it
    /// then (unless it refuses it: non-finite, wrong kind).
    pub const DELIVERED: CommandFate = CommandFate(0);
    /// Lost on its link at random (`loss`, `burst`, `range_loss`).
    pub const LOST: CommandFate = CommandFate(1);
    /// Not carried: sooner than 1/`rate_hz` after the last command its link carried.
    pub const RATE_LIMITED: CommandFate = CommandFate(2);
    /// Sent inside a blackout of its link.
    pub const BLACKOUT: CommandFate = CommandFate(3);
    /// Lockstep: it answered a tick the world had already left (its agent had missed the
    /// deadline), so it was discarded before its link.
    pub const LATE: CommandFate = CommandFate(4);
    /// It answered a frame not yet published: refused before its link.
    pub const FUTURE: CommandFate = CommandFate(5);
    /// Realtime: a newer command of its agent was held already; dropped before its link.
    pub const SUPERSEDED: CommandFate = CommandFate(6);
    /// Its id names no vehicle, so it has no link: the world was handed it and refused it.
    pub const NO_LINK: CommandFate = CommandFate(7);
}

/// A command as an agent sent it and the world took it in, with what the network layer
/// did with it: for the log (runs with `[comm]`), so that a delayed, lost or reordered
/// command can be told from the applied ones ([`AppliedCommand`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct SentCommand {
    /// Simulated time the world took it in and handed it to its link: the tick's start in
    /// lockstep, the wall clock's simulated time in realtime.
    pub sent_time_ns: SimTimeNs,
    /// [`CommandFate::DELIVERED`]: when its link delivers it; 0 otherwise.
    pub due_time_ns: SimTimeNs,
    /// As the agent sent it: `command.tick` is the frame it was computed for.
    pub command: Command,
    pub fate: CommandFate,
    pub _reserved: u32,
}
