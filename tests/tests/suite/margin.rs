//! `swarm margin` as a user runs it: the bisection finds c5-goal's command-latency margin,
//! a sweep over its bracket confirms both ends (the pass below, the failure above), in
//! fewer runs than the grid that found it; seeds that change nothing count as one
//! sample; bad ranges are refused before anything runs.

use std::path::Path;
use std::process::Output;

use serde_json::Value;
use swarm_tests::{scenario_path, swarm, temp_dir};

fn margin(scenario: &str, args: &[&str], out: &Path) -> Output {
    swarm()
        .arg("margin")
        .arg(scenario_path(scenario))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn json(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("margin.json")).unwrap()).unwrap()
}

#[test]
fn the_margin_of_c5_goal_is_a_passing_latency_beside_a_failing_one() {
    let out = temp_dir();
    let args = [
        "--links",
        "command,beacon",
        "--seeds",
        "1-3",
        "--range",
        "0,50ms",
        "--jobs",
        "1",
    ];
    let output = margin("c5-goal", &args, out.path());
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let m = json(out.path());
    let (pass, fail) = (
        m["margin"].as_f64().unwrap(),
        m["first_failing"].as_f64().unwrap(),
    );
    // One 2 ms control period apart (docs/communication.md's grid: 7 ms [10]).
    assert!((fail - pass - 0.002).abs() < 1e-12, "{m}");
    assert!((0.006..=0.010).contains(&pass), "{pass}");
    assert!(
        stdout.contains(&format!("{} ms [{} ms]", pass * 1e3, fail * 1e3)),
        "{stdout}"
    );
    // At loss 0 nothing in c5-goal depends on the seed: three seeds, one sample.
    assert_eq!(m["passing"]["runs"], 1, "{m}");
    assert!(stdout.contains("1 distinct outcome of 3 seeds"), "{stdout}");
    // A grid over the same range at the same resolution would run 26 × 3 = 78.
    let runs = m["runs"].as_u64().unwrap();
    assert!(runs <= 20, "{runs} runs");

    // The negative control: a sweep at both ends of the bracket agrees, all three seeds
    // ok at the margin and not at the first failing latency.
    let grid = temp_dir();
    let output = swarm()
        .arg("sweep")
        .arg(scenario_path("c5-goal"))
        .args(["--links", "command,beacon", "--seeds", "1-3", "--latency"])
        .arg(format!("{}ms,{}ms", pass * 1e3, fail * 1e3))
        .arg("--out")
        .arg(grid.path())
        .output()
        .unwrap();
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let csv = std::fs::read_to_string(grid.path().join("results.csv")).unwrap();
    let ok: Vec<(f64, bool)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[9] == "true")
        })
        .collect();
    assert_eq!(ok.len(), 6, "{csv}");
    assert!(
        ok.iter().all(|(l, good)| *good == (*l < fail - 1e-9)),
        "{csv}"
    );
}

#[test]
fn impossible_ranges_are_refused_before_any_run() {
    let out = temp_dir();
    for (args, message) in [
        (vec!["--range", "20ms,5ms"], "not a range"),
        (vec!["--range", "5ms"], "give LOW,HIGH"),
        (
            vec!["--vary", "loss", "--range", "0,1.5"],
            "not a probability",
        ),
        (vec!["--resolution", "0"], "resolution"),
        (vec!["--vary", "delay"], "invalid value 'delay'"),
        (vec!["--latency", "5ms"], "is the setting varied"),
        (vec!["--loss", "1.5"], "not a probability"),
    ] {
        let output = margin("c5-goal", &args, out.path());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_ne!(output.status.code(), Some(0), "{args:?}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!out.path().join("margin.json").exists(), "{args:?}");
    }
}
