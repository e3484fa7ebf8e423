//! swarm's own channels as protobuf messages (package `swarm`): [`prost`] types with
//! explicit tags, and their conversions from and to the wire types of
//! [`swarm_schemas::wire`]. The descriptor that a recording carries for them is built in
//! `descriptor` from the same numbers; the recorder's tests check the two agree.
//!
//! A tag, once released, keeps its field for good: files recorded today must decode with
//! tomorrow's code and with the schema they carry. A field may be added under a new tag;
//! a field dropped leaves its tag unused. Field names and units are those of the JSON
//! recordings before them (`position`, `age_mean_ms`, …). Vectors are `repeated double`
//! (packed), three or four numbers as in the wire types; proto3 leaves a zero scalar out,
//! which decodes as zero. Enumerations keep the wire types' numbers, so a value this
//! version does not know survives as its number.

use swarm_schemas::wire;

/// A repeated field decoded with another length than its wire array's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("field `{field}` holds {len} numbers, not {expected}")]
pub struct WrongLength {
    pub field: &'static str,
    pub len: usize,
    pub expected: usize,
}

fn array<const N: usize>(field: &'static str, v: &[f64]) -> Result<[f64; N], WrongLength> {
    v.try_into().map_err(|_| WrongLength {
        field,
        len: v.len(),
        expected: N,
    })
}

/// Overwrites `dst` with `src`, keeping its allocation.
fn set(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// Overwrites `dst` with `src`, keeping its allocation.
fn set_text(dst: &mut String, src: &str) {
    dst.clear();
    dst.push_str(src);
}

/// `/frame` (`swarm.Frame`): one frame of the world, every vehicle.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Frame {
    /// Control tick.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// Simulated time, ns.
    #[prost(uint64, tag = "2")]
    pub sim_time_ns: u64,
    /// In vehicle order.
    #[prost(message, repeated, tag = "3")]
    pub vehicles: Vec<VehicleState>,
}

impl Frame {
    /// Overwrites this message with a frame, reusing its vectors.
    pub fn set(&mut self, header: &wire::FrameHeader, states: &[wire::VehicleState]) {
        self.tick = header.tick;
        self.sim_time_ns = header.sim_time_ns;
        self.vehicles.truncate(states.len());
        self.vehicles
            .resize_with(states.len(), VehicleState::default);
        for (m, s) in self.vehicles.iter_mut().zip(states) {
            m.set(s);
        }
    }

    /// The frame's states as the wire carries them.
    pub fn states(&self) -> Result<Vec<wire::VehicleState>, WrongLength> {
        self.vehicles
            .iter()
            .map(wire::VehicleState::try_from)
            .collect()
    }
}

/// One vehicle's measured state in a [`Frame`]. Earth frame NED, body FRD.
#[derive(Clone, PartialEq, prost::Message)]
pub struct VehicleState {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// Earth-frame (NED) position, m.
    #[prost(double, repeated, tag = "2")]
    pub position: Vec<f64>,
    /// Earth-frame (NED) velocity, m/s.
    #[prost(double, repeated, tag = "3")]
    pub velocity: Vec<f64>,
    /// Body-to-earth quaternion [w, x, y, z] (scalar first).
    #[prost(double, repeated, tag = "4")]
    pub attitude: Vec<f64>,
    /// Body-frame (FRD) angular velocity, rad/s.
    #[prost(double, repeated, tag = "5")]
    pub angular_velocity: Vec<f64>,
}

impl VehicleState {
    fn set(&mut self, s: &wire::VehicleState) {
        self.id = s.id;
        set(&mut self.position, &s.position);
        set(&mut self.velocity, &s.velocity);
        set(&mut self.attitude, &s.attitude);
        set(&mut self.angular_velocity, &s.angular_velocity);
    }
}

impl From<&wire::VehicleState> for VehicleState {
    fn from(s: &wire::VehicleState) -> Self {
        let mut m = VehicleState::default();
        m.set(s);
        m
    }
}

impl TryFrom<&VehicleState> for wire::VehicleState {
    type Error = WrongLength;
    fn try_from(m: &VehicleState) -> Result<Self, WrongLength> {
        Ok(wire::VehicleState {
            position: array("position", &m.position)?,
            velocity: array("velocity", &m.velocity)?,
            attitude: array("attitude", &m.attitude)?,
            angular_velocity: array("angular_velocity", &m.angular_velocity)?,
            id: m.id,
            _reserved: 0,
        })
    }
}

