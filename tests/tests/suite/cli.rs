//! The `swarm` binary as a user meets it: exit codes, messages, outputs.

use std::process::Output;

use swarm_schemas::summary::Summary;
use swarm_tests::{files_left_by, scenario_path, swarm, temp_dir};

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn run_writes_the_summary_and_exits_zero() {
    let out = temp_dir();
    let output = swarm()
        .args(["run", "--duration", "2", "--out"])
        .arg(out.path())
        .arg(scenario_path("c1-goal"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let summary: Summary =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(
        (summary.scenario.as_str(), summary.vehicles, summary.ticks),
        ("c1-goal", 12, 1000)
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("no collision"));
    assert_eq!(files_left_by(out.path()), Vec::<std::path::PathBuf>::new());
}

#[test]
fn malformed_scenario_exits_one_naming_the_problem() {
    let dir = temp_dir();
    let text = std::fs::read_to_string(scenario_path("c1-goal")).unwrap();
    let broken = dir.path().join("broken.toml");
    std::fs::write(&broken, text.replace("mass_kg = 0.35", "mass_kg = 0.0")).unwrap();
    let output = swarm()
        .arg("run")
        .arg(&broken)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert!(
        message.contains("broken.toml") && message.contains("fleet.model.mass_kg"),
        "{message}"
    );
    assert!(message.contains("line "), "{message}");
    assert!(!dir.path().join("summary.json").exists(), "nothing ran");
    assert!(!dir.path().join("logs").exists(), "no process started");
}

#[test]
fn missing_scenario_is_a_clear_error() {
    let output = swarm()
        .args(["run", "no-such-scenario.toml"])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert!(
        message.contains("no-such-scenario.toml") && message.contains("Caused by"),
        "{message}"
    );
}

#[test]
fn check_accepts_every_shipped_scenario() {
    let mut command = swarm();
    command.arg("check");
    for entry in std::fs::read_dir(swarm_tests::scenarios_dir()).unwrap() {
        command.arg(entry.unwrap().path());
    }
    let output = command.output().unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
}

#[test]
fn record_none_writes_no_recording_and_an_unknown_topic_is_named_with_the_topics() {
    let out = temp_dir();
    let output = swarm()
        .args(["run", "--duration", "0.1", "--record", "none", "--out"])
        .arg(out.path())
        .arg(scenario_path("c1-goal"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    assert!(out.path().join("summary.json").exists());
    assert!(!out.path().join("run.mcap").exists());

    let output = swarm()
        .args(["run", "--record", "frame,/telemetri", "--out"])
        .arg(out.path())
        .arg(scenario_path("c1-goal"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert!(
        message.contains("unknown topic `/telemetri`") && message.contains("/telemetry"),
        "{message}"
    );
}

#[test]
fn run_help_explains_the_recording_options() {
    let output = swarm().args(["run", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&output.stdout);
    for needle in [
        "--record <TOPICS>",
        "none",
        "--tf-rate <HZ>",
        "[default: 50]",
    ] {
        assert!(help.contains(needle), "{needle} missing from:\n{help}");
    }
}

/// `swarm completions SHELL` prints a script that knows every user-facing subcommand and
/// option; an unknown shell is refused with the ones there are.
#[test]
fn completions_know_the_subcommands_and_refuse_an_unknown_shell() {
    for shell in ["bash", "zsh", "fish"] {
        let output = swarm().args(["completions", shell]).output().unwrap();
        assert_eq!(
            output.status.code(),
            Some(0),
            "{shell}: {}",
            stderr(&output)
        );
        let script = String::from_utf8_lossy(&output.stdout);
        for word in [
            "run",
            "sweep",
            "replay",
            "verify",
            "agents-per-process",
            "wait",
        ] {
            assert!(script.contains(word), "{shell}: no `{word}`");
        }
    }
    let output = swarm().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(stderr(&output).contains("bash"), "{}", stderr(&output));
}

#[test]
fn a_second_run_into_the_same_out_refuses_while_the_first_goes_on() {
    let dir = temp_dir();
    let out = dir.path().join("out");
    let mut first = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--quiet", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // The first holds the directory once its lock file names it.
    let held = swarm_tests::eventually(std::time::Duration::from_secs(30), || {
        std::fs::read_to_string(out.join(".swarm-run.lock"))
            .is_ok_and(|pid| pid.trim() == first.id().to_string())
    });
    assert!(held, "the first run never took its output directory");
    let second = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--in-process", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(second.status.code(), Some(1), "{second:?}");
    let message = stderr(&second);
    assert!(
        message.contains(&format!("another run (pid {})", first.id()))
            && message.contains("another --out"),
        "{message}"
    );
    // The first is undisturbed and leaves a complete recording; the directory is then
    // free for the next run.
    assert!(first.wait().unwrap().success());
    assert!(
        swarm_recorder::inspect(&out.join("run.mcap"))
            .unwrap()
            .summary_agrees()
    );
    let third = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--in-process", "--duration", "0.1", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(third.status.success(), "{third:?}");
}

#[test]
fn ctrl_c_ends_an_in_process_run_with_its_summary_and_exit_one() {
    let out = temp_dir();
    // 3000 s of c1-goal: about a minute in process, far longer than the test waits.
    let child = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--in-process", "--duration", "3000", "--out"])
        .arg(out.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = nix::unistd::Pid::from_raw(child.id() as i32);
    nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT).unwrap();
    let stopped = std::time::Instant::now();
    let output = child.wait_with_output().unwrap();
    assert!(stopped.elapsed().as_secs() < 10, "{:?}", stopped.elapsed());
    assert_eq!(output.status.code(), Some(1), "{}", stderr(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("agents 0–11: interrupted"), "{stdout}");
    let summary: Summary =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap())
            .unwrap();
    assert!(
        summary.sim_time_s > 0.0 && summary.sim_time_s < 3000.0,
        "{}",
        summary.sim_time_s
    );
    assert!(
        summary
            .agents
            .iter()
            .all(|a| a.outcome.as_str() == "interrupted")
    );
}
