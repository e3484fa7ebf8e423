//! `swarm run --live` and `swarm replay --live`: a Foxglove WebSocket client (the SDK's
//! subprotocol `foxglove.sdk.v1`) is told of every recorded topic as protobuf with its
//! schema, and gets frames, transforms and the scene once it subscribes; the run's
//! recording is the one a run without `--live` writes.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, ChildStderr, Command, Stdio};
use std::time::{Duration, Instant};

use prost::Message as _;
use serde_json::{Value, json};
use swarm_recorder::{Recording, Topic, proto};
use swarm_tests::{scenario_path, swarm, temp_dir};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::{Message, WebSocket};

use crate::verify::record;

/// The subprotocol of the Foxglove SDK's WebSocket server.
const SUBPROTOCOL: &str = "foxglove.sdk.v1";
/// Opcode of a binary `messageData`.
const MESSAGE_DATA: u8 = 1;

/// A child that a failing test does not leave behind.
struct KillOnDrop(Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        if self.0.try_wait().is_ok_and(|s| s.is_none()) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

/// Reads `stderr` until a line for each of `prefixes` has come; returns their rests, and
/// a thread that reads the rest of it (so that the child never blocks on a full pipe).
fn lines_starting_with(
    stderr: ChildStderr,
    prefixes: &[&str],
) -> (Vec<String>, std::thread::JoinHandle<String>) {
    let mut stderr = BufReader::new(stderr);
    let mut found: Vec<Option<String>> = vec![None; prefixes.len()];
    let mut seen = String::new();
    while found.iter().any(Option::is_none) {
        let mut line = String::new();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "stderr ended before {prefixes:?}: {seen}"
        );
        for (p, f) in prefixes.iter().zip(&mut found) {
            if let Some(rest) = line.strip_prefix(p) {
                *f = Some(rest.trim_end().to_owned());
            }
        }
        seen.push_str(&line);
    }
    let rest = std::thread::spawn(move || {
        let mut rest = String::new();
        let _ = stderr.read_to_string(&mut rest);
        rest
    });
    (found.into_iter().map(Option::unwrap).collect(), rest)
}

/// The `ws://…` address of the announcement line's rest.
fn url_of(announcement: &str) -> String {
    let url = announcement.split_whitespace().next().unwrap().to_owned();
    assert!(url.starts_with("ws://127.0.0.1:"), "{announcement}");
    url
}

/// A client connected with the SDK's subprotocol, reads time out after 20 s.
fn connect(url: &str) -> WebSocket<TcpStream> {
    let mut request = url.into_client_request().unwrap();
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        HeaderValue::from_static(SUBPROTOCOL),
    );
    let stream = TcpStream::connect(url.strip_prefix("ws://").unwrap()).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    let (socket, response) = tungstenite::client(request, stream).unwrap();
    assert_eq!(
        response.headers().get("Sec-WebSocket-Protocol").unwrap(),
        SUBPROTOCOL
    );
    socket
}

/// What the server advertised: per topic its channel.
type Channels = BTreeMap<String, Value>;

/// Reads `serverInfo`, then `advertise` messages until every topic of `expected` is
/// advertised; checks each one's encodings and schema name.
fn server_info_and_channels(
    socket: &mut WebSocket<TcpStream>,
    expected: &[Topic],
) -> (Value, Channels) {
    let mut info = None;
    let mut channels = Channels::new();
    while info.is_none() || expected.iter().any(|t| !channels.contains_key(t.name())) {
        let Message::Text(text) = socket.read().unwrap() else {
            continue;
        };
        let message: Value = serde_json::from_str(&text).unwrap();
        match message["op"].as_str() {
            Some("serverInfo") => info = Some(message),
            Some("advertise") => {
                for c in message["channels"].as_array().unwrap() {
                    channels.insert(c["topic"].as_str().unwrap().to_owned(), c.clone());
                }
            }
            _ => {}
        }
    }
    for topic in expected {
        let c = &channels[topic.name()];
        assert_eq!(c["encoding"], "protobuf", "{c}");
        assert_eq!(c["schemaEncoding"], "protobuf", "{c}");
        assert_eq!(c["schemaName"], topic.schema_name(), "{c}");
        assert!(!c["schema"].as_str().unwrap().is_empty(), "{c}");
    }
    (info.unwrap(), channels)
}

