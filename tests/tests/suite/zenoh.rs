//! `--transport zenoh`: the agents join the world's gateway over Zenoh (TCP on the
//! loopback here, as from another computer), and the run is the iceoryx2 run: the same
//! trajectories bit for bit in lockstep, the same complete log.

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::Duration;

use swarm_recorder::Topic;
use swarm_schemas::summary::Summary;
use swarm_tests::{scenario_path, swarm, temp_dir};

use crate::processes::{Run, no_process_left};

/// `swarm run NAME EXTRA --transport zenoh` against the same run in-process: every final
/// state equal, every agent completed, every command and telemetry sample in the log
/// (recorded at full rate, so that every one that crossed the gateway is counted).
fn assert_zenoh_equals_in_process(name: &str, extra: &[&str], vehicles: u64) {
    let (dir, local) = (temp_dir(), temp_dir());
    let over_zenoh = [extra, &["--transport", "zenoh", "--full-rate"]].concat();
    let summary = Run::start(name, dir.path(), &over_zenoh).finish(Duration::from_secs(300), &[0]);
    let in_process = [extra, &["--in-process"]].concat();
    let expected =
        Run::start(name, local.path(), &in_process).finish(Duration::from_secs(120), &[0]);
    assert_eq!(summary.clock, "lockstep");
    assert_eq!(summary.agents.len(), expected.agents.len());
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "{name}: vehicle {}", a.id);
        assert!(
            a.outcome.is_completed(),
            "{name}: vehicle {}: {}",
            a.id,
            a.outcome
        );
    }
    let comm = summary.comm.as_ref().expect("a multi-process run");
    assert_eq!((comm.commands_missing, comm.deadline_misses), (0, 0));
    let ticks = summary.frames_recorded - 1;
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert_eq!(mcap.count(Topic::Command), vehicles * ticks);
    assert_eq!(mcap.count(Topic::Telemetry), vehicles * ticks);
    assert!(mcap.summary_agrees());
    no_process_left(dir.path());
}

#[test]
fn lockstep_over_zenoh_equals_in_process_bit_for_bit() {
    assert_zenoh_equals_in_process("c1-goal", &["--duration", "2"], 12);
}

/// Leaders' beacons go up through the gateway and come down to the followers with the
/// next frame; states perceived through the links come down with the frame too.
#[test]
fn beacons_and_delivered_states_cross_the_gateway() {
    assert_zenoh_equals_in_process("c5-rot-both", &["--duration", "1"], 16);
    assert_zenoh_equals_in_process(
        "c1-goal",
        &["--duration", "1", "--links", "own_state,neighbour_state"],
        12,
    );
}

/// Every vehicle of a c1-goal run of `duration` s (`summary`) completed and ended where
/// the in-process run's does.
fn assert_c1_goal_flew_as_in_process(summary: &Summary, duration: f64) {
    let local = temp_dir();
    let duration = duration.to_string();
    let expected = Run::start(
        "c1-goal",
        local.path(),
        &["--duration", &duration, "--in-process"],
    )
    .finish(Duration::from_secs(120), &[0]);
    assert_eq!(summary.agents.len(), expected.agents.len());
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
        assert!(a.outcome.is_completed(), "vehicle {}: {}", a.id, a.outcome);
    }
}

/// The command `swarm run` (`run`, its stderr piped) prints for the hand-started agent
/// `id`.
fn printed_command(run: &mut std::process::Child, id: u32) -> String {
    let mut stderr = BufReader::new(run.stderr.take().unwrap());
    let mut line = String::new();
    let prefix = format!("start agent {id} yourself: ");
    loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "no command printed"
        );
        if let Some((_, command)) = line.split_once(&prefix) {
            return command.trim().to_owned();
        }
    }
}

