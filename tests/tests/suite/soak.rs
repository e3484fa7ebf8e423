//! Resources over many runs and across a killed sweep: back-to-back multi-process runs
//! leave nothing behind, one by one, nor leave the test holding a descriptor on what they
//! made; a sweep of
//! multi-process runs SIGKILLed mid-way takes its runs' processes with it, and `swarm
//! clean` then removes their files.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use swarm_ipc::RunId;
use swarm_tests::{
    agent_pid, eventually, files_left, files_left_by, processes_mentioning, run_id_of, scenario,
    swarm, temp_dir,
};

use crate::processes::{Run, no_process_left};

/// A copy of c1-goal with 2 vehicles, in `dir`.
fn two_vehicles(dir: &Path) -> PathBuf {
    let mut s = scenario("c1-goal");
    s.fleet.count = 2;
    let file = dir.join("c1-goal-2.toml");
    std::fs::write(&file, toml::to_string(&s).unwrap()).unwrap();
    file
}

/// How many descriptors this process holds on what the soak's runs make: files under
/// `dir` (their outputs) and in `/dev/shm` (iceoryx2's segments). Only these: the suite's
/// other tests run as threads of this process (`cargo test`) and open descriptors of their
/// own meanwhile.
fn fds_on_runs(dir: &Path) -> usize {
    std::fs::read_dir("/proc/self/fd")
        .unwrap()
        .filter_map(|e| std::fs::read_link(e.ok()?.path()).ok())
        .filter(|target| target.starts_with(dir) || target.starts_with("/dev/shm"))
        .count()
}

/// What the machine holds that runs could leak, printed before and after each soak (not
/// asserted: the suite's other tests make and remove such files meanwhile; run alone,
/// `cargo test --release -p swarm-tests --test suite -- soak:: --test-threads 1
/// --nocapture`, for docs/recording.md): files in `/dev/shm`, entries in the temp dir,
/// and this process's resident memory in kB.
fn footprint() -> String {
    let count = |dir: &Path| std::fs::read_dir(dir).map_or(0, |d| d.count());
    let rss = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
            line.split_whitespace().nth(1)?.parse::<u64>().ok()
        })
        .unwrap_or(0);
    format!(
        "{} files in /dev/shm, {} entries in the temp dir, {rss} kB resident",
        count(Path::new("/dev/shm")),
        count(&std::env::temp_dir())
    )
}

/// Back-to-back runs of this many: about 0.35 s each on two cores.
const RUNS: usize = 200;

#[test]
fn back_to_back_runs_leave_no_files_processes_or_descriptors() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let file = two_vehicles(dir.path());
    let fds = fds_on_runs(dir.path());
    // Negative control: a file held open in the soak's directory is counted.
    let held = std::fs::File::create(dir.path().join("held")).unwrap();
    assert_eq!(fds_on_runs(dir.path()), fds + 1);
    drop(held);
    let before = footprint();
    let started = Instant::now();
    for k in 0..RUNS {
        let out = dir.path().join(format!("run-{k}"));
        let output = swarm()
            .arg("run")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .args(["--duration", "0.05"])
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "run {k}: exit {:?}: {}",
            output.status.code(),
            String::from_utf8_lossy(&output.stderr)
        );
        // Checked at once: the next run removes a dead run's files, which would hide a
        // run that left its own.
        assert_eq!(files_left_by(&out), Vec::<PathBuf>::new(), "run {k}");
        assert_eq!(
            processes_mentioning(&out.display().to_string()),
            Vec::<u32>::new(),
            "run {k}"
        );
        std::fs::remove_dir_all(&out).unwrap();
    }
    let took = started.elapsed();
    eprintln!(
        "{RUNS} runs in {:.1} s ({:.0} ms each); before: {before}; after: {}",
        took.as_secs_f64(),
        took.as_secs_f64() * 1000.0 / RUNS as f64,
        footprint()
    );
    assert_eq!(
        fds_on_runs(dir.path()),
        fds,
        "descriptors of the test on the runs' files before and after"
    );
}

/// The runs of the sweep writing to `out` whose root directory is in the temp dir, from
/// the owner file each holds, which names the run's recording.
fn runs_with_root_dirs_under(out: &Path) -> BTreeSet<RunId> {
    let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
        return BTreeSet::new();
    };
    let out = out.display().to_string();
    entries
        .filter_map(|e| {
            let owner = std::fs::read_to_string(e.ok()?.path().join("owner.toml")).ok()?;
            let owner: toml::Table = owner.parse().ok()?;
            owner
                .get("recording")?
                .as_str()?
                .starts_with(&out)
                .then_some(())?;
            RunId::new(owner.get("run")?.as_str()?).ok()
        })
        .collect()
}

