//! The `swarm.*` channels of a recording: JSON views that borrow the wire types (nothing is
//! copied to encode a message), and the hand-written JSON Schema of each.
//!
//! Every schema names every field its message has and forbids others
//! (`additionalProperties: false`), so a field added here without its schema fails the
//! recorder's tests. A non-finite number, which the world never lets into a state, would
//! be written as `null` by serde_json.

use serde::Serialize;
use serde_json::{Value, json};
use swarm_schemas::wire::{Beacon, Command, CommandKind, LeaderLink, Telemetry, VehicleState};

use super::{EventKind, Level};

/// `/frame`: one frame of the world, every vehicle.
#[derive(Serialize)]
pub(super) struct FrameMessage<'a> {
    pub tick: u64,
    pub sim_time_ns: u64,
    #[serde(serialize_with = "vehicles")]
    pub vehicles: &'a [VehicleState],
}

fn vehicles<S: serde::Serializer>(states: &&[VehicleState], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(states.iter().map(|v| VehicleMessage {
        id: v.id,
        position: &v.position,
        velocity: &v.velocity,
        attitude: &v.attitude,
        angular_velocity: &v.angular_velocity,
    }))
}

#[derive(Serialize)]
struct VehicleMessage<'a> {
    id: u32,
    position: &'a [f64; 3],
    velocity: &'a [f64; 3],
    attitude: &'a [f64; 4],
    angular_velocity: &'a [f64; 3],
}

/// `/command`: one agent's command.
#[derive(Serialize)]
pub(super) struct CommandMessage<'a> {
    id: u32,
    tick: u64,
    kind: &'static str,
    thrust: f64,
    vector: &'a [f64; 3],
}

impl<'a> From<&'a Command> for CommandMessage<'a> {
    fn from(c: &'a Command) -> Self {
        CommandMessage {
            id: c.id,
            tick: c.tick,
            kind: match c.kind {
                CommandKind::THRUST_TORQUE => "thrust_torque",
                CommandKind::FORCE => "force",
                _ => "unknown",
            },
            thrust: c.thrust,
            vector: &c.vector,
        }
    }
}

/// `/telemetry`: every field of the wire [`Telemetry`].
#[derive(Serialize)]
pub(super) struct TelemetryMessage<'a> {
    id: u32,
    tick: u64,
    position_error: &'a [f64; 3],
    velocity_error: &'a [f64; 3],
    heading_error: f64,
    attitude_error: f64,
    demanded_force: &'a [f64; 3],
    force: &'a [f64; 3],
    avoidance: &'a [f64; 3],
    velocity_estimate: &'a [f64; 3],
    velocity_disturbance_estimate: &'a [f64; 3],
    angular_disturbance_estimate: &'a [f64; 3],
    inverse_mass_estimate: f64,
    inverse_inertia_estimate: &'a [f64; 3],
    neighbours: u32,
    leader_link: &'static str,
}

impl<'a> From<&'a Telemetry> for TelemetryMessage<'a> {
    fn from(t: &'a Telemetry) -> Self {
        TelemetryMessage {
            id: t.id,
            tick: t.tick,
            position_error: &t.position_error,
            velocity_error: &t.velocity_error,
            heading_error: t.heading_error,
            attitude_error: t.attitude_error,
            demanded_force: &t.demanded_force,
            force: &t.force,
            avoidance: &t.avoidance,
            velocity_estimate: &t.velocity_estimate,
            velocity_disturbance_estimate: &t.velocity_disturbance_estimate,
            angular_disturbance_estimate: &t.angular_disturbance_estimate,
            inverse_mass_estimate: t.inverse_mass_estimate,
            inverse_inertia_estimate: &t.inverse_inertia_estimate,
            neighbours: t.neighbours,
            leader_link: match t.leader_link {
                LeaderLink::NONE => "none",
                LeaderLink::IN_RANGE => "in_range",
                LeaderLink::HELD => "held",
                LeaderLink::NEVER_SEEN => "never_seen",
                _ => "unknown",
            },
        }
    }
}

