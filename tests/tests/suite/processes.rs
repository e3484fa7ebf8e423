//! The multi-process runtime end to end: the real `swarm` binary starting the world and
//! one agent process per vehicle over iceoryx2.

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use swarm_recorder::{Recording, Topic};
use swarm_schemas::summary::Summary;
use swarm_schemas::wire::{Command, CommandFate, SentCommand};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::{
    agent_pid, eventually, files_left_by, processes_mentioning, read_summary, run_id_of, scenario,
    scenario_path, swarm, temp_dir,
};

/// A `swarm run` of a shipped scenario in a process of its own, writing to `out`.
pub(crate) struct Run {
    pub(crate) child: Child,
    out: PathBuf,
}

impl Run {
    pub(crate) fn start(name: &str, out: &Path, extra: &[&str]) -> Run {
        Run::start_file(&scenario_path(name), out, extra)
    }

    /// A run of the scenario file `scenario`.
    pub(crate) fn start_file(scenario: &Path, out: &Path, extra: &[&str]) -> Run {
        let child = swarm()
            .arg("run")
            .arg(scenario)
            .arg("--out")
            .arg(out)
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("swarm starts");
        Run {
            child,
            out: out.to_owned(),
        }
    }

    /// Waits for the run up to `timeout`, killing it if it takes longer; asserts that it
    /// exited with one of `codes` (showing its stderr if not) and reads its summary.
    pub(crate) fn finish(mut self, timeout: Duration, codes: &[i32]) -> Summary {
        let deadline = Instant::now() + timeout;
        while self.child.try_wait().unwrap().is_none() {
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("swarm did not end within {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let status = self.child.wait().unwrap();
        let mut stderr = String::new();
        if let Some(mut pipe) = self.child.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut pipe, &mut stderr);
        }
        let code = status.code();
        assert!(
            code.is_some_and(|code| codes.contains(&code)),
            "exit {code:?}, expected one of {codes:?}: {stderr}"
        );
        read_summary(&self.out)
    }
}

/// A test that fails before `finish` still stops its run, as Ctrl-C would, so that no
/// supervisor outlives it.
impl Drop for Run {
    fn drop(&mut self) {
        if self.child.try_wait().is_ok_and(|s| s.is_none()) {
            let _ = kill(Pid::from_raw(self.child.id() as i32), Signal::SIGINT);
            let given_up = Instant::now() + Duration::from_secs(10);
            while self.child.try_wait().is_ok_and(|s| s.is_none()) && Instant::now() < given_up {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

pub(crate) fn no_process_left(out: &Path) {
    let needle = out.display().to_string();
    assert!(
        eventually(Duration::from_secs(5), || processes_mentioning(&needle)
            .is_empty()),
        "processes left: {:?}",
        processes_mentioning(&needle)
    );
}

/// Ticks of a 500 Hz run of `ticks` ticks whose `/telemetry` and `/command` the default
/// recording keeps: every 50th (10 Hz), from tick 0.
fn sampled_ticks(ticks: u64) -> u64 {
    ticks.div_ceil(50)
}

/// The in-process run of shipped scenario `name`, which must exit with one of `codes`.
fn in_process(name: &str, out: &Path, extra: &[&str], codes: &[i32]) -> Summary {
    Run::start(name, out, &[&["--in-process"], extra].concat())
        .finish(Duration::from_secs(120), codes)
}

#[test]
fn c1_goal_across_processes_equals_in_process_and_its_log_is_complete() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let summary = Run::start("c1-goal", dir.path(), &[]).finish(Duration::from_secs(300), &[0]);
    let expected = in_process("c1-goal", local.path(), &[], &[0]);
    assert_eq!(summary.clock, "lockstep");
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(
            a.final_state, b.final_state,
            "vehicle {} differs from the in-process run",
            a.id
        );
        assert!(a.outcome.is_completed(), "{}", a.outcome);
        assert!(a.final_position_error_m <= 0.05 && a.final_heading_error_rad <= 0.05);
    }
    assert!(
        summary.min_inter_agent_distance_m.is_some_and(|d| d >= 0.3) && summary.collisions == 0
    );
    assert_eq!((summary.frames_recorded, summary.frames_lost), (15_001, 0));
    let comm = summary
        .comm
        .as_ref()
        .expect("a multi-process run reports its links");
    assert_eq!(comm.latency_ns.count, 15_000);
    assert_eq!(comm.deadline_misses, 0);
    assert!(!comm.lockstep_broken);
    assert_eq!(
        comm.realtime, None,
        "lockstep has no realtime clock to report"
    );

    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert!(mcap.log_time_non_decreasing);
    assert!(
        mcap.frames.consecutive && mcap.frames.first == Some(0) && mcap.frames.last == Some(15_000)
    );
    assert_eq!(mcap.count(Topic::Frame), summary.frames_recorded);
    // /tf at its default 50 Hz: every 10th tick of 2 ms, the final one among them.
    assert_eq!(
        mcap.count(Topic::Tf),
        (summary.frames_recorded - 1) / 10 + 1
    );
    // /safety at 50 Hz too (no collision); /command and /telemetry at 10 Hz: every 50th
    // tick's, from every agent.
    assert_eq!(
        mcap.count(Topic::Safety),
        (summary.frames_recorded - 1) / 10 + 1
    );
    assert_eq!(mcap.undecodable(), 0);
    assert_eq!(mcap.count(Topic::Command), 12 * sampled_ticks(15_000));
    assert_eq!(mcap.count(Topic::Telemetry), 12 * sampled_ticks(15_000));
    // The default recording of c1-goal is at most a quarter of the 64.9 MB the JSON
    // recorder wrote (docs/recording.md).
    let bytes = std::fs::metadata(dir.path().join("run.mcap"))
        .unwrap()
        .len();
    assert!(bytes <= 16_200_000, "run.mcap has {bytes} B");
    assert!(
        mcap.summary_agrees(),
        "the file's statistics disagree with its messages"
    );
    assert!(
        mcap.run_metadata()
            .is_some_and(|m| m.contains_key("scenario_toml"))
    );
    no_process_left(dir.path());
}

/// 256 vehicles, each in its own process: they start (agents' nodes do not list each
/// other), fly 2 s in lockstep without a deadline miss and end where the in-process run
/// ends, bit for bit. Before agent nodes left dead-node cleanup to the supervisor, this
/// run took 40.9 s here with 45 deadline misses (docs/performance.md).
#[test]
fn two_hundred_fifty_six_processes_fly_in_lockstep_equal_to_in_process() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = ["--duration", "2", "--record", "none"];
    let summary =
        Run::start("c1-goal-256", dir.path(), &extra).finish(Duration::from_secs(600), &[0]);
    let expected = in_process("c1-goal-256", local.path(), &extra[..2], &[0]);
    assert_eq!(summary.agents.len(), 256);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
        assert!(a.outcome.is_completed(), "vehicle {}: {}", a.id, a.outcome);
    }
    let comm = summary.comm.as_ref().expect("a multi-process run's links");
    assert_eq!(comm.deadline_misses, 0);
    assert!(!comm.lockstep_broken);
    no_process_left(dir.path());
}