/// `Command.kind`: the numbers of [`wire::CommandKind`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum CommandKind {
    /// Quadrotor thrust T and body torque.
    ThrustTorque = 0,
    /// Point-mass earth-frame force.
    Force = 1,
}

/// `/command` (`swarm.Command`): one agent's command, as the world applied it.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Command {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// Tick of the frame the command answers.
    #[prost(uint64, tag = "2")]
    pub tick: u64,
    /// A [`CommandKind`].
    #[prost(enumeration = "CommandKind", tag = "3")]
    pub kind: i32,
    /// Total thrust T, N (thrust_torque only).
    #[prost(double, tag = "4")]
    pub thrust: f64,
    /// Body torque, N m (thrust_torque) or earth-frame force, N (force).
    #[prost(double, repeated, tag = "5")]
    pub vector: Vec<f64>,
}

impl Command {
    /// Overwrites this message with `c`, reusing its vector.
    pub fn set(&mut self, c: &wire::Command) {
        self.id = c.id;
        self.tick = c.tick;
        self.kind = c.kind.0 as i32;
        self.thrust = c.thrust;
        set(&mut self.vector, &c.vector);
    }
}

impl From<&wire::Command> for Command {
    fn from(c: &wire::Command) -> Self {
        let mut m = Command::default();
        m.set(c);
        m
    }
}

impl TryFrom<&Command> for wire::Command {
    type Error = WrongLength;
    fn try_from(m: &Command) -> Result<Self, WrongLength> {
        Ok(wire::Command {
            tick: m.tick,
            thrust: m.thrust,
            vector: array("vector", &m.vector)?,
            id: m.id,
            kind: wire::CommandKind(m.kind as u32),
        })
    }
}

/// `SentCommand.fate`: the numbers of [`wire::CommandFate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum CommandFate {
    /// Carried by its link; applied at `due_time_ns` (unless the world refused it).
    Delivered = 0,
    /// Lost on its link at random.
    Lost = 1,
    /// Not carried: above its link's rate.
    RateLimited = 2,
    /// Sent inside a blackout of its link.
    Blackout = 3,
    /// Lockstep: answered a tick the world had left; discarded before its link.
    Late = 4,
    /// Answered a frame not yet published: refused before its link.
    Future = 5,
    /// Realtime: a newer command of its agent was held; dropped before its link.
    Superseded = 6,
    /// Its id names no vehicle: no link, refused by the world.
    NoLink = 7,
}

/// `/command_sent` (`swarm.SentCommand`): one agent's command as it sent it and the world
/// took it in, before the network layer, with what became of it (runs with `[comm]`).
/// Fields 1–5 are those of [`Command`]; the log time is `sent_time_ns`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct SentCommand {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// Tick of the frame the command answers: the one it was computed for.
    #[prost(uint64, tag = "2")]
    pub tick: u64,
    /// A [`CommandKind`].
    #[prost(enumeration = "CommandKind", tag = "3")]
    pub kind: i32,
    /// Total thrust T, N (thrust_torque only).
    #[prost(double, tag = "4")]
    pub thrust: f64,
    /// Body torque, N m (thrust_torque) or earth-frame force, N (force).
    #[prost(double, repeated, tag = "5")]
    pub vector: Vec<f64>,
    /// A [`CommandFate`].
    #[prost(enumeration = "CommandFate", tag = "6")]
    pub fate: i32,
    /// Simulated time the world took it in and handed it to its link, ns.
    #[prost(uint64, tag = "7")]
    pub sent_time_ns: u64,
    /// When its link delivers it, ns; absent unless `fate` is `delivered`.
    #[prost(uint64, optional, tag = "8")]
    pub due_time_ns: Option<u64>,
}

