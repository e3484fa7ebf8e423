use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use ::foxglove::schemas::{FrameTransforms, Log, SceneUpdate};
use prost::Message as _;
use prost::encoding::{WireType, decode_key, decode_varint};
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FileDescriptorSet};
use swarm_schemas::Scenario;
use swarm_schemas::wire::{
    AgentLinkStats, Beacon, Command, CommandFate, CommandKind, FrameHeader, LeaderLink,
    SentCommand, Telemetry, VehicleState,
};

use super::*;

const C1_GOAL: &str = include_str!("../../scenarios/c1-goal.toml");

fn scenario() -> Scenario {
    Scenario::parse(C1_GOAL, "c1-goal.toml").expect("c1-goal parses")
}

fn metadata(scenario: &Scenario) -> RunMetadata {
    RunMetadata::new("test-run", "lockstep", scenario)
}

const PERIOD_NS: u64 = 2_000_000;

/// Every channel, every message: `/tf` at every frame, the sampled topics at every tick.
fn every_frame() -> RecordOptions {
    RecordOptions::default().full_rate()
}

/// The states of tick `k`: every vehicle of `scenario` near its start, yawed a little.
fn states(scenario: &Scenario, k: u64) -> Vec<VehicleState> {
    let t = k as f64 * 1e-3;
    scenario
        .start_positions()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let half_yaw = 0.05 * (i as f64 + t);
            VehicleState {
                position: [p[0], p[1], -t],
                velocity: [0.0, 0.0, -0.5],
                attitude: [half_yaw.cos(), 0.0, 0.0, half_yaw.sin()],
                angular_velocity: [0.0, 0.0, 0.1],
                id: i as u32,
                _reserved: 0,
            }
        })
        .collect()
}

/// What [`record_run`] wrote, to compare the file against.
struct Written {
    path: PathBuf,
    counts: RecordCounts,
    frames: u64,
    vehicles: u64,
}

/// Records `frames` ticks of a 12-vehicle run: frame, safety, a command (as sent, and
/// applied unless lost: vehicle 3 loses those of odd ticks) and telemetry per vehicle, and
/// events of every kind, one of them given a time earlier than the last.
fn record_run(dir: &Path, frames: u64) -> Written {
    let scenario = scenario();
    let path = dir.join("run.mcap");
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario), &every_frame()).unwrap();
    rec.event(0, Level::Info, "supervisor", "run started")
        .unwrap();
    rec.obstacles(
        0,
        &[VerticalCylinder {
            centre_m: [3.0, 4.0],
            radius_m: 0.5,
            height_m: 12.0,
        }],
    )
    .unwrap();
    let mut sweep = swarm_measure::proximity::Sweep::default();
    let mut metrics = swarm_measure::swarm_metrics::MetricsMonitor::for_scenario(&scenario);
    for k in 0..frames {
        let header = FrameHeader {
            tick: k,
            sim_time_ns: k * PERIOD_NS,
            flags: if k + 1 == frames {
                FrameHeader::FINAL
            } else {
                0
            },
        };
        let states = states(&scenario, k);
        rec.frame(&header, &states).unwrap();
        let positions: Vec<[f64; 3]> = states.iter().map(|s| s.position).collect();
        let closest = sweep.scan(&positions, 0.3);
        rec.safety(&header, closest, 0).unwrap();
        if let Some(sample) = metrics.observe(k, &states, closest.map(|c| c.distance)) {
            rec.metrics(header.sim_time_ns, &sample).unwrap();
        }
        let truth: Vec<VehicleTruth> = states
            .iter()
            .map(|s| VehicleTruth {
                id: s.id,
                velocity_disturbance: [0.5, 1.0, 1.5],
                mass_kg: 0.35,
                ..VehicleTruth::default()
            })
            .collect();
        rec.truth(&header, &truth).unwrap();
        let links: Vec<AgentLinkStats> = states
            .iter()
            .map(|s| AgentLinkStats {
                vehicle: s.id,
                channel: swarm_schemas::channel::Channel::Command.number(),
                counts: swarm_schemas::wire::LinkCounts {
                    sent: k + 1,
                    delivered: k,
                    lost: 1,
                    ..Default::default()
                },
                age_mean_ns: 2_000_000,
                age_max_ns: 4_000_000,
            })
            .collect();
        rec.comm(&header, &links).unwrap();
        if header.is_final() {
            continue;
        }
        let command = |id: u32| {
            if id.is_multiple_of(2) {
                Command::thrust_torque(id, k, 3.4, [0.0, 0.01, -0.02])
            } else {
                Command::force(id, k, [0.1, 0.0, -3.4])
            }
        };
        let lost = |id: u32| id == 3 && k % 2 == 1;
        // As the supervisor does: the tick's sent commands, then the applied ones.
        for s in &states {
            rec.command_sent(&SentCommand {
                sent_time_ns: header.sim_time_ns,
                due_time_ns: if lost(s.id) {
                    0
                } else {
                    header.sim_time_ns + 1000
                },
                command: command(s.id),
                fate: if lost(s.id) {
                    CommandFate::LOST
                } else {
                    CommandFate::DELIVERED
                },
                _reserved: 0,
            })
            .unwrap();
        }
        for s in &states {
            if !lost(s.id) {
                rec.command(header.sim_time_ns + 1000, &command(s.id))
                    .unwrap();
            }
            let t = Telemetry {
                tick: k,
                position_error: [0.1, -0.2, 0.3],
                heading_error: 0.01,
                neighbours: 3,
                id: s.id,
                ..Telemetry::default()
            };
            rec.telemetry(header.sim_time_ns + 1000, &t).unwrap();
        }
        rec.beacon(
            header.sim_time_ns,
            &Beacon {
                tick: k,
                sim_time_ns: header.sim_time_ns,
                position: states[0].position,
                heading: [0.1, 0.0, 0.0],
                leader: 0,
                ..Beacon::default()
            },
        )
        .unwrap();
    }
    let last = (frames - 1) * PERIOD_NS;
    let kinds = [
        EventKind::Collision {
            pair: [2, 5],
            distance_m: 0.25,
        },
        EventKind::DeadlineMiss { agent: 3, tick: 2 },
        EventKind::AgentExit {
            agent: 7,
            code: None,
            signal: Some(9),
        },
        EventKind::CommandRejected { agent: 1, tick: 1 },
        EventKind::Crash {
            agent: 4,
            cause: "ground_impact",
            tick: 3,
            speed_m_s: 13.9,
            position_m: [1.0, 2.0, 0.0],
        },
    ];
    for kind in &kinds {
        rec.event_with_kind(last, Level::Warning, "world", "something happened", kind)
            .unwrap();
    }
    // Reported late: its time is before the last frame's.
    rec.event(PERIOD_NS, Level::Error, "agent-3", "late report")
        .unwrap();
    let counts = rec.finish().unwrap();
    Written {
        path,
        counts,
        frames,
        vehicles: scenario.fleet.count as u64,
    }
}

/// Every message of the file: topic, log time, bytes.
fn messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect()
}

/// Every message on `topic`, decoded as `M`, with its log time.
fn decoded<M: prost::Message + Default>(path: &Path, topic: Topic) -> Vec<(u64, M)> {
    messages(path)
        .into_iter()
        .filter(|(t, _, _)| t == topic.name())
        .map(|(_, time, data)| (time, M::decode(&data[..]).unwrap()))
        .collect()
}

