//! `[external]` vehicles: a program of the user's per vehicle, started and supervised by
//! `swarm run` like the built-in agent — the Rust SDK's example flies c1-goal under a lossy
//! command link with the same network accounting as the built-in agents, flies beside them
//! in one fleet, and every way such a program can fail to start ends the run with a
//! message naming it, exit code 1 and nothing left behind.

use std::path::Path;
use std::process::Output;

use swarm_schemas::summary::Summary;
use swarm_tests::{
    check_claims, external_program, files_left_by, read_summary, scenario, scenario_path, swarm,
    temp_dir,
};

/// `swarm run FILE --out OUT ARGS…`, its output.
fn run(file: &Path, out: &Path, args: &[&str]) -> Output {
    swarm()
        .arg("run")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(args)
        .output()
        .expect("swarm runs")
}

fn example() -> String {
    let program = external_program(&scenario("c1-goal-external"));
    program.to_str().expect("a UTF-8 path").to_owned()
}

#[test]
fn external_agents_see_a_lossy_command_link_as_the_built_in_ones_do() {
    let lossy = ["--duration", "2", "--latency", "20ms", "--loss", "0.1"];
    let file = scenario_path("c1-goal");
    let (built_in_dir, external_dir) = (temp_dir(), temp_dir());
    let built_in = run(&file, built_in_dir.path(), &lossy);
    assert!(built_in.status.success(), "{built_in:?}");
    let program = example();
    let mut args = lossy.to_vec();
    args.extend(["--agent-cmd", &program]);
    let external = run(&file, external_dir.path(), &args);
    assert!(external.status.success(), "{external:?}");
    let (b, e): (Summary, Summary) = (
        read_summary(built_in_dir.path()),
        read_summary(external_dir.path()),
    );
    assert_eq!(
        (b.controller.as_str(), e.controller.as_str()),
        ("c1", "external")
    );
    let (bn, en) = (b.network.unwrap(), e.network.unwrap());
    // Every vehicle answered every tick in both, and each link dropped about a tenth.
    assert_eq!(en.command.counts.sent, bn.command.counts.sent);
    assert_eq!(en.command.counts.sent, 12 * 1000);
    for n in [&bn, &en] {
        let lost = n.command.counts.lost as f64 / n.command.counts.sent as f64;
        assert!((0.08..0.12).contains(&lost), "{lost}");
        assert!(n.command.age_ns.p50 >= 20_000_000, "{:?}", n.command.age_ns);
    }
    assert_eq!(en.vehicles.len(), 12);
    assert!(
        e.agents.iter().all(|a| a.outcome.is_completed()),
        "{:?}",
        e.agents
    );
    assert!(files_left_by(external_dir.path()).is_empty());
}

#[test]
fn a_fleet_of_built_in_and_external_vehicles_converges() {
    let dir = temp_dir();
    let program = example();
    let mut s = scenario("c1-goal");
    s.external = Some(swarm_schemas::scenario::External {
        command: vec![program],
        vehicles: (0..6).collect(),
    });
    let file = dir.path().join("mixed.toml");
    std::fs::write(&file, toml::to_string(&s).unwrap()).unwrap();
    let out = dir.path().join("out");
    let ran = run(&file, &out, &[]);
    assert!(ran.status.success(), "{ran:?}");
    let summary = read_summary(&out);
    assert_eq!(summary.controller, "c1 and external (6 of 12)");
    check_claims(&s, &summary);
}

#[test]
fn a_program_that_exits_at_start_ends_the_run_at_once_naming_its_log() {
    let dir = temp_dir();
    let out = run(
        &scenario_path("c1-goal"),
        dir.path(),
        &["--duration", "1", "--agent-cmd", "false"],
    );
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("exited with code 1 before the first frame")
            && stderr.contains("logs/agent-"),
        "{stderr}"
    );
    let summary = read_summary(dir.path());
    assert_eq!(summary.frames_recorded, 0);
    assert!(summary.failure.is_some());
    assert!(files_left_by(dir.path()).is_empty());
    assert!(swarm_tests::processes_mentioning(&dir.path().display().to_string()).is_empty());
}

#[test]
fn a_program_that_is_not_there_is_named_with_a_hint() {
    let dir = temp_dir();
    let out = run(
        &scenario_path("c1-goal"),
        dir.path(),
        &[
            "--duration",
            "1",
            "--agent-cmd",
            "no-such-agent-program --vehicle {id}",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("`no-such-agent-program`") && stderr.contains("hint"),
        "{stderr}"
    );
    assert!(files_left_by(dir.path()).is_empty());
}

#[test]
fn external_vehicles_do_not_fly_in_process() {
    let dir = temp_dir();
    let args = ["--duration", "1", "--agent-cmd", "my-agent", "--in-process"];
    let out = run(&scenario_path("c1-goal"), dir.path(), &args);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("[external]") && stderr.contains("--in-process"),
        "{stderr}"
    );
}