/// `/beacon`: every field of the wire [`Beacon`].
#[derive(Serialize)]
pub(super) struct BeaconMessage<'a> {
    leader: u32,
    recipient: u32,
    tick: u64,
    position: &'a [f64; 3],
    velocity: &'a [f64; 3],
    acceleration: &'a [f64; 3],
    heading: &'a [f64; 3],
}

impl<'a> From<&'a Beacon> for BeaconMessage<'a> {
    fn from(b: &'a Beacon) -> Self {
        BeaconMessage {
            leader: b.leader,
            recipient: b.recipient,
            tick: b.tick,
            position: &b.position,
            velocity: &b.velocity,
            acceleration: &b.acceleration,
            heading: &b.heading,
        }
    }
}

/// `/truth`: the world truth of every vehicle at one frame.
#[derive(Serialize)]
pub(super) struct TruthMessage<'a> {
    pub tick: u64,
    pub vehicles: &'a [swarm_schemas::wire::VehicleTruth],
}

/// `/comm`: what the network layer's links did for each vehicle so far.
#[derive(Serialize)]
pub(super) struct CommMessage {
    pub tick: u64,
    pub links: Vec<LinkCounts>,
}

/// One vehicle's counts on one channel.
#[derive(Serialize)]
pub(super) struct LinkCounts {
    pub vehicle: u32,
    pub channel: &'static str,
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
    pub rate_limited: u64,
    pub blackout: u64,
    pub age_mean_ms: f64,
    pub age_max_ms: f64,
}

impl From<&swarm_schemas::wire::AgentLinkStats> for LinkCounts {
    fn from(l: &swarm_schemas::wire::AgentLinkStats) -> LinkCounts {
        let channels = swarm_schemas::wire::AgentLinkStats::CHANNELS;
        LinkCounts {
            vehicle: l.vehicle,
            channel: channels
                .get(l.channel as usize)
                .copied()
                .unwrap_or("unknown"),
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

/// `/safety`: the supervisor's measurement of one frame.
#[derive(Serialize)]
pub(super) struct SafetyMessage {
    pub tick: u64,
    pub min_distance_m: Option<f64>,
    pub pair: Option<[u32; 2]>,
    pub new_collisions: u64,
}

/// `/events`: something that happened, for humans and scripts.
#[derive(Serialize)]
pub(super) struct EventMessage<'a> {
    pub level: Level,
    pub source: &'a str,
    pub message: &'a str,
    pub kind: Option<&'a EventKind>,
}

fn numbers(len: usize, description: &str) -> Value {
    json!({
        "type": "array",
        "items": { "type": "number" },
        "minItems": len,
        "maxItems": len,
        "description": description,
    })
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<&String> = properties.as_object().expect("properties").keys().collect();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
        "additionalProperties": false,
    })
}

fn unsigned(description: &str) -> Value {
    json!({ "type": "integer", "minimum": 0, "description": description })
}

/// Schema of `/frame` (`swarm.Frame`).
pub(super) fn frame_schema() -> Value {
    let vehicle = object(
        "swarm.VehicleState",
        "Measured state of one vehicle. Earth frame NED (x north, y east, z down), body FRD.",
        json!({
            "id": unsigned("Vehicle id"),
            "position": numbers(3, "Earth-frame (NED) position, m"),
            "velocity": numbers(3, "Earth-frame (NED) velocity, m/s"),
            "attitude": numbers(4, "Body-to-earth quaternion [w, x, y, z] (scalar first)"),
            "angular_velocity": numbers(3, "Body-frame (FRD) angular velocity, rad/s"),
        }),
    );
    object(
        "swarm.Frame",
        "One frame of the world: every vehicle's state at one tick",
        json!({
            "tick": unsigned("Control tick"),
            "sim_time_ns": unsigned("Simulated time, ns"),
            "vehicles": { "type": "array", "items": vehicle, "description": "In vehicle order" },
        }),
    )
}

/// Schema of `/command` (`swarm.Command`).
pub(super) fn command_schema() -> Value {
    object(
        "swarm.Command",
        "One agent's actuator command for one tick",
        json!({
            "id": unsigned("Vehicle id"),
            "tick": unsigned("Tick of the frame the command answers"),
            "kind": {
                "type": "string",
                "enum": ["thrust_torque", "force", "unknown"],
                "description": "thrust_torque: quadrotor T and body torque; force: point-mass earth-frame force",
            },
            "thrust": { "type": "number", "description": "Total thrust T, N (thrust_torque only)" },
            "vector": numbers(3, "Body torque, N m (thrust_torque) or earth-frame force, N (force)"),
        }),
    )
}

