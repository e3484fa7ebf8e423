//! The realtime world measures how well it keeps its own clock: how late each frame went
//! out after its due time, and which of the ticks without a fresh command followed a
//! frame published more than half a period late (the world's delay, not the agent's).
//! Driven by a scripted transport whose agent answers each frame 0.5 ms after it went
//! out, and whose publication of one frame takes 1.8 ms (a 2 ms period). And the bench
//! that measures it on this machine, `swarm bench --clock realtime`.

use std::collections::VecDeque;
use std::convert::Infallible;
use std::time::{Duration, Instant};

use swarm_bench::realtime::{REALTIME_JSON, REALTIME_MD};
use swarm_network::Network;
use swarm_schemas::wire::Command;
use swarm_tests::{scenario, swarm, temp_dir};
use swarm_world::{Clock, Frame, Scheduler, Transport, Uplink, World};

/// The tick whose frame goes out late.
const SLOW_TICK: u64 = 10;
const SLOW_PUBLISH: Duration = Duration::from_micros(1800);
const ANSWER_AFTER: Duration = Duration::from_micros(500);

/// One agent that hovers, answering each frame `ANSWER_AFTER` after its publication.
struct SlowFrame {
    hover_n: f64,
    /// The answers not yet read, each with when it can be.
    answers: VecDeque<(Instant, Command)>,
}

impl Transport for SlowFrame {
    type Error = Infallible;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), Infallible> {
        let tick = frame.header.tick;
        if tick == SLOW_TICK {
            std::thread::sleep(SLOW_PUBLISH);
        }
        let command = Command::thrust_torque(0, tick, self.hover_n, [0.0; 3]);
        self.answers
            .push_back((Instant::now() + ANSWER_AFTER, command));
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, Infallible> {
        match self.answers.front() {
            Some(&(at, command)) if Instant::now() >= at => {
                self.answers.pop_front();
                Ok(Some(Uplink::Command(command)))
            }
            _ => Ok(None),
        }
    }

    fn wait(&mut self, timeout: Duration) -> Result<(), Infallible> {
        let until = Instant::now() + timeout;
        let wake = self.answers.front().map_or(until, |&(at, _)| at.min(until));
        std::thread::sleep(wake.saturating_duration_since(Instant::now()));
        Ok(())
    }
}

#[test]
fn a_frame_published_late_is_measured_and_its_missing_command_blamed_on_the_world() {
    let mut s = scenario("c1-goal");
    s.fleet.count = 1;
    s.timing.duration_s = 40.0 * s.timing.control_period_s;
    let swarm_schemas::scenario::VehicleModel::Quadrotor(q) = s.fleet.model else {
        panic!("c1-goal flies quadrotors");
    };
    let mut transport = SlowFrame {
        hover_n: q.mass_kg * swarm_world::GRAVITY_M_S2,
        answers: VecDeque::new(),
    };
    let ticks = s.timing.ticks();
    let clock = Clock::Realtime { speed: 1.0 };
    let mut scheduler = Scheduler::new(World::new(&s), Network::new(&s), ticks, clock);
    let Ok(()) = scheduler.run(&mut transport, Duration::from_secs(60));
    let stats = scheduler.stats();

    // Every frame's lateness is measured, the slow one's at least its extra time.
    assert_eq!(stats.frame_lateness.count, ticks);
    assert!(
        stats.frame_lateness.max_ns >= SLOW_PUBLISH.as_nanos() as u64,
        "{:?}",
        stats.frame_lateness
    );
    // Its answer came 2.3 ms after the due time, past the next one: that tick had no
    // fresh command, the world's late frame is to blame for it, and the answer, read in
    // the next period, is late.
    assert!(stats.commands_missing >= 1, "{stats:?}");
    assert!(stats.commands_missing_late_frame >= 1, "{stats:?}");
    assert!(stats.commands_missing_late_frame <= stats.commands_missing);
    assert!(stats.commands_late >= 1, "{stats:?}");
}

/// `swarm bench --clock realtime`: per fleet size the timer probe's wake-ups, one per
/// period, and the realtime run's counts, in realtime.json and realtime.md.
#[test]
fn realtime_bench_writes_the_probe_and_the_run_per_fleet_size() {
    let out = temp_dir();
    let output = swarm()
        .args(["bench", "--clock", "realtime", "--vehicles", "1,2"])
        .args(["--seconds", "0.5", "--out"])
        .arg(out.path())
        .arg(swarm_tests::scenario_path("c1-goal"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join(REALTIME_JSON)).unwrap())
            .unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, vehicles) in rows.iter().zip([1, 2]) {
        assert_eq!(row["vehicles"], vehicles);
        assert_eq!(row["probe"]["wakes"], 250);
        assert_eq!(row["agent_ticks"], 250 * vehicles);
        assert!(row["missing_late_frame"].as_u64() <= row["missing"].as_u64());
    }
    let md = std::fs::read_to_string(out.path().join(REALTIME_MD)).unwrap();
    assert!(md.contains("| 2 | "), "{md}");
    assert!(
        stdout.contains(REALTIME_JSON),
        "the paths are printed:\n{stdout}"
    );
}

#[test]
fn realtime_bench_refuses_the_lockstep_options() {
    let output = swarm()
        .args(["bench", "--clock", "realtime", "--transport", "udp"])
        .arg(swarm_tests::scenario_path("c1-goal"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--transport is for the lockstep bench"),
        "{stderr}"
    );
}