#[test]
fn recording_counts_match_what_was_written_and_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 5);
    let (frames, vehicles) = (w.frames, w.vehicles);
    assert_eq!(w.counts.get(Topic::Frame), frames);
    assert_eq!(w.counts.get(Topic::Tf), frames);
    assert_eq!(w.counts.get(Topic::Safety), frames);
    // Vehicle 3 lost the commands of ticks 1 and 3.
    assert_eq!(w.counts.get(Topic::Command), (frames - 1) * vehicles - 2);
    assert_eq!(w.counts.get(Topic::CommandSent), (frames - 1) * vehicles);
    assert_eq!(w.counts.get(Topic::Telemetry), (frames - 1) * vehicles);
    assert_eq!(w.counts.get(Topic::Events), 7);
    assert_eq!(w.counts.get(Topic::Log), 7);
    assert_eq!(w.counts.get(Topic::Scene), 2);

    let found = inspect(&w.path).unwrap();
    for (topic, n) in w.counts.iter() {
        assert_eq!(found.count(topic), n, "{}", topic.name());
        let seen = &found.topics[topic.name()];
        assert_eq!(seen.schema, topic.schema_name());
        assert_eq!(seen.schema_encoding, "protobuf");
        assert_eq!(seen.message_encoding, "protobuf");
    }
    assert_eq!(found.messages, w.counts.total());
    assert_eq!(found.undecodable(), 0);
    assert!(found.summary_agrees(), "{found:#?}");
    let summary = found.summary.as_ref().unwrap();
    assert_eq!(summary.messages, w.counts.total());
    assert_eq!(summary.metadata_records, 1);
}

#[test]
fn every_frame_tick_appears_once_and_log_time_never_decreases() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 6);
    let found = inspect(&w.path).unwrap();
    assert_eq!(
        found.frames,
        FrameTicks {
            count: 6,
            first: Some(0),
            last: Some(5),
            consecutive: true,
        }
    );
    assert!(found.log_time_non_decreasing);
    assert!(found.publish_time_is_log_time);
    assert_eq!(found.log_time_range_ns, Some((0, 5 * PERIOD_NS)));

    // The late event was written at the last time, and keeps its own in its timestamp.
    let logs = decoded::<Log>(&w.path, Topic::Log);
    let (time, late) = logs
        .iter()
        .find(|(_, log)| log.message == "late report")
        .unwrap();
    assert_eq!(*time, 5 * PERIOD_NS);
    assert_eq!(late.timestamp.unwrap().nsec() as u64, PERIOD_NS);
    assert_eq!(late.level, ::foxglove::schemas::log::Level::Error as i32);
    assert_eq!(late.name, "agent-3");
    assert!(late.file.ends_with("tests.rs") && late.line > 0, "{late:?}");
}

#[test]
fn metadata_holds_the_run_and_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 2);
    let found = inspect(&w.path).unwrap();
    let run = found.run_metadata().expect("swarm.run record");
    assert_eq!(run["run_id"], "test-run");
    assert_eq!(run["clock"], "lockstep");
    assert_eq!(run["swarm_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["seed"], "1");
    assert_eq!(run["vehicles"], "12");
    assert_eq!(run["scenario_name"], "c1-goal");
    assert_eq!(run["controller"], "c1");
    assert!(run["start_time"].ends_with('Z'), "{}", run["start_time"]);
    assert!(run["start_time_unix_ns"].parse::<u128>().unwrap() > 0);
    let scenario = scenario();
    let from_toml = Scenario::parse(&run["scenario_toml"], "metadata").unwrap();
    assert_eq!(from_toml, scenario);
    let from_json: Scenario = serde_json::from_str(&run["scenario_json"]).unwrap();
    assert_eq!(from_json, scenario);
}

#[test]
fn frame_message_carries_every_state_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 3);
    let frames = decoded::<proto::Frame>(&w.path, Topic::Frame);
    let (log_time, frame) = frames.iter().find(|(_, f)| f.tick == 2).unwrap();
    assert_eq!(*log_time, 2 * PERIOD_NS);
    assert_eq!(frame.sim_time_ns, 2 * PERIOD_NS);
    assert_eq!(frame.states().unwrap(), states(&scenario(), 2));
}

#[test]
fn commands_telemetry_truth_and_beacons_decode_to_what_was_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 3);
    let commands = decoded::<proto::Command>(&w.path, Topic::Command);
    let c = Command::try_from(&commands[1].1).unwrap();
    assert_eq!(c, Command::force(1, 0, [0.1, 0.0, -3.4]));
    assert_eq!(commands[1].1.kind, proto::CommandKind::Force as i32);
    let sent = decoded::<proto::SentCommand>(&w.path, Topic::CommandSent);
    let (time, lost) = &sent[12 + 3];
    assert_eq!(*time, PERIOD_NS);
    assert_eq!(
        (lost.fate, lost.due_time_ns),
        (proto::CommandFate::Lost as i32, None)
    );
    let lost = SentCommand::try_from(lost).unwrap();
    assert_eq!(lost.command, Command::force(3, 1, [0.1, 0.0, -3.4]));
    let delivered = SentCommand::try_from(&sent[1].1).unwrap();
    assert_eq!(
        (
            delivered.fate,
            delivered.sent_time_ns,
            delivered.due_time_ns
        ),
        (CommandFate::DELIVERED, 0, 1000)
    );
    assert_eq!(delivered.command, Command::force(1, 0, [0.1, 0.0, -3.4]));
    let telemetry = decoded::<proto::Telemetry>(&w.path, Topic::Telemetry);
    let t = Telemetry::try_from(&telemetry[13].1).unwrap();
    assert_eq!((t.id, t.tick, t.neighbours), (1, 1, 3));
    assert_eq!(t.position_error, [0.1, -0.2, 0.3]);
    let truth = decoded::<proto::Truth>(&w.path, Topic::Truth);
    let v = VehicleTruth::try_from(&truth[2].1.vehicles[5]).unwrap();
    assert_eq!(
        (v.id, v.mass_kg, v.velocity_disturbance),
        (5, 0.35, [0.5, 1.0, 1.5])
    );
    let beacons = decoded::<proto::Beacon>(&w.path, Topic::Beacon);
    let b = Beacon::try_from(&beacons[1].1).unwrap();
    assert_eq!(
        (b.tick, b.sim_time_ns, b.heading),
        (1, PERIOD_NS, [0.1, 0.0, 0.0])
    );
    let comm = decoded::<proto::Comm>(&w.path, Topic::Comm);
    let link = AgentLinkStats::from(&comm[2].1.links[4]);
    assert_eq!(
        (link.vehicle, link.counts.sent, link.counts.delivered),
        (4, 3, 2)
    );
    assert_eq!((link.age_mean_ns, link.age_max_ns), (2_000_000, 4_000_000));
    let events = decoded::<proto::Event>(&w.path, Topic::Events);
    let crash = events.iter().find_map(|(_, e)| match &e.kind {
        Some(proto::event::Kind::Crash(c)) => Some(c.clone()),
        _ => None,
    });
    let crash = crash.expect("the crash event");
    assert_eq!(crash.cause, proto::CrashCause::GroundImpact as i32);
    assert_eq!((crash.agent, crash.position_m), (4, vec![1.0, 2.0, 0.0]));
}