/// Schema of `/telemetry` (`swarm.Telemetry`).
pub(super) fn telemetry_schema() -> Value {
    object(
        "swarm.Telemetry",
        "What an agent's controller computed at one tick; fields a controller lacks are zero",
        json!({
            "id": unsigned("Vehicle id"),
            "tick": unsigned("Tick of the frame the step answered"),
            "position_error": numbers(3, "p_e = p - p_d, m"),
            "velocity_error": numbers(3, "v_e = v - alpha_v, m/s"),
            "heading_error": { "type": "number", "description": "psi - psi_d, wrapped, rad" },
            "attitude_error": { "type": "number", "description": "Rotation angle of Q_e, rad" },
            "demanded_force": numbers(3, "Virtual control F before the thrust limits, m/s^2"),
            "force": numbers(3, "F after the limits, m/s^2"),
            "avoidance": numbers(3, "Avoidance part of Omega, sum_j beta'_ij p_ij"),
            "velocity_estimate": numbers(3, "Estimated linear velocity (observers), m/s"),
            "velocity_disturbance_estimate": numbers(3, "Estimate of d_v, m/s^2"),
            "angular_disturbance_estimate": numbers(3, "Estimate of d_omega, rad/s^2"),
            "inverse_mass_estimate": { "type": "number", "description": "Estimate of 1/m (adaptive controllers), 1/kg" },
            "inverse_inertia_estimate": numbers(3, "Estimate of diag(J)^-1 (adaptive controllers), 1/(kg m^2)"),
            "neighbours": unsigned("Neighbours inside the sensing radius"),
            "leader_link": {
                "type": "string",
                "enum": ["none", "in_range", "held", "never_seen", "unknown"],
                "description": "A follower's link to its leader: in_range (fresh beacon from inside the sensing radius), held (none usable: the leader's last known position held, then its planned reference), never_seen; none for leaders and virtual-structure vehicles",
            },
        }),
    )
}

/// Schema of `/beacon` (`swarm.Beacon`).
pub(super) fn beacon_schema() -> Value {
    object(
        "swarm.Beacon",
        "What a group leader told one follower after one step, as the world delivered it",
        json!({
            "leader": unsigned("The leader's vehicle id"),
            "recipient": unsigned("The follower the world delivered it to"),
            "tick": unsigned("Tick of the frame the leader's step answered"),
            "position": numbers(3, "The leader's position, m (NED)"),
            "velocity": numbers(3, "The leader's velocity, m/s"),
            "acceleration": numbers(3, "The acceleration its command produces, as the leader estimates it, m/s^2"),
            "heading": numbers(3, "The leader's heading reference psi_d and its first two derivatives"),
        }),
    )
}

/// Schema of `/truth` (`swarm.Truth`).
pub(super) fn truth_schema() -> Value {
    let vehicle = object(
        "swarm.VehicleTruth",
        "What the world's truth model holds for one vehicle; the agents never see it",
        json!({
            "id": unsigned("Vehicle id"),
            "velocity_disturbance": numbers(3, "d_v, earth frame, m/s^2"),
            "angular_disturbance": numbers(3, "d_omega, body frame, rad/s^2"),
            "mass_kg": { "type": "number", "description": "True mass, kg" },
            "inertia_kg_m2": numbers(3, "True principal moments, kg m^2"),
        }),
    );
    object(
        "swarm.Truth",
        "The world truth of every vehicle at one frame, next to which the estimates on /telemetry can be drawn",
        json!({
            "tick": unsigned("Control tick"),
            "vehicles": { "type": "array", "items": vehicle, "description": "In vehicle order" },
        }),
    )
}

