//! Messages exchanged over shared memory between the world and the agents.
//!
//! Every type is `#[repr(C)]`, holds only fixed-size fields and carries a versioned type
//! name (`swarm.v2.<Type>`, given in [`crate::wire_layout`], which also marks each one
//! zero-copy for iceoryx2 with the `zero-copy` feature), so both ends agree on the layout
//! without serialisation. Vectors are `[f64; 3]`,
//! quaternions `[η, q1, q2, q3]` (scalar first); conversion to nalgebra happens at the
//! edge of the math crates. The in-process runner uses the same types, so the data an
//! agent sees does not depend on the transport.

/// Simulated time of a tick, in integer nanoseconds.
pub type SimTimeNs = u64;

mod command;
pub use command::{AppliedCommand, Command, CommandFate, CommandKind, SentCommand};

/// User header of a frame: which tick it is and when.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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

/// A vehicle's state as a state channel of the network layer delivered it to one agent
/// (`[comm.own_state]`, `[comm.neighbour_state]`): the agent perceives it with its age.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct StateDelivery {
    /// When the world sent it: the time of the frame it was measured in.
    pub sent_ns: SimTimeNs,
    /// The sender's state then (its `id` names the sender).
    pub state: VehicleState,
}

/// The world truth of one vehicle at one instant, which its agent never sees; serialised
/// as it is logged on `/truth`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
#[repr(C)]
pub struct VehicleTruth {
    /// d_v, m/s² (earth frame).
    pub velocity_disturbance: [f64; 3],
    /// d_ω, rad/s² (body frame).
    pub angular_disturbance: [f64; 3],
    /// True mass, kg.
    pub mass_kg: f64,
    /// True principal moments of inertia, kg m² (zero for a point mass).
    pub inertia_kg_m2: [f64; 3],
    pub id: u32,
    #[serde(skip)]
    pub _reserved: u32,
}

/// What an agent's controller computed at one tick, for the log: tracking errors and the
/// virtual controls. Fields a controller does not have stay zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
    /// The controller's estimate of its linear velocity (observers), m/s.
    pub velocity_estimate: [f64; 3],
    /// Estimate of d_v, m/s².
    pub velocity_disturbance_estimate: [f64; 3],
    /// Estimate of d_ω, rad/s².
    pub angular_disturbance_estimate: [f64; 3],
    /// Estimate of 1/m (adaptive controllers), 1/kg.
    pub inverse_mass_estimate: f64,
    /// Estimate of diag(J)⁻¹ (adaptive controllers), 1/(kg m²).
    pub inverse_inertia_estimate: [f64; 3],
    /// Neighbours inside the sensing radius.
    pub neighbours: u32,
    pub id: u32,
    /// A follower's link to its leader at this step.
    pub leader_link: LeaderLink,
}

/// How a follower knew its leader at one step (thesis §4.5/§4.6 assume it always does).
/// A plain integer, like [`CommandKind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(C)]
pub struct LeaderLink(pub u32);

impl LeaderLink {
    /// Not a follower (a leader, or a virtual-structure vehicle).
    pub const NONE: LeaderLink = LeaderLink(0);
    /// A fresh beacon from inside the sensing radius.
    pub const IN_RANGE: LeaderLink = LeaderLink(1);
    /// No usable beacon: the follower holds the leader's last known position, and after
    /// a while steers by the leader's planned reference.
    pub const HELD: LeaderLink = LeaderLink(2);
    /// No beacon yet: the follower waits where it stands.
    pub const NEVER_SEEN: LeaderLink = LeaderLink(3);
}

