//! The protobuf descriptor of swarm's channels, built in code (no protoc at build time):
//! one file `swarm/recording.proto`, package `swarm`, which every `swarm.*` channel's
//! schema carries as a serialized `FileDescriptorSet`, so that any protobuf reader
//! decodes the messages with what the file holds. Names, numbers and types mirror the
//! [`proto`](super::proto) types field for field; the recorder's tests encode every
//! message and check each field on the wire against this descriptor.

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto,
    FileDescriptorProto, FileDescriptorSet, OneofDescriptorProto,
};

/// The name of the file every `swarm.*` schema holds.
pub(super) const FILE: &str = "swarm/recording.proto";

/// A field's type: a scalar, or a message or enum named in full (`.swarm.VehicleState`).
#[derive(Clone, Copy)]
enum Ty {
    Double,
    Uint32,
    Uint64,
    Int32,
    Text,
    Message(&'static str),
    Enum(&'static str),
}

/// How many values a field holds.
#[derive(Clone, Copy)]
enum Card {
    /// One; proto3 leaves it out when it is zero.
    One,
    /// Any number; numbers packed.
    Repeated,
    /// One or none, told apart (proto3 `optional`).
    Optional,
    /// A member of the message's oneof with this index.
    OneOf(i32),
}

use Card::*;
use Ty::*;

/// A field: name, number, type, cardinality.
type Field = (&'static str, i32, Ty, Card);

fn field(
    &(name, number, ty, card): &Field,
    oneofs: &mut Vec<OneofDescriptorProto>,
) -> FieldDescriptorProto {
    let (r#type, type_name) = match ty {
        Double => (Type::Double, None),
        Uint32 => (Type::Uint32, None),
        Uint64 => (Type::Uint64, None),
        Int32 => (Type::Int32, None),
        Text => (Type::String, None),
        Message(name) => (Type::Message, Some(name.to_owned())),
        Enum(name) => (Type::Enum, Some(name.to_owned())),
    };
    let (label, oneof_index, proto3_optional) = match card {
        One => (Label::Optional, None, None),
        Repeated => (Label::Repeated, None, None),
        // A proto3 optional field is the one member of a synthetic oneof `_<name>`, which
        // comes after the message's real oneofs.
        Optional => {
            oneofs.push(OneofDescriptorProto {
                name: Some(format!("_{name}")),
                options: None,
            });
            (Label::Optional, Some(oneofs.len() as i32 - 1), Some(true))
        }
        OneOf(index) => (Label::Optional, Some(index), None),
    };
    FieldDescriptorProto {
        name: Some(name.to_owned()),
        number: Some(number),
        label: Some(label as i32),
        r#type: Some(r#type as i32),
        type_name,
        oneof_index,
        proto3_optional,
        ..FieldDescriptorProto::default()
    }
}

/// A message with its fields, nested enums and real oneofs.
fn message(
    name: &str,
    fields: &[Field],
    enums: Vec<EnumDescriptorProto>,
    oneofs: &[&str],
) -> DescriptorProto {
    let mut oneof_decl: Vec<OneofDescriptorProto> = oneofs
        .iter()
        .map(|&n| OneofDescriptorProto {
            name: Some(n.to_owned()),
            options: None,
        })
        .collect();
    let field = fields.iter().map(|f| field(f, &mut oneof_decl)).collect();
    DescriptorProto {
        name: Some(name.to_owned()),
        field,
        enum_type: enums,
        oneof_decl,
        ..DescriptorProto::default()
    }
}

/// An enum; its values are named as the JSON recordings spelled them.
fn enumeration(name: &str, values: &[(&str, i32)]) -> EnumDescriptorProto {
    EnumDescriptorProto {
        name: Some(name.to_owned()),
        value: values
            .iter()
            .map(|&(name, number)| EnumValueDescriptorProto {
                name: Some(name.to_owned()),
                number: Some(number),
                options: None,
            })
            .collect(),
        ..EnumDescriptorProto::default()
    }
}

/// `swarm/recording.proto`.
pub(super) fn file() -> FileDescriptorProto {
    let vector = |name, number| (name, number, Double, Repeated);
    let messages = vec![
        message(
            "Frame",
            &[
                ("tick", 1, Uint64, One),
                ("sim_time_ns", 2, Uint64, One),
                ("vehicles", 3, Message(".swarm.VehicleState"), Repeated),
            ],
            vec![],
            &[],
        ),
        message(
            "VehicleState",
            &[
                ("id", 1, Uint32, One),
                vector("position", 2),
                vector("velocity", 3),
                vector("attitude", 4),
                vector("angular_velocity", 5),
            ],
            vec![],
            &[],
        ),
        message(
            "Command",
            &[
                ("id", 1, Uint32, One),
                ("tick", 2, Uint64, One),
                ("kind", 3, Enum(".swarm.Command.Kind"), One),
                ("thrust", 4, Double, One),
                vector("vector", 5),
            ],
            vec![enumeration("Kind", &[("thrust_torque", 0), ("force", 1)])],
            &[],
        ),
        message(
            "SentCommand",
            &[
                ("id", 1, Uint32, One),
                ("tick", 2, Uint64, One),
                ("kind", 3, Enum(".swarm.Command.Kind"), One),
                ("thrust", 4, Double, One),
                vector("vector", 5),
                ("fate", 6, Enum(".swarm.SentCommand.Fate"), One),
                ("sent_time_ns", 7, Uint64, One),
                ("due_time_ns", 8, Uint64, Optional),
            ],
            vec![enumeration(
                "Fate",
                &[
                    ("delivered", 0),
                    ("lost", 1),
                    ("rate_limited", 2),
                    ("blackout", 3),
                    ("late", 4),
                    ("future", 5),
                    ("superseded", 6),
                    ("no_link", 7),
                ],
            )],
            &[],
        ),
        message(
            "Telemetry",
            &[
                ("id", 1, Uint32, One),
                ("tick", 2, Uint64, One),
                vector("position_error", 3),
                vector("velocity_error", 4),
                ("heading_error", 5, Double, One),
                ("attitude_error", 6, Double, One),
                vector("demanded_force", 7),
                vector("force", 8),
                vector("avoidance", 9),
                vector("velocity_estimate", 10),
                vector("velocity_disturbance_estimate", 11),
                vector("angular_disturbance_estimate", 12),
                ("inverse_mass_estimate", 13, Double, One),
                vector("inverse_inertia_estimate", 14),
                ("neighbours", 15, Uint32, One),
                ("leader_link", 16, Enum(".swarm.Telemetry.LeaderLink"), One),
            ],
            vec![enumeration(
                "LeaderLink",
                &[("none", 0), ("in_range", 1), ("held", 2), ("never_seen", 3)],
            )],
            &[],
        ),
        message(
            "Beacon",
            &[
                ("leader", 1, Uint32, One),
                ("recipient", 2, Uint32, One),
                ("tick", 3, Uint64, One),
                vector("position", 4),
                vector("velocity", 5),
                vector("acceleration", 6),
                vector("heading", 7),
                ("sim_time_ns", 8, Uint64, One),
            ],
            vec![],
            &[],
        ),
        message(
            "Truth",
            &[
                ("tick", 1, Uint64, One),
                ("vehicles", 2, Message(".swarm.VehicleTruth"), Repeated),
            ],
            vec![],
            &[],
        ),
        message(
            "VehicleTruth",
            &[
                ("id", 1, Uint32, One),
                vector("velocity_disturbance", 2),
                vector("angular_disturbance", 3),
                ("mass_kg", 4, Double, One),
                vector("inertia_kg_m2", 5),
            ],
            vec![],
            &[],
        ),
        message(
            "Comm",
            &[
                ("tick", 1, Uint64, One),
                ("links", 2, Message(".swarm.LinkCounts"), Repeated),
            ],
            vec![],
            &[],
        ),
        message(
            "LinkCounts",
            &[
                ("vehicle", 1, Uint32, One),
                ("channel", 2, Enum(".swarm.LinkCounts.Channel"), One),
                ("sent", 3, Uint64, One),
                ("delivered", 4, Uint64, One),
                ("lost", 5, Uint64, One),
                ("rate_limited", 6, Uint64, One),
                ("blackout", 7, Uint64, One),
                ("age_mean_ms", 8, Double, One),
                ("age_max_ms", 9, Double, One),
            ],
            vec![enumeration(
                "Channel",
                &[
                    ("command", 0),
                    ("beacon", 1),
                    ("own_state", 2),
                    ("neighbour_state", 3),
                ],
            )],
            &[],
        ),
        message(
            "Safety",
            &[
                ("tick", 1, Uint64, One),
                ("min_distance_m", 2, Double, Optional),
                ("pair", 3, Uint32, Repeated),
                ("new_collisions", 4, Uint64, One),
            ],
            vec![],
            &[],
        ),
        message(
            "Metrics",
            &[
                ("tick", 1, Uint64, One),
                ("order", 2, Double, Optional),
                ("mean_speed_m_s", 3, Double, One),
                ("components", 4, Uint32, One),
                ("edges", 5, Uint32, One),
                ("algebraic_connectivity", 6, Double, Optional),
                ("nearest_neighbour_mean_m", 7, Double, Optional),
            ],
            vec![],
            &[],
        ),
        message(
            "Event",
            &[
                ("level", 1, Enum(".swarm.Event.Level"), One),
                ("source", 2, Text, One),
                ("message", 3, Text, One),
                ("collision", 4, Message(".swarm.Collision"), OneOf(0)),
                ("deadline_miss", 5, Message(".swarm.DeadlineMiss"), OneOf(0)),
                ("agent_exit", 6, Message(".swarm.AgentExit"), OneOf(0)),
                (
                    "command_rejected",
                    7,
                    Message(".swarm.CommandRejected"),
                    OneOf(0),
                ),
                ("crash", 8, Message(".swarm.Crash"), OneOf(0)),
            ],
            vec![enumeration(
                "Level",
                &[("info", 0), ("warning", 1), ("error", 2)],
            )],
            &["kind"],
        ),
        message(
            "Collision",
            &[
                ("pair", 1, Uint32, Repeated),
                ("distance_m", 2, Double, One),
            ],
            vec![],
            &[],
        ),
        message(
            "DeadlineMiss",
            &[("agent", 1, Uint32, One), ("tick", 2, Uint64, One)],
            vec![],
            &[],
        ),
        message(
            "AgentExit",
            &[
                ("agent", 1, Uint32, One),
                ("code", 2, Int32, Optional),
                ("signal", 3, Int32, Optional),
            ],
            vec![],
            &[],
        ),
        message(
            "CommandRejected",
            &[("agent", 1, Uint32, One), ("tick", 2, Uint64, One)],
            vec![],
            &[],
        ),
        message(
            "Crash",
            &[
                ("agent", 1, Uint32, One),
                ("cause", 2, Enum(".swarm.Crash.Cause"), One),
                ("tick", 3, Uint64, One),
                ("speed_m_s", 4, Double, One),
                ("position_m", 5, Double, Repeated),
            ],
            vec![enumeration(
                "Cause",
                &[
                    ("unknown", 0),
                    ("ground_impact", 1),
                    ("tipped", 2),
                    ("out_of_bounds", 3),
                ],
            )],
            &[],
        ),
    ];
    FileDescriptorProto {
        name: Some(FILE.to_owned()),
        package: Some("swarm".to_owned()),
        message_type: messages,
        syntax: Some("proto3".to_owned()),
        ..FileDescriptorProto::default()
    }
}

/// The schema data of every `swarm.*` channel: the serialized `FileDescriptorSet` of
/// [`file`].
pub(super) fn file_descriptor_set() -> Vec<u8> {
    FileDescriptorSet { file: vec![file()] }.encode_to_vec()
}
