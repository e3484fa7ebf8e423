//! `swarm sweep` as a user runs it: the grid's CSV, sweep.json and heat maps; shards that
//! merge into the unsharded CSV byte for byte; the same rows on every run and with any
//! number of threads or as separate processes; bad lists refused with a clear message.

use std::path::Path;
use std::process::Output;

use swarm_tests::{scenario_path, swarm, temp_dir};

/// 4 latencies × 3 losses × 3 seeds of c1-goal, 2 s each.
const GRID: [&str; 8] = [
    "--duration",
    "2",
    "--latency",
    "0,2ms,5ms,10ms",
    "--loss",
    "0,0.1,0.3",
    "--seeds",
    "1-3",
];

/// Runs `swarm sweep c1-goal <args> --out <out>`.
fn sweep(args: &[&str], out: &Path) -> Output {
    swarm()
        .arg("sweep")
        .arg(scenario_path("c1-goal"))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn succeeded(output: &Output) -> &Output {
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn csv(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("results.csv")).unwrap()
}

#[test]
fn a_sweep_writes_a_row_per_run_its_json_and_heat_maps() {
    let out = temp_dir();
    let output = sweep(&GRID, out.path());
    let stdout = String::from_utf8_lossy(&succeeded(&output).stdout).into_owned();
    assert!(stdout.contains("36 of 36 runs"), "{stdout}");

    let text = csv(out.path());
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "latency_s,jitter_s,loss,seed,min_distance_m,collisions,crashed,final_error_max_m,final_error_mean_m,ok"
    );
    assert_eq!(lines.len(), 1 + 36);
    let cells = |i: usize| lines[1 + i].split(',').collect::<Vec<_>>();
    assert!((0..36).all(|i| cells(i).len() == 10));
    // Grid order: latency slowest, then loss, seed fastest; c1-goal has no jitter.
    assert_eq!(cells(0)[..4], ["0", "0", "0", "1"]);
    assert_eq!(cells(5)[..4], ["0", "0", "0.1", "3"]);
    assert_eq!(cells(35)[..4], ["0.01", "0", "0.3", "3"]);
    assert!(
        cells(0)[9] == "false",
        "2 s is too short to settle within expect.final_position_error_m"
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("sweep.json")).unwrap())
            .unwrap();
    assert_eq!(json["plan"]["points"], 36);
    assert_eq!(json["plan"]["grid"]["latency_s"]["swept"][3], 0.01);
    assert_eq!(json["plan"]["grid"]["jitter_s"]["scenario"], 0.0);
    assert_eq!(json["command_line"][1], "sweep");
    let cells = json["cells"].as_array().unwrap();
    assert_eq!(
        cells.len(),
        12,
        "one per latency × loss: jitter is not swept"
    );
    assert_eq!(cells[0]["runs"], 3);
    for name in ["min_distance.png", "final_error.png"] {
        let png = std::fs::read(out.path().join(name)).unwrap();
        assert_eq!(png[..8], *b"\x89PNG\r\n\x1a\n", "{name}");
    }
}

/// `ok` can be true, and a collision alone makes it false: c1-goal's full 30 s settle
/// with 2 ms of latency, and with 30 % of the commands lost too, but seed 2 then brings
/// two vehicles 4 cm apart.
#[test]
fn ok_is_false_for_a_run_that_settles_after_a_collision() {
    let out = temp_dir();
    succeeded(&sweep(
        &["--latency", "2ms", "--loss", "0,0.3", "--seeds", "2"],
        out.path(),
    ));
    let text = csv(out.path());
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let (collisions, final_error_max, ok) = (5, 7, 9);
    assert_eq!((rows[0][collisions], rows[0][ok]), ("0", "true"));
    let settled = rows[1][final_error_max].parse::<f64>().unwrap() < 0.05;
    assert!(
        settled && rows[1][collisions] != "0" && rows[1][ok] == "false",
        "{text}"
    );
}

#[test]
fn shards_merge_into_the_unsharded_csv_byte_for_byte() {
    let dir = temp_dir();
    let whole = dir.path().join("whole");
    succeeded(&sweep(&GRID, &whole));
    let parts: Vec<_> = (0..2)
        .map(|i| dir.path().join(format!("shard-{i}")))
        .collect();
    for (i, part) in parts.iter().enumerate() {
        let shard = format!("{i}/2");
        succeeded(&sweep(&[&GRID[..], &["--shard", &shard]].concat(), part));
        assert_eq!(csv(part).lines().count(), 1 + 18);
        assert!(
            !part.join("min_distance.png").exists(),
            "a part draws no map"
        );
    }
    let merged = dir.path().join("merged");
    let output = swarm()
        .args(["sweep", "merge"])
        .args(&parts)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    succeeded(&output);
    assert_eq!(csv(&merged), csv(&whole));
    assert!(merged.join("min_distance.png").exists());

    let incomplete = swarm()
        .args(["sweep", "merge"])
        .arg(&parts[1])
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(incomplete.status.code(), Some(1));
    let message = String::from_utf8_lossy(&incomplete.stderr);
    assert!(
        message.contains("18 of the 36 grid points; point 0 is missing"),
        "{message}"
    );
}