/// c1-goal with `--restart-agents 1`, once agent 3 has started and the run has recorded
/// 3 MB (c1-goal writes about 0.58 MB per simulated second, so the fleet is 5 s or more
/// into the flight, and the world waits for agent 3 at a lockstep deadline when it dies);
/// returns the run and agent 3's pid. Not earlier: a controller restarted in the first
/// moments of the climb can fly its vehicle into the ground (killed 0.04 s in, the vehicle
/// hit it at 1.07 m/s 0.4 s later: exit 2), an outcome of its own, and when a run
/// records its first frames depends on the machine.
fn start_with_one_restart(out: &Path) -> (Run, u32) {
    let extra = [
        "--duration",
        "20",
        "--deadline",
        "0.5",
        "--restart-agents",
        "1",
    ];
    let run = Run::start("c1-goal", out, &extra);
    let pid = eventually(Duration::from_secs(30), || agent_pid(out, 3).is_some())
        .then(|| agent_pid(out, 3).unwrap())
        .expect("agent 3 starts");
    let recorded = || std::fs::metadata(out.join("run.mcap")).is_ok_and(|m| m.len() > 3 << 20);
    assert!(
        eventually(Duration::from_secs(60), recorded),
        "the run records 5 s of flight"
    );
    (run, pid)
}

/// Kills agent 3 and waits for `--restart-agents` to start it again; returns the new pid.
fn kill_and_await_restart(out: &Path, pid: u32) -> u32 {
    kill(Pid::from_raw(pid as i32), Signal::SIGKILL).unwrap();
    eventually(Duration::from_secs(30), || {
        agent_pid(out, 3).is_some_and(|p| p != pid)
    })
    .then(|| agent_pid(out, 3).unwrap())
    .expect("agent 3 is started again")
}

