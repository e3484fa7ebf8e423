//! Fixtures for the test suite: the shipped scenarios, the `swarm` binary built in the
//! suite's own profile, and throw-away output directories.

use std::path::PathBuf;
use std::process::Command;

use swarm_ipc::RunId;
use swarm_schemas::Scenario;

pub mod golden;

/// The workspace's `scenarios/` directory.
pub fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

/// Path of the shipped scenario `name` (without `.toml`).
pub fn scenario_path(name: &str) -> PathBuf {
    scenarios_dir().join(format!("{name}.toml"))
}

/// The shipped scenario `name`, loaded and validated.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// A command running the `swarm` binary of this build.
///
/// Cargo builds the binary with the workspace's tests because the supervisor package has
/// integration tests of its own; it sits beside the `deps/` directory of this test.
pub fn swarm() -> Command {
    let exe = std::env::current_exe().expect("the test knows its executable");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("tests run from target/<profile>/deps");
    let path = profile_dir.join("swarm");
    assert!(
        path.exists(),
        "{} is missing (hint: run the suite with `cargo nextest run --workspace --release`)",
        path.display()
    );
    Command::new(path)
}

/// Makes the tests that start whole swarms of processes, or time them, run one at a time
/// within the suite: the `processes` group of `.config/nextest.toml`, which nextest runs
/// one at a time by itself, while `cargo test` runs a binary's tests on parallel threads
/// (there a 256-process run beside the realtime-clock test made it miss 7-10 % of its
/// commands). Hold the guard for the whole test.
pub fn one_swarm_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    // A test that failed holding it leaves it poisoned; the next one still runs alone.
    ONE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A fresh directory, removed when dropped.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("swarm-test-")
        .tempdir()
        .expect("cannot create a temporary directory")
}

/// Process ids of the processes whose command line mentions `needle` (e.g. a run's output
/// directory, which every process of the run is given).
pub fn processes_mentioning(needle: &str) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline"))
                .map(|c| String::from_utf8_lossy(&c).contains(needle))
                .unwrap_or(false)
        })
        .collect()
}

/// The pid of the agent process of vehicle `id` of the run writing to `out`, once it runs.
pub fn agent_pid(out: &std::path::Path, id: u32) -> Option<u32> {
    let needle = out.display().to_string();
    processes_mentioning(&needle).into_iter().find(|pid| {
        std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| {
            let args: Vec<&[u8]> = c.split(|&b| b == 0).collect();
            args.contains(&b"agent".as_slice())
                && args
                    .windows(2)
                    .any(|w| w[0] == b"--id" && w[1] == id.to_string().as_bytes())
        })
    })
}

/// The run id of the run writing to `out`, from the command line of one of its children
/// (`--run ID`), while they run.
pub fn run_id_of(out: &std::path::Path) -> Option<RunId> {
    processes_mentioning(&out.display().to_string())
        .into_iter()
        .find_map(|pid| {
            let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).ok()?;
            let args: Vec<&[u8]> = cmdline.split(|&b| b == 0).collect();
            let id = args.windows(2).find(|w| w[0] == b"--run")?[1];
            RunId::new(std::str::from_utf8(id).ok()?).ok()
        })
}

/// What of `run` is on the machine: its root directory, if it exists, and its files in the
/// shared-memory file system.
pub fn files_left(run: &RunId) -> Vec<PathBuf> {
    let root = run.root_dir();
    root.exists()
        .then_some(root)
        .into_iter()
        .chain(swarm_ipc::shared_memory_files(run))
        .collect()
}

/// What the run whose complete recording is `dir/run.mcap` left on the machine (see
/// [`files_left`]).
pub fn files_left_by(dir: &std::path::Path) -> Vec<PathBuf> {
    let mcap = swarm_recorder::inspect(&dir.join("run.mcap")).expect("a complete recording");
    let id = &mcap.run_metadata().expect("the run's metadata")["run_id"];
    files_left(&RunId::new(id).expect("a run id"))
}