/// Subscribes to `topics` (subscription id = position + 1).
fn subscribe(socket: &mut WebSocket<TcpStream>, channels: &Channels, topics: &[Topic]) {
    let subscriptions: Vec<Value> = topics
        .iter()
        .enumerate()
        .map(|(i, t)| json!({"id": i + 1, "channelId": channels[t.name()]["id"]}))
        .collect();
    let message = json!({"op": "subscribe", "subscriptions": subscriptions});
    socket
        .send(Message::Text(message.to_string().into()))
        .unwrap();
}

/// Reads until a `messageData` of every subscription of `topics` came (within 60 s);
/// returns per topic the payloads and log times received.
fn data_of(
    socket: &mut WebSocket<TcpStream>,
    topics: &[Topic],
) -> BTreeMap<Topic, Vec<(u64, Vec<u8>)>> {
    let mut got: BTreeMap<Topic, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    let give_up = Instant::now() + Duration::from_secs(60);
    while topics.iter().any(|t| !got.contains_key(t)) {
        assert!(Instant::now() < give_up, "only {:?} came", got.keys());
        let Message::Binary(data) = socket.read().unwrap() else {
            continue;
        };
        assert_eq!(data[0], MESSAGE_DATA);
        let id = u32::from_le_bytes(data[1..5].try_into().unwrap()) as usize;
        let time = u64::from_le_bytes(data[5..13].try_into().unwrap());
        got.entry(topics[id - 1])
            .or_default()
            .push((time, data[13..].to_vec()));
    }
    got
}