/// `--restart-agents`: a killed agent is started again and its vehicle flies on to the
/// formation; the restart, the way the process died and the vehicle's downtime are in
/// the summary. A second death past the limit of one stays dead.
#[test]
fn a_killed_agent_is_restarted_up_to_the_limit_and_its_vehicle_flies_on() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let (run, pid) = start_with_one_restart(dir.path());
    kill_and_await_restart(dir.path(), pid);
    // The world went on without the dead agent at its deadline: no longer lockstep.
    let summary = run.finish(Duration::from_secs(120), &[3]);
    assert!(summary.comm.as_ref().is_some_and(|c| c.lockstep_broken));
    let agent = &summary.agents[3];
    assert!(agent.outcome.is_completed(), "{}", agent.outcome);
    assert_eq!(agent.restarts.len(), 1, "{:?}", agent.restarts);
    let restart = &agent.restarts[0];
    assert_eq!(restart.exit, "killed by SIGKILL");
    // A few ticks without a command: the deadline's tick and the new process's start.
    let down = restart
        .downtime_s
        .expect("the new process commanded its vehicle");
    assert!(down > 0.0 && down < 1.0, "{restart:?}");
    assert!(agent.final_position_error_m < 0.05, "{agent:?}");
    assert!(summary.crashes.is_empty() && summary.collisions == 0);
    assert!(
        summary
            .agents
            .iter()
            .all(|a| a.id == 3 || a.restarts.is_empty())
    );
    no_process_left(dir.path());

    let dir = temp_dir();
    let (run, pid) = start_with_one_restart(dir.path());
    let second = kill_and_await_restart(dir.path(), pid);
    std::thread::sleep(Duration::from_millis(300));
    kill(Pid::from_raw(second as i32), Signal::SIGKILL).unwrap();
    let summary = run.finish(Duration::from_secs(120), &[1, 2]);
    let agent = &summary.agents[3];
    assert_eq!(agent.restarts.len(), 1, "{:?}", agent.restarts);
    assert!(
        agent.outcome.as_str().ends_with("killed by SIGKILL"),
        "{}",
        agent.outcome
    );
    no_process_left(dir.path());
}

/// A dead agent's vehicle has its motors cut at the deadline and falls: killed in the
/// climb, it hits the ground hard or, tilted as it climbs, tips past 90° first; a crash
/// by the world's rule either way, so the run is a safety violation (2) rather than only
/// an error (1).
#[test]
fn a_killed_agent_is_reported_its_vehicle_crashes_and_the_others_fly_on() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let run = Run::start(
        "c1-goal",
        dir.path(),
        &["--duration", "20", "--deadline", "0.5"],
    );
    let pid = eventually(Duration::from_secs(30), || {
        agent_pid(dir.path(), 3).is_some()
    })
    .then(|| agent_pid(dir.path(), 3).unwrap())
    .expect("agent 3 starts");
    // Let the swarm climb (the log grows by about 2 MB per simulated second, in steps of
    // a chunk, about 0.3 s of flight), then kill the agent without warning. Which crash
    // follows depends on the tick it dies at: of 16 kills at 0.6 to 3 MB, 14 vehicles
    // hit the ground and 2 tipped past 90° on the way down.
    assert!(eventually(Duration::from_secs(30), || dir
        .path()
        .join("run.mcap")
        .metadata()
        .is_ok_and(|m| m.len() > 2_000_000)));
    kill(Pid::from_raw(pid as i32), Signal::SIGKILL).unwrap();
    let summary = run.finish(Duration::from_secs(120), &[2]);
    let outcome = summary.agents[3].outcome.as_str();
    assert!(outcome.starts_with("crashed at "), "{outcome}");
    assert!(outcome.ends_with("; killed by SIGKILL"), "{outcome}");
    assert_eq!(summary.crashes.len(), 1, "{:?}", summary.crashes);
    let crash = &summary.crashes[0];
    assert_eq!(crash.vehicle, 3);
    match crash.cause.as_str() {
        "ground_impact" => {
            assert!(outcome.contains(": hit the ground at "), "{outcome}");
            assert!(
                crash.speed_m_s > 1.0 && crash.position_m[2] == 0.0,
                "{crash:?}"
            );
        }
        "tipped" => assert!(outcome.contains(": tipped past 90°"), "{outcome}"),
        other => panic!("vehicle 3 crashed by {other}: {crash:?}"),
    }
    assert!(
        summary
            .agents
            .iter()
            .filter(|a| a.id != 3)
            .all(|a| a.outcome.is_completed())
    );
    assert_eq!(summary.frames_lost, 0);
    assert_eq!(summary.ticks, 10_000, "the run went to its end");
    let comm = summary.comm.as_ref().unwrap();
    assert!(comm.deadline_misses >= 1 && comm.lockstep_broken);
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert!(mcap.frames.consecutive && mcap.log_time_non_decreasing);
    no_process_left(dir.path());

    // The next run starts cleanly.
    let next = temp_dir();
    Run::start("c1-goal", next.path(), &["--duration", "1"]).finish(Duration::from_secs(60), &[0]);
}

