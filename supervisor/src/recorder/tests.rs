use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;
use swarm_schemas::Scenario;
use swarm_schemas::wire::{AgentLinkStats, Beacon, Command, FrameHeader, Telemetry, VehicleState};

use super::*;

const C1_GOAL: &str = include_str!("../../../scenarios/c1-goal.toml");

fn scenario() -> Scenario {
    Scenario::parse(C1_GOAL, "c1-goal.toml").expect("c1-goal parses")
}

fn metadata(scenario: &Scenario) -> RunMetadata {
    RunMetadata::new("test-run", "lockstep", scenario)
}

const PERIOD_NS: u64 = 2_000_000;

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

/// Records `frames` ticks of a 12-vehicle run: frame, safety, a command and telemetry per
/// vehicle, and events of every kind, one of them given a time earlier than the last.
fn record_run(dir: &Path, frames: u64) -> Written {
    let scenario = scenario();
    let path = dir.join("run.mcap");
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario)).unwrap();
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
    let mut sweep = crate::proximity::Sweep::default();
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
                channel: AgentLinkStats::COMMAND,
                sent: k + 1,
                delivered: k,
                lost: 1,
                age_mean_ns: 2_000_000,
                age_max_ns: 4_000_000,
                ..AgentLinkStats::default()
            })
            .collect();
        rec.comm(&header, &links).unwrap();
        if header.is_final() {
            continue;
        }
        for s in &states {
            let c = if s.id % 2 == 0 {
                Command::thrust_torque(s.id, k, 3.4, [0.0, 0.01, -0.02])
            } else {
                Command::force(s.id, k, [0.1, 0.0, -3.4])
            };
            rec.command(header.sim_time_ns + 1000, &c).unwrap();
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

/// Every message of the file: topic, log time, JSON.
fn messages(path: &Path) -> Vec<(String, u64, Value)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let json = serde_json::from_slice(&m.data).unwrap();
            (m.channel.topic.clone(), m.log_time, json)
        })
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
    assert_eq!(w.counts.get(Topic::Command), (frames - 1) * vehicles);
    assert_eq!(w.counts.get(Topic::Telemetry), (frames - 1) * vehicles);
    assert_eq!(w.counts.get(Topic::Events), 7);
    assert_eq!(w.counts.get(Topic::Log), 7);
    assert_eq!(w.counts.get(Topic::Scene), 2);

    let found = inspect(&w.path).unwrap();
    for (topic, n) in w.counts.iter() {
        assert_eq!(found.count(topic), n, "{}", topic.name());
        let seen = &found.topics[topic.name()];
        assert_eq!(seen.schema, topic.schema_name());
        assert_eq!(seen.schema_encoding, "jsonschema");
        assert_eq!(seen.message_encoding, "json");
    }
    assert_eq!(found.messages, w.counts.total());
    assert_eq!(found.invalid_json(), 0);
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
    let all = messages(&w.path);
    let late = all
        .iter()
        .find(|(topic, _, json)| topic == "/log" && json["message"] == "late report")
        .unwrap();
    assert_eq!(late.1, 5 * PERIOD_NS);
    assert_eq!(late.2["timestamp"]["nsec"], PERIOD_NS);
    assert_eq!(late.2["level"], 4);
    assert_eq!(late.2["name"], "agent-3");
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
fn frame_message_carries_every_state_under_the_schema_field_names() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 3);
    let all = messages(&w.path);
    let (_, log_time, frame) = all
        .iter()
        .find(|(t, _, j)| t == "/frame" && j["tick"] == 2)
        .unwrap();
    assert_eq!(*log_time, 2 * PERIOD_NS);
    assert_eq!(frame["sim_time_ns"], 2 * PERIOD_NS);

    let schema = Topic::Frame.schema();
    let keys = |v: &Value| {
        v.as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect::<BTreeSet<_>>()
    };
    assert_eq!(keys(frame), keys(&schema["properties"]));
    let vehicle_schema = &schema["properties"]["vehicles"]["items"]["properties"];
    let expected = states(&scenario(), 2);
    let vehicles = frame["vehicles"].as_array().unwrap();
    assert_eq!(vehicles.len(), expected.len());
    for (v, s) in vehicles.iter().zip(&expected) {
        assert_eq!(keys(v), keys(vehicle_schema));
        let decoded: [f64; 4] = serde_json::from_value(v["attitude"].clone()).unwrap();
        // Bit for bit: serde_json writes the shortest text that parses back to the same f64.
        assert_eq!(decoded, s.attitude);
        assert_eq!(v["id"], s.id);
    }
}