/// What a group leader publishes after each step for its followers: its measured state,
/// the acceleration its command produces (estimated from the thrust it applies) and its
/// heading reference, i.e. everything a follower needs for its reference p_L + L_F(t)
/// and that reference's derivatives (thesis §4.5.1, §4.6.1). Followers accept it only
/// from inside their sensing radius and at most [`Beacon::MAX_AGE_S`] old.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct Beacon {
    /// Tick of the frame the leader's step answered.
    pub tick: u64,
    pub sim_time_ns: SimTimeNs,
    /// p_L, m (NED).
    pub position: [f64; 3],
    /// v_L, m/s.
    pub velocity: [f64; 3],
    /// The acceleration the leader's last command asks for, m/s².
    pub acceleration: [f64; 3],
    /// The leader's heading reference ψ_d and its first two derivatives.
    pub heading: [f64; 3],
    /// The leader's vehicle id.
    pub leader: u32,
    /// The follower the world delivered this copy to; [`Beacon::EVERY`] as the leader
    /// sends it.
    pub recipient: u32,
}

impl Beacon {
    /// `recipient` of a beacon not yet addressed to one follower.
    pub const EVERY: u32 = u32::MAX;

    /// A beacon older than this (simulated time) is not used: the link counts as lost.
    /// In lockstep a follower always has the beacon of the previous tick, so scenarios
    /// with groups need a control period of at most half of it (validation).
    pub const MAX_AGE_S: f64 = 0.1;
}

/// What happened, in a [`WorldEvent`]. A plain integer, like [`CommandKind`], so a byte
/// pattern from another process is never an invalid value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub struct WorldEventKind(pub u32);

impl WorldEventKind {
    /// Lockstep: the agent sent no command for the tick within the deadline. From now on
    /// the world does not wait for it, and its vehicle's motors are cut until it answers
    /// again. `value`: the deadline, s.
    pub const DEADLINE_MISS: WorldEventKind = WorldEventKind(1);
    /// The world refused a command (non-finite numbers, wrong kind, unknown vehicle, or a
    /// tick not yet published); the vehicle holds its last command. `value`: the
    /// reason, one of the `WorldEvent::REJECTED_*` codes.
    pub const COMMAND_REJECTED: WorldEventKind = WorldEventKind(2);
    /// Lockstep: an agent that had missed a deadline answered the current frame again and
    /// is waited for from now on. `value`: ticks it was away.
    pub const AGENT_RETURNED: WorldEventKind = WorldEventKind(3);
    /// The agent had not connected when the world's startup wait ended. The run starts
    /// anyway; in lockstep the world waits for it at tick 0 like for any agent (so a
    /// `DEADLINE_MISS` follows unless it connects in time). Sent before frame 0. `value`:
    /// the startup wait, s.
    pub const AGENT_ABSENT_AT_START: WorldEventKind = WorldEventKind(4);
    /// No command of the agent's had taken effect for the `[comm.failsafe]` time, and the
    /// failsafe acted (its action applies until a command arrives again). `value`: the
    /// age of the newest applied command, s.
    pub const FAILSAFE: WorldEventKind = WorldEventKind(5);
    /// A number of the vehicle turned NaN or infinite for the first time: in a command
    /// (which the world refused) or in its state after a control period. Sent once per
    /// vehicle; `tick` is the frame the world was at (for a state, the first frame that
    /// shows it). `value`: the first such field, its index in
    /// [`WorldEvent::NOT_FINITE_FIELDS`].
    pub const NOT_FINITE: WorldEventKind = WorldEventKind(6);
    /// The Zenoh gateway refused messages that claimed to be the agent's (`agent`) but
    /// did not carry its key, or named another vehicle inside, or did not decode: a
    /// stranger, or another vehicle's agent. `value`: how many so far this run (a later
    /// event's count includes an earlier one's). Sent by the gateway, at most every
    /// 50 ms per vehicle; `tick` is the newest frame it had sent.
    pub const UPLINK_REFUSED: WorldEventKind = WorldEventKind(7);
}

/// Something the world noticed about one agent, for the log.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct WorldEvent {
    /// Tick of the frame the world was at.
    pub tick: u64,
    /// Simulated time of that frame.
    pub sim_time_ns: SimTimeNs,
    pub kind: WorldEventKind,
    /// The agent (vehicle id) it concerns; for a rejected command, the id it named.
    pub agent: u32,
    /// Detail, by `kind` (see [`WorldEventKind`]).
    pub value: f64,
}

