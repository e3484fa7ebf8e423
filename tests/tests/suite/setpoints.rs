//! Setpoint commands and the onboard loop, end to end: c1-goal's torques over a late,
//! lossy command link tip vehicles past 90°, and the same law sending thrust-attitude
//! setpoints to the vehicles' onboard attitude loop (`scenarios/c1-goal-setpoints.toml`)
//! keeps every vehicle upright over the same link and still converges; across processes
//! it is the in-process run bit for bit, and `swarm verify` re-runs it IDENTICAL.

use std::path::Path;

use swarm_schemas::summary::Summary;
use swarm_tests::{read_summary, scenario_path, swarm, temp_dir};

/// The command link of the issue the rig answers: 20 ms late, 20 % lost.
const LATE_LOSSY_COMMANDS: [&str; 6] = ["--latency", "20ms", "--loss", "0.2", "--links", "command"];

/// Runs shipped scenario `name` with `extra`, expecting exit `code`, and reads its summary.
fn run(name: &str, out: &Path, extra: &[&str], code: i32) -> Summary {
    let output = swarm()
        .arg("run")
        .arg(scenario_path(name))
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("swarm runs");
    assert_eq!(
        output.status.code(),
        Some(code),
        "{name} {extra:?}: {}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    read_summary(out)
}

fn tipped(summary: &Summary) -> usize {
    summary
        .crashes
        .iter()
        .filter(|c| c.cause == "tipped")
        .count()
}

#[test]
fn torques_over_a_late_lossy_link_tip_vehicles_and_setpoints_keep_them_upright() {
    let (torques, setpoints) = (temp_dir(), temp_dir());
    let extra = [&["--in-process"][..], &LATE_LOSSY_COMMANDS].concat();
    // The control: thrust and torque commands, delayed and dropped, throw vehicles over
    // (two of twelve at seed 1), and the run says so in its exit code.
    let torque = run("c1-goal", torques.path(), &extra, 2);
    assert!(tipped(&torque) >= 1, "{:?}", torque.crashes);
    // The same law and link with T and Q_d for the onboard loop: nobody tips, the
    // formation forms as without the link.
    let setpoint = run("c1-goal-setpoints", setpoints.path(), &extra, 0);
    assert!(setpoint.crashes.is_empty(), "{:?}", setpoint.crashes);
    assert_eq!(setpoint.collisions, 0);
    assert!(
        setpoint.final_position_error_m.max <= 0.05,
        "{:?}",
        setpoint.final_position_error_m
    );
    let network = setpoint.network.expect("a run with links reports them");
    assert!(
        network.command.counts.lost > 0,
        "the link did drop commands"
    );
}

#[test]
fn setpoints_across_processes_equal_in_process_and_verify_identical() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let (dir, local) = (temp_dir(), temp_dir());
    let extra = [&["--duration", "3"][..], &LATE_LOSSY_COMMANDS].concat();
    let processes = run("c1-goal-setpoints", dir.path(), &extra, 0);
    let expected = run(
        "c1-goal-setpoints",
        local.path(),
        &[&["--in-process"][..], &extra].concat(),
        0,
    );
    for (a, b) in processes.agents.iter().zip(&expected.agents) {
        assert_eq!(a.final_state, b.final_state, "vehicle {}", a.id);
    }
    assert_eq!(processes.network, expected.network);
    let verify = swarm()
        .arg("verify")
        .arg(dir.path().join("run.mcap"))
        .output()
        .expect("swarm verify runs");
    let report = String::from_utf8_lossy(&verify.stdout);
    assert!(
        verify.status.success() && report.contains("IDENTICAL"),
        "{report}"
    );
}