/// A vehicle whose agent the user starts: the run prints the command, which needs no
/// scenario or run id (the gateway sends them), and the run completes with it.
#[test]
fn an_agent_started_by_hand_joins_with_the_printed_command() {
    let dir = temp_dir();
    let mut run = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args([
            "--duration",
            "0.5",
            "--transport",
            "zenoh",
            "--manual-agent",
            "3",
        ])
        .arg("--out")
        .arg(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let command = printed_command(&mut run, 3);
    let args: Vec<&str> = command.split_whitespace().skip(1).collect();
    assert!(
        args.contains(&"--connect") && !args.contains(&"--scenario"),
        "{command}"
    );
    let agent = swarm().args(&args).output().unwrap();
    assert!(
        agent.status.success(),
        "{command}: {}",
        String::from_utf8_lossy(&agent.stderr)
    );
    assert!(run.wait().unwrap().success());
    let summary = swarm_tests::read_summary(dir.path());
    assert_c1_goal_flew_as_in_process(&summary, 0.5);
    no_process_left(dir.path());
}

/// A vehicle the run does not have has no key: its agent is refused when it connects,
/// with a hint at the key.
#[test]
fn the_gateway_refuses_a_vehicle_the_scenario_does_not_have() {
    let dir = temp_dir();
    let mut run = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args([
            "--duration",
            "0.5",
            "--transport",
            "zenoh",
            "--manual-agent",
            "0",
        ])
        .arg("--out")
        .arg(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let command = printed_command(&mut run, 0);
    let right: Vec<&str> = command.split_whitespace().skip(1).collect();
    let id = right.iter().position(|a| *a == "--id").unwrap() + 1;
    let mut wrong = right.clone();
    wrong[id] = "12";
    let wrong = swarm().args(&wrong).output().unwrap();
    assert_eq!(wrong.status.code(), Some(1));
    let said = String::from_utf8_lossy(&wrong.stderr);
    assert!(said.contains("agent 12") && said.contains("key"), "{said}");
    let right = swarm().args(&right).output().unwrap();
    assert!(right.status.success());
    assert!(run.wait().unwrap().success());
    no_process_left(dir.path());
}

#[test]
fn listen_without_the_zenoh_transport_is_refused_with_a_hint() {
    let dir = temp_dir();
    let output = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--listen", "127.0.0.1:7447", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let said = String::from_utf8_lossy(&output.stderr);
    assert!(said.contains("--transport zenoh"), "{said}");
}

/// Listening beyond the loopback without TLS or authentication is refused before any
/// process starts, with what it would expose and the way out; `--insecure` is the way
/// (the network-namespace test below listens on a veth address with it).
#[test]
fn listening_beyond_the_loopback_needs_tls_or_insecure() {
    for listen in ["tcp/0.0.0.0:7447", "192.168.7.1"] {
        let dir = temp_dir();
        let output = swarm()
            .arg("run")
            .arg(scenario_path("c1-goal"))
            .args(["--transport", "zenoh", "--listen", listen, "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(output.status.code(), Some(1), "{listen}");
        let said = String::from_utf8_lossy(&output.stderr);
        assert!(
            said.contains("over TLS") && said.contains("--insecure"),
            "{said}"
        );
        assert!(!dir.path().join("run.mcap").exists(), "nothing started");
    }
    // Port 0 would be a port no agent knows.
    let output = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args([
            "--transport",
            "zenoh",
            "--listen",
            "tcp/127.0.0.1:0",
            "--out",
        ])
        .arg(temp_dir().path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("port 0"));
    // Negative control: the loopback needs no flag (a free port; a run of a few ticks).
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let listen = format!("tcp/127.0.0.1:{port}");
    let dir = temp_dir();
    let output = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--transport", "zenoh", "--listen", &listen])
        .args(["--duration", "0.01", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{said}");
}

/// A network namespace with a veth link to this one, removed when dropped: another
/// computer, as far as the agent inside can tell. `None` where the test may not make
/// one (not root, no `ip`).
struct OtherHost {
    name: String,
    /// The address of this side of the link; the namespace's is the next one.
    here: String,
}

impl OtherHost {
    fn make() -> Option<OtherHost> {
        let pid = std::process::id();
        let name = format!("swarm-test-{pid}");
        let (outside, inside) = (
            format!("swt{}a", pid % 100_000),
            format!("swt{}b", pid % 100_000),
        );
        let (third, fourth) = ((pid >> 6) & 255, (pid & 63) * 4);
        let here = format!("10.231.{third}.{}", fourth + 1);
        let there = format!("10.231.{third}.{}", fourth + 2);
        let ip = |args: &[&str]| {
            std::process::Command::new("ip")
                .args(args)
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success())
        };
        if !ip(&["netns", "add", &name]) {
            return None;
        }
        let host = OtherHost { name, here };
        let made = ip(&[
            "link", "add", &outside, "type", "veth", "peer", "name", &inside,
        ]) && ip(&["link", "set", &inside, "netns", &host.name])
            && ip(&["addr", "add", &format!("{}/30", host.here), "dev", &outside])
            && ip(&["link", "set", &outside, "up"])
            && ip(&[
                "-n",
                &host.name,
                "addr",
                "add",
                &format!("{there}/30"),
                "dev",
                &inside,
            ])
            && ip(&["-n", &host.name, "link", "set", &inside, "up"]);
        made.then_some(host)
    }
}

impl Drop for OtherHost {
    fn drop(&mut self) {
        // Deleting the namespace deletes its end of the link, and with it the other.
        let _ = std::process::Command::new("ip")
            .args(["netns", "del", &self.name])
            .status();
    }
}

/// Vehicle 3's agent in a network namespace of its own, reaching the world's gateway
/// over a veth link (the other agents over the host's side of it): the run equals the
/// in-process one.
#[test]
fn an_agent_in_another_network_namespace_flies_its_vehicle() {
    let Some(host) = OtherHost::make() else {
        eprintln!("skipped: cannot make a network namespace here (needs root and `ip`)");
        return;
    };
    let dir = temp_dir();
    let listen = format!("tcp/{}:7447", host.here);
    let extra = ["--duration", "0.5"];
    let mut run = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(extra)
        .args([
            "--transport",
            "zenoh",
            "--manual-agent",
            "3",
            "--listen",
            &listen,
            "--insecure",
        ])
        .arg("--out")
        .arg(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let exe = swarm().get_program().to_owned();
    // The run writes the vehicles' keys as it starts.
    let key = dir.path().join("keys/vehicle-3.key");
    assert!(swarm_tests::eventually(Duration::from_secs(30), || key.exists()));
    let agent = std::process::Command::new("ip")
        .args(["netns", "exec", &host.name])
        .arg(exe)
        .args(["agent", "--id", "3", "--connect", &listen, "--key"])
        .arg(&key)
        .output()
        .unwrap();
    assert!(
        agent.status.success(),
        "{}",
        String::from_utf8_lossy(&agent.stderr)
    );
    assert!(run.wait().unwrap().success());
    let summary = swarm_tests::read_summary(dir.path());
    assert_c1_goal_flew_as_in_process(&summary, 0.5);
    no_process_left(dir.path());
}

/// The test certificates (`tests/tls`): a CA and the gateway's certificate for
/// `localhost` and 127.0.0.1, signed by it.
fn tls_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tls")
        .join(name)
}

/// A Zenoh client of the gateway at `endpoint` over TLS, as user `user` (none: no
/// credentials at all).
fn stranger_session(endpoint: &str, user: Option<(&str, &str)>) -> zenoh::Result<zenoh::Session> {
    use zenoh::Wait;
    let mut config = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: String| c.insert_json5(k, &v).unwrap();
    set(&mut config, "mode", "\"client\"".into());
    set(&mut config, "connect/endpoints", format!("[{endpoint:?}]"));
    set(&mut config, "connect/timeout_ms", "3000".into());
    set(&mut config, "scouting/multicast/enabled", "false".into());
    let ca = tls_file("ca.pem").display().to_string();
    set(
        &mut config,
        "transport/link/tls/root_ca_certificate",
        format!("{ca:?}"),
    );
    if let Some((user, password)) = user {
        set(
            &mut config,
            "transport/auth/usrpwd/user",
            format!("{user:?}"),
        );
        set(
            &mut config,
            "transport/auth/usrpwd/password",
            format!("{password:?}"),
        );
    }
    zenoh::open(config).wait()
}

/// Over TLS with the vehicles' keys: a session without credentials is refused when it
/// opens; one with vehicle 0's key can neither join as vehicle 1 nor command it, and
/// what it sent is refused, counted and reported (summary, exit code 4); the other
/// vehicles fly as they do without it.
#[test]
fn strangers_and_another_vehicles_agent_cannot_fly_a_vehicle_and_are_counted() {
    use swarm_remote::access::{KEY_BYTES, VehicleKey};
    use swarm_schemas::datagram;
    use swarm_schemas::wire::{Command, CommandKind};
    use zenoh::Wait;

    let dir = temp_dir();
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tls/127.0.0.1:{port}");
    let mut run = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args([
            "--duration",
            "0.5",
            "--transport",
            "zenoh",
            "--manual-agent",
            "1",
        ])
        .args(["--listen", &endpoint])
        .arg("--tls-cert")
        .arg(tls_file("gateway.pem"))
        .arg("--tls-key")
        .arg(tls_file("gateway.key"))
        .arg("--tls-ca")
        .arg(tls_file("ca.pem"))
        .arg("--out")
        .arg(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let command = printed_command(&mut run, 1);
    let args: Vec<&str> = command.split_whitespace().skip(1).collect();
    let after = |flag: &str| args[args.iter().position(|a| *a == flag).unwrap() + 1];
    let run_id = after("--run").to_owned();
    assert!(
        args.contains(&"--tls-ca") && after("--connect") == endpoint,
        "{command}"
    );

    // No credentials, or vehicle 1's name with a key of one's own: no session.
    assert!(
        stranger_session(&endpoint, None).is_err(),
        "a session without credentials"
    );
    let guess = VehicleKey::generate().unwrap().to_hex();
    assert!(
        stranger_session(&endpoint, Some(("vehicle-1", &guess))).is_err(),
        "a session with a guessed key"
    );
    // Vehicle 0's agent (its key file) tries vehicle 1.
    let key0 = VehicleKey::load(&dir.path().join("keys/vehicle-0.key")).unwrap();
    let session = stranger_session(&endpoint, Some(("vehicle-0", &key0.to_hex()))).unwrap();
    let joined = session
        .get(format!("swarm/{run_id}/join/1"))
        .payload(&key0.as_bytes()[..])
        .timeout(Duration::from_secs(5))
        .wait()
        .unwrap()
        .recv()
        .expect("a reply to the join");
    assert!(
        joined.into_result().is_err(),
        "vehicle 0's key joined as vehicle 1"
    );
    let command = Command {
        tick: 0,
        thrust: 100.0,
        vector: [0.0; 3],
        attitude: Command::LEVEL,
        yaw: 0.0,
        id: 1,
        kind: CommandKind::THRUST_TORQUE,
    };
    let mut uplink = Vec::new();
    datagram::encode_uplink(None, &command, &mut uplink);
    let with_key0: Vec<u8> = key0.as_bytes().iter().chain(&uplink).copied().collect();
    let without_key: Vec<u8> = [0u8; KEY_BYTES].iter().chain(&uplink).copied().collect();
    // On vehicle 1's key: with vehicle 0's key, with none, and garbage; on vehicle 0's
    // own, with its key, a command naming vehicle 1.
    let forged = [
        (1, with_key0.clone()),
        (1, without_key),
        (1, b"garbage".to_vec()),
        (0, with_key0),
    ];
    for (on, bytes) in &forged {
        session
            .put(format!("swarm/{run_id}/uplink/{on}"), bytes.clone())
            .wait()
            .unwrap();
    }
    // Flushed before the agent that starts the run comes.
    session.close().wait().unwrap();

    let agent = swarm().args(&args).output().unwrap();
    assert!(
        agent.status.success(),
        "{command:?}: {}",
        String::from_utf8_lossy(&agent.stderr)
    );
    let status = run.wait().unwrap();
    assert_eq!(
        status.code(),
        Some(4),
        "a run with refused messages exits 4"
    );
    let summary = swarm_tests::read_summary(dir.path());
    // The join, and the four uplinks.
    assert_eq!(summary.uplinks_refused, 1 + forged.len() as u64);
    assert_c1_goal_flew_as_in_process(&summary, 0.5);
    no_process_left(dir.path());
}

/// Beyond the loopback the gateway listens over TLS (or with --insecure); a TLS endpoint
/// without its files, and a key file others may read, are refused with a hint.
#[test]
fn listening_beyond_the_loopback_without_tls_and_an_exposed_key_are_refused() {
    let dir = temp_dir();
    let refused = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args([
            "--transport",
            "zenoh",
            "--listen",
            "tls/0.0.0.0:7447",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("needs --tls-cert"), "{err}");
    let key = dir.path().join("vehicle-0.key");
    std::fs::write(&key, "00112233445566778899aabbccddeeff\n").unwrap();
    // Readable by others whatever the umask (under 077 the file would be private).
    std::fs::set_permissions(&key, std::os::unix::fs::PermissionsExt::from_mode(0o644)).unwrap();
    let agent = swarm()
        .args(["agent", "--id", "0", "--connect", "127.0.0.1:1", "--key"])
        .arg(&key)
        .output()
        .unwrap();
    assert_eq!(agent.status.code(), Some(1));
    let err = String::from_utf8_lossy(&agent.stderr);
    assert!(err.contains("chmod 600"), "{err}");
}