impl WorldEvent {
    /// [`WorldEventKind::COMMAND_REJECTED`]: the id names no vehicle.
    pub const REJECTED_UNKNOWN_VEHICLE: f64 = 1.0;
    /// [`WorldEventKind::COMMAND_REJECTED`]: the vehicle's model takes no command of
    /// that kind.
    pub const REJECTED_WRONG_KIND: f64 = 2.0;
    /// [`WorldEventKind::COMMAND_REJECTED`]: NaN or infinity in the command.
    pub const REJECTED_NOT_FINITE: f64 = 3.0;
    /// [`WorldEventKind::COMMAND_REJECTED`]: it answers a frame the world has not published.
    pub const REJECTED_FUTURE_TICK: f64 = 4.0;
    /// [`WorldEventKind::COMMAND_REJECTED`]: an attitude setpoint of zero length.
    pub const REJECTED_NO_ROTATION: f64 = 5.0;
    /// [`WorldEventKind::NOT_FINITE`]: the fields a `value` names, commands' first, then
    /// the state's, then the setpoint fields added later (numbers once given stay).
    pub const NOT_FINITE_FIELDS: [&'static str; 10] = [
        "command thrust",
        "command vector x",
        "command vector y",
        "command vector z",
        "position",
        "velocity",
        "attitude",
        "angular velocity",
        "command attitude",
        "command yaw",
    ];

    /// The field a [`WorldEventKind::NOT_FINITE`] event names.
    pub fn not_finite_field(&self) -> &'static str {
        Self::NOT_FINITE_FIELDS
            .get(self.value as usize)
            .copied()
            .unwrap_or("a field unknown to this version")
    }
}

/// Why the world counts a vehicle as crashed, in a [`Crash`]. A plain integer, like
/// [`CommandKind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C)]
pub struct CrashCause(pub u32);

impl CrashCause {
    /// It touched the ground faster than the scenario's landing speed.
    pub const GROUND_IMPACT: CrashCause = CrashCause(1);
    /// It tipped past 90°: its thrust axis pointed below the horizon.
    pub const TIPPED: CrashCause = CrashCause(2);
    /// It left the world's bounds.
    pub const OUT_OF_BOUNDS: CrashCause = CrashCause(3);

    /// Its name in the summary and the log: `ground_impact`, `tipped`, `out_of_bounds`.
    pub fn name(self) -> &'static str {
        match self {
            CrashCause::GROUND_IMPACT => "ground_impact",
            CrashCause::TIPPED => "tipped",
            CrashCause::OUT_OF_BOUNDS => "out_of_bounds",
            _ => "unknown",
        }
    }
}

/// The first crash of one vehicle, as the world found it after a physics step. The
/// world goes on simulating the vehicle as before; only this first crash is reported.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Crash {
    /// The first frame that shows it: the end of the control period it happened in.
    pub tick: u64,
    /// End of the physics step that found it (at most the frame's time).
    pub sim_time_ns: SimTimeNs,
    /// Where the vehicle was then (NED), m; for a ground impact, where it hit.
    pub position: [f64; 3],
    /// For a ground impact, the downward speed at contact; otherwise the vehicle's speed,
    /// m/s.
    pub speed_m_s: f64,
    pub id: u32,
    pub cause: CrashCause,
}

/// Count and percentiles of one latency, in nanoseconds (wall or simulated, as the field
/// that holds it says). Percentiles come from a log-linear histogram and are exact below
/// 64 ns and within 1/32 above; `max_ns` is exact. All zero when `count` is zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(C)]
pub struct LatencyStats {
    pub count: u64,
    pub p50_ns: u64,
    pub p99_ns: u64,
    pub max_ns: u64,
}

/// What links did with the messages handed to them: the counts every report of the
/// network layer shares (the world's per-channel [`LinkStats`], the per-vehicle
/// [`AgentLinkStats`], the summary's channels and vehicles, the recording's `/comm`). In
/// `summary.json` its fields stand in place of the struct that holds it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[repr(C)]
pub struct LinkCounts {
    /// Messages handed to the links.
    pub sent: u64,
    /// Messages that took effect: commands applied, beacons and states delivered.
    pub delivered: u64,
    /// Lost at random (loss, bursts, range).
    pub lost: u64,
    /// Not sent: above the link's rate.
    pub rate_limited: u64,
    /// Sent inside a blackout.
    pub blackout: u64,
}