/// Waits up to `timeout` for `child` and returns its exit code.
fn exit_code(child: &mut Child, timeout: Duration) -> Option<i32> {
    let give_up = Instant::now() + timeout;
    while child.try_wait().unwrap().is_none() {
        assert!(Instant::now() < give_up, "still running after {timeout:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait().unwrap().code()
}

/// What two lockstep recordings of one scenario share: every message count, the frames
/// and safety measurements, and every command and telemetry sample. Those two are
/// compared by tick and vehicle: their log times and their order within a tick depend on
/// when the supervisor drained them (a message is never logged before one already
/// written), with or without `--live`.
fn assert_same_content(a: &Path, b: &Path) {
    let (ia, ib) = (
        swarm_recorder::inspect(a).unwrap(),
        swarm_recorder::inspect(b).unwrap(),
    );
    for topic in Topic::ALL {
        assert_eq!(ia.count(topic), ib.count(topic), "{}", topic.name());
    }
    let (ra, rb) = (Recording::open(a).unwrap(), Recording::open(b).unwrap());
    assert!(ra.frames == rb.frames, "the frames differ");
    assert!(ra.safety == rb.safety, "the safety measurements differ");
    let commands = |r: &Recording| {
        let mut c: Vec<_> = r.commands.iter().map(|c| c.message).collect();
        c.sort_by_key(|c| (c.tick, c.id));
        c
    };
    assert!(commands(&ra) == commands(&rb), "the commands differ");
    let telemetry = |r: &Recording| {
        let mut t: Vec<_> = r.telemetry.iter().map(|t| t.message).collect();
        t.sort_by_key(|t| (t.tick, t.id));
        t
    };
    assert!(telemetry(&ra) == telemetry(&rb), "the telemetry differs");
}

/// A lockstep run with `--live` on a free port: the client connects while the world waits
/// for the agent the test starts by hand, is told of every topic, gets frames, `/tf` and
/// the vehicles' scene; a second client that never reads does not hold the run back; the
/// run exits 0 with the recording a run without `--live` writes.
#[test]
fn a_live_run_serves_every_topic_to_a_foxglove_client_and_records_the_same() {
    let dir = temp_dir();
    let out = dir.path().join("live");
    let mut run = KillOnDrop(
        swarm()
            .arg("run")
            .arg(scenario_path("c1-goal"))
            .args(["--duration", "0.3", "--out"])
            .arg(&out)
            .args(["--manual-agent", "0", "--live", "127.0.0.1:0"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let stderr = run.0.stderr.take().unwrap();
    let (found, rest) = lines_starting_with(stderr, &["live view: ", "start agent 0 yourself: "]);
    let url = url_of(&found[0]);
    assert!(found[0].contains("Foxglove WebSocket"), "{}", found[0]);

    let mut socket = connect(&url);
    let (info, channels) = server_info_and_channels(&mut socket, &Topic::ALL);
    assert!(
        info["name"].as_str().unwrap().starts_with("swarm"),
        "{info}"
    );
    let topics = [Topic::Frame, Topic::Tf, Topic::Scene];
    subscribe(&mut socket, &channels, &topics);
    // A client that subscribes to everything and never reads: the server drops what it
    // cannot send rather than hold the run back.
    let mut stalled = connect(&url);
    let (_, stalled_channels) = server_info_and_channels(&mut stalled, &Topic::ALL);
    subscribe(&mut stalled, &stalled_channels, &Topic::ALL);
    stalled.flush().unwrap();

    let mut words = found[1].split_whitespace();
    let mut agent = KillOnDrop(
        Command::new(words.next().unwrap())
            .args(words)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let got = data_of(&mut socket, &topics);
    let frame = proto::Frame::decode(got[&Topic::Frame][0].1.as_slice()).unwrap();
    assert_eq!(frame.vehicles.len(), 12);
    assert_eq!(got[&Topic::Frame][0].0, frame.sim_time_ns);
    let tf = foxglove_transforms(&got[&Topic::Tf][0].1);
    assert_eq!(tf, 1 + 12, "the root transform and one per vehicle");
    drop(socket);

    let code = exit_code(&mut run.0, Duration::from_secs(120));
    drop(stalled);
    let stderr = rest.join().unwrap();
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(exit_code(&mut agent.0, Duration::from_secs(30)), Some(0));

    let plain = record("c1-goal", &dir.path().join("plain"), &[], &[0]);
    assert_same_content(&out.join("run.mcap"), &plain.join("run.mcap"));
}

/// `swarm replay --live`: the recording's channels are served as the file declares them,
/// and a client that comes after the start still gets the scene and the frames.
#[test]
fn a_replay_serves_the_recording_live() {
    let dir = temp_dir();
    let out = record("c1-goal", &dir.path().join("run"), &[], &[0]);
    // 0.3 s of frames at a tenth of the recorded rate: 3 s to connect and subscribe.
    let mut replay = KillOnDrop(
        swarm()
            .args(["replay".as_ref(), out.as_os_str()])
            .args(["--speed", "0.1", "--live", "127.0.0.1:0"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let stderr = replay.0.stderr.take().unwrap();
    let (found, rest) = lines_starting_with(stderr, &["live view: "]);
    let mut socket = connect(&url_of(&found[0]));
    let recorded = [
        Topic::Frame,
        Topic::Tf,
        Topic::Safety,
        Topic::Command,
        Topic::Telemetry,
        Topic::Events,
        Topic::Log,
        Topic::Scene,
    ];
    let (_, channels) = server_info_and_channels(&mut socket, &recorded);
    let topics = [Topic::Frame, Topic::Scene];
    subscribe(&mut socket, &channels, &topics);
    let got = data_of(&mut socket, &topics);
    let recording = Recording::open(&out.join("run.mcap")).unwrap();
    let frame = proto::Frame::decode(got[&Topic::Frame][0].1.as_slice()).unwrap();
    assert!(
        recording
            .frames
            .iter()
            .any(|f| (f.tick, f.sim_time_ns) == (frame.tick, frame.sim_time_ns)),
        "tick {} is not recorded",
        frame.tick
    );
    drop(socket);
    let code = exit_code(&mut replay.0, Duration::from_secs(60));
    assert_eq!(code, Some(0), "{}", rest.join().unwrap());
}

/// The number of transforms in a `foxglove.FrameTransforms` message.
fn foxglove_transforms(data: &[u8]) -> usize {
    // FrameTransforms { repeated FrameTransform transforms = 1; }: count field 1's entries.
    let mut count = 0;
    let mut buf = data;
    while !buf.is_empty() {
        let key = prost::encoding::decode_varint(&mut buf).unwrap();
        assert_eq!(key, (1 << 3) | 2, "field 1, length-delimited");
        let len = prost::encoding::decode_varint(&mut buf).unwrap() as usize;
        buf = &buf[len..];
        count += 1;
    }
    count
}

/// A port in use is refused before the run starts, saying what to do; an ADDR that is no
/// address (the scenario taken for it) is refused by the parser.
#[test]
fn a_port_in_use_is_a_clear_error_before_the_run() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let dir = temp_dir();
    let out = dir.path().join("run");
    let output = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .arg("--out")
        .arg(&out)
        .args(["--live", &format!("127.0.0.1:{port}")])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!("cannot serve the live view on 127.0.0.1:{port}"))
            && stderr.contains("--live 127.0.0.1:0"),
        "{stderr}"
    );
    assert!(!out.join("run.mcap").exists());
    assert!(!out.join("scenario.toml").exists());

    let output = swarm()
        .args(["run", "--live"])
        .arg(scenario_path("c1-goal"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("is not an address HOST:PORT"), "{stderr}");
}
