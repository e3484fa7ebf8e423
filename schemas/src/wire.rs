//! Messages exchanged over shared memory between the world and the agents.
//!
//! Every type is `#[repr(C)]`, holds only fixed-size fields and carries a versioned type
//! name, so both ends agree on the layout without serialisation. Vectors are `[f64; 3]`,
//! quaternions `[η, q1, q2, q3]` (scalar first); conversion to nalgebra happens at the
//! edge of the math crates. The in-process runner uses the same types, so the data an
//! agent sees does not depend on the transport.

use iceoryx2::prelude::ZeroCopySend;

/// Simulated time of a tick, in integer nanoseconds.
pub type SimTimeNs = u64;

/// User header of a frame: which tick it is and when.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("swarm.v1.FrameHeader")]
#[repr(C)]
pub struct FrameHeader {
    pub tick: u64,
    pub sim_time_ns: SimTimeNs,
    /// [`FrameHeader::FINAL`] on the last frame of a run, which no agent answers.
    pub flags: u64,
}

impl FrameHeader {
    /// Set on the frame after the last control tick.
    pub const FINAL: u64 = 1;

    /// Whether this is the last frame of the run.
    pub fn is_final(&self) -> bool {
        self.flags & Self::FINAL != 0
    }
}

/// The measured state of one vehicle; a frame is a slice of these in vehicle order.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("swarm.v1.VehicleState")]
#[repr(C)]
pub struct VehicleState {
    /// Earth-frame (NED) position, m.
    pub position: [f64; 3],
    /// Earth-frame velocity, m/s.
    pub velocity: [f64; 3],
    /// Body-to-earth attitude quaternion [η, q1, q2, q3].
    pub attitude: [f64; 4],
    /// Body-frame angular velocity, rad/s.
    pub angular_velocity: [f64; 3],
    pub id: u32,
    pub _reserved: u32,
}

/// What a command asks the vehicle's actuators for. A plain integer rather than a Rust
/// enum: a byte pattern from another process must never be an invalid value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[type_name("swarm.v1.CommandKind")]
#[repr(C)]
pub struct CommandKind(pub u32);

impl CommandKind {
    /// Total thrust T (N) along −z of the body and body torque τ (N m): quadrotors.
    pub const THRUST_TORQUE: CommandKind = CommandKind(0);
    /// Earth-frame force (N): point-mass vehicles.
    pub const FORCE: CommandKind = CommandKind(1);
}

/// One agent's actuator command for one tick.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("swarm.v1.Command")]
#[repr(C)]
pub struct Command {
    /// Tick of the frame the command answers.
    pub tick: u64,
    /// T for [`CommandKind::THRUST_TORQUE`]; unused otherwise.
    pub thrust: f64,
    /// τ (body frame) or the earth-frame force, by `kind`.
    pub vector: [f64; 3],
    pub id: u32,
    pub kind: CommandKind,
}

impl Command {
    /// A quadrotor command.
    pub fn thrust_torque(id: u32, tick: u64, thrust: f64, torque: [f64; 3]) -> Command {
        Command {
            tick,
            thrust,
            vector: torque,
            id,
            kind: CommandKind::THRUST_TORQUE,
        }
    }

    /// A point-mass command.
    pub fn force(id: u32, tick: u64, force: [f64; 3]) -> Command {
        Command {
            tick,
            thrust: 0.0,
            vector: force,
            id,
            kind: CommandKind::FORCE,
        }
    }

    /// Whether every number in it is finite; the world applies no other.
    pub fn is_finite(&self) -> bool {
        self.thrust.is_finite() && self.vector.iter().all(|x| x.is_finite())
    }
}

/// What an agent's controller computed at one tick, for the log: tracking errors and the
/// virtual controls. Fields a controller does not have stay zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("swarm.v1.Telemetry")]
#[repr(C)]
pub struct Telemetry {
    /// Tick of the frame the step answered.
    pub tick: u64,
    /// p_e = p − p_d, m.
    pub position_error: [f64; 3],
    /// v_e = v − α_v, m/s.
    pub velocity_error: [f64; 3],
    /// ψ − ψ_d, wrapped, rad.
    pub heading_error: f64,
    /// Rotation angle of Q_e, rad.
    pub attitude_error: f64,
    /// The virtual control F as demanded, before the thrust limits, m/s².
    pub demanded_force: [f64; 3],
    /// F after the limits, m/s².
    pub force: [f64; 3],
    /// Σ_j β′_ij p_ij, the avoidance part of Ω.
    pub avoidance: [f64; 3],
    /// Neighbours inside the sensing radius.
    pub neighbours: u32,
    pub id: u32,
}