#[test]
fn wire_types_round_trip_through_the_proto_types() {
    let state = VehicleState {
        position: [1.0, -2.5, -10.0],
        velocity: [0.1, 0.2, 0.3],
        attitude: [0.5, 0.5, -0.5, 0.5],
        angular_velocity: [1e-300, -0.0, f64::MAX],
        id: 7,
        _reserved: 0,
    };
    let decode = |m: &proto::VehicleState| proto::VehicleState::decode(&m.encode_to_vec()[..]);
    let back = decode(&proto::VehicleState::from(&state)).unwrap();
    assert_eq!(VehicleState::try_from(&back).unwrap(), state);
    let t = Telemetry {
        tick: 9,
        velocity_estimate: [1.0, 2.0, 3.0],
        inverse_inertia_estimate: [4.0, 5.0, 6.0],
        leader_link: LeaderLink::HELD,
        id: 3,
        ..Telemetry::default()
    };
    let m = proto::Telemetry::decode(&proto::Telemetry::from(&t).encode_to_vec()[..]).unwrap();
    assert_eq!(Telemetry::try_from(&m).unwrap(), t);
    // A kind this version does not know survives as its number.
    let c = Command {
        kind: CommandKind(7),
        ..Command::force(2, 4, [1.0, 2.0, 3.0])
    };
    let m = proto::Command::decode(&proto::Command::from(&c).encode_to_vec()[..]).unwrap();
    assert_eq!(Command::try_from(&m).unwrap(), c);
    // Every setpoint kind round-trips with its attitude or heading; a thrust-torque
    // command writes neither (its recording is as before the setpoint kinds).
    for setpoint in [
        Command::thrust_attitude(2, 4, 3.4, [0.9, 0.1, -0.2, 0.3]),
        Command::thrust_rates(2, 4, 3.4, [0.1, 0.2, 0.3]),
        Command::velocity(2, 4, [1.0, -1.0, 0.5], 0.7),
        Command::position(2, 4, [5.0, 5.0, -10.0], -3.0),
    ] {
        let m = proto::Command::decode(&proto::Command::from(&setpoint).encode_to_vec()[..]);
        assert_eq!(Command::try_from(&m.unwrap()).unwrap(), setpoint);
    }
    let torque = proto::Command::from(&Command::thrust_torque(2, 4, 3.4, [0.0; 3]));
    assert!(torque.attitude.is_empty() && torque.yaw.is_none());
    // So does a fate; `due_time_ns` is kept for a delivered command only.
    for (fate, due) in [(CommandFate::DELIVERED, 40), (CommandFate(9), 0)] {
        let s = SentCommand {
            sent_time_ns: 30,
            due_time_ns: due,
            command: c,
            fate,
            _reserved: 0,
        };
        let m = proto::SentCommand::from(&s);
        assert_eq!(m.due_time_ns, (due > 0).then_some(due));
        let m = proto::SentCommand::decode(&m.encode_to_vec()[..]).unwrap();
        assert_eq!(SentCommand::try_from(&m).unwrap(), s);
    }
    let b = Beacon {
        tick: 5,
        sim_time_ns: 10_000_000,
        acceleration: [0.0, 0.0, -9.81],
        leader: 1,
        recipient: 4,
        ..Beacon::default()
    };
    assert_eq!(Beacon::try_from(&proto::Beacon::from(&b)).unwrap(), b);
    // A vector of the wrong length is refused, naming the field.
    let short = proto::VehicleState {
        attitude: vec![1.0, 0.0, 0.0],
        ..back
    };
    let err = VehicleState::try_from(&short).unwrap_err();
    assert_eq!((err.field, err.len, err.expected), ("attitude", 3, 4));
}

#[test]
fn tf_starts_with_the_enu_root_and_gives_each_vehicle_its_pose() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 2);
    let (_, tf) = &decoded::<FrameTransforms>(&w.path, Topic::Tf)[0];
    let transforms = &tf.transforms;
    assert_eq!(transforms.len() as u64, 1 + w.vehicles);
    assert_eq!(transforms[0].parent_frame_id, ENU_FRAME);
    assert_eq!(transforms[0].child_frame_id, WORLD_FRAME);
    let expected = states(&scenario(), 0);
    for (t, s) in transforms[1..].iter().zip(&expected) {
        assert_eq!(t.parent_frame_id, WORLD_FRAME);
        assert_eq!(t.child_frame_id, format!("vehicle_{}", s.id));
        // In single precision.
        let translation = t.translation.unwrap();
        assert_eq!(translation.y, s.position[1] as f32 as f64);
        assert!((translation.y - s.position[1]).abs() <= 1e-7 * s.position[1].abs());
        // Ours is [w, x, y, z]; Foxglove's {x, y, z, w}.
        let rotation = t.rotation.unwrap();
        assert_eq!(
            (rotation.w, rotation.z),
            (s.attitude[0] as f32 as f64, s.attitude[3] as f32 as f64)
        );
    }
    let (_, scene) = &decoded::<SceneUpdate>(&w.path, Topic::Scene)[0];
    assert_eq!(scene.entities.len() as u64, w.vehicles);
    let e = &scene.entities[4];
    assert_eq!(e.frame_id, "vehicle_4");
    let lifetime = e.lifetime.unwrap();
    assert_eq!((lifetime.sec(), lifetime.nsec()), (0, 0));
}

/// Every message type of `set`, by full name (`.swarm.Frame`), nested ones included.
fn message_types(set: &FileDescriptorSet) -> HashMap<String, &DescriptorProto> {
    fn add<'a>(
        prefix: &str,
        d: &'a DescriptorProto,
        out: &mut HashMap<String, &'a DescriptorProto>,
    ) {
        let name = format!("{prefix}.{}", d.name());
        for nested in &d.nested_type {
            add(&name, nested, out);
        }
        out.insert(name, d);
    }
    let mut out = HashMap::new();
    for file in &set.file {
        for d in &file.message_type {
            add(&format!(".{}", file.package()), d, &mut out);
        }
    }
    out
}

/// Walks `data` as a message of type `ty` (full name) of `types`: every field on the wire
/// must be declared, with a wire type its declared type has (repeated scalars packed), and
/// nested messages are walked too. Returns the numbers of the fields seen, per type.
fn walk(
    types: &HashMap<String, &DescriptorProto>,
    ty: &str,
    mut data: &[u8],
    seen: &mut BTreeMap<String, BTreeSet<i32>>,
) -> Result<(), String> {
    let d = types
        .get(ty)
        .ok_or(format!("{ty} is not in the descriptor"))?;
    while !data.is_empty() {
        let (number, wire) = decode_key(&mut data).map_err(|e| format!("{ty}: {e}"))?;
        let field = d
            .field
            .iter()
            .find(|f| f.number() == number as i32)
            .ok_or(format!("{ty}: field {number} is not in the descriptor"))?;
        let packed = field.label() == Label::Repeated;
        let expected = match field.r#type() {
            Type::String | Type::Bytes | Type::Message => WireType::LengthDelimited,
            _ if packed => WireType::LengthDelimited,
            Type::Double | Type::Fixed64 | Type::Sfixed64 => WireType::SixtyFourBit,
            Type::Float | Type::Fixed32 | Type::Sfixed32 => WireType::ThirtyTwoBit,
            _ => WireType::Varint,
        };
        if wire != expected {
            return Err(format!(
                "{ty}.{}: wire type {wire:?}, the descriptor says {expected:?}",
                field.name()
            ));
        }
        let skip = match wire {
            WireType::Varint => {
                decode_varint(&mut data).map_err(|e| e.to_string())?;
                0
            }
            WireType::SixtyFourBit => 8,
            WireType::ThirtyTwoBit => 4,
            _ => decode_varint(&mut data).map_err(|e| e.to_string())? as usize,
        };
        let (value, rest) = data
            .split_at_checked(skip)
            .ok_or(format!("{ty}: cut short"))?;
        if field.r#type() == Type::Message {
            walk(types, field.type_name(), value, seen)?;
        } else if packed && field.r#type() == Type::Double && value.len() % 8 != 0 {
            return Err(format!(
                "{ty}.{}: not a whole number of doubles",
                field.name()
            ));
        }
        data = rest;
        seen.entry(ty.to_owned()).or_default().insert(number as i32);
    }
    Ok(())
}

/// The descriptor a recording carries matches the encoding of every message in it.
#[test]
fn every_message_matches_the_descriptor_stored_in_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 3);
    let bytes = std::fs::read(&w.path).unwrap();
    let mut topics = BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(
            (
                schema.encoding.as_str(),
                m.channel.message_encoding.as_str()
            ),
            ("protobuf", "protobuf")
        );
        let set = FileDescriptorSet::decode(&schema.data[..]).unwrap();
        let types = message_types(&set);
        let ty = format!(".{}", schema.name);
        walk(&types, &ty, &m.data, &mut BTreeMap::new())
            .unwrap_or_else(|e| panic!("{}: {e}", m.channel.topic));
        topics.insert(m.channel.topic.clone());
    }
    let all: BTreeSet<String> = Topic::ALL.iter().map(|t| t.name().to_owned()).collect();
    assert_eq!(topics, all);
}