impl SentCommand {
    /// Overwrites this message with `s`, reusing its vector.
    pub fn set(&mut self, s: &wire::SentCommand) {
        let c = &s.command;
        self.id = c.id;
        self.tick = c.tick;
        self.kind = c.kind.0 as i32;
        self.thrust = c.thrust;
        set(&mut self.vector, &c.vector);
        self.fate = s.fate.0 as i32;
        self.sent_time_ns = s.sent_time_ns;
        self.due_time_ns = (s.fate == wire::CommandFate::DELIVERED).then_some(s.due_time_ns);
    }
}

impl From<&wire::SentCommand> for SentCommand {
    fn from(s: &wire::SentCommand) -> Self {
        let mut m = SentCommand::default();
        m.set(s);
        m
    }
}

impl TryFrom<&SentCommand> for wire::SentCommand {
    type Error = WrongLength;
    fn try_from(m: &SentCommand) -> Result<Self, WrongLength> {
        Ok(wire::SentCommand {
            sent_time_ns: m.sent_time_ns,
            due_time_ns: m.due_time_ns.unwrap_or(0),
            command: wire::Command {
                tick: m.tick,
                thrust: m.thrust,
                vector: array("vector", &m.vector)?,
                id: m.id,
                kind: wire::CommandKind(m.kind as u32),
            },
            fate: wire::CommandFate(m.fate as u32),
            _reserved: 0,
        })
    }
}

/// `Telemetry.leader_link`: the numbers of [`wire::LeaderLink`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum LeaderLink {
    /// Not a follower: a leader or a virtual-structure vehicle.
    None = 0,
    /// A fresh beacon from inside the sensing radius.
    InRange = 1,
    /// No usable beacon: the leader's last known position held, then its plan.
    Held = 2,
    /// No beacon yet.
    NeverSeen = 3,
}

/// `/telemetry` (`swarm.Telemetry`): what an agent's controller computed at one tick;
/// fields a controller lacks are zero.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Telemetry {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// Tick of the frame the step answered.
    #[prost(uint64, tag = "2")]
    pub tick: u64,
    /// p_e = p − p_d, m.
    #[prost(double, repeated, tag = "3")]
    pub position_error: Vec<f64>,
    /// v_e = v − α_v, m/s.
    #[prost(double, repeated, tag = "4")]
    pub velocity_error: Vec<f64>,
    /// ψ − ψ_d, wrapped, rad.
    #[prost(double, tag = "5")]
    pub heading_error: f64,
    /// Rotation angle of Q_e, rad.
    #[prost(double, tag = "6")]
    pub attitude_error: f64,
    /// Virtual control F before the thrust limits, m/s².
    #[prost(double, repeated, tag = "7")]
    pub demanded_force: Vec<f64>,
    /// F after the limits, m/s².
    #[prost(double, repeated, tag = "8")]
    pub force: Vec<f64>,
    /// Avoidance part of Ω, Σ_j β′_ij p_ij.
    #[prost(double, repeated, tag = "9")]
    pub avoidance: Vec<f64>,
    /// Estimated linear velocity (observers), m/s.
    #[prost(double, repeated, tag = "10")]
    pub velocity_estimate: Vec<f64>,
    /// Estimate of d_v, m/s².
    #[prost(double, repeated, tag = "11")]
    pub velocity_disturbance_estimate: Vec<f64>,
    /// Estimate of d_ω, rad/s².
    #[prost(double, repeated, tag = "12")]
    pub angular_disturbance_estimate: Vec<f64>,
    /// Estimate of 1/m (adaptive controllers), 1/kg.
    #[prost(double, tag = "13")]
    pub inverse_mass_estimate: f64,
    /// Estimate of diag(J)⁻¹ (adaptive controllers), 1/(kg m²).
    #[prost(double, repeated, tag = "14")]
    pub inverse_inertia_estimate: Vec<f64>,
    /// Neighbours inside the sensing radius.
    #[prost(uint32, tag = "15")]
    pub neighbours: u32,
    /// A [`LeaderLink`].
    #[prost(enumeration = "LeaderLink", tag = "16")]
    pub leader_link: i32,
}