#[test]
fn ctrl_c_stops_every_process_and_leaves_a_readable_log() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let run = Run::start("c1-goal", dir.path(), &["--duration", "600"]);
    assert!(eventually(Duration::from_secs(30), || dir
        .path()
        .join("run.mcap")
        .metadata()
        .is_ok_and(|m| m.len() > 100_000)));
    kill(Pid::from_raw(run.child.id() as i32), Signal::SIGINT).unwrap();
    let summary = run.finish(Duration::from_secs(30), &[1]);
    no_process_left(dir.path());
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert!(mcap.summary_agrees() && mcap.frames.consecutive && mcap.count(Topic::Frame) > 0);
    assert_eq!(files_left_by(dir.path()), Vec::<PathBuf>::new());
    assert!(
        summary
            .agents
            .iter()
            .all(|a| a.outcome.as_str() == "interrupted"),
        "{:?}",
        summary.agents
    );
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (a, b, local) = (temp_dir(), temp_dir(), temp_dir());
    let args = ["--duration", "3"];
    let runs = [
        Run::start("c1-helix", a.path(), &args),
        Run::start("c1-helix", b.path(), &args),
    ];
    let summaries = runs.map(|run| run.finish(Duration::from_secs(120), &[0]));
    let expected = in_process("c1-helix", local.path(), &args, &[0]);
    for (dir, summary) in [&a, &b].into_iter().zip(summaries) {
        assert_eq!(summary.frames_lost, 0);
        let states: Vec<_> = summary.agents.iter().map(|a| a.final_state).collect();
        let want: Vec<_> = expected.agents.iter().map(|a| a.final_state).collect();
        assert_eq!(
            states,
            want,
            "{} differs from the in-process run",
            dir.path().display()
        );
    }
}

#[test]
fn realtime_clock_runs_on_the_wall_clock_and_measures_command_age() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let started = Instant::now();
    let args = ["--clock", "realtime", "--speed", "2", "--duration", "3"];
    // How well the swarm flies on the wall clock depends on the machine's load; what is
    // checked here is the clock and its bookkeeping, so a safety violation (2) is allowed.
    let summary = Run::start("c1-goal", dir.path(), &args).finish(Duration::from_secs(60), &[0, 2]);
    assert!(
        started.elapsed() >= Duration::from_millis(1500),
        "3 s at 2× take 1.5 s of wall time"
    );
    assert_eq!(
        (summary.clock.as_str(), summary.frames_lost),
        ("realtime", 0)
    );
    let comm = summary.comm.as_ref().unwrap();
    assert!(comm.latency_kind.contains("age"), "{}", comm.latency_kind);
    assert!(comm.commands_applied > 0 && comm.latency_ns.count == comm.commands_applied);
    // A command is applied when it comes; its age is the time since the frame it answers
    // was due, mostly less than the period (2 ms of simulated time).
    let age = &comm.latency_ns;
    assert!(age.p50 > 0 && age.p50 < 2_000_000, "{age:?}");
    no_process_left(dir.path());
}

/// Regression: every timed wait ended in iceoryx2's socket timeout, which the kernel
/// counts in whole timer ticks (4–8 ms for any wait up to 4 ms), so the realtime world
/// woke periods late and more than half of the control ticks of 2 vehicles at speed 1
/// went without a fresh command. With precise waits a tick goes without one only when
/// the machine keeps an agent off the CPU for a whole period, which a loaded machine does
/// now and then: a run may miss 5 % of its ticks, and one of three runs must do no worse.
#[test]
fn realtime_two_vehicles_at_speed_1_miss_few_commands() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    const TRIES: usize = 3;
    let dir = temp_dir();
    let mut scenario = scenario("c1-goal");
    scenario.fleet.count = 2;
    let file = dir.path().join("c1-goal-2.toml");
    std::fs::write(&file, toml::to_string(&scenario).unwrap()).unwrap();
    let args = ["--clock", "realtime", "--speed", "1", "--duration", "2"];
    let mut runs = Vec::new();
    for attempt in 0..TRIES {
        let out = dir.path().join(format!("run-{attempt}"));
        // The clock is checked here, not the flight: a safety violation (2) is allowed.
        let summary = Run::start_file(&file, &out, &args).finish(Duration::from_secs(60), &[0, 2]);
        let ticks = summary.ticks * summary.agents.len() as u64;
        assert_eq!((summary.clock.as_str(), ticks), ("realtime", 2_000));
        let comm = summary.comm.as_ref().unwrap();
        let missing = comm.commands_missing;
        // The world measured its own clock: every frame's lateness, and which of the
        // missing commands followed a late frame.
        let timing = comm.realtime.expect("a realtime run reports its clock");
        assert_eq!(timing.frame_lateness_ns.count, summary.ticks);
        assert!(timing.commands_missing_late_frame <= missing);
        runs.push(format!(
            "{missing} of {ticks} ({} after a late frame)",
            timing.commands_missing_late_frame
        ));
        if missing * 20 <= ticks {
            return;
        }
    }
    panic!("commands missing in every run: {runs:?}");
}