#[test]
fn rows_repeat_on_every_run_whatever_the_number_of_threads() {
    let dir = temp_dir();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let grid = ["--duration", "1", "--loss", "0.1,0.3", "--seeds", "1-3"];
    succeeded(&sweep(&[&grid[..], &["--jobs", "1"]].concat(), &a));
    succeeded(&sweep(&[&grid[..], &["--jobs", "3"]].concat(), &b));
    assert_eq!(csv(&a), csv(&b));
}

/// The multi-process runner gives the rows of the in-process one: lockstep runs equal
/// in-process runs bit for bit, link model included.
#[test]
fn a_multi_process_sweep_gives_the_in_process_rows() {
    let dir = temp_dir();
    let (local, processes) = (dir.path().join("local"), dir.path().join("processes"));
    let grid = ["--duration", "0.5", "--latency", "5ms", "--loss", "0,0.3"];
    succeeded(&sweep(&grid, &local));
    succeeded(&sweep(&[&grid[..], &["--processes"]].concat(), &processes));
    assert_eq!(csv(&processes), csv(&local));
    assert!(
        processes
            .join("runs/1_latency-5ms_loss-0.3_seed-1/run.mcap")
            .exists()
    );
}

#[test]
fn bad_lists_and_shards_are_refused_with_a_clear_message() {
    let out = temp_dir();
    for (args, message) in [
        (
            &["--latency", "0,,5ms"][..],
            "'--latency <DURATION,...>': item 2 of the list is empty",
        ),
        (&["--latency", "0,5min"], "unknown unit `min`"),
        (&["--loss", "0.1,1.5"], "1.5 is not a probability in [0, 1]"),
        (&["--seeds", "9-1"], "the range 9-1 is empty"),
        (
            &["--shard", "2/2"],
            "shard index 2 is out of range for 2 shards (0 to 1)",
        ),
        (
            &["--seeds", "1-2", "--shard", "3/4"],
            "shard 3/4 has no points: the grid has 2",
        ),
    ] {
        let output = sweep(args, out.path());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!out.path().join("results.csv").exists(), "{args:?} ran");
    }
}

