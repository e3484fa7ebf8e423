//! The recording as a reader without swarm's code sees it: the reference Python reader
//! (`mcap` with `mcap-protobuf-support` from PyPI) decodes every topic of a fresh run
//! through the descriptors in the file alone. `.ci/run` installs the modules; a machine
//! without them skips the test, unless `CI` is set.

use std::process::Command;
use std::time::Duration;

use serde_json::Value;
use swarm_recorder::Topic;
use swarm_tests::temp_dir;

use crate::processes::Run;

/// Decodes every message of the recording given as argument and prints, as JSON, per
/// topic its count and values the test checks against what swarm knows.
const READER: &str = r#"
import json, sys
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

topics = {}
def seen(topic):
    return topics.setdefault(topic, {"count": 0})

with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    for schema, channel, message, m in reader.iter_decoded_messages():
        t = seen(channel.topic)
        t["count"] += 1
        t["schema"] = schema.name
        if channel.topic == "/frame":
            t.setdefault("first_tick", m.tick)
            t["last_tick"] = m.tick
            t["last_positions"] = [list(v.position) for v in m.vehicles]
            t["last_attitudes"] = [list(v.attitude) for v in m.vehicles]
        elif channel.topic == "/tf":
            t["root"] = [m.transforms[0].parent_frame_id, m.transforms[0].child_frame_id]
            t["children"] = [x.child_frame_id for x in m.transforms[1:]]
            t["last_translation"] = [m.transforms[1].translation.x, m.transforms[1].translation.y, m.transforms[1].translation.z]
        elif channel.topic == "/command":
            t.setdefault("ids", [])
            if m.id not in t["ids"]:
                t["ids"].append(m.id)
            t["kind"] = m.DESCRIPTOR.fields_by_name["kind"].enum_type.values_by_number[m.kind].name
        elif channel.topic == "/command_sent":
            fate = m.DESCRIPTOR.fields_by_name["fate"].enum_type.values_by_number[m.fate].name
            t.setdefault("fates", {})
            t["fates"][fate] = t["fates"].get(fate, 0) + 1
            t["due_after_sent"] = t.get("due_after_sent", True) and (
                not m.HasField("due_time_ns") or m.due_time_ns >= m.sent_time_ns)
        elif channel.topic == "/telemetry":
            t["last_tick"] = max(t.get("last_tick", 0), m.tick)
            t["vector_lengths"] = [len(m.position_error), len(m.inverse_inertia_estimate)]
        elif channel.topic == "/safety":
            if m.HasField("min_distance_m"):
                t["min_distance_m"] = min(t.get("min_distance_m", float("inf")), m.min_distance_m)
        elif channel.topic == "/events":
            t.setdefault("messages", []).append(m.message)
        elif channel.topic == "/log":
            t.setdefault("names", [])
            if m.name not in t["names"]:
                t["names"].append(m.name)
        elif channel.topic == "/scene":
            t.setdefault("entities", []).append(len(m.entities))
        elif channel.topic == "/truth":
            t["vehicles"] = len(m.vehicles)
            t["mass_kg"] = m.vehicles[0].mass_kg
        elif channel.topic == "/beacon":
            t.setdefault("leaders", [])
            if m.leader not in t["leaders"]:
                t["leaders"].append(m.leader)
            t["to_itself"] = t.get("to_itself", 0) + (m.recipient == m.leader)
        elif channel.topic == "/comm":
            link = m.links[0]
            t["channel"] = link.DESCRIPTOR.fields_by_name["channel"].enum_type.values_by_number[link.channel].name
            t["links"] = len(m.links)
json.dump(topics, sys.stdout)
"#;