/// The scheduling policy of process `pid` (field 41 of `/proc/<pid>/stat`).
fn scheduling_policy(pid: u32) -> Option<u32> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name, which ends with the last ')', start at field 3.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(41 - 3)?.parse().ok()
}

/// `--rt-priority` puts the world and the agents, not the supervisor, under SCHED_FIFO.
/// Where this user may not use it, the run is refused before anything starts, with the
/// reason; the test then checks that instead.
#[test]
fn rt_priority_puts_world_and_agents_under_sched_fifo() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    const SCHED_FIFO: u32 = 1;
    let dir = temp_dir();
    let mut scenario = scenario("c1-goal");
    scenario.fleet.count = 2;
    let file = dir.path().join("c1-goal-2.toml");
    std::fs::write(&file, toml::to_string(&scenario).unwrap()).unwrap();
    let out = dir.path().join("run");
    let args = [
        "--clock",
        "realtime",
        "--duration",
        "3",
        "--rt-priority",
        "5",
    ];
    let mut run = Run::start_file(&file, &out, &args);
    if swarm_supervisor::rt_priority::check(5).is_err() {
        let status = run.child.wait().unwrap();
        let mut stderr = String::new();
        std::io::Read::read_to_string(&mut run.child.stderr.take().unwrap(), &mut stderr).unwrap();
        assert_eq!(status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("CAP_SYS_NICE"), "{stderr}");
        return;
    }
    let needle = out.display().to_string();
    let supervisor = run.child.id();
    let children = || -> Vec<u32> {
        processes_mentioning(&needle)
            .into_iter()
            .filter(|&pid| pid != supervisor)
            .collect()
    };
    assert!(
        eventually(Duration::from_secs(20), || children().len() == 3),
        "world and two agents: {:?}",
        children()
    );
    for pid in children() {
        assert_eq!(scheduling_policy(pid), Some(SCHED_FIFO), "process {pid}");
    }
    assert_eq!(scheduling_policy(supervisor), Some(0), "the supervisor");
    run.finish(Duration::from_secs(60), &[0, 2]);
    no_process_left(&out);
}

#[test]
fn world_truth_is_logged_beside_the_estimates() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let summary = Run::start("c2-sine", dir.path(), &["--duration", "1"])
        .finish(Duration::from_secs(60), &[0]);
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert_eq!(mcap.count(Topic::Truth), summary.frames_recorded);
    assert_eq!(
        mcap.count(Topic::Telemetry),
        9 * sampled_ticks(summary.frames_recorded - 1)
    );
    assert!(mcap.summary_agrees());
}

/// Controller 5's leaders publish their beacons over shared memory and the followers use
/// the one from before each tick: the lockstep run across 17 processes (world and 16
/// agents) is bit-identical to the in-process one, which hands the beacons over between
/// ticks itself, and the log holds every beacon. 5 s of c5-rot-both, turning leaders and
/// followers.
#[test]
fn c5_beacons_across_processes_equal_the_in_process_handover() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = ["--duration", "5"];
    let summary =
        Run::start("c5-rot-both", dir.path(), &extra).finish(Duration::from_secs(300), &[0]);
    let expected = in_process("c5-rot-both", local.path(), &extra, &[0]);
    assert_eq!(summary.clock, "lockstep");
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(
            a.final_state, b.final_state,
            "vehicle {} differs from the in-process run",
            a.id
        );
        assert!(a.outcome.is_completed(), "{}", a.outcome);
    }
    let range = summary.leader_range.expect("c5 has groups");
    assert_eq!(range, expected.leader_range.unwrap());
    assert_eq!(range.out_of_range_s, 0.0);
    // Every delivered beacon is in the log: one per follower and tick (each tick's
    // beacons arrive with the next frame, the last ones with the final frame).
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    let ticks = summary.frames_recorded - 1;
    assert_eq!(mcap.count(Topic::Telemetry), 16 * sampled_ticks(ticks));
    assert_eq!(mcap.count(Topic::Beacon), 12 * ticks);
    assert!(mcap.summary_agrees());
    no_process_left(dir.path());
}