#[test]
fn tf_starts_with_the_enu_root_and_gives_each_vehicle_its_pose() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 2);
    let all = messages(&w.path);
    let (_, _, tf) = all.iter().find(|(t, _, _)| t == "/tf").unwrap();
    let transforms = tf["transforms"].as_array().unwrap();
    assert_eq!(transforms.len() as u64, 1 + w.vehicles);
    assert_eq!(transforms[0]["parent_frame_id"], ENU_FRAME);
    assert_eq!(transforms[0]["child_frame_id"], WORLD_FRAME);
    let expected = states(&scenario(), 0);
    for (t, s) in transforms[1..].iter().zip(&expected) {
        assert_eq!(t["parent_frame_id"], WORLD_FRAME);
        assert_eq!(t["child_frame_id"], format!("vehicle_{}", s.id));
        assert_eq!(t["translation"]["y"], s.position[1]);
        // Ours is [w, x, y, z]; Foxglove's {x, y, z, w}.
        assert_eq!(t["rotation"]["w"], s.attitude[0]);
        assert_eq!(t["rotation"]["z"], s.attitude[3]);
    }
    let (_, _, scene) = all.iter().find(|(t, _, _)| t == "/scene").unwrap();
    let entities = scene["entities"].as_array().unwrap();
    assert_eq!(entities.len() as u64, w.vehicles);
    assert_eq!(entities[4]["frame_id"], "vehicle_4");
    assert_eq!(entities[4]["lifetime"]["sec"], 0);
    assert_eq!(entities[4]["lifetime"]["nsec"], 0);
}

/// Checks `value` against the parts of JSON Schema the recorder's schemas use: type,
/// properties, required, additionalProperties, items, minItems, maxItems, const, enum,
/// oneOf, minimum and maximum.
fn validate(value: &Value, schema: &Value, at: &str) -> Result<(), String> {
    let fail = |what: String| Err(format!("{at}: {what}"));
    if let Some(types) = schema.get("type") {
        let types: Vec<&str> = match types {
            Value::String(t) => vec![t.as_str()],
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
            _ => return fail("bad type".into()),
        };
        let ok = types.iter().any(|t| match *t {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "number" => value.is_number(),
            "integer" => value.is_u64() || value.is_i64(),
            "boolean" => value.is_boolean(),
            "null" => value.is_null(),
            _ => false,
        });
        if !ok {
            return fail(format!("{value} is not {types:?}"));
        }
    }
    if let Some(c) = schema.get("const")
        && c != value
    {
        return fail(format!("{value} is not {c}"));
    }
    if let Some(Value::Array(options)) = schema.get("enum")
        && !options.contains(value)
    {
        return fail(format!("{value} is not one of {options:?}"));
    }
    if let Some(Value::Array(branches)) = schema.get("oneOf") {
        let matching = branches
            .iter()
            .filter(|b| validate(value, b, at).is_ok())
            .count();
        if matching != 1 {
            return fail(format!("{value} matches {matching} branches of oneOf"));
        }
    }
    if let Some(n) = value.as_f64() {
        if schema
            .get("minimum")
            .and_then(Value::as_f64)
            .is_some_and(|m| n < m)
        {
            return fail(format!("{n} below minimum"));
        }
        if schema
            .get("maximum")
            .and_then(Value::as_f64)
            .is_some_and(|m| n > m)
        {
            return fail(format!("{n} above maximum"));
        }
    }
    if let Value::Object(fields) = value {
        let properties = schema.get("properties").and_then(Value::as_object);
        for name in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            if !fields.contains_key(name.as_str().unwrap()) {
                return fail(format!("missing {name}"));
            }
        }
        for (name, field) in fields {
            match properties.and_then(|p| p.get(name)) {
                Some(s) => validate(field, s, &format!("{at}.{name}"))?,
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    return fail(format!("unexpected field {name}"));
                }
                None => {}
            }
        }
    }
    if let Value::Array(items) = value {
        let len = items.len() as u64;
        if schema
            .get("minItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| len < m)
        {
            return fail(format!("{len} items, too few"));
        }
        if schema
            .get("maxItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| len > m)
        {
            return fail(format!("{len} items, too many"));
        }
        if let Some(s) = schema.get("items") {
            for (i, item) in items.iter().enumerate() {
                validate(item, s, &format!("{at}[{i}]"))?;
            }
        }
    }
    Ok(())
}

#[test]
fn every_message_validates_against_the_schema_stored_in_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let w = record_run(dir.path(), 3);
    let bytes = std::fs::read(&w.path).unwrap();
    let mut topics = BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let schema: Value = serde_json::from_slice(&schema.data).unwrap();
        let value: Value = serde_json::from_slice(&m.data).unwrap();
        validate(&value, &schema, &m.channel.topic).unwrap();
        topics.insert(m.channel.topic.clone());
    }
    let all: BTreeSet<String> = Topic::ALL.iter().map(|t| t.name().to_owned()).collect();
    assert_eq!(topics, all);
}