/// Schema of `/comm` (`swarm.Comm`).
pub(super) fn comm_schema() -> Value {
    let link = object(
        "swarm.LinkCounts",
        "What one channel's links did for one vehicle since the start: its commands, or the beacons and states addressed to it",
        json!({
            "vehicle": unsigned("Vehicle id"),
            "channel": {
                "type": "string",
                "enum": ["command", "beacon", "own_state", "neighbour_state", "unknown"],
                "description": "The network layer's channel",
            },
            "sent": unsigned("Messages handed to the links"),
            "delivered": unsigned("Messages that took effect"),
            "lost": unsigned("Lost at random (loss, bursts, range)"),
            "rate_limited": unsigned("Not sent: above the link's rate"),
            "blackout": unsigned("Sent inside a blackout"),
            "age_mean_ms": { "type": "number", "description": "Mean age of the delivered messages when they took effect, ms" },
            "age_max_ms": { "type": "number", "description": "Largest such age, ms" },
        }),
    );
    object(
        "swarm.Comm",
        "The network layer's counts per vehicle and channel, every 0.1 s of simulated time and at the end (runs with [comm])",
        json!({
            "tick": unsigned("Control tick"),
            "links": { "type": "array", "items": link, "description": "By vehicle, then channel" },
        }),
    )
}

/// Schema of `/safety` (`swarm.Safety`).
pub(super) fn safety_schema() -> Value {
    object(
        "swarm.Safety",
        "The supervisor's safety measurement of one frame",
        json!({
            "tick": unsigned("Tick of the frame"),
            "min_distance_m": {
                "type": ["number", "null"],
                "description": "Smallest inter-vehicle distance, m; null with fewer than two vehicles",
            },
            "pair": {
                "type": ["array", "null"],
                "items": { "type": "integer", "minimum": 0 },
                "minItems": 2,
                "maxItems": 2,
                "description": "Ids of the closest pair, lower first; null with fewer than two vehicles",
            },
            "new_collisions": unsigned("Pairs that came inside the safety radius at this frame"),
        }),
    )
}

/// Schema of `/events` (`swarm.Event`), including every [`EventKind`].
pub(super) fn event_schema() -> Value {
    let kind = |name: &str, description: &str, mut fields: Value| {
        fields
            .as_object_mut()
            .expect("fields")
            .insert("type".into(), json!({ "const": name }));
        object(&format!("swarm.EventKind.{name}"), description, fields)
    };
    let kinds = json!([
        { "type": "null" },
        kind("collision", "Two vehicles came inside the safety radius", json!({
            "pair": { "type": "array", "items": { "type": "integer", "minimum": 0 }, "minItems": 2, "maxItems": 2 },
            "distance_m": { "type": "number" },
        })),
        kind("deadline_miss", "An agent's command did not arrive before the deadline", json!({
            "agent": unsigned("Vehicle id"),
            "tick": unsigned("Tick whose command was missed"),
        })),
        kind("agent_exit", "An agent process ended", json!({
            "agent": unsigned("Vehicle id"),
            "code": { "type": ["integer", "null"], "description": "Exit code, if it exited" },
            "signal": { "type": ["integer", "null"], "description": "Signal, if one killed it" },
        })),
        kind("command_rejected", "The world refused a command holding NaN or infinity", json!({
            "agent": unsigned("Vehicle id"),
            "tick": unsigned("Tick the command answered"),
        })),
        kind("crash", "A vehicle crashed: hit the ground too fast, tipped past 90° or left the world's bounds", json!({
            "agent": unsigned("Vehicle id"),
            "cause": { "type": "string", "enum": ["ground_impact", "tipped", "out_of_bounds"] },
            "tick": unsigned("First frame that shows the crash"),
            "speed_m_s": { "type": "number", "description": "Ground impact: downward speed at contact; otherwise the vehicle's speed, m/s" },
            "position_m": numbers(3, "Where the vehicle was (NED), m"),
        })),
    ]);
    object(
        "swarm.Event",
        "Something that happened during the run; the same event is on /log as foxglove.Log",
        json!({
            "level": { "type": "string", "enum": ["info", "warning", "error"] },
            "source": { "type": "string", "description": "Who reports it: supervisor, world, agent-<id>" },
            "message": { "type": "string" },
            "kind": { "oneOf": kinds, "description": "Structured form of the event, when it has one" },
        }),
    )
}