impl Telemetry {
    /// Overwrites this message with `t`, reusing its vectors.
    pub fn set(&mut self, t: &wire::Telemetry) {
        self.id = t.id;
        self.tick = t.tick;
        set(&mut self.position_error, &t.position_error);
        set(&mut self.velocity_error, &t.velocity_error);
        self.heading_error = t.heading_error;
        self.attitude_error = t.attitude_error;
        set(&mut self.demanded_force, &t.demanded_force);
        set(&mut self.force, &t.force);
        set(&mut self.avoidance, &t.avoidance);
        set(&mut self.velocity_estimate, &t.velocity_estimate);
        set(
            &mut self.velocity_disturbance_estimate,
            &t.velocity_disturbance_estimate,
        );
        set(
            &mut self.angular_disturbance_estimate,
            &t.angular_disturbance_estimate,
        );
        self.inverse_mass_estimate = t.inverse_mass_estimate;
        set(
            &mut self.inverse_inertia_estimate,
            &t.inverse_inertia_estimate,
        );
        self.neighbours = t.neighbours;
        self.leader_link = t.leader_link.0 as i32;
    }
}

impl From<&wire::Telemetry> for Telemetry {
    fn from(t: &wire::Telemetry) -> Self {
        let mut m = Telemetry::default();
        m.set(t);
        m
    }
}

impl TryFrom<&Telemetry> for wire::Telemetry {
    type Error = WrongLength;
    fn try_from(m: &Telemetry) -> Result<Self, WrongLength> {
        Ok(wire::Telemetry {
            tick: m.tick,
            position_error: array("position_error", &m.position_error)?,
            velocity_error: array("velocity_error", &m.velocity_error)?,
            heading_error: m.heading_error,
            attitude_error: m.attitude_error,
            demanded_force: array("demanded_force", &m.demanded_force)?,
            force: array("force", &m.force)?,
            avoidance: array("avoidance", &m.avoidance)?,
            velocity_estimate: array("velocity_estimate", &m.velocity_estimate)?,
            velocity_disturbance_estimate: array(
                "velocity_disturbance_estimate",
                &m.velocity_disturbance_estimate,
            )?,
            angular_disturbance_estimate: array(
                "angular_disturbance_estimate",
                &m.angular_disturbance_estimate,
            )?,
            inverse_mass_estimate: m.inverse_mass_estimate,
            inverse_inertia_estimate: array(
                "inverse_inertia_estimate",
                &m.inverse_inertia_estimate,
            )?,
            neighbours: m.neighbours,
            id: m.id,
            leader_link: wire::LeaderLink(m.leader_link as u32),
        })
    }
}

/// `/beacon` (`swarm.Beacon`): what a group leader told one follower after one step, as
/// the world delivered it.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Beacon {
    /// The leader's vehicle id.
    #[prost(uint32, tag = "1")]
    pub leader: u32,
    /// The follower the world delivered it to.
    #[prost(uint32, tag = "2")]
    pub recipient: u32,
    /// Tick of the frame the leader's step answered.
    #[prost(uint64, tag = "3")]
    pub tick: u64,
    /// The leader's position, m (NED).
    #[prost(double, repeated, tag = "4")]
    pub position: Vec<f64>,
    /// The leader's velocity, m/s.
    #[prost(double, repeated, tag = "5")]
    pub velocity: Vec<f64>,
    /// The acceleration its command produces, as the leader estimates it, m/s².
    #[prost(double, repeated, tag = "6")]
    pub acceleration: Vec<f64>,
    /// The leader's heading reference ψ_d and its first two derivatives.
    #[prost(double, repeated, tag = "7")]
    pub heading: Vec<f64>,
    /// Simulated time the leader sent it, ns (the message's log time is its delivery).
    #[prost(uint64, tag = "8")]
    pub sim_time_ns: u64,
}

impl Beacon {
    /// Overwrites this message with `b`, reusing its vectors.
    pub fn set(&mut self, b: &wire::Beacon) {
        self.leader = b.leader;
        self.recipient = b.recipient;
        self.tick = b.tick;
        set(&mut self.position, &b.position);
        set(&mut self.velocity, &b.velocity);
        set(&mut self.acceleration, &b.acceleration);
        set(&mut self.heading, &b.heading);
        self.sim_time_ns = b.sim_time_ns;
    }
}

impl From<&wire::Beacon> for Beacon {
    fn from(b: &wire::Beacon) -> Self {
        let mut m = Beacon::default();
        m.set(b);
        m
    }
}