#[test]
fn a_sweep_of_processes_killed_mid_way_leaves_no_process_and_clean_removes_its_files() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let file = two_vehicles(dir.path());
    let out = dir.path().join("sweep");
    let sweep = || {
        let mut command = swarm();
        command
            .arg("sweep")
            .arg(&file)
            .args(["--processes", "--latency", "0,2ms", "--seeds", "1-3"])
            .args(["--duration", "0.5", "--out"])
            .arg(&out)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        command
    };
    let mut child = sweep().spawn().unwrap();

    // Every run seen while the sweep goes, until one is running after the first run's
    // directory appeared.
    let mut seen = BTreeSet::new();
    let runs = out.join("runs");
    assert!(
        eventually(Duration::from_secs(30), || {
            let id = run_id_of(&out);
            seen.extend(id.clone());
            id.is_some() && std::fs::read_dir(&runs).is_ok_and(|mut d| d.next().is_some())
        }),
        "the sweep's first run starts"
    );
    assert!(
        child.try_wait().unwrap().is_none(),
        "the sweep still runs when killed"
    );
    kill(Pid::from_raw(child.id() as i32), Signal::SIGKILL).unwrap();
    let killed_at = Instant::now();
    child.wait().unwrap();
    no_process_left(&out);
    let gone_after = killed_at.elapsed();

    // The runs that finished removed their own files; the killed one's stay until a clean.
    let mut runs_of_sweep = seen;
    runs_of_sweep.extend(runs_with_root_dirs_under(&out));
    assert!(!runs_of_sweep.is_empty());
    let cleaned = swarm().arg("clean").output().unwrap();
    assert!(cleaned.status.success());
    for run in &runs_of_sweep {
        assert_eq!(
            files_left(run),
            Vec::<PathBuf>::new(),
            "run {run:?}: {}",
            String::from_utf8_lossy(&cleaned.stdout)
        );
    }
    eprintln!(
        "children gone {:.3} s after the kill; {} runs of the sweep seen",
        gone_after.as_secs_f64(),
        runs_of_sweep.len()
    );

    // The same sweep resumed, in the same directory, completes.
    let again = sweep().arg("--resume").status().unwrap();
    assert!(again.success(), "{again:?}");
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7, "{csv}");
    no_process_left(&out);
    for run in std::fs::read_dir(&runs).unwrap() {
        let run = run.unwrap().path();
        assert_eq!(
            files_left_by(&run),
            Vec::<PathBuf>::new(),
            "{}",
            run.display()
        );
    }
}

/// Runs killed at seeded random moments, a third each with SIGKILL to the world, to an
/// agent and to the supervisor.
const KILLED: usize = 50;

/// Which process of a run a kill hits.
#[derive(Debug, Clone, Copy)]
enum Victim {
    World,
    Agent(u32),
    Supervisor,
}

/// The process of the run writing to `out` whose command line holds `word` (`world`).
fn child_with_arg(out: &Path, word: &[u8]) -> Option<u32> {
    processes_mentioning(&out.display().to_string())
        .into_iter()
        .find(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline"))
                .is_ok_and(|c| c.split(|&b| b == 0).any(|arg| arg == word))
        })
}