/// Every field of swarm's descriptor is one the proto types write: a message with every
/// field set shows every declared number on the wire (the check above shows no other).
#[test]
fn every_field_of_the_descriptor_is_written_by_the_proto_types() {
    let set = FileDescriptorSet::decode(&Topic::Frame.schema()[..]).unwrap();
    let types = message_types(&set);
    let v = |n: usize| vec![1.5; n];
    let full_state = proto::VehicleState {
        id: 1,
        position: v(3),
        velocity: v(3),
        attitude: v(4),
        angular_velocity: v(3),
    };
    let truth = proto::VehicleTruth {
        id: 1,
        velocity_disturbance: v(3),
        angular_disturbance: v(3),
        mass_kg: 1.0,
        inertia_kg_m2: v(3),
    };
    let link = proto::LinkCounts {
        vehicle: 1,
        channel: 1,
        sent: 1,
        delivered: 1,
        lost: 1,
        rate_limited: 1,
        blackout: 1,
        age_mean_ms: 1.0,
        age_max_ms: 1.0,
    };
    let t = Telemetry {
        tick: 1,
        position_error: [1.0; 3],
        velocity_error: [1.0; 3],
        heading_error: 1.0,
        attitude_error: 1.0,
        demanded_force: [1.0; 3],
        force: [1.0; 3],
        avoidance: [1.0; 3],
        velocity_estimate: [1.0; 3],
        velocity_disturbance_estimate: [1.0; 3],
        angular_disturbance_estimate: [1.0; 3],
        inverse_mass_estimate: 1.0,
        inverse_inertia_estimate: [1.0; 3],
        neighbours: 1,
        id: 1,
        leader_link: LeaderLink::HELD,
    };
    let b = Beacon {
        tick: 1,
        sim_time_ns: 1,
        position: [1.0; 3],
        velocity: [1.0; 3],
        acceleration: [1.0; 3],
        heading: [1.0; 3],
        leader: 1,
        recipient: 1,
    };
    let kinds = [
        EventKind::Collision {
            pair: [1, 2],
            distance_m: 0.1,
        },
        EventKind::DeadlineMiss { agent: 1, tick: 1 },
        EventKind::AgentExit {
            agent: 1,
            code: Some(0),
            signal: Some(9),
        },
        EventKind::CommandRejected { agent: 1, tick: 1 },
        EventKind::Crash {
            agent: 1,
            cause: "tipped",
            tick: 1,
            speed_m_s: 1.0,
            position_m: [1.0; 3],
        },
    ];
    let mut samples: Vec<(&str, Vec<u8>)> = vec![
        (
            ".swarm.Frame",
            proto::Frame {
                tick: 1,
                sim_time_ns: 1,
                vehicles: vec![full_state],
            }
            .encode_to_vec(),
        ),
        (
            ".swarm.Command",
            proto::Command::from(&Command {
                kind: CommandKind::FORCE,
                ..Command::thrust_torque(1, 1, 1.0, [1.0; 3])
            })
            .encode_to_vec(),
        ),
        (
            ".swarm.SentCommand",
            proto::SentCommand::from(&SentCommand {
                sent_time_ns: 1,
                due_time_ns: 1,
                command: Command {
                    kind: CommandKind::FORCE,
                    ..Command::thrust_torque(1, 1, 1.0, [1.0; 3])
                },
                fate: CommandFate::DELIVERED,
                _reserved: 0,
            })
            .encode_to_vec(),
        ),
        (
            ".swarm.SentCommand",
            proto::SentCommand::from(&SentCommand {
                sent_time_ns: 1,
                due_time_ns: 0,
                command: Command::force(1, 1, [1.0; 3]),
                fate: CommandFate::RATE_LIMITED,
                _reserved: 0,
            })
            .encode_to_vec(),
        ),
        // The setpoint fields: an attitude, and a heading.
        (
            ".swarm.Command",
            proto::Command::from(&Command::thrust_attitude(1, 1, 1.0, [0.5; 4])).encode_to_vec(),
        ),
        (
            ".swarm.Command",
            proto::Command::from(&Command::position(1, 1, [1.0; 3], 1.0)).encode_to_vec(),
        ),
        (
            ".swarm.SentCommand",
            proto::SentCommand::from(&SentCommand {
                sent_time_ns: 1,
                due_time_ns: 1,
                command: Command::thrust_attitude(1, 1, 1.0, [0.5; 4]),
                fate: CommandFate::DELIVERED,
                _reserved: 0,
            })
            .encode_to_vec(),
        ),
        (
            ".swarm.SentCommand",
            proto::SentCommand::from(&SentCommand {
                sent_time_ns: 1,
                due_time_ns: 1,
                command: Command::velocity(1, 1, [1.0; 3], 1.0),
                fate: CommandFate::DELIVERED,
                _reserved: 0,
            })
            .encode_to_vec(),
        ),
        (
            ".swarm.Telemetry",
            proto::Telemetry::from(&t).encode_to_vec(),
        ),
        (".swarm.Beacon", proto::Beacon::from(&b).encode_to_vec()),
        (
            ".swarm.Truth",
            proto::Truth {
                tick: 1,
                vehicles: vec![truth],
            }
            .encode_to_vec(),
        ),
        (
            ".swarm.Comm",
            proto::Comm {
                tick: 1,
                links: vec![link],
            }
            .encode_to_vec(),
        ),
        (
            ".swarm.Safety",
            proto::Safety {
                tick: 1,
                min_distance_m: Some(0.0),
                pair: vec![1, 2],
                new_collisions: 1,
            }
            .encode_to_vec(),
        ),
        (
            ".swarm.Metrics",
            proto::Metrics {
                tick: 1,
                order: Some(1.0),
                mean_speed_m_s: 1.0,
                components: 1,
                edges: 1,
                algebraic_connectivity: Some(0.0),
                nearest_neighbour_mean_m: Some(1.0),
            }
            .encode_to_vec(),
        ),
    ];
    for kind in &kinds {
        let mut event = proto::Event::default();
        event.set(proto::Level::Warning, "world", "text", Some(kind.into()));
        samples.push((".swarm.Event", event.encode_to_vec()));
    }
    let mut seen = BTreeMap::new();
    for (ty, data) in &samples {
        walk(&types, ty, data, &mut seen).unwrap_or_else(|e| panic!("{e}"));
    }
    for (name, d) in &types {
        let declared: BTreeSet<i32> = d.field.iter().map(|f| f.number()).collect();
        assert_eq!(seen.get(name), Some(&declared), "{name}");
    }
}

/// Negative control: the walk refuses a message under a descriptor it does not match
/// (a Command's varint field 3 is Telemetry's packed `position_error`), and a field the
/// descriptor lacks (DeadlineMiss has only fields 1 and 2).
/// The fields of each recorded wire type (its layout, `swarm wire-layout`) that its
/// message in `types` lacks, in words. `SentCommand.command` is flattened into the
/// message, as the recorder writes it, and so is `AgentLinkStats.counts`; a `_reserved` field and the frame header's `flags`
/// are not recorded; the link counts' ages are in ms, not ns.
fn wire_fields_missing(types: &HashMap<String, &DescriptorProto>) -> Vec<String> {
    const RECORDED: [(&str, &str); 8] = [
        ("FrameHeader", ".swarm.Frame"),
        ("VehicleState", ".swarm.VehicleState"),
        ("Command", ".swarm.Command"),
        ("SentCommand", ".swarm.SentCommand"),
        ("Telemetry", ".swarm.Telemetry"),
        ("Beacon", ".swarm.Beacon"),
        ("VehicleTruth", ".swarm.VehicleTruth"),
        ("AgentLinkStats", ".swarm.LinkCounts"),
    ];
    let layouts = swarm_schemas::wire_layout::layouts();
    let fields_of = |name: &str| -> Vec<&'static str> {
        let layout = layouts
            .iter()
            .find(|l| l.name == name)
            .expect("a wire type");
        layout.fields.iter().map(|f| f.name).collect()
    };
    let mut missing = Vec::new();
    for (wire, message) in RECORDED {
        let Some(descriptor) = types.get(message) else {
            missing.push(format!("{wire}: no message {message}"));
            continue;
        };
        let declared: BTreeSet<&str> = descriptor.field.iter().map(|f| f.name()).collect();
        let mut names = fields_of(wire);
        if wire == "SentCommand" {
            names.retain(|&n| n != "command");
            names.extend(fields_of("Command"));
        }
        if wire == "AgentLinkStats" {
            names.retain(|&n| n != "counts");
            names.extend(fields_of("LinkCounts"));
        }
        for name in names {
            let recorded = match (wire, name) {
                (_, "_reserved") | ("FrameHeader", "flags") => continue,
                ("AgentLinkStats", "age_mean_ns") => "age_mean_ms",
                ("AgentLinkStats", "age_max_ns") => "age_max_ms",
                (_, name) => name,
            };
            if !declared.contains(recorded) {
                missing.push(format!("{wire}.{name}: not in {message}"));
            }
        }
    }
    missing
}