#[test]
fn the_validator_rejects_what_the_schemas_forbid() {
    let frame = Topic::Frame.schema();
    let good = serde_json::json!({ "tick": 1, "sim_time_ns": 2, "vehicles": [] });
    validate(&good, &frame, "/frame").unwrap();
    let extra = serde_json::json!({ "tick": 1, "sim_time_ns": 2, "vehicles": [], "x": 0 });
    assert!(validate(&extra, &frame, "/frame").is_err());
    let missing = serde_json::json!({ "tick": 1, "vehicles": [] });
    assert!(validate(&missing, &frame, "/frame").is_err());
    let log = Topic::Log.schema();
    let bad_level = serde_json::json!({
        "timestamp": { "sec": 0, "nsec": 0 }, "level": 9, "message": "", "name": "",
        "file": "", "line": 0,
    });
    assert!(validate(&bad_level, &log, "/log").is_err());
}

#[test]
fn a_recorder_dropped_without_finish_still_leaves_a_complete_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let scenario = scenario();
    let result = std::panic::catch_unwind(|| {
        let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario)).unwrap();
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
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario)).unwrap();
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
fn safety_without_a_pair_is_null() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let scenario = scenario();
    let mut rec = Recorder::create(&path, &scenario, &metadata(&scenario)).unwrap();
    let header = FrameHeader::default();
    rec.safety(&header, None, 0).unwrap();
    let pair = crate::proximity::ClosestPair {
        distance: 0.25,
        pair: [1, 4],
    };
    rec.safety(&header, Some(pair), 1).unwrap();
    rec.finish().unwrap();
    let safety: Vec<Value> = messages(&path)
        .into_iter()
        .filter(|(t, _, _)| t == "/safety")
        .map(|(_, _, j)| j)
        .collect();
    assert!(safety[0]["min_distance_m"].is_null() && safety[0]["pair"].is_null());
    assert_eq!(safety[1]["min_distance_m"], 0.25);
    assert_eq!(safety[1]["pair"], serde_json::json!([1, 4]));
    assert_eq!(safety[1]["new_collisions"], 1);
}

/// Records `ticks` frames of c1-goal into `path`, flushing after every `flush_every`, and
/// returns the file's bytes on disk before `finish` (what a SIGKILL then leaves) and after.
fn killed_and_finished(path: &Path, ticks: u64, flush_every: u64) -> (Vec<u8>, Vec<u8>) {
    let scenario = scenario();
    let mut rec = Recorder::create(path, &scenario, &metadata(&scenario)).unwrap();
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
    assert_eq!(recording.commands.len(), per_tick);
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
    assert_eq!(recording.comm[4].message.links[0].sent, 5);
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
    assert!(Recording::open(&not_mcap).is_err());
}