/// Whether `python3` has the reference reader's modules.
fn python_reader_installed() -> bool {
    Command::new("python3")
        .args(["-c", "import mcap.reader, mcap_protobuf.decoder"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// c4-one-leader (13 quadrotors, one leader, a `[truth]` table) with links on, so that
/// every topic has messages: 0.2 s, 100 ticks, every message of each (`--full-rate`).
#[test]
fn the_reference_python_reader_decodes_every_topic_through_the_schemas_in_the_file() {
    if !python_reader_installed() {
        let why = "python3 lacks the modules mcap and mcap_protobuf (hint: python3 -m pip \
                   install mcap mcap-protobuf-support protobuf)";
        assert!(std::env::var_os("CI").is_none(), "{why}");
        eprintln!("skipped: {why}");
        return;
    }
    let dir = temp_dir();
    let args = ["--duration", "0.2", "--latency", "1ms", "--full-rate"];
    // What the reader sees is checked here, not the flight: a violation (2) is allowed.
    let summary =
        Run::start("c4-one-leader", dir.path(), &args).finish(Duration::from_secs(120), &[0, 2]);
    let recording = dir.path().join("run.mcap");
    let mcap = swarm_recorder::inspect(&recording).unwrap();
    let script = dir.path().join("read.py");
    std::fs::write(&script, READER).unwrap();
    let output = Command::new("python3")
        .arg(&script)
        .arg(&recording)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let read: Value = serde_json::from_slice(&output.stdout).unwrap();
    for topic in Topic::ALL {
        let t = &read[topic.name()];
        assert_eq!(t["count"], mcap.count(topic), "{}", topic.name());
        assert!(mcap.count(topic) > 0, "{} has no message", topic.name());
        assert_eq!(t["schema"], topic.schema_name());
    }

    let vehicles = summary.vehicles as u64;
    let frame = &read["/frame"];
    assert_eq!(frame["count"], summary.frames_recorded);
    assert_eq!(
        (&frame["first_tick"], &frame["last_tick"]),
        (&0.into(), &summary.ticks.into())
    );
    // The last frame is the summary's final state, bit for bit.
    for (i, agent) in summary.agents.iter().enumerate() {
        let position: [f64; 3] =
            serde_json::from_value(frame["last_positions"][i].clone()).unwrap();
        let attitude: [f64; 4] =
            serde_json::from_value(frame["last_attitudes"][i].clone()).unwrap();
        assert_eq!(
            (position, attitude),
            (agent.final_state.position, agent.final_state.attitude)
        );
    }
    let tf = &read["/tf"];
    assert_eq!(tf["root"], serde_json::json!(["world_enu", "world"]));
    assert_eq!(tf["children"][12], "vehicle_12");
    // In single precision: /tf is a view (/frame has the exact numbers).
    let last = summary.agents[0]
        .final_state
        .position
        .map(|x| x as f32 as f64);
    assert_eq!(tf["last_translation"], serde_json::json!(last));
    let commands = &read["/command"];
    assert_eq!(commands["ids"].as_array().unwrap().len() as u64, vehicles);
    assert_eq!(commands["kind"], "thrust_torque");
    // Every command the agents sent went through its 1 ms link: none lost.
    let sent = &read["/command_sent"];
    assert_eq!(sent["count"], vehicles * summary.ticks);
    assert_eq!(
        sent["fates"],
        serde_json::json!({ "delivered": vehicles * summary.ticks })
    );
    assert_eq!(sent["due_after_sent"], true);
    let telemetry = &read["/telemetry"];
    assert_eq!(telemetry["count"], vehicles * summary.ticks);
    assert_eq!(telemetry["last_tick"], summary.ticks - 1);
    assert_eq!(telemetry["vector_lengths"], serde_json::json!([3, 3]));
    assert_eq!(
        read["/safety"]["min_distance_m"].as_f64(),
        summary.min_inter_agent_distance_m
    );
    assert!(
        read["/events"]["messages"][0]
            .as_str()
            .unwrap()
            .contains("started")
    );
    assert!(
        read["/log"]["names"]
            .as_array()
            .unwrap()
            .contains(&"supervisor".into())
    );
    assert_eq!(read["/scene"]["entities"][0], vehicles);
    let truth = &read["/truth"];
    assert_eq!(truth["vehicles"], vehicles);
    assert!(truth["mass_kg"].as_f64().unwrap() > 0.0);
    let beacon = &read["/beacon"];
    assert_eq!(beacon["leaders"], serde_json::json!([0]));
    assert_eq!(beacon["to_itself"], 0);
    let comm = &read["/comm"];
    assert_eq!(comm["channel"], "command");
    assert!(comm["links"].as_u64().unwrap() >= vehicles);
}