/// The shares of a Monte-Carlo sweep, in sweep.json and on the terminal, count the rows
/// of its results.csv: mc-c1-16 over seeds 6–9, seed 8 bringing a pair inside the safety
/// radius, flown 8 s (not all settle by then).
#[test]
fn a_sweeps_shares_count_its_csv_rows() {
    let out = temp_dir();
    let output = swarm()
        .arg("sweep")
        .arg(scenario_path("mc-c1-16"))
        .args(["--seeds", "6-9", "--duration", "8", "--out"])
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&succeeded(&output).stdout).into_owned();
    let text = csv(out.path());
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4);
    let (collisions, crashed, final_error_max, ok) = (5, 6, 7, 9);
    let count = |f: &dyn Fn(&Vec<&str>) -> bool| rows.iter().filter(|r| f(r)).count();
    let expected = [
        ("collision_free", count(&|r| r[collisions] == "0")),
        ("crash_free", count(&|r| r[crashed] == "0")),
        (
            "converged",
            count(&|r| r[final_error_max].parse::<f64>().unwrap() <= 0.05),
        ),
        ("ok", count(&|r| r[ok] == "true")),
    ];
    assert_eq!(expected[0].1, 3, "seed 8 collides: {text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("sweep.json")).unwrap())
            .unwrap();
    let totals = &json["totals"];
    assert_eq!(totals["runs"], 4);
    for (name, n) in expected {
        let share = &totals[name];
        assert_eq!(share["count"], n, "{name}: {totals}");
        assert_eq!(share["share"].as_f64().unwrap(), n as f64 / 4.0, "{name}");
        let (lower, upper) = (
            share["lower_95"].as_f64().unwrap(),
            share["upper_95"].as_f64().unwrap(),
        );
        assert!(
            lower <= n as f64 / 4.0 && n as f64 / 4.0 <= upper,
            "{name}: {share}"
        );
        let label = name.replace('_', "-");
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{label} ")))
            .unwrap_or_else(|| panic!("no {label} line in {stdout}"));
        assert!(line.contains(&format!(" {n}/4 ")), "{line}");
    }
    let closest = rows
        .iter()
        .map(|r| r[4].parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(totals["worst_min_distance_m"].as_f64(), Some(closest));
}

/// 2 latencies × 2 losses × 5 seeds of c1-goal, 20 s each: long enough per run (some
/// 0.3 s) for the sweep to be killed half-way.
const LONG_GRID: [&str; 10] = [
    "--duration",
    "20",
    "--latency",
    "0,5ms",
    "--loss",
    "0,0.1",
    "--seeds",
    "1-5",
    "--jobs",
    "1",
];

/// The grid points in `dir`'s journal, one per complete line.
fn journaled(dir: &Path) -> Vec<usize> {
    let text = std::fs::read_to_string(dir.join("journal.csv")).unwrap_or_default();
    let complete = &text[..text.rfind('\n').map_or(0, |end| end + 1)];
    complete
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// The sweep of [`LONG_GRID`] into `out`, started and running, once `runs` of its runs
/// are in its journal (stderr piped, stdout dropped).
fn long_sweep_with_runs(out: &Path, runs: usize) -> std::process::Child {
    let child = swarm()
        .arg("sweep")
        .arg(scenario_path("c1-goal"))
        .args(LONG_GRID)
        .arg("--out")
        .arg(out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while journaled(out).len() < runs {
        assert!(started.elapsed().as_secs() < 120, "no {runs} runs in 120 s");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

#[test]
fn a_killed_sweep_resumes_without_running_its_finished_points_again() {
    let whole = temp_dir();
    succeeded(&sweep(&LONG_GRID, whole.path()));

    let out = temp_dir();
    let mut child = long_sweep_with_runs(out.path(), 3);
    child.kill().unwrap();
    child.wait().unwrap();
    let before = journaled(out.path());
    assert!(before.len() < 20, "the sweep ended before the kill");
    assert!(!out.path().join("results.csv").exists());

    // Another grid into the same directory is refused: it is not this sweep.
    let other: Vec<&str> = LONG_GRID
        .map(|a| if a == "0,0.1" { "0,0.2" } else { a })
        .to_vec();
    let refused = sweep(&[&other[..], &["--resume"]].concat(), out.path());
    assert_eq!(refused.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("its grid differs"), "{stderr}");
    assert_eq!(
        journaled(out.path()),
        before,
        "a refused resume keeps the journal"
    );

    // The same command without --resume is refused too: it would lose the journal.
    let fresh = sweep(&LONG_GRID, out.path());
    assert_eq!(fresh.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&fresh.stderr);
    assert!(
        stderr.contains(&format!("stopped with {} runs finished", before.len()))
            && stderr.contains("--resume"),
        "{stderr}"
    );
    assert_eq!(journaled(out.path()), before);

    let resumed = sweep(&[&LONG_GRID[..], &["--resume"]].concat(), out.path());
    let stdout = String::from_utf8_lossy(&succeeded(&resumed).stdout).into_owned();
    assert!(
        stdout.contains(&format!(
            "20 of 20 runs (in-process, 20 s simulated each, {} of them from the journal",
            before.len()
        )),
        "{stdout}"
    );
    assert_eq!(csv(out.path()), csv(whole.path()));
    // Every point ran once: the journal holds each index once, the killed run's first.
    let mut after = journaled(out.path());
    assert_eq!(after[..before.len()], before[..]);
    after.sort_unstable();
    assert_eq!(after, (0..20).collect::<Vec<_>>());

    // The negative control: over a finished sweep, the same command without --resume runs
    // every point again.
    let again = sweep(&LONG_GRID, out.path());
    let stdout = String::from_utf8_lossy(&succeeded(&again).stdout).into_owned();
    assert!(!stdout.contains("from the journal"), "{stdout}");
    assert_eq!(journaled(out.path()).len(), 20);
}

#[test]
fn ctrl_c_stops_an_in_process_sweep_that_then_resumes() {
    let out = temp_dir();
    let child = long_sweep_with_runs(out.path(), 1);
    let pid = nix::unistd::Pid::from_raw(child.id() as i32);
    nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT).unwrap();
    let stopped = std::time::Instant::now();
    let output = child.wait_with_output().unwrap();
    // The run in progress finishes (a second or two), no other starts.
    assert!(stopped.elapsed().as_secs() < 30, "{:?}", stopped.elapsed());
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    let kept = journaled(out.path());
    assert!(
        stderr.contains(&format!("interrupted after {} of 20 runs", kept.len()))
            && stderr.contains("--resume"),
        "{stderr}"
    );
    assert!(kept.len() < 20, "the sweep ended before Ctrl-C");
    assert!(!out.path().join("results.csv").exists());
    // Negative control of the stop: the resumed sweep runs the rest.
    let resumed = sweep(&[&LONG_GRID[..], &["--resume"]].concat(), out.path());
    let stdout = String::from_utf8_lossy(&succeeded(&resumed).stdout).into_owned();
    assert!(
        stdout.contains(&format!("{} of them from the journal", kept.len())),
        "{stdout}"
    );
}