impl TryFrom<&Beacon> for wire::Beacon {
    type Error = WrongLength;
    fn try_from(m: &Beacon) -> Result<Self, WrongLength> {
        Ok(wire::Beacon {
            tick: m.tick,
            sim_time_ns: m.sim_time_ns,
            position: array("position", &m.position)?,
            velocity: array("velocity", &m.velocity)?,
            acceleration: array("acceleration", &m.acceleration)?,
            heading: array("heading", &m.heading)?,
            leader: m.leader,
            recipient: m.recipient,
        })
    }
}

/// `/truth` (`swarm.Truth`): the world truth of every vehicle at one frame.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Truth {
    /// Control tick.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// In vehicle order.
    #[prost(message, repeated, tag = "2")]
    pub vehicles: Vec<VehicleTruth>,
}

impl Truth {
    /// Overwrites this message with one frame's truth, reusing its vectors.
    pub fn set(&mut self, header: &wire::FrameHeader, vehicles: &[wire::VehicleTruth]) {
        self.tick = header.tick;
        self.vehicles.truncate(vehicles.len());
        self.vehicles
            .resize_with(vehicles.len(), VehicleTruth::default);
        for (m, v) in self.vehicles.iter_mut().zip(vehicles) {
            m.set(v);
        }
    }
}

/// What the world's truth model holds for one vehicle; the agents never see it.
#[derive(Clone, PartialEq, prost::Message)]
pub struct VehicleTruth {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// d_v, earth frame, m/s².
    #[prost(double, repeated, tag = "2")]
    pub velocity_disturbance: Vec<f64>,
    /// d_ω, body frame, rad/s².
    #[prost(double, repeated, tag = "3")]
    pub angular_disturbance: Vec<f64>,
    /// True mass, kg.
    #[prost(double, tag = "4")]
    pub mass_kg: f64,
    /// True principal moments, kg m².
    #[prost(double, repeated, tag = "5")]
    pub inertia_kg_m2: Vec<f64>,
}

impl VehicleTruth {
    fn set(&mut self, v: &wire::VehicleTruth) {
        self.id = v.id;
        set(&mut self.velocity_disturbance, &v.velocity_disturbance);
        set(&mut self.angular_disturbance, &v.angular_disturbance);
        self.mass_kg = v.mass_kg;
        set(&mut self.inertia_kg_m2, &v.inertia_kg_m2);
    }
}

impl From<&wire::VehicleTruth> for VehicleTruth {
    fn from(v: &wire::VehicleTruth) -> Self {
        let mut m = VehicleTruth::default();
        m.set(v);
        m
    }
}

impl TryFrom<&VehicleTruth> for wire::VehicleTruth {
    type Error = WrongLength;
    fn try_from(m: &VehicleTruth) -> Result<Self, WrongLength> {
        Ok(wire::VehicleTruth {
            velocity_disturbance: array("velocity_disturbance", &m.velocity_disturbance)?,
            angular_disturbance: array("angular_disturbance", &m.angular_disturbance)?,
            mass_kg: m.mass_kg,
            inertia_kg_m2: array("inertia_kg_m2", &m.inertia_kg_m2)?,
            id: m.id,
            _reserved: 0,
        })
    }
}

/// `LinkCounts.channel`: the numbers of [`wire::AgentLinkStats::CHANNELS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum LinkChannel {
    Command = 0,
    Beacon = 1,
    OwnState = 2,
    NeighbourState = 3,
}

/// `/comm` (`swarm.Comm`): the network layer's counts per vehicle and channel, every
/// 0.1 s of simulated time and at the end (runs with `[comm]`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct Comm {
    /// Control tick.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// By vehicle, then channel.
    #[prost(message, repeated, tag = "2")]
    pub links: Vec<LinkCounts>,
}

impl Comm {
    /// Overwrites this message with one sample of the counts, reusing its vector.
    pub fn set(&mut self, header: &wire::FrameHeader, links: &[wire::AgentLinkStats]) {
        self.tick = header.tick;
        self.links.clear();
        self.links.extend(links.iter().map(LinkCounts::from));
    }
}

