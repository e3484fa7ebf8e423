//! Crash detection end to end: a vehicle whose motors are cut 10 m up falls and hits the
//! ground at free-fall speed, which the summary, its agent's outcome and the exit code
//! report alike in-process and across processes; the same vehicle left hovering is no
//! crash.

use std::process::Stdio;

use swarm_schemas::Scenario;
use swarm_schemas::scenario::StartLayout;
use swarm_schemas::scenario::comm::{Blackout, Comm, Failsafe, FailsafeAction};
use swarm_schemas::summary::Summary;
use swarm_supervisor::in_process;
use swarm_tests::{read_summary, scenario, swarm, temp_dir};

/// Free fall from 10 m: √(2 g h), m/s (the model has no drag).
const FALL_SPEED_M_S: f64 = 14.007;

/// c1-goal with one vehicle, 4 s, starting where its reference holds it (10 m up). With
/// `cut`, a blackout stops its commands at 1 s and the failsafe cuts its motors 0.1 s
/// later, so it falls.
fn lone_hover(cut: bool) -> Scenario {
    let mut s = scenario("c1-goal");
    s.fleet.count = 1;
    s.fleet.start = StartLayout::Positions {
        positions_m: vec![[5.0, 10.0, -10.0]],
    };
    s.timing.duration_s = 4.0;
    if cut {
        s.comm = Some(Comm {
            blackouts: vec![Blackout {
                vehicles: vec![0],
                from_s: 1.0,
                ..Blackout::default()
            }],
            failsafe: Failsafe {
                after_s: Some(0.1),
                action: FailsafeAction::Cut,
            },
            ..Comm::default()
        });
    }
    s
}

/// The one crash of `summary`, checked to be the free fall of the cut vehicle.
fn assert_fell_from_10_m(summary: &Summary) {
    assert_eq!(summary.crashes.len(), 1, "{:?}", summary.crashes);
    let crash = &summary.crashes[0];
    assert_eq!((crash.vehicle, crash.cause.as_str()), (0, "ground_impact"));
    assert!(
        (crash.speed_m_s - FALL_SPEED_M_S).abs() < 0.1,
        "hit at {} m/s",
        crash.speed_m_s
    );
    // Cut at 1.1 s, on the ground √(2 h / g) = 1.43 s later.
    assert!((crash.time_s - 2.53).abs() < 0.02, "{crash:?}");
    assert_eq!(crash.position_m[2], 0.0);
    let outcome = summary.agents[0].outcome.as_str();
    assert!(
        outcome.starts_with("crashed at 2.5") && outcome.contains("hit the ground at 14.0"),
        "{outcome}"
    );
}

#[test]
fn a_vehicle_whose_motors_are_cut_10_m_up_crashes_at_free_fall_speed() {
    let summary = in_process::run(&lone_hover(true), &mut ());
    assert_fell_from_10_m(&summary);
    assert_eq!(summary.network.unwrap().failsafes, 1);
    assert_eq!(summary.collisions, 0, "a crash is not a collision");
}

#[test]
fn the_same_vehicle_left_hovering_is_no_crash() {
    let summary = in_process::run(&lone_hover(false), &mut ());
    assert!(summary.crashes.is_empty(), "{:?}", summary.crashes);
    assert!(summary.agents[0].outcome.is_completed());
    let z = summary.agents[0].final_state.position[2];
    assert!((z + 10.0).abs() < 0.01, "it holds 10 m, z = {z}");
    let json = serde_json::to_value(&summary).unwrap();
    assert!(json.get("crashes").is_none(), "no crash, no `crashes` key");
}

/// Exit code 2, a safety violation, from the real binary: in-process and in a lockstep
/// run across processes, whose summaries (crash and final state) are the same.
#[test]
fn a_crash_exits_2_in_process_and_across_processes_alike() {
    let dir = temp_dir();
    let file = dir.path().join("lone-drop.toml");
    std::fs::write(&file, toml::to_string(&lone_hover(true)).unwrap()).unwrap();
    let run = |out: &str, extra: &[&str]| {
        let out = dir.path().join(out);
        let status = swarm()
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .stdout(Stdio::null())
            .status()
            .expect("swarm runs");
        assert_eq!(status.code(), Some(2), "{out:?}");
        read_summary(&out)
    };
    let (local, processes) = (run("in-process", &["--in-process"]), run("lockstep", &[]));
    assert_fell_from_10_m(&processes);
    assert_eq!(processes.crashes, local.crashes);
    assert_eq!(processes.agents[0].outcome, local.agents[0].outcome);
    assert_eq!(processes.agents[0].final_state, local.agents[0].final_state);
}
