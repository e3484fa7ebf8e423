//! The UDP loopback baseline of `swarm bench --transport udp`: the world's scheduler over
//! UDP sockets, with agents as threads of this test (and, through the binary, as
//! processes), must fly the in-process run bit for bit; it is the same lockstep loop.

use std::thread;
use std::time::Duration;

use swarm_agent::udp::{UdpAgentOptions, run_udp_agent};
use swarm_bench::{BENCH_JSON, BENCH_PNG, first_difference};
use swarm_network::Network;
use swarm_schemas::Scenario;
use swarm_schemas::datagram::UdpWait;
use swarm_supervisor::in_process;
use swarm_tests::{scenario, swarm, temp_dir};
use swarm_world::udp::UdpWorld;
use swarm_world::{Clock, Scheduler, World};

/// `name`, cut to `ticks` control periods and, if given, `vehicles`.
fn cut(name: &str, vehicles: Option<usize>, ticks: u64) -> Scenario {
    let mut s = scenario(name);
    if let Some(n) = vehicles {
        s.fleet.count = n;
    }
    s.timing.duration_s = ticks as f64 * s.timing.control_period_s;
    s
}

/// Runs `scenario` over UDP with one agent thread per vehicle; the final states and the
/// deadline misses.
fn over_udp(scenario: &Scenario, wait: UdpWait) -> (Vec<swarm_schemas::wire::VehicleState>, u64) {
    let count = scenario.fleet.count;
    let mut world = UdpWorld::bind(count, wait).unwrap();
    let address = world.local_addr().unwrap();
    let agents: Vec<_> = (0..count as u32)
        .map(|id| {
            let scenario = scenario.clone();
            let options = UdpAgentOptions {
                world: address,
                wait,
                idle_timeout: Duration::from_secs(30),
            };
            thread::spawn(move || run_udp_agent(&scenario, id, &options))
        })
        .collect();
    world.wait_for_agents(Duration::from_secs(30)).unwrap();
    let ticks = scenario.timing.ticks();
    let network = Network::new(scenario);
    let mut scheduler = Scheduler::new(World::new(scenario), network, ticks, Clock::Lockstep);
    scheduler.run(&mut world, Duration::from_secs(10)).unwrap();
    let stats = scheduler.publish_final(&mut world, |_, _| Ok(())).unwrap();
    for agent in agents {
        assert_eq!(
            agent.join().unwrap().unwrap(),
            ticks,
            "one command per tick"
        );
    }
    (world.final_states().to_vec(), stats.deadline_misses)
}

fn assert_same_as_in_process(scenario: &Scenario, wait: UdpWait) {
    let local = in_process::run_measured(scenario, &mut ());
    let (states, misses) = over_udp(scenario, wait);
    assert_eq!(
        misses,
        0,
        "{}: a lockstep run without deadline misses",
        wait.name()
    );
    if let Some(why) = first_difference(&local.final_states, &states) {
        panic!("{} over UDP ({}): {why}", scenario.name, wait.name());
    }
}

#[test]
fn udp_lockstep_equals_the_in_process_run_bit_for_bit() {
    let scenario = cut("c1-goal", Some(3), 200);
    for wait in [UdpWait::Blocking, UdpWait::Yield] {
        assert_same_as_in_process(&scenario, wait);
    }
    // Spinning threads need a core each.
    assert_same_as_in_process(&cut("c1-goal", Some(1), 200), UdpWait::BusyPoll);
}

/// A leader's beacons go up with its command and down to its followers with the next
/// frame, as over shared memory.
#[test]
fn udp_lockstep_carries_the_beacons_of_a_group() {
    assert_same_as_in_process(&cut("c4-one-leader", None, 200), UdpWait::Blocking);
}

/// The bench itself: agents as processes, the floor beside them, bench.json and bench.png
/// written, every UDP row identical to the in-process run.
#[test]
fn bench_over_udp_writes_its_rows_and_matches_in_process() {
    let out = temp_dir();
    let output = swarm()
        .args(["bench", "--transport", "udp", "--udp-wait", "blocking"])
        .args(["--vehicles", "3", "--ticks", "200", "--out"])
        .arg(out.path())
        .arg(swarm_tests::scenario_path("c1-goal"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join(BENCH_JSON)).unwrap())
            .unwrap();
    let rows = json["rows"].as_array().unwrap();
    let kinds: Vec<_> = rows
        .iter()
        .map(|r| {
            (
                r["transport"].as_str().unwrap(),
                r["mode"].as_str().unwrap(),
                r["strategy"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("loopback", "in-process", "none"),
            ("futex", "floor", "event"),
            ("udp", "processes", "blocking")
        ]
    );
    assert_eq!(rows[2]["identical_to_in_process"], true);
    assert_eq!(rows[2]["ticks"], 200);
    // Set against the floor measured beside it; the floor row and in-process are not.
    assert!(
        rows[2]["of_floor"].as_f64().is_some_and(|e| e > 0.0),
        "{}",
        rows[2]
    );
    assert!(rows[0]["of_floor"].is_null() && rows[1]["of_floor"].is_null());
    assert_eq!(rows[1]["ticks"], 200);
    assert!(json["cores"].as_u64().unwrap() >= 1);
    let png = std::fs::read(out.path().join(BENCH_PNG)).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "bench.png is a PNG");
    assert!(
        stdout.contains(BENCH_JSON),
        "the paths are printed:\n{stdout}"
    );
}

/// `--record` adds a recorded row beside the unrecorded one, and that run writes its
/// recording (the negative control: the unrecorded run's directory has none).
#[test]
fn bench_record_rows_record_and_the_others_do_not() {
    let out = temp_dir();
    let output = swarm()
        .args([
            "bench",
            "--record",
            "default",
            "--vehicles",
            "2",
            "--ticks",
            "100",
        ])
        .arg("--out")
        .arg(out.path())
        .arg(swarm_tests::scenario_path("c1-goal"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join(BENCH_JSON)).unwrap())
            .unwrap();
    let modes: Vec<_> = json["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["mode"].as_str().unwrap().to_owned())
        .collect();
    assert_eq!(modes, ["in-process", "floor", "recorded", "processes"]);
    let dir = out.path().join("c1-goal-x2");
    assert!(
        std::fs::metadata(dir.join("iceoryx2-recorded/run.mcap"))
            .unwrap()
            .len()
            > 1000
    );
    assert!(!dir.join("iceoryx2/run.mcap").exists());
}