/// What one channel's links did for one vehicle since the start: its commands, or the
/// beacons and states addressed to it.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct LinkCounts {
    #[prost(uint32, tag = "1")]
    pub vehicle: u32,
    /// A [`LinkChannel`].
    #[prost(enumeration = "LinkChannel", tag = "2")]
    pub channel: i32,
    /// Messages handed to the links.
    #[prost(uint64, tag = "3")]
    pub sent: u64,
    /// Messages that took effect.
    #[prost(uint64, tag = "4")]
    pub delivered: u64,
    /// Lost at random (loss, bursts, range).
    #[prost(uint64, tag = "5")]
    pub lost: u64,
    /// Not sent: above the link's rate.
    #[prost(uint64, tag = "6")]
    pub rate_limited: u64,
    /// Sent inside a blackout.
    #[prost(uint64, tag = "7")]
    pub blackout: u64,
    /// Mean age of the delivered messages when they took effect, ms.
    #[prost(double, tag = "8")]
    pub age_mean_ms: f64,
    /// Largest such age, ms.
    #[prost(double, tag = "9")]
    pub age_max_ms: f64,
}

impl From<&wire::AgentLinkStats> for LinkCounts {
    fn from(l: &wire::AgentLinkStats) -> Self {
        LinkCounts {
            vehicle: l.vehicle,
            channel: l.channel as i32,
            sent: l.sent,
            delivered: l.delivered,
            lost: l.lost,
            rate_limited: l.rate_limited,
            blackout: l.blackout,
            age_mean_ms: l.age_mean_ns as f64 * 1e-6,
            age_max_ms: l.age_max_ns as f64 * 1e-6,
        }
    }
}

impl From<&LinkCounts> for wire::AgentLinkStats {
    /// The ages back in ns, rounded: exact for any age written from ns below 2⁵³ ns.
    fn from(m: &LinkCounts) -> Self {
        wire::AgentLinkStats {
            vehicle: m.vehicle,
            channel: m.channel as u32,
            sent: m.sent,
            delivered: m.delivered,
            lost: m.lost,
            rate_limited: m.rate_limited,
            blackout: m.blackout,
            age_mean_ns: (m.age_mean_ms * 1e6).round() as u64,
            age_max_ns: (m.age_max_ms * 1e6).round() as u64,
        }
    }
}

/// `/safety` (`swarm.Safety`): the supervisor's safety measurement of one frame.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Safety {
    /// Tick of the frame.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// Smallest inter-vehicle distance, m; absent with fewer than two vehicles.
    #[prost(double, optional, tag = "2")]
    pub min_distance_m: Option<f64>,
    /// Ids of the closest pair, lower first; empty with fewer than two vehicles.
    #[prost(uint32, repeated, tag = "3")]
    pub pair: Vec<u32>,
    /// Pairs that came inside the safety radius at this frame.
    #[prost(uint64, tag = "4")]
    pub new_collisions: u64,
}

/// `/metrics` (`swarm.Metrics`): the swarm metrics of one sampled frame (module
/// `swarm_metrics`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct Metrics {
    /// Tick of the frame.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// Velocity alignment ‖Σ vᵢ‖ / Σ ‖vᵢ‖ in [0, 1]; absent while the fleet hovers.
    #[prost(double, optional, tag = "2")]
    pub order: Option<f64>,
    /// Mean speed of the vehicles, m/s.
    #[prost(double, tag = "3")]
    pub mean_speed_m_s: f64,
    /// Connected components of the sensing graph, and its edges.
    #[prost(uint32, tag = "4")]
    pub components: u32,
    #[prost(uint32, tag = "5")]
    pub edges: u32,
    /// λ₂ of the sensing graph's Laplacian; absent for one vehicle or over 100.
    #[prost(double, optional, tag = "6")]
    pub algebraic_connectivity: Option<f64>,
    /// Mean over the vehicles of the distance to the nearest other, m.
    #[prost(double, optional, tag = "7")]
    pub nearest_neighbour_mean_m: Option<f64>,
}

impl Metrics {
    pub fn set(&mut self, s: &crate::swarm_metrics::MetricsSample) {
        *self = Metrics {
            tick: s.tick,
            order: s.order,
            mean_speed_m_s: s.mean_speed_m_s,
            components: s.components,
            edges: s.edges,
            algebraic_connectivity: s.algebraic_connectivity,
            nearest_neighbour_mean_m: s.nearest_neighbour_mean_m,
        };
    }
}