/// The three declarations of a recorded type agree: its wire layout, the message the
/// file's descriptor declares, and what the reader gets back (the round trips above and
/// [`a_recording_reads_back_as_it_was_written`]).
#[test]
fn every_field_of_a_recorded_wire_type_is_in_its_message() {
    let set = FileDescriptorSet::decode(&Topic::Frame.schema()[..]).unwrap();
    let types = message_types(&set);
    assert_eq!(wire_fields_missing(&types), Vec::<String>::new());
    // Negative control: a message that lost a field is caught.
    let mut telemetry = (*types[".swarm.Telemetry"]).clone();
    telemetry.field.retain(|f| f.name() != "heading_error");
    let mut damaged = types.clone();
    damaged.insert(".swarm.Telemetry".to_owned(), &telemetry);
    assert_eq!(
        wire_fields_missing(&damaged),
        ["Telemetry.heading_error: not in .swarm.Telemetry"]
    );
}

#[test]
fn the_descriptor_check_refuses_a_mismatch() {
    let set = FileDescriptorSet::decode(&Topic::Frame.schema()[..]).unwrap();
    let types = message_types(&set);
    let command = proto::Command::from(&Command::force(1, 2, [1.0; 3])).encode_to_vec();
    let err = walk(&types, ".swarm.Telemetry", &command, &mut BTreeMap::new()).unwrap_err();
    assert!(err.contains("position_error"), "{err}");
    let telemetry = proto::Telemetry::from(&Telemetry {
        neighbours: 2,
        ..Telemetry::default()
    })
    .encode_to_vec();
    let err = walk(
        &types,
        ".swarm.DeadlineMiss",
        &telemetry,
        &mut BTreeMap::new(),
    )
    .unwrap_err();
    assert!(err.contains("not in the descriptor"), "{err}");
}

#[test]
fn only_the_chosen_topics_are_recorded_and_none_writes_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario();
    let path = dir.path().join("run.mcap");
    let options = RecordOptions {
        topics: TopicSet::parse("/frame,tf,events").unwrap(),
        tf_rate_hz: 100.0,
        ..RecordOptions::default()
    };
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario), &options).unwrap();
    for k in 0..12 {
        let header = FrameHeader {
            tick: k,
            sim_time_ns: k * PERIOD_NS,
            flags: if k == 11 { FrameHeader::FINAL } else { 0 },
        };
        let states = states(&scenario, k);
        rec.frame(&header, &states).unwrap();
        rec.safety(&header, None, 0).unwrap();
        rec.command(header.sim_time_ns, &Command::force(0, k, [0.0; 3]))
            .unwrap();
    }
    rec.event(0, Level::Info, "supervisor", "done").unwrap();
    let counts = rec.finish().unwrap();
    // 100 Hz at a 2 ms period: ticks 0, 5 and 10, and the final frame.
    assert_eq!(counts.get(Topic::Tf), 4);
    let found = inspect(&path).unwrap();
    let topics: BTreeSet<&str> = found.topics.keys().map(String::as_str).collect();
    assert_eq!(topics, BTreeSet::from(["/events", "/frame", "/tf"]));
    assert_eq!(found.count(Topic::Frame), 12);
    assert!(found.summary_agrees());
    let tf_ticks: Vec<u64> = decoded::<FrameTransforms>(&path, Topic::Tf)
        .iter()
        .map(|(t, _)| t / PERIOD_NS)
        .collect();
    assert_eq!(tf_ticks, [0, 5, 10, 11]);

    let none = dir.path().join("none.mcap");
    let options = RecordOptions {
        topics: TopicSet::NONE,
        ..RecordOptions::default()
    };
    let mut rec = Recorder::create(&none, &scenario, &metadata(&scenario), &options).unwrap();
    rec.frame(&FrameHeader::default(), &states(&scenario, 0))
        .unwrap();
    rec.flush().unwrap();
    assert_eq!(rec.finish().unwrap().total(), 0);
    assert!(!none.exists());
}

/// Ticks of the messages on `topic`, by the tick inside them.
fn ticks_on(path: &Path, topic: Topic) -> Vec<u64> {
    match topic {
        Topic::Telemetry => decoded::<proto::Telemetry>(path, topic)
            .iter()
            .map(|(_, m)| m.tick)
            .collect(),
        Topic::Command => decoded::<proto::Command>(path, topic)
            .iter()
            .map(|(_, m)| m.tick)
            .collect(),
        Topic::CommandSent => decoded::<proto::SentCommand>(path, topic)
            .iter()
            .map(|(_, m)| m.tick)
            .collect(),
        Topic::Safety => decoded::<proto::Safety>(path, topic)
            .iter()
            .map(|(_, m)| m.tick)
            .collect(),
        _ => unreachable!(),
    }
}

/// By default `/telemetry`, `/command` and `/command_sent` keep every 50th tick of a
/// 500 Hz run (10 Hz), every agent's message of such a tick, whenever it comes (a command
/// applied a tick late is kept with its tick); `/safety` keeps 50 Hz, the frame of a new
/// collision and the final frame; `/frame` keeps every frame. At full rate every message
/// is kept.
#[test]
fn the_sampled_topics_keep_whole_ticks_at_their_rate_and_safety_its_collisions() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = scenario();
    let record = |name: &str, options: &RecordOptions| {
        let path = dir.path().join(name);
        let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario), options).unwrap();
        for k in 0..=120 {
            let header = FrameHeader {
                tick: k,
                sim_time_ns: k * PERIOD_NS,
                flags: if k == 120 { FrameHeader::FINAL } else { 0 },
            };
            rec.frame(&header, &states(&scenario, k)).unwrap();
            rec.safety(&header, None, u64::from(k == 33)).unwrap();
            if header.is_final() {
                continue;
            }
            for id in 0..2 {
                let c = Command::force(id, k, [0.0; 3]);
                rec.command_sent(&SentCommand {
                    sent_time_ns: header.sim_time_ns,
                    due_time_ns: header.sim_time_ns + PERIOD_NS,
                    command: c,
                    fate: CommandFate::DELIVERED,
                    _reserved: 0,
                })
                .unwrap();
                let t = Telemetry {
                    tick: k,
                    id,
                    ..Telemetry::default()
                };
                rec.telemetry(header.sim_time_ns, &t).unwrap();
            }
            // Applied a tick later than sent.
            if let Some(before) = k.checked_sub(1) {
                for id in 0..2 {
                    rec.command(header.sim_time_ns, &Command::force(id, before, [0.0; 3]))
                        .unwrap();
                }
            }
        }
        rec.finish().unwrap();
        path
    };
    let sampled = record("sampled.mcap", &RecordOptions::default());
    assert_eq!(Recording::open(&sampled).unwrap().run.sample_every, 50);
    let kept = [0, 0, 50, 50, 100, 100];
    for topic in [Topic::Telemetry, Topic::CommandSent, Topic::Command] {
        assert_eq!(ticks_on(&sampled, topic), kept, "{}", topic.name());
    }
    let mut safety: Vec<u64> = (0..=120).step_by(10).collect();
    safety.insert(4, 33);
    assert_eq!(ticks_on(&sampled, Topic::Safety), safety);
    assert_eq!(inspect(&sampled).unwrap().count(Topic::Frame), 121);

    let options = RecordOptions {
        sample_rate_hz: Some(100.0),
        safety_rate_hz: Some(1.0),
        ..RecordOptions::default()
    };
    let faster = record("faster.mcap", &options);
    assert_eq!(ticks_on(&faster, Topic::Telemetry).len(), 2 * 24);
    assert_eq!(ticks_on(&faster, Topic::Safety), [0, 33, 120]);

    let full = record("full.mcap", &RecordOptions::default().full_rate());
    assert_eq!(Recording::open(&full).unwrap().run.sample_every, 1);
    let found = inspect(&full).unwrap();
    assert_eq!(found.count(Topic::Telemetry), 2 * 120);
    assert_eq!(found.count(Topic::CommandSent), 2 * 120);
    assert_eq!(found.count(Topic::Command), 2 * 119);
    assert_eq!(found.count(Topic::Safety), 121);
    assert_eq!(found.count(Topic::Tf), 121);
}