/// `--agents-per-process 5` puts the 16 vehicles of c5-rot-both in four agent processes
/// (5, 5, 5 and 1), each vehicle with its own node, services, sensing and beacons: the
/// world cannot tell, and the run equals the in-process one bit for bit.
#[test]
fn grouped_agents_equal_one_process_per_vehicle() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = ["--duration", "3"];
    let grouped = [&extra[..], &["--agents-per-process", "5"]].concat();
    let summary =
        Run::start("c5-rot-both", dir.path(), &grouped).finish(Duration::from_secs(300), &[0]);
    let expected = in_process("c5-rot-both", local.path(), &extra, &[0]);
    assert_eq!(summary.agents.len(), 16);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
        assert!(a.outcome.is_completed(), "vehicle {}: {}", a.id, a.outcome);
    }
    let comm = summary.comm.as_ref().expect("a multi-process run");
    assert_eq!((comm.commands_missing, comm.deadline_misses), (0, 0));
    let mut logs: Vec<String> = std::fs::read_dir(dir.path().join("logs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    logs.sort();
    assert_eq!(
        logs,
        [
            "agent-15.log",
            "agents-0-4.log",
            "agents-10-14.log",
            "agents-5-9.log",
            "world.log"
        ]
    );
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert_eq!(
        mcap.count(Topic::Telemetry),
        16 * sampled_ticks(summary.frames_recorded - 1)
    );
    no_process_left(dir.path());
}

/// The wait strategy decides when a process looks, not what it finds: with polling
/// (`spin`, `yield`) as with the default sleep on the event, the lockstep run equals the
/// in-process one bit for bit.
#[test]
fn every_wait_strategy_gives_the_in_process_trajectories() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let local = temp_dir();
    let extra = ["--duration", "1"];
    let expected = in_process("c1-goal", local.path(), &extra, &[0]);
    for strategy in ["spin:20us", "yield"] {
        let dir = temp_dir();
        let args = [&extra[..], &["--wait", strategy, "--record", "none"]].concat();
        let summary =
            Run::start("c1-goal", dir.path(), &args).finish(Duration::from_secs(300), &[0]);
        for (a, b) in summary.agents.iter().zip(&expected.agents) {
            assert_eq!(a.final_state, b.final_state, "{strategy}: vehicle {}", a.id);
        }
        let comm = summary.comm.expect("a multi-process run");
        assert_eq!(comm.deadline_misses, 0, "{strategy}");
        no_process_left(dir.path());
    }
}

/// The network layer sits in the world's scheduler, which both runners drive: with
/// latency, jitter and loss on every command and beacon link, the lockstep run over
/// processes still equals the in-process one bit for bit, and so do the link counts and
/// the crash reports (these links drive point mass 6 into the ground 0.4 s in, so both
/// runs exit 2).
#[test]
fn comm_model_across_processes_equals_in_process() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = [
        "--duration",
        "3",
        "--latency",
        "4ms",
        "--jitter",
        "3ms",
        "--loss",
        "0.1",
    ];
    let summary =
        Run::start("c5-rot-followers", dir.path(), &extra).finish(Duration::from_secs(300), &[2]);
    let expected = in_process("c5-rot-followers", local.path(), &extra, &[2]);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
        assert_eq!(a.outcome, b.outcome, "vehicle {}", a.id);
    }
    assert!(!summary.crashes.is_empty());
    assert_eq!(summary.crashes, expected.crashes);
    let (network, in_process) = (summary.network.unwrap(), expected.network.unwrap());
    assert_eq!(network, in_process);
    assert!(network.command.counts.lost > 0 && network.beacon.counts.lost > 0);
    assert!(network.beacon.age_ns.p50 >= 4_000_000);
    // The per-vehicle counts on /comm: every 0.1 s of simulated time and at the end.
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert_eq!(mcap.count(Topic::Comm), 3_000 / 100 + 1);
    no_process_left(dir.path());
}

