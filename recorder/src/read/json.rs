//! The JSON form of each `swarm.*` message, as recordings of earlier versions hold it.

use serde::Deserialize;
use swarm_schemas::wire;

use super::{CommandKind, LeaderLink, RecordedFrame, RecordedTruth};

#[derive(Deserialize)]
pub(super) struct Frame {
    tick: u64,
    sim_time_ns: u64,
    vehicles: Vec<Vehicle>,
}

#[derive(Deserialize)]
struct Vehicle {
    id: u32,
    position: [f64; 3],
    velocity: [f64; 3],
    attitude: [f64; 4],
    angular_velocity: [f64; 3],
}

impl From<Frame> for RecordedFrame {
    fn from(f: Frame) -> RecordedFrame {
        RecordedFrame {
            tick: f.tick,
            sim_time_ns: f.sim_time_ns,
            states: f
                .vehicles
                .into_iter()
                .map(|v| wire::VehicleState {
                    position: v.position,
                    velocity: v.velocity,
                    attitude: v.attitude,
                    angular_velocity: v.angular_velocity,
                    id: v.id,
                    _reserved: 0,
                })
                .collect(),
        }
    }
}

#[derive(Deserialize)]
pub(super) struct Command {
    id: u32,
    tick: u64,
    kind: String,
    thrust: f64,
    vector: [f64; 3],
}

impl TryFrom<Command> for wire::Command {
    type Error = String;
    fn try_from(c: Command) -> Result<wire::Command, String> {
        // Recordings of this format predate the setpoint kinds.
        let kind = match c.kind.as_str() {
            "thrust_torque" => CommandKind::THRUST_TORQUE,
            "force" => CommandKind::FORCE,
            other => return Err(format!("unknown command kind `{other}`")),
        };
        Ok(wire::Command {
            tick: c.tick,
            thrust: c.thrust,
            vector: c.vector,
            attitude: wire::Command::LEVEL,
            yaw: 0.0,
            id: c.id,
            kind,
        })
    }
}

#[derive(Deserialize)]
pub(super) struct Telemetry {
    id: u32,
    tick: u64,
    position_error: [f64; 3],
    velocity_error: [f64; 3],
    heading_error: f64,
    attitude_error: f64,
    demanded_force: [f64; 3],
    force: [f64; 3],
    avoidance: [f64; 3],
    velocity_estimate: [f64; 3],
    velocity_disturbance_estimate: [f64; 3],
    angular_disturbance_estimate: [f64; 3],
    inverse_mass_estimate: f64,
    inverse_inertia_estimate: [f64; 3],
    neighbours: u32,
    leader_link: String,
}

impl TryFrom<Telemetry> for wire::Telemetry {
    type Error = String;
    fn try_from(t: Telemetry) -> Result<wire::Telemetry, String> {
        let leader_link = match t.leader_link.as_str() {
            "none" => LeaderLink::NONE,
            "in_range" => LeaderLink::IN_RANGE,
            "held" => LeaderLink::HELD,
            "never_seen" => LeaderLink::NEVER_SEEN,
            other => return Err(format!("unknown leader link `{other}`")),
        };
        Ok(wire::Telemetry {
            tick: t.tick,
            position_error: t.position_error,
            velocity_error: t.velocity_error,
            heading_error: t.heading_error,
            attitude_error: t.attitude_error,
            demanded_force: t.demanded_force,
            force: t.force,
            avoidance: t.avoidance,
            velocity_estimate: t.velocity_estimate,
            velocity_disturbance_estimate: t.velocity_disturbance_estimate,
            angular_disturbance_estimate: t.angular_disturbance_estimate,
            inverse_mass_estimate: t.inverse_mass_estimate,
            inverse_inertia_estimate: t.inverse_inertia_estimate,
            neighbours: t.neighbours,
            id: t.id,
            leader_link,
        })
    }
}

#[derive(Deserialize)]
pub(super) struct Beacon {
    leader: u32,
    recipient: u32,
    tick: u64,
    position: [f64; 3],
    velocity: [f64; 3],
    acceleration: [f64; 3],
    heading: [f64; 3],
}

impl From<Beacon> for wire::Beacon {
    fn from(b: Beacon) -> wire::Beacon {
        wire::Beacon {
            tick: b.tick,
            sim_time_ns: 0,
            position: b.position,
            velocity: b.velocity,
            acceleration: b.acceleration,
            heading: b.heading,
            leader: b.leader,
            recipient: b.recipient,
        }
    }
}

#[derive(Deserialize)]
pub(super) struct Truth {
    tick: u64,
    vehicles: Vec<VehicleTruth>,
}

#[derive(Deserialize)]
struct VehicleTruth {
    id: u32,
    velocity_disturbance: [f64; 3],
    angular_disturbance: [f64; 3],
    mass_kg: f64,
    inertia_kg_m2: [f64; 3],
}

impl From<Truth> for RecordedTruth {
    fn from(t: Truth) -> RecordedTruth {
        RecordedTruth {
            tick: t.tick,
            vehicles: t
                .vehicles
                .into_iter()
                .map(|v| wire::VehicleTruth {
                    velocity_disturbance: v.velocity_disturbance,
                    angular_disturbance: v.angular_disturbance,
                    mass_kg: v.mass_kg,
                    inertia_kg_m2: v.inertia_kg_m2,
                    id: v.id,
                    _reserved: 0,
                })
                .collect(),
        }
    }
}