#[test]
fn grouped_external_agents_fly_as_one_process_each_does() {
    // The SDK's example started once per group of four (SWARM_VEHICLES, `{ids}`): the
    // same trajectories bit for bit as a process per vehicle, and a log per group.
    let program = example();
    let (single, grouped) = (temp_dir(), temp_dir());
    let file = scenario_path("c1-goal");
    let args = ["--duration", "2", "--agent-cmd", &program];
    let one = run(&file, single.path(), &args);
    assert!(one.status.success(), "{one:?}");
    let four = run(
        &file,
        grouped.path(),
        &[&args[..], &["--agents-per-process", "4"]].concat(),
    );
    assert!(four.status.success(), "{four:?}");
    let (a, b) = (read_summary(single.path()), read_summary(grouped.path()));
    for (x, y) in a.agents.iter().zip(&b.agents) {
        assert_eq!(x.final_state, y.final_state, "vehicle {}", x.id);
        assert!(y.outcome.is_completed(), "{}", y.outcome);
    }
    for log in ["agents-0-3.log", "agents-4-7.log", "agents-8-11.log"] {
        assert!(grouped.path().join("logs").join(log).exists(), "{log}");
    }
}

#[test]
fn a_process_of_built_in_and_external_vehicles_is_refused() {
    let dir = temp_dir();
    let text = std::fs::read_to_string(scenario_path("c1-goal")).unwrap()
        + "\n[external]\ncommand = [\"my-agent\", \"{ids}\"]\nvehicles = [1, 2]\n";
    let file = dir.path().join("mixed.toml");
    std::fs::write(&file, text).unwrap();
    let out = run(
        &file,
        &dir.path().join("out"),
        &["--duration", "1", "--agents-per-process", "2"],
    );
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--agents-per-process 2 puts vehicles 0 to 1 in one process")
            && stderr.contains("hint"),
        "{stderr}"
    );
}

#[test]
fn the_sdk_started_by_hand_says_what_it_needs() {
    let out = std::process::Command::new(example())
        .env_remove("SWARM_VEHICLE")
        .output()
        .expect("the example runs");
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("SWARM_VEHICLE is not set"), "{stderr}");
}

#[test]
fn verify_re_runs_the_world_against_the_recorded_commands_and_replay_refuses() {
    let dir = temp_dir();
    let program = example();
    let lossy = [
        "--duration",
        "1",
        "--latency",
        "10ms",
        "--loss",
        "0.2",
        "--agent-cmd",
        &program,
    ];
    let ran = run(&scenario_path("c1-goal-external"), dir.path(), &lossy);
    assert!(ran.status.success(), "{ran:?}");
    let verify = swarm().arg("verify").arg(dir.path()).output().unwrap();
    let report = String::from_utf8_lossy(&verify.stdout);
    assert_eq!(verify.status.code(), Some(0), "{verify:?}");
    assert!(
        report.contains("[external] programs") && report.contains("IDENTICAL"),
        "{report}"
    );
    let replay = swarm()
        .args(["replay", "--agent", "3"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(replay.status.code(), Some(1), "{replay:?}");
    assert!(String::from_utf8_lossy(&replay.stderr).contains("--scenario FILE"));
}

/// Negative control of the verification: a recording whose commands were tampered with
/// re-runs into other frames, and one that lacks a command is refused with its vehicle
/// and tick.
#[test]
fn verify_of_an_external_run_notices_a_changed_or_missing_command() {
    use swarm_recorder::Recording;
    let dir = temp_dir();
    let program = example();
    let ran = run(
        &scenario_path("c1-goal-external"),
        dir.path(),
        &["--duration", "0.2", "--agent-cmd", &program],
    );
    assert!(ran.status.success(), "{ran:?}");
    let recording = Recording::open(&dir.path().join("run.mcap")).unwrap();
    assert!(
        recording.commands.len() >= 12 * 100,
        "every tick's commands are kept"
    );
    let file = dir.path().join("run.mcap");
    let verify = |r: Recording| swarm_supervisor::verify::verify_recording(r, file.clone());
    let verified = verify(recording.clone()).unwrap();
    assert!(verified.recorded_commands && verified.comparison.identical());
    let mut changed = recording.clone();
    let k = changed.commands.len() / 2;
    changed.commands[k].message.thrust *= 1.5;
    assert!(!verify(changed).unwrap().comparison.identical());
    let mut thinned = recording;
    let gone = thinned.commands.remove(k).message;
    match verify(thinned) {
        Err(swarm_supervisor::verify::VerifyError::External { vehicle, tick, .. }) => {
            assert_eq!((vehicle, tick), (gone.id, gone.tick));
        }
        other => panic!("{other:?}"),
    }
}