#[test]
fn runs_killed_at_random_moments_leave_nothing_after_clean_and_every_recording_reads() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let file = two_vehicles(dir.path());
    let fds = fds_on_runs(dir.path());
    let before = footprint();
    // A seeded stream of moments (a 64-bit LCG): the same kills on every run of the test.
    let mut state: u64 = 0x005e_ed0f_50a6;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        state >> 33
    };
    let (mut recovered, mut finished, mut runs) = (0, 0, BTreeSet::new());
    for k in 0..KILLED {
        let out = dir.path().join(format!("killed-{k}"));
        let victim = match k % 3 {
            0 => Victim::World,
            1 => Victim::Agent((next() % 2) as u32),
            _ => Victim::Supervisor,
        };
        let mut run = Run::start_file(&file, &out, &["--duration", "600"]);
        let mut summary_frames = None;
        let supervisor = run.child.id();
        assert!(
            eventually(Duration::from_secs(30), || run_id_of(&out).is_some()),
            "run {k} starts"
        );
        runs.extend(run_id_of(&out));
        // Up to 1.5 s in: start-up (agents connecting, frame 0) or flight.
        std::thread::sleep(Duration::from_millis(next() % 1500));
        let pid = match victim {
            Victim::World => child_with_arg(&out, b"world"),
            Victim::Agent(id) => agent_pid(&out, id),
            Victim::Supervisor => Some(supervisor),
        };
        let pid = pid.unwrap_or_else(|| panic!("run {k}: no {victim:?} to kill"));
        kill(Pid::from_raw(pid as i32), Signal::SIGKILL).unwrap();
        let recording = out.join("run.mcap");
        match victim {
            Victim::Supervisor => {
                run.child.wait().unwrap();
                no_process_left(&out);
                let rebuilt = swarm().arg("recover").arg(&recording).output().unwrap();
                assert!(
                    rebuilt.status.success(),
                    "run {k}: recover: {}",
                    String::from_utf8_lossy(&rebuilt.stderr)
                );
                recovered += 1;
            }
            // A dead world ends the run (exit 1); a dead agent's vehicle falls while the
            // run goes on, which Ctrl-C then stops (exit 1, or 2 if it hit the ground).
            _ => {
                if let Victim::Agent(_) = victim {
                    std::thread::sleep(Duration::from_millis(200));
                    kill(Pid::from_raw(supervisor as i32), Signal::SIGINT).unwrap();
                }
                let summary = run.finish(Duration::from_secs(120), &[1, 2]);
                summary_frames = Some((summary.frames_recorded, summary.frames_lost));
                assert_eq!(summary.frames_lost, 0, "run {k} ({victim:?}): frames lost");
                let dead = match victim {
                    Victim::Agent(id) => vec![id as usize],
                    _ => vec![0, 1],
                };
                for id in dead {
                    let outcome = &summary.agents[id].outcome;
                    assert!(!outcome.is_completed(), "run {k}: agent {id} {outcome}");
                }
                no_process_left(&out);
                finished += 1;
            }
        }
        let mcap = swarm_recorder::inspect(&recording)
            .unwrap_or_else(|e| panic!("run {k} ({victim:?}): {e}"));
        assert_eq!(mcap.undecodable(), 0, "run {k}");
        if !mcap.frames.consecutive {
            let kept = dir.keep();
            panic!(
                "run {k} ({victim:?}): frames {:?} (summary: recorded, lost \
                 {summary_frames:?}) in {}",
                mcap.frames,
                kept.join(format!("killed-{k}")).display()
            );
        }
    }
    let cleaned = swarm().arg("clean").output().unwrap();
    assert!(cleaned.status.success());
    for run in &runs {
        assert_eq!(
            files_left(run),
            Vec::<PathBuf>::new(),
            "run {run:?}: {}",
            String::from_utf8_lossy(&cleaned.stdout)
        );
    }
    assert_eq!(
        fds_on_runs(dir.path()),
        fds,
        "descriptors on the runs' files"
    );
    eprintln!(
        "{KILLED} runs killed: {finished} ended by their supervisor, {recovered} recovered; \
         {} runs' files removed; before: {before}; \
         after clean: {}",
        runs.len(),
        footprint()
    );
}

/// A supervisor late to its first drain (a loaded machine) still records every frame: the
/// world waits for the log (the pace of the rendezvous page) instead of running past the
/// supervisor's buffer. The supervisor is stopped from the moment its world process
/// appears, before it could attach to the world's publishers, and let go 0.5 s later;
/// before the pace the recording lost every frame past the 64th until then, and the
/// summary counted them in `frames_lost`.
#[test]
fn a_supervisor_late_to_its_first_drain_still_records_every_frame() {
    let _alone = swarm_tests::one_swarm_at_a_time();
    let dir = temp_dir();
    let file = two_vehicles(dir.path());
    let out = dir.path().join("late");
    let run = Run::start_file(&file, &out, &["--duration", "2"]);
    let supervisor = Pid::from_raw(run.child.id() as i32);
    let mut world = None;
    let deadline = Instant::now() + Duration::from_secs(30);
    while world.is_none() && Instant::now() < deadline {
        world = child_with_arg(&out, b"world");
        std::thread::sleep(Duration::from_millis(1));
    }
    assert!(world.is_some(), "the world starts");
    kill(supervisor, Signal::SIGSTOP).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    kill(supervisor, Signal::SIGCONT).unwrap();
    let summary = run.finish(Duration::from_secs(60), &[0]);
    assert_eq!(summary.frames_lost, 0, "frames lost");
    let mcap = swarm_recorder::inspect(&out.join("run.mcap")).unwrap();
    assert!(mcap.frames.consecutive, "{:?}", mcap.frames);
    assert_eq!(mcap.frames.count, summary.frames_recorded);
    assert_eq!(mcap.frames.last, Some(summary.ticks));
    no_process_left(&out);
}