#[test]
fn topic_lists_parse_with_or_without_the_slash_and_unknown_ones_are_named() {
    let set = TopicSet::parse("frame,/tf").unwrap();
    assert!(set.contains(Topic::Frame) && set.contains(Topic::Tf));
    assert!(!set.contains(Topic::Command));
    assert_eq!(TopicSet::parse("all").unwrap(), TopicSet::ALL);
    assert!(TopicSet::parse("none").unwrap().is_empty());
    let err = TopicSet::parse("/frame,/frames").unwrap_err();
    assert!(
        err.contains("`/frames`") && err.contains("/telemetry"),
        "{err}"
    );
}

/// Recordings of earlier versions are JSON: they still open, and what is not JSON in
/// them is counted.
#[test]
fn a_json_recording_of_an_earlier_version_is_read_by_its_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.mcap");
    let mut writer = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let schema = writer
        .add_schema("swarm.Frame", "jsonschema", br#"{"type":"object"}"#)
        .unwrap();
    let frame = writer
        .add_channel(schema, "/frame", "json", &BTreeMap::new())
        .unwrap();
    let messages: [&[u8]; 3] = [br#"{"tick":0}"#, br#"{"tick":1,"vehicles":[]}"#, b"{tick"];
    for (k, data) in messages.into_iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: frame,
            sequence: k as u32,
            log_time: k as u64,
            publish_time: k as u64,
        };
        writer.write_to_known_channel(&header, data).unwrap();
    }
    writer.finish().unwrap();
    drop(writer);
    let found = inspect(&path).unwrap();
    assert_eq!(found.count(Topic::Frame), 3);
    assert_eq!(found.undecodable(), 1);
    assert_eq!((found.frames.count, found.frames.last), (2, Some(1)));
    assert_eq!(found.topics["/frame"].message_encoding, "json");
}

#[test]
fn a_recorder_dropped_without_finish_still_leaves_a_complete_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let scenario = scenario();
    let result = std::panic::catch_unwind(|| {
        let mut rec =
            Recorder::create(&path, &scenario, &metadata(&scenario), &every_frame()).unwrap();
        for k in 0..4 {
            let header = FrameHeader {
                tick: k,
                sim_time_ns: k * PERIOD_NS,
                flags: 0,
            };
            rec.frame(&header, &states(&scenario, k)).unwrap();
        }
        panic!("the supervisor failed mid-run");
    });
    assert!(result.is_err());
    let found = inspect(&path).unwrap();
    assert_eq!(found.count(Topic::Frame), 4);
    assert_eq!(found.frames.last, Some(3));
    assert!(found.summary_agrees(), "{found:#?}");
}

#[test]
fn flushed_messages_survive_a_process_killed_before_finish() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let scenario = scenario();
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario), &every_frame()).unwrap();
    for k in 0..3 {
        let header = FrameHeader {
            tick: k,
            sim_time_ns: k * PERIOD_NS,
            flags: 0,
        };
        rec.frame(&header, &states(&scenario, k)).unwrap();
    }
    rec.flush().unwrap();
    // What a SIGKILL now would leave: the bytes on disk, without summary or footer.
    let bytes = std::fs::read(&path).unwrap();
    drop(rec);
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let frames = mcap::MessageStream::new_with_options(&bytes, options)
        .unwrap()
        .map_while(Result::ok)
        .filter(|m| m.channel.topic == "/frame")
        .count();
    assert_eq!(frames, 3);
    // inspect() reports such a file as damaged rather than guessing.
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes).unwrap();
    let err = inspect(&cut).unwrap_err();
    assert!(matches!(err, RecordError::Read { .. }), "{err:?}");
    assert!(err.to_string().contains("cut.mcap"), "{err}");
}

#[test]
fn a_missing_file_is_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let err = inspect(&dir.path().join("nothing.mcap")).unwrap_err();
    assert!(matches!(err, RecordError::Open { .. }));
    assert!(err.to_string().contains("nothing.mcap"), "{err}");
}

#[test]
fn safety_without_a_pair_has_no_distance() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let scenario = scenario();
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario), &every_frame()).unwrap();
    let header = FrameHeader::default();
    rec.safety(&header, None, 0).unwrap();
    let pair = swarm_measure::proximity::ClosestPair {
        distance: 0.25,
        pair: [1, 4],
    };
    rec.safety(&header, Some(pair), 1).unwrap();
    rec.finish().unwrap();
    let safety = decoded::<proto::Safety>(&path, Topic::Safety);
    assert_eq!(
        (safety[0].1.min_distance_m, &safety[0].1.pair[..]),
        (None, &[][..])
    );
    let with_pair = &safety[1].1;
    assert_eq!(with_pair.min_distance_m, Some(0.25));
    assert_eq!(
        (&with_pair.pair[..], with_pair.new_collisions),
        (&[1, 4][..], 1)
    );
}

/// Records `ticks` frames of c1-goal into `path`, flushing after every `flush_every`, and
/// returns the file's bytes on disk before `finish` (what a SIGKILL then leaves) and after.
fn killed_and_finished(path: &Path, ticks: u64, flush_every: u64) -> (Vec<u8>, Vec<u8>) {
    let scenario = scenario();
    let mut rec = Recorder::create(path, &scenario, &metadata(&scenario), &every_frame()).unwrap();
    for k in 0..ticks {
        let header = FrameHeader {
            tick: k,
            sim_time_ns: k * PERIOD_NS,
            flags: 0,
        };
        rec.frame(&header, &states(&scenario, k)).unwrap();
        if (k + 1) % flush_every == 0 {
            rec.flush().unwrap();
        }
    }
    let killed = std::fs::read(path).unwrap();
    rec.finish().unwrap();
    (killed, std::fs::read(path).unwrap())
}