/// c3-sine (3 vehicles) with its commands 3 ms late and vehicle 1's link losing 30 %:
/// `/command_sent` holds every command each agent sent, for the tick it was computed for,
/// and what its link did with it. Vehicle 1 sent more than the world applied; the counts
/// per vehicle are the link counts on `/comm`; the applied commands are the delivered
/// ones due by the last step, and the lost ones were never applied. The in-process runner hands its observer the same sent commands.
#[test]
fn commands_as_sent_show_what_a_lossy_link_did_with_each() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let text = std::fs::read_to_string(scenario_path("c3-sine")).unwrap()
        + "\n[comm.command]\nlatency_s = 0.003\n\n[[comm.override]]\nchannel = \"command\"\nvehicles = [1]\nloss = 0.3\n";
    let file = dir.path().join("lossy.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let summary = Run::start_file(&file, &out, &["--duration", "1", "--full-rate"])
        .finish(Duration::from_secs(120), &[0, 2]);
    let recording = Recording::open(&out.join("run.mcap")).unwrap();
    let period_ns = 2_000_000;
    let last_step_ns = (summary.ticks - 1) * period_ns;
    let links = &recording
        .comm
        .last()
        .expect("/comm has the final counts")
        .message;
    for id in 0..3 {
        let sent: Vec<&SentCommand> = recording
            .commands_sent
            .iter()
            .map(|s| &s.message)
            .filter(|s| s.command.id == id)
            .collect();
        let applied: Vec<_> = recording
            .commands
            .iter()
            .filter(|c| c.message.id == id)
            .collect();
        let link = links
            .links
            .iter()
            .find(|l| l.vehicle == id && l.channel == "command")
            .unwrap();
        let fated = |fate| sent.iter().filter(|s| s.fate == fate).count() as u64;
        assert_eq!(
            sent.len() as u64,
            summary.ticks,
            "vehicle {id} answers every tick"
        );
        assert_eq!(sent.len() as u64, link.counts.sent, "vehicle {id}");
        assert_eq!(fated(CommandFate::LOST), link.counts.lost, "vehicle {id}");
        assert_eq!(
            fated(CommandFate::DELIVERED) + link.counts.lost,
            link.counts.sent
        );
        assert_eq!(applied.len() as u64, link.counts.delivered, "vehicle {id}");
        // Applied: exactly the delivered commands due by the last step, in order, each
        // logged no earlier than the first tick at or after its due time (a log time
        // never goes back, so it may be later).
        let due: Vec<&SentCommand> = sent
            .iter()
            .copied()
            .filter(|s| s.fate == CommandFate::DELIVERED && s.due_time_ns <= last_step_ns)
            .collect();
        let taken: Vec<Command> = applied.iter().map(|c| c.message).collect();
        let delivered: Vec<Command> = due.iter().map(|s| s.command).collect();
        assert!(taken == delivered, "vehicle {id}: applied ≠ delivered");
        for (c, s) in applied.iter().zip(&due) {
            assert!(c.time_ns >= s.due_time_ns.div_ceil(period_ns) * period_ns);
        }
        for s in &sent {
            assert_eq!(s.sent_time_ns, s.command.tick * period_ns);
            if s.fate == CommandFate::LOST {
                assert!(!taken.iter().any(|c| c.tick == s.command.tick));
            }
        }
        if id == 1 {
            assert!(link.counts.lost > 0 && sent.len() > applied.len());
        } else {
            assert_eq!(link.counts.lost, 0, "vehicle {id}");
        }
    }

    /// Every sent command the in-process runner hands its observer.
    #[derive(Default)]
    struct Sent(Vec<SentCommand>);
    impl Progress for Sent {
        fn advance(&mut self, _: u64, _: u64) {}
        fn command_sent(&mut self, sent: &SentCommand) {
            self.0.push(*sent);
        }
    }
    let mut local = Sent::default();
    in_process::run(&recording.run.scenario, &mut local);
    // The order the world took them in within a tick is that of their arrival.
    let by_tick = |mut v: Vec<SentCommand>| {
        v.sort_by_key(|s| (s.command.tick, s.command.id));
        v
    };
    let recorded = recording.commands_sent.iter().map(|s| s.message).collect();
    assert!(by_tick(local.0) == by_tick(recorded));
    no_process_left(&out);
}

/// With the state channels on, each agent perceives what its `delivered-states` service
/// brings, late and lossy; the multi-process lockstep run still equals the in-process
/// one bit for bit.
#[test]
fn state_channels_across_processes_equal_in_process() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = [
        "--duration",
        "2",
        "--links",
        "own_state,neighbour_state",
        "--latency",
        "4ms",
        "--loss",
        "0.1",
    ];
    let summary =
        Run::start("c5-rot-followers", dir.path(), &extra).finish(Duration::from_secs(300), &[0]);
    let expected = in_process("c5-rot-followers", local.path(), &extra, &[0]);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
    }
    let (network, in_process) = (summary.network.unwrap(), expected.network.unwrap());
    assert_eq!(network, in_process);
    let neighbours = network.neighbour_state.unwrap();
    assert!(neighbours.counts.lost > 0 && neighbours.age_ns.p50 >= 4_000_000);
    no_process_left(dir.path());
}

