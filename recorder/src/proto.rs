//! swarm's own channels as protobuf messages (package `swarm`): the [`prost`] types the
//! build generates from `proto/swarm/recording.proto`, their one declaration (with its
//! rules for tags, units and enumerations), and their conversions from and to the wire
//! types of [`swarm_schemas::wire`]. The descriptor set a recording carries is compiled
//! from the same file (module `descriptor`). An enumeration keeps the wire type's numbers,
//! so a value this version does not know survives as its number.

#![allow(missing_docs, clippy::doc_lazy_continuation)]

include!(concat!(env!("OUT_DIR"), "/swarm.rs"));

/// `Command.kind`.
pub use command::Kind as CommandKind;
/// `Crash.cause`.
pub use crash::Cause as CrashCause;
/// `Event.level`.
pub use event::Level;
/// `LinkCounts.channel`.
pub use link_counts::Channel as LinkChannel;
/// `SentCommand.fate`.
pub use sent_command::Fate as CommandFate;
/// `Telemetry.leader_link`.
pub use telemetry::LeaderLink;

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

/// Overwrites `dst` with one message per item of `src`, set by `set`, keeping the
/// allocations of the messages already there.
fn set_each<M: Default, W>(dst: &mut Vec<M>, src: &[W], set: fn(&mut M, &W)) {
    dst.truncate(src.len());
    dst.resize_with(src.len(), M::default);
    for (m, w) in dst.iter_mut().zip(src) {
        set(m, w);
    }
}

/// `From<&wire::T> for T` for the messages that overwrite themselves with `set`: a
/// default message, set.
macro_rules! from_wire_by_set {
    ($($name:ident),* $(,)?) => {$(
        impl From<&wire::$name> for $name {
            fn from(w: &wire::$name) -> Self {
                let mut m = $name::default();
                m.set(w);
                m
            }
        }
    )*};
}

from_wire_by_set!(
    VehicleState,
    Command,
    SentCommand,
    Telemetry,
    Beacon,
    VehicleTruth
);

impl Frame {
    /// Overwrites this message with a frame, reusing its vectors.
    pub fn set(&mut self, header: &wire::FrameHeader, states: &[wire::VehicleState]) {
        self.tick = header.tick;
        self.sim_time_ns = header.sim_time_ns;
        set_each(&mut self.vehicles, states, VehicleState::set);
    }