#[test]
fn a_killed_recording_is_rebuilt_from_its_intact_chunks_and_recovering_again_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    // Flushed after tick 99, 199 and 299; ticks 300 to 349 are in the open chunk.
    let (killed, _) = killed_and_finished(&path, 350, 100);
    std::fs::write(&path, &killed).unwrap();
    assert!(!is_finished(&path).unwrap());

    let Recovery::Rebuilt(rebuilt) = recover(&path, None).unwrap() else {
        panic!("a killed recording is not complete");
    };
    assert_eq!(rebuilt.written, path);
    assert_eq!(rebuilt.backup, Some(backup_path(&path)));
    assert_eq!(std::fs::read(backup_path(&path)).unwrap(), killed);
    assert!(
        rebuilt.end.is_some() && rebuilt.dropped_bytes > 0,
        "{rebuilt:?}"
    );
    assert_eq!(rebuilt.original_bytes, killed.len() as u64);
    assert_eq!(rebuilt.damaged_chunks, 0);
    let found = inspect(&path).unwrap();
    assert!(found.summary_agrees() && is_finished(&path).unwrap());
    assert!(found.frames.consecutive && found.frames.first == Some(0));
    assert!(found.frames.last >= Some(299), "{:?}", found.frames);
    assert_eq!(found.messages, rebuilt.messages);
    assert_eq!(found.log_time_range_ns, rebuilt.log_time_range_ns);
    assert_eq!(found.count(Topic::Frame), found.count(Topic::Tf));
    assert!(
        found
            .run_metadata()
            .is_some_and(|m| m["run_id"] == "test-run")
    );

    let before = std::fs::read(&path).unwrap();
    let again = recover(&path, None).unwrap();
    assert!(
        matches!(again, Recovery::Complete { messages, .. } if messages == found.messages),
        "{again:?}"
    );
    assert_eq!(
        std::fs::read(&path).unwrap(),
        before,
        "a complete file is left as it is"
    );
}

#[test]
fn recovering_to_another_file_leaves_the_original_alone() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let (killed, _) = killed_and_finished(&path, 150, 100);
    std::fs::write(&path, &killed).unwrap();
    let out = dir.path().join("fixed.mcap");
    let Recovery::Rebuilt(rebuilt) = recover(&path, Some(&out)).unwrap() else {
        panic!("a killed recording is not complete");
    };
    assert_eq!(
        (rebuilt.written.as_path(), rebuilt.backup),
        (out.as_path(), None)
    );
    assert_eq!(std::fs::read(&path).unwrap(), killed);
    assert!(!backup_path(&path).exists());
    assert!(inspect(&out).unwrap().summary_agrees());
    // In place now: the backup it would make must not replace an earlier one.
    std::fs::write(backup_path(&path), b"earlier").unwrap();
    let refused = recover(&path, None).unwrap_err();
    assert!(
        matches!(refused, RecoverError::BackupExists { .. }),
        "{refused}"
    );
}

/// Wherever the writer stopped, the rebuilt file is complete and holds a prefix of the
/// messages; a file cut before its header is not taken for a recording.
#[test]
fn a_recording_cut_anywhere_is_rebuilt_into_a_complete_prefix() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let (_, finished) = killed_and_finished(&path, 400, 60);
    let total = inspect(&path).unwrap().messages;
    let cuts = (1..24).map(|i| finished.len() * i / 24).chain([4, 8, 20]);
    for cut in cuts {
        let file = dir.path().join(format!("cut-{cut}.mcap"));
        std::fs::write(&file, &finished[..cut]).unwrap();
        match recover(&file, None) {
            Ok(Recovery::Rebuilt(r)) => {
                let found = inspect(&file).unwrap();
                assert!(found.summary_agrees(), "cut at {cut}");
                assert!(
                    found.frames.consecutive && found.messages <= total,
                    "cut at {cut}"
                );
                let end = r.end.as_ref().map_or(cut as u64, |e| e.offset);
                assert_eq!(r.dropped_bytes, cut as u64 - end, "cut at {cut}");
            }
            Ok(complete) => panic!("cut at {cut} taken for complete: {complete:?}"),
            Err(e) => assert!(
                cut < 64 && matches!(e, RecoverError::NotMcap { .. }),
                "cut at {cut}: {e}"
            ),
        }
    }
}

#[test]
fn a_damaged_chunk_is_skipped_and_the_chunks_after_it_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let (_, mut bytes) = killed_and_finished(&path, 400, 100);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chunks = &summary.chunk_indexes;
    assert!(chunks.len() >= 4, "{} chunks", chunks.len());
    // A byte in the middle of the compressed data of the last chunk but one.
    let damaged = &chunks[chunks.len() - 2];
    let at = (damaged.chunk_start_offset + damaged.chunk_length / 2) as usize;
    bytes[at] ^= 0xff;
    std::fs::write(&path, &bytes).unwrap();
    let Recovery::Rebuilt(rebuilt) = recover(&path, None).unwrap() else {
        panic!("a damaged chunk goes unnoticed");
    };
    assert_eq!((rebuilt.damaged_chunks, rebuilt.end), (1, None));
    assert_eq!(rebuilt.chunks as usize, chunks.len() - 1);
    assert_eq!(rebuilt.dropped_bytes, damaged.chunk_length);
    let found = inspect(&path).unwrap();
    assert!(found.summary_agrees());
    assert_eq!(
        found.frames.last,
        Some(399),
        "the chunks after the damaged one are kept"
    );
    assert!(
        found.frames.first == Some(0) && !found.frames.consecutive,
        "the damaged chunk's frames are missing: {:?}",
        found.frames
    );
}

#[test]
fn a_recording_reads_back_as_it_was_written() {
    let dir = tempfile::tempdir().unwrap();
    let frames = 20;
    let written = record_run(dir.path(), frames);
    let recording = Recording::open(&written.path).unwrap();
    let scenario = scenario();

    assert_eq!(recording.run.run_id, "test-run");
    assert_eq!(recording.run.clock, "lockstep");
    assert_eq!(recording.run.seed, scenario.seed);
    assert_eq!(recording.run.scenario.name, scenario.name);
    assert_eq!(recording.vehicles(), scenario.fleet.count);

    assert_eq!(recording.frames.len() as u64, frames);
    for (k, frame) in recording.frames.iter().enumerate() {
        assert_eq!(frame.tick, k as u64);
        assert_eq!(frame.sim_time_ns, k as u64 * PERIOD_NS);
        // Bit for bit: the yaw quaternions are not short decimals.
        assert_eq!(frame.states, states(&scenario, k as u64));
    }
    let per_tick = (frames - 1) as usize * scenario.fleet.count;
    // Vehicle 3 lost the commands of odd ticks.
    assert_eq!(
        recording.commands.len(),
        per_tick - (frames as usize - 1) / 2
    );
    assert_eq!(recording.commands_sent.len(), per_tick);
    let lost = &recording.commands_sent[scenario.fleet.count + 3];
    assert_eq!(lost.time_ns, PERIOD_NS);
    assert_eq!(
        (
            lost.message.fate,
            lost.message.command.id,
            lost.message.command.tick
        ),
        (CommandFate::LOST, 3, 1)
    );
    let c = &recording.commands[1];
    assert_eq!(c.time_ns, 1000);
    assert_eq!(c.message, Command::force(1, 0, [0.1, 0.0, -3.4]));
    assert_eq!(recording.telemetry.len(), per_tick);
    let t = &recording.telemetry[scenario.fleet.count + 2].message;
    assert_eq!((t.tick, t.id, t.neighbours), (1, 2, 3));
    assert_eq!(t.position_error, [0.1, -0.2, 0.3]);
    assert_eq!(recording.beacons.len(), frames as usize - 1);
    // Log times never decrease, so a beacon logged after telemetry takes its time.
    let beacon = &recording.beacons[3];
    assert_eq!(beacon.message.tick, 3);
    assert_eq!(beacon.message.sim_time_ns, beacon.time_ns);
    assert!(beacon.time_ns >= 3 * PERIOD_NS);
    assert_eq!(recording.truth.len() as u64, frames);
    assert_eq!(recording.truth[0].vehicles[0].mass_kg, 0.35);
    assert_eq!(recording.safety.len() as u64, frames);
    assert!(recording.safety[0].min_distance_m.is_some());
    assert_eq!(recording.comm.len() as u64, frames);
    assert_eq!(recording.comm[4].message.links[0].counts.sent, 5);
    assert_eq!(recording.comm[4].message.links[0].channel, "command");
    assert_eq!(recording.events.len(), 7);
    assert!(recording.events.iter().any(|e| e.message.kind.is_some()));
}