/// The delay-aware safety filter (`[safety_filter.delay_aware]`) on late, jittered and
/// lossy neighbour states: the multi-process lockstep run equals the in-process one bit
/// for bit.
#[test]
fn the_delay_aware_filter_across_processes_equals_in_process() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = [
        "--duration",
        "2",
        "--links",
        "neighbour_state",
        "--latency",
        "90ms",
        "--jitter",
        "30ms",
        "--loss",
        "0.3",
    ];
    let summary =
        Run::start("mc-c1-16-delay", dir.path(), &extra).finish(Duration::from_secs(300), &[0]);
    let expected = in_process("mc-c1-16-delay", local.path(), &extra, &[0]);
    for (a, b) in summary.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
    }
    assert_eq!(summary.network, expected.network);
    no_process_left(dir.path());
}

/// Regression: a killed world used to leave no `summary.json`. Now the summary of what was
/// observed until then is written with the failure in it, the run exits 1 and the log
/// stays readable.
#[test]
fn a_killed_world_still_leaves_a_summary_that_names_the_failure() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let run = Run::start("c1-goal", dir.path(), &["--duration", "20"]);
    let needle = dir.path().display().to_string();
    let world = || {
        processes_mentioning(&needle).into_iter().find(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline"))
                .is_ok_and(|c| c.split(|&b| b == 0).any(|arg| arg == b"world"))
        })
    };
    assert!(eventually(Duration::from_secs(30), || dir
        .path()
        .join("run.mcap")
        .metadata()
        .is_ok_and(|m| m.len() > 100_000)));
    let pid = world().expect("the world runs");
    kill(Pid::from_raw(pid as i32), Signal::SIGKILL).unwrap();
    let summary = run.finish(Duration::from_secs(120), &[1]);
    let failure = summary.failure.expect("the summary names the failure");
    assert!(failure.contains("world"), "{failure}");
    assert!(summary.frames_recorded > 0 && summary.ticks < 10_000);
    assert!(summary.agents.iter().all(|a| !a.outcome.is_completed()));
    let mcap = swarm_recorder::inspect(&dir.path().join("run.mcap")).unwrap();
    assert!(mcap.frames.consecutive);
    no_process_left(dir.path());
}

/// `swarm services` lists a live run, its services with their payload types and the
/// nodes on them, and writes the configuration that points `iox2` at the run.
#[test]
fn services_lists_a_live_runs_services_and_points_iox2_at_it() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let run = Run::start("c1-goal", dir.path(), &["--duration", "600"]);
    let id = eventually(Duration::from_secs(30), || {
        run_id_of(dir.path()).is_some() && agent_pid(dir.path(), 11).is_some()
    })
    .then(|| run_id_of(dir.path()).unwrap())
    .expect("the run starts");
    let services = |args: &[&str]| swarm().arg("services").args(args).output().unwrap();

    let live = services(&[]);
    assert!(live.status.success());
    assert!(
        String::from_utf8_lossy(&live.stdout)
            .lines()
            .any(|l| l == id.as_str())
    );

    // Every node is up once the world has frame 0 out; until then some may be missing.
    let mut text = String::new();
    eventually(Duration::from_secs(30), || {
        let listed = services(&[id.as_str()]);
        assert!(listed.status.success());
        text = String::from_utf8_lossy(&listed.stdout).into_owned();
        text.contains("nodes (14)")
    });
    assert!(text.contains(&format!("run {id}: 15 services")), "{text}");
    assert!(
        text.contains(&format!(
            "swarm/{id}/frame [publish-subscribe] swarm.v2.VehicleState (112 B) + swarm.v2.FrameHeader header"
        )),
        "{text}"
    );
    assert!(
        text.contains("nodes (14): agent-0, agent-1, agent-2"),
        "{text}"
    );
    assert!(text.contains("supervisor, world"), "{text}");
    let config = id.root_dir().join("config/iceoryx2.toml");
    let written = std::fs::read_to_string(&config).unwrap();
    assert!(written.contains(&id.files().file_prefix()), "{written}");
    assert!(text.contains(&format!(
        "cd {} && iox2 service list",
        id.root_dir().display()
    )));

    let unknown = services(&["no-such-run"]);
    assert_eq!(unknown.status.code(), Some(1));
    let why = String::from_utf8_lossy(&unknown.stderr);
    assert!(
        why.contains("no live run no-such-run") && why.contains(id.as_str()),
        "{why}"
    );

    // Interrupted in flight (the recording has frames) or not, a stopped run exits 1.
    kill(Pid::from_raw(run.child.id() as i32), Signal::SIGINT).unwrap();
    let summary = run.finish(Duration::from_secs(60), &[1]);
    assert_eq!(summary.agents.len(), 12, "{summary:?}");
    // Even agents still starting when it came: the supervisor asks again while they go.
    assert!(
        summary
            .agents
            .iter()
            .all(|a| a.outcome.as_str() == "interrupted"),
        "{:?}",
        summary.agents
    );
    no_process_left(dir.path());
}
