//! `--transport zenoh`: the agents join the world's gateway over Zenoh (TCP on the
//! loopback here, as from another computer), and the run is the iceoryx2 run: the same
//! trajectories bit for bit in lockstep, the same complete log.

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::Duration;

use swarm_recorder::Topic;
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
    let mut stderr = BufReader::new(run.stderr.take().unwrap());
    let mut line = String::new();
    let command = loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "no command printed"
        );
        if let Some((_, command)) = line.split_once("start agent 3 yourself: ") {
            break command.trim().to_owned();
        }
    };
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
    let local = temp_dir();
    let expected = Run::start(
        "c1-goal",
        local.path(),
        &["--duration", "0.5", "--in-process"],
    )
    .finish(Duration::from_secs(120), &[0]);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
        assert!(a.outcome.is_completed(), "vehicle {}: {}", a.id, a.outcome);
    }
    no_process_left(dir.path());
}

/// A vehicle the run does not have is refused by the gateway, with the fleet's range.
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
    let mut stderr = BufReader::new(run.stderr.take().unwrap());
    let mut line = String::new();
    let endpoint = loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "no command printed"
        );
        if let Some((_, endpoint)) = line.split_once("--connect ") {
            break endpoint.trim().to_owned();
        }
    };
    let wrong = swarm()
        .args(["agent", "--id", "12", "--connect", &endpoint])
        .output()
        .unwrap();
    assert_eq!(wrong.status.code(), Some(1));
    let said = String::from_utf8_lossy(&wrong.stderr);
    assert!(
        said.contains("refused") && said.contains("vehicles 0 to 11"),
        "{said}"
    );
    let right = swarm()
        .args(["agent", "--id", "0", "--connect", &endpoint])
        .output()
        .unwrap();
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
fn listening_beyond_the_loopback_needs_insecure() {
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
            said.contains("no TLS or authentication") && said.contains("--insecure"),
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
    let agent = std::process::Command::new("ip")
        .args(["netns", "exec", &host.name])
        .arg(exe)
        .args(["agent", "--id", "3", "--connect", &listen])
        .output()
        .unwrap();
    assert!(
        agent.status.success(),
        "{}",
        String::from_utf8_lossy(&agent.stderr)
    );
    assert!(run.wait().unwrap().success());
    let summary = swarm_tests::read_summary(dir.path());
    let local = temp_dir();
    let expected = Run::start(
        "c1-goal",
        local.path(),
        &[&extra[..], &["--in-process"]].concat(),
    )
    .finish(Duration::from_secs(120), &[0]);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
    }
    no_process_left(dir.path());
}