#[test]
fn an_unfinished_recording_is_refused_with_the_way_out() {
    let dir = tempfile::tempdir().unwrap();
    let written = record_run(dir.path(), 5);
    let bytes = std::fs::read(&written.path).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let err = Recording::open(&cut).unwrap_err().to_string();
    assert!(err.contains("swarm recover"), "{err}");
    let not_mcap = dir.path().join("scenario.mcap");
    std::fs::write(&not_mcap, C1_GOAL).unwrap();
    let err = Recording::open(&not_mcap).unwrap_err().to_string();
    assert!(err.contains("is not an MCAP file"), "{err}");
}

/// A recording of an earlier version (JSON messages, JSON Schemas) still opens as a
/// [`Recording`], its numbers exact.
#[test]
fn a_json_recording_of_an_earlier_version_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("old.mcap");
    let scenario = scenario();
    let mut writer = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let sampling = super::metadata::Sampling {
        sample_every: 1,
        safety_every: 1,
        tf_rate_hz: 50.0,
    };
    let mut record =
        super::metadata::run_metadata(&scenario, &metadata(&scenario), sampling).unwrap();
    // Recordings of that time kept every tick and did not say so.
    for key in [
        "sample_every_ticks",
        "safety_every_ticks",
        "tf_rate_hz",
        "sampling",
    ] {
        assert!(record.metadata.remove(key).is_some(), "{key}");
    }
    writer.write_metadata(&record).unwrap();
    let messages: [(&str, &str); 5] = [
        (
            "/frame",
            r#"{"tick":3,"sim_time_ns":6000000,"vehicles":[{"id":0,"position":[0.1,0.2,-0.30000000000000004],"velocity":[0,0,0],"attitude":[1,0,0,0],"angular_velocity":[0,0,0]}]}"#,
        ),
        (
            "/command",
            r#"{"id":0,"tick":3,"kind":"force","thrust":0.0,"vector":[1.5,0,-3.4]}"#,
        ),
        (
            "/safety",
            r#"{"tick":3,"min_distance_m":null,"pair":null,"new_collisions":0}"#,
        ),
        (
            "/comm",
            r#"{"tick":3,"links":[{"vehicle":0,"channel":"beacon","sent":2,"delivered":1,"lost":1,"rate_limited":0,"blackout":0,"age_mean_ms":2.0,"age_max_ms":4.0}]}"#,
        ),
        (
            "/events",
            r#"{"level":"warning","source":"world","message":"late","kind":{"type":"deadline_miss","agent":0,"tick":3}}"#,
        ),
    ];
    for (k, (topic, json)) in messages.into_iter().enumerate() {
        let schema = writer
            .add_schema(&format!("swarm{topic}"), "jsonschema", b"{}")
            .unwrap();
        let channel = writer
            .add_channel(schema, topic, "json", &BTreeMap::new())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 0,
            log_time: 6_000_000 + k as u64,
            publish_time: 6_000_000 + k as u64,
        };
        writer
            .write_to_known_channel(&header, json.as_bytes())
            .unwrap();
    }
    writer.finish().unwrap();
    drop(writer);

    let recording = Recording::open(&path).unwrap();
    assert_eq!(recording.run.run_id, "test-run");
    assert_eq!(recording.run.sample_every, 1, "every tick kept");
    let frame = &recording.frames[0];
    assert_eq!((frame.tick, frame.sim_time_ns), (3, 6_000_000));
    assert_eq!(frame.states[0].position, [0.1, 0.2, -0.30000000000000004]);
    let c = &recording.commands[0];
    assert_eq!(c.message, Command::force(0, 3, [1.5, 0.0, -3.4]));
    assert_eq!(recording.safety[0].min_distance_m, None);
    assert_eq!(recording.comm[0].message.links[0].channel, "beacon");
    let event = &recording.events[0].message;
    assert_eq!(
        (event.level.as_str(), event.message.as_str()),
        ("warning", "late")
    );
    // The same structured form a protobuf recording gives.
    let kind = EventKind::DeadlineMiss { agent: 0, tick: 3 };
    let protobuf = dir.path().join("new.mcap");
    let mut rec =
        Recorder::create(&protobuf, &scenario, &metadata(&scenario), &every_frame()).unwrap();
    rec.event_with_kind(0, Level::Warning, "world", "late", &kind)
        .unwrap();
    rec.finish().unwrap();
    let new = Recording::open(&protobuf).unwrap();
    assert_eq!(new.events[0].message, *event);
}

/// The protobuf type of `field` as the topics table writes it: `[]` repeated, `?`
/// optional, a message by its name without the package's dot.
fn field_type(field: &prost_types::FieldDescriptorProto) -> String {
    let ty = match field.r#type() {
        Type::Message | Type::Enum => field.type_name().trim_start_matches('.').to_owned(),
        other => other
            .as_str_name()
            .trim_start_matches("TYPE_")
            .to_lowercase(),
    };
    if field.label() == Label::Repeated {
        format!("[]{ty}")
    } else if field.proto3_optional() {
        format!("{ty}?")
    } else {
        ty
    }
}

/// `docs/topics.md`, made from the topics and the descriptor the files carry.
fn topics_table() -> String {
    let set = FileDescriptorSet::decode(&Topic::Frame.schema()[..]).unwrap();
    let types = message_types(&set);
    let fields = |name: &str| -> String {
        types[name]
            .field
            .iter()
            .map(|f| format!("`{}` {}", f.name(), field_type(f)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = String::from(
        "# The topics of `run.mcap`\n\n\
         Every topic is protobuf with its schema in the file. Units are SI (m, m/s, rad, \
         rad/s, N, N m, kg) unless the name says otherwise (`_ns`, `_ms`); positions are \
         NED, quaternions scalar first; an enum's values are in the file's schema. A type `[]T` is repeated, `T?` optional (absent, not zero, when unset).\n\n\
         `/frame` has every frame; by default `/telemetry`, `/command` and `/command_sent` \
         keep 10 Hz of ticks, `/safety` and `/tf` 50 Hz (`swarm run --full-rate` keeps \
         every message; the `swarm.run` metadata says which ticks a file keeps, and \
         [recording.md](recording.md) why). `/tf`, a view for the 3D \
         panel, holds the poses in single precision; every other number is exact.\n\n\
         This file is made by the test `tests::the_topics_table_is_current` of the \
         recorder crate from the descriptor the recordings carry (`SWARM_BLESS=1 cargo \
         test --release -p swarm-recorder topics_table` rewrites it).\n\n\
         | topic | message | fields |\n|---|---|---|\n",
    );
    let mut nested = BTreeSet::new();
    for topic in Topic::ALL {
        let schema = topic.schema_name();
        let key = format!(".{schema}");
        let listed = if types.contains_key(&key) {
            for f in &types[&key].field {
                if f.r#type() == Type::Message {
                    nested.insert(f.type_name().to_owned());
                }
            }
            fields(&key)
        } else {
            "Foxglove's own schema".to_owned()
        };
        out += &format!("| `{}` | `{schema}` | {listed} |\n", topic.name());
    }
    out += "\nThe messages inside them:\n\n| message | fields |\n|---|---|\n";
    while let Some(name) = nested.pop_first() {
        for f in &types[&name].field {
            if f.r#type() == Type::Message {
                nested.insert(f.type_name().to_owned());
            }
        }
        out += &format!(
            "| `{}` | {} |\n",
            name.trim_start_matches('.'),
            fields(&name)
        );
    }
    out
}

/// `docs/topics.md` lists every topic and field the recorder writes.
#[test]
fn the_topics_table_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/topics.md");
    let table = topics_table();
    if std::env::var_os("SWARM_BLESS").is_some() {
        std::fs::write(&path, &table).unwrap();
    }
    let written = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        written == table,
        "docs/topics.md is out of date: rewrite it with SWARM_BLESS=1 (test the_topics_table_is_current)"
    );
}

mod hostile;