impl LinkCounts {
    /// Lost, rate-limited or blacked out: sent but never delivered.
    pub fn dropped(&self) -> u64 {
        self.lost + self.rate_limited + self.blackout
    }
}

/// What the links of one channel did over a run (module `swarm_network`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(C)]
pub struct LinkStats {
    pub counts: LinkCounts,
    /// Age of each delivered message when it took effect, simulated ns.
    pub age: LatencyStats,
}

/// What one channel's links did for one vehicle so far: its commands sent, or the
/// beacons and states addressed to it. Published as a slice (every vehicle, every
/// channel) every [`AgentLinkStats::PERIOD_S`] of simulated time and with the final frame,
/// in runs with `[comm]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(C)]
pub struct AgentLinkStats {
    pub vehicle: u32,
    /// The [`Channel`](crate::channel::Channel)'s number.
    pub channel: u32,
    pub counts: LinkCounts,
    /// Mean and largest age of the delivered messages when they took effect, ns.
    pub age_mean_ns: u64,
    pub age_max_ns: u64,
}

impl AgentLinkStats {
    /// How often the counts are published, simulated seconds.
    pub const PERIOD_S: f64 = 0.1;
}

/// What the world counted over a whole run; published once, just before the final frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct WorldStats {
    /// Control ticks integrated.
    pub ticks: u64,
    /// Simulated time at the end.
    pub sim_time_ns: SimTimeNs,
    /// Wall time from frame 0 to the final frame.
    pub wall_time_ns: u64,
    /// [`WorldStats::LOCKSTEP`] or [`WorldStats::REALTIME`].
    pub clock: u32,
    pub _reserved: u32,
    /// Realtime speed (simulated seconds per wall second); 0 in lockstep.
    pub speed: f64,
    /// Commands that reached a vehicle.
    pub commands_applied: u64,
    /// Commands refused (see [`WorldEventKind::COMMAND_REJECTED`]).
    pub commands_rejected: u64,
    /// Commands that answered an older frame than the current one. Lockstep discards
    /// them; realtime applies them unless the agent's newer command is already held.
    pub commands_late: u64,
    /// (agent, tick) pairs without a command for the tick in time: in lockstep, none by
    /// the end of the tick's wait (deadline misses and ticks of agents not waited for);
    /// in realtime, no new command from the agent during the tick's period.
    pub commands_missing: u64,
    /// Realtime: of `commands_missing`, those of a frame the world published more than
    /// half a period after its due time (its own wake-up or work ran late), which left
    /// the agent less than half the period to answer.
    pub commands_missing_late_frame: u64,
    /// Lockstep deadline misses ([`WorldEventKind::DEADLINE_MISS`] events).
    pub deadline_misses: u64,
    /// Realtime: frames published late because the world fell behind the wall clock.
    pub overruns: u64,
    /// Lockstep, per tick: wall time from starting to publish the frame to holding a
    /// command of that tick from every agent waited for (or to the deadline), ns.
    pub lockstep_latency: LatencyStats,
    /// Realtime, per applied command: simulated time at application minus simulated time
    /// of the frame it answers, ns.
    pub command_age: LatencyStats,
    /// Realtime, per frame: wall time from its due time to its publication, ns: how late
    /// the world itself keeps its clock.
    pub frame_lateness: LatencyStats,
    /// The channels of the network layer.
    pub command_link: LinkStats,
    pub beacon_link: LinkStats,
    pub own_state_link: LinkStats,
    pub neighbour_state_link: LinkStats,
    /// Failsafe actions taken ([`WorldEventKind::FAILSAFE`] events).
    pub failsafes: u64,
}

impl WorldStats {
    /// The world waited for every agent's command each tick.
    pub const LOCKSTEP: u32 = 0;
    /// The world ran on the wall clock.
    pub const REALTIME: u32 = 1;
}