/// Polls `condition` every 20 ms for up to `timeout`; whether it became true.
pub fn eventually(timeout: std::time::Duration, mut condition: impl FnMut() -> bool) -> bool {
    let deadline = std::time::Instant::now() + timeout;
    while std::time::Instant::now() < deadline {
        if condition() {
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    condition()
}

/// Checks that the file at `path`, shipped in the repository, is `generated` (`what` says
/// what made it), or with `SWARM_BLESS` set rewrites it; `test` names the suite's tests
/// that do, for the hint.
pub fn assert_blessed(path: &std::path::Path, generated: &str, what: &str, test: &str) {
    if std::env::var_os("SWARM_BLESS").is_some() {
        std::fs::write(path, generated).unwrap();
        return;
    }
    let text = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        text == generated,
        "{} is not {what} (hint: SWARM_BLESS=1 cargo test --release -p swarm-tests --test \
         suite {test} rewrites it)",
        path.display()
    );
}

/// Reads `dir/summary.json`.
pub fn read_summary(dir: &std::path::Path) -> swarm_schemas::summary::Summary {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .unwrap_or_else(|e| panic!("cannot read {}/summary.json: {e}", dir.display()));
    serde_json::from_str(&text).expect("summary.json parses")
}

/// Runs `s` in-process, unobserved.
pub fn in_process_run(s: &Scenario) -> swarm_schemas::summary::Summary {
    swarm_supervisor::in_process::run(s, &mut ())
}

/// Runs `s` in-process (reporting to `progress`) and checks what the thesis claims for it
/// against the tolerances its file states: no pair closer than the safety radius (some
/// pair closer, for a comparison with `expect.safety_violation`), no
/// vehicle crashed, every vehicle's final position and heading error within `[expect]`,
/// no command rejected.
pub fn assert_meets_claims(
    s: &Scenario,
    progress: &mut dyn swarm_supervisor::progress::Progress,
) -> swarm_schemas::summary::Summary {
    let summary = swarm_supervisor::in_process::run(s, progress);
    check_claims(s, &summary);
    summary
}

/// What [`assert_meets_claims`] checks, of a summary however the run was flown.
pub fn check_claims(s: &Scenario, summary: &swarm_schemas::summary::Summary) {
    let name = &s.name;
    assert_eq!(summary.ticks, s.timing.ticks());
    if let Some(distance) = summary.min_inter_agent_distance_m {
        let safe = distance >= s.avoidance.safety_radius_m && summary.collisions == 0;
        assert!(
            safe != s.expect.safety_violation,
            "{name}: vehicles {:?} came {distance:.3} m apart at t = {:?} s{}",
            summary.min_distance_pair,
            summary.min_distance_time_s,
            if safe {
                " (expect.safety_violation: the comparison should come inside the safety radius)"
            } else {
                ""
            }
        );
    }
    assert!(summary.crashes.is_empty(), "{name}: {:?}", summary.crashes);
    for agent in &summary.agents {
        assert!(
            agent.final_position_error_m <= s.expect.final_position_error_m,
            "{name}: vehicle {} ends {:.4} m off its reference",
            agent.id,
            agent.final_position_error_m
        );
        assert!(
            agent.final_heading_error_rad <= s.expect.final_heading_error_rad,
            "{name}: vehicle {} ends {:.4} rad off its heading",
            agent.id,
            agent.final_heading_error_rad
        );
    }
    if let Some(range) = &summary.leader_range {
        assert!(
            range.out_of_range_s <= s.expect.leader_out_of_range_s,
            "{name}: follower {:?} spent {:.3} s beyond its leader's sensing radius (widest {:.3} m)",
            range.out_of_range_follower,
            range.out_of_range_s,
            range.widest_m
        );
    }
    assert_eq!(summary.commands_rejected, 0);
}

/// The program an `[external]` scenario's command names, as this build made it: the
/// example binary of the same name beside the `swarm` binary of [`swarm`]
/// (`target/<profile>/examples/`), whichever profile the suite runs in.
pub fn external_program(s: &Scenario) -> PathBuf {
    let external = s.external.as_ref().expect("an [external] scenario");
    let program = std::path::Path::new(&external.command[0]);
    let name = program.file_name().expect("a program name");
    let swarm = swarm();
    let profile_dir = std::path::Path::new(swarm.get_program())
        .parent()
        .expect("target/<profile>/swarm")
        .to_owned();
    let path = profile_dir.join("examples").join(name);
    assert!(
        path.exists(),
        "{} is missing (hint: `cargo test --workspace` builds the examples)",
        path.display()
    );
    path
}

/// Whether the run writing to `out` has recorded frames: its `run.mcap` has grown past the
/// header and metadata the recorder writes at the start (about 9 kB for c1-goal) by a
/// chunk of frames, which it closes at least every `swarm_recorder::FLUSH_PERIOD` once the
/// world ticks.
pub fn recording_frames(out: &std::path::Path) -> bool {
    std::fs::metadata(out.join("run.mcap")).is_ok_and(|m| m.len() > 64 * 1024)
}