    /// The frame's states as the wire carries them.
    pub fn states(&self) -> Result<Vec<wire::VehicleState>, WrongLength> {
        self.vehicles
            .iter()
            .map(wire::VehicleState::try_from)
            .collect()
    }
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

/// The setpoint fields of a recorded command: the attitude only for `thrust_attitude`
/// (an empty list otherwise), the heading only for `velocity` and `position`, so a
/// recording of thrust-torque commands is as it always was.
fn set_setpoint(attitude: &mut Vec<f64>, yaw: &mut Option<f64>, c: &wire::Command) {
    attitude.clear();
    if c.kind == wire::CommandKind::THRUST_ATTITUDE {
        attitude.extend_from_slice(&c.attitude);
    }
    *yaw = matches!(
        c.kind,
        wire::CommandKind::VELOCITY | wire::CommandKind::POSITION
    )
    .then_some(c.yaw);
}

/// The wire command of recorded fields, an absent attitude the level one.
fn wire_command(
    id: u32,
    tick: u64,
    kind: i32,
    thrust: f64,
    vector: &[f64],
    attitude: &[f64],
    yaw: Option<f64>,
) -> Result<wire::Command, WrongLength> {
    Ok(wire::Command {
        tick,
        thrust,
        vector: array("vector", vector)?,
        attitude: if attitude.is_empty() {
            wire::Command::LEVEL
        } else {
            array("attitude", attitude)?
        },
        yaw: yaw.unwrap_or(0.0),
        id,
        kind: wire::CommandKind(kind as u32),
    })
}

/// Sets the fields of a message with `Command`'s fields (`Command`, `SentCommand`) from
/// the wire command `$c`, reusing its vectors.
macro_rules! set_command_of {
    ($m:expr, $c:expr) => {{
        let c: &wire::Command = $c;
        $m.id = c.id;
        $m.tick = c.tick;
        $m.kind = c.kind.0 as i32;
        $m.thrust = c.thrust;
        set(&mut $m.vector, &c.vector);
        set_setpoint(&mut $m.attitude, &mut $m.yaw, c);
    }};
}

impl Command {
    /// Overwrites this message with `c`, reusing its vectors.
    pub fn set(&mut self, c: &wire::Command) {
        set_command_of!(self, c);
    }
}

/// The wire command of a message with `Command`'s fields (`Command`, `SentCommand`).
macro_rules! wire_command_of {
    ($m:expr) => {
        wire_command(
            $m.id,
            $m.tick,
            $m.kind,
            $m.thrust,
            &$m.vector,
            &$m.attitude,
            $m.yaw,
        )
    };
}

impl TryFrom<&Command> for wire::Command {
    type Error = WrongLength;
    fn try_from(m: &Command) -> Result<Self, WrongLength> {
        wire_command_of!(m)
    }
}

impl SentCommand {
    /// Overwrites this message with `s`, reusing its vector.
    pub fn set(&mut self, s: &wire::SentCommand) {
        set_command_of!(self, &s.command);
        self.fate = s.fate.0 as i32;
        self.sent_time_ns = s.sent_time_ns;
        self.due_time_ns = (s.fate == wire::CommandFate::DELIVERED).then_some(s.due_time_ns);
    }
}

impl TryFrom<&SentCommand> for wire::SentCommand {
    type Error = WrongLength;
    fn try_from(m: &SentCommand) -> Result<Self, WrongLength> {
        Ok(wire::SentCommand {
            sent_time_ns: m.sent_time_ns,
            due_time_ns: m.due_time_ns.unwrap_or(0),
            command: wire_command_of!(m)?,
            fate: wire::CommandFate(m.fate as u32),
            _reserved: 0,
        })
    }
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

impl Truth {
    /// Overwrites this message with one frame's truth, reusing its vectors.
    pub fn set(&mut self, header: &wire::FrameHeader, vehicles: &[wire::VehicleTruth]) {
        self.tick = header.tick;
        set_each(&mut self.vehicles, vehicles, VehicleTruth::set);
    }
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

impl Comm {
    /// Overwrites this message with one sample of the counts, reusing its vector.
    pub fn set(&mut self, header: &wire::FrameHeader, links: &[wire::AgentLinkStats]) {
        self.tick = header.tick;
        self.links.clear();
        self.links.extend(links.iter().map(LinkCounts::from));
    }
}

impl From<&wire::AgentLinkStats> for LinkCounts {
    fn from(l: &wire::AgentLinkStats) -> Self {
        let c = &l.counts;
        LinkCounts {
            vehicle: l.vehicle,
            channel: l.channel as i32,
            sent: c.sent,
            delivered: c.delivered,
            lost: c.lost,
            rate_limited: c.rate_limited,
            blackout: c.blackout,
            age_mean_ms: l.age_mean_ns as f64 * 1e-6,
            age_max_ms: l.age_max_ns as f64 * 1e-6,
        }
    }
}

impl LinkCounts {
    /// The counts this message holds beside its vehicle, channel and ages.
    pub fn counts(&self) -> wire::LinkCounts {
        wire::LinkCounts {
            sent: self.sent,
            delivered: self.delivered,
            lost: self.lost,
            rate_limited: self.rate_limited,
            blackout: self.blackout,
        }
    }
}

impl From<&LinkCounts> for wire::AgentLinkStats {
    /// The ages back in ns, rounded: exact for any age written from ns below 2⁵³ ns.
    fn from(m: &LinkCounts) -> Self {
        wire::AgentLinkStats {
            vehicle: m.vehicle,
            channel: m.channel as u32,
            counts: m.counts(),
            age_mean_ns: (m.age_mean_ms * 1e6).round() as u64,
            age_max_ns: (m.age_max_ms * 1e6).round() as u64,
        }
    }
}

impl Metrics {
    pub fn set(&mut self, s: &swarm_measure::swarm_metrics::MetricsSample) {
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

impl Event {
    /// Overwrites this message, reusing its strings.
    pub fn set(&mut self, level: Level, source: &str, message: &str, kind: Option<event::Kind>) {
        self.level = level as i32;
        set_text(&mut self.source, source);
        set_text(&mut self.message, message);
        self.kind = kind;
    }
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