/// `Event.level`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum Level {
    Info = 0,
    Warning = 1,
    Error = 2,
}

/// `/events` (`swarm.Event`): something that happened, for humans and scripts; the same
/// event is on `/log` as `foxglove.Log`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Event {
    /// A [`Level`].
    #[prost(enumeration = "Level", tag = "1")]
    pub level: i32,
    /// Who reports it: `supervisor`, `world`, `agent-<id>`.
    #[prost(string, tag = "2")]
    pub source: String,
    #[prost(string, tag = "3")]
    pub message: String,
    /// Structured form of the event, when it has one.
    #[prost(oneof = "event::Kind", tags = "4, 5, 6, 7, 8")]
    pub kind: Option<event::Kind>,
}

impl Event {
    /// Overwrites this message, reusing its strings.
    pub fn set(&mut self, level: Level, source: &str, message: &str, kind: Option<event::Kind>) {
        self.level = level as i32;
        set_text(&mut self.source, source);
        set_text(&mut self.message, message);
        self.kind = kind;
    }
}

/// The structured forms of an [`Event`].
pub mod event {
    /// `Event.kind`, a oneof.
    #[derive(Clone, PartialEq, prost::Oneof)]
    pub enum Kind {
        #[prost(message, tag = "4")]
        Collision(super::Collision),
        #[prost(message, tag = "5")]
        DeadlineMiss(super::DeadlineMiss),
        #[prost(message, tag = "6")]
        AgentExit(super::AgentExit),
        #[prost(message, tag = "7")]
        CommandRejected(super::CommandRejected),
        #[prost(message, tag = "8")]
        Crash(super::Crash),
    }
}

/// Two vehicles came inside the safety radius.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Collision {
    #[prost(uint32, repeated, tag = "1")]
    pub pair: Vec<u32>,
    #[prost(double, tag = "2")]
    pub distance_m: f64,
}

/// An agent's command did not arrive before the deadline.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct DeadlineMiss {
    #[prost(uint32, tag = "1")]
    pub agent: u32,
    /// Tick whose command was missed.
    #[prost(uint64, tag = "2")]
    pub tick: u64,
}

/// An agent process ended.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct AgentExit {
    #[prost(uint32, tag = "1")]
    pub agent: u32,
    /// Exit code, if it exited.
    #[prost(int32, optional, tag = "2")]
    pub code: Option<i32>,
    /// Signal, if one killed it.
    #[prost(int32, optional, tag = "3")]
    pub signal: Option<i32>,
}

/// The world refused a command holding NaN or infinity.
#[derive(Clone, Copy, PartialEq, prost::Message)]
pub struct CommandRejected {
    #[prost(uint32, tag = "1")]
    pub agent: u32,
    /// Tick the command answered.
    #[prost(uint64, tag = "2")]
    pub tick: u64,
}

/// `Crash.cause`: the numbers of [`wire::CrashCause`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum CrashCause {
    Unknown = 0,
    GroundImpact = 1,
    Tipped = 2,
    OutOfBounds = 3,
}

impl CrashCause {
    /// The cause named `name` (`ground_impact`, `tipped`, `out_of_bounds`).
    pub fn from_name(name: &str) -> CrashCause {
        match name {
            "ground_impact" => CrashCause::GroundImpact,
            "tipped" => CrashCause::Tipped,
            "out_of_bounds" => CrashCause::OutOfBounds,
            _ => CrashCause::Unknown,
        }
    }
}

/// A vehicle crashed: hit the ground too fast, tipped past 90° or left the world's bounds.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Crash {
    #[prost(uint32, tag = "1")]
    pub agent: u32,
    /// A [`CrashCause`].
    #[prost(enumeration = "CrashCause", tag = "2")]
    pub cause: i32,
    /// First frame that shows the crash.
    #[prost(uint64, tag = "3")]
    pub tick: u64,
    /// Ground impact: downward speed at contact; otherwise the vehicle's speed, m/s.
    #[prost(double, tag = "4")]
    pub speed_m_s: f64,
    /// Where the vehicle was (NED), m.
    #[prost(double, repeated, tag = "5")]
    pub position_m: Vec<f64>,
}
