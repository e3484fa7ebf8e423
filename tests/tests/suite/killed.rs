//! A supervisor killed outright (SIGKILL) in the middle of a multi-process run: its
//! children go, `swarm recover` rebuilds its recording, and `swarm clean` or the next run
//! removes its files in /dev/shm and the temp dir, and none of a live run's.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use swarm_ipc::RunId;
use swarm_recorder::backup_path;
use swarm_tests::{eventually, files_left, recording_frames, run_id_of, scenario, swarm, temp_dir};

use crate::processes::{Run, no_process_left};

/// What a killed run left, and what the test measured of it.
struct Killed {
    run: RunId,
    /// Wall time the world ticked before the kill, at most: from a flush period before
    /// the first chunk of frames was seen on disk.
    ran: Duration,
    /// How long the children took to go after the kill.
    children_gone_after: Duration,
}

/// Starts `run`, lets it record for `record` once its processes are up, then SIGKILLs the
/// supervisor and waits for the children to go.
fn kill_mid_run(mut run: Run, out: &Path, record: Duration) -> Killed {
    let child = &mut run.child;
    assert!(
        eventually(Duration::from_secs(30), || run_id_of(out).is_some()),
        "the run starts"
    );
    let id = run_id_of(out).unwrap();
    assert!(
        eventually(Duration::from_secs(60), || recording_frames(out)),
        "the run records frames"
    );
    // The first chunk closes at most a flush period after the first frame.
    let started = Instant::now() - swarm_recorder::FLUSH_PERIOD;
    std::thread::sleep(record);
    kill(Pid::from_raw(child.id() as i32), Signal::SIGKILL).unwrap();
    let killed_at = Instant::now();
    child.wait().unwrap();
    no_process_left(out);
    Killed {
        run: id,
        ran: killed_at - started,
        children_gone_after: killed_at.elapsed(),
    }
}

/// The last tick the world reached, from its log: it ends with "interrupted by a signal at
/// tick N" when the supervisor's death takes it down.
fn world_last_tick(out: &Path) -> u64 {
    let log = std::fs::read_to_string(out.join("logs/world.log")).unwrap();
    let (_, tail) = log
        .rsplit_once("at tick ")
        .unwrap_or_else(|| panic!("the world's log names its last tick: {log}"));
    tail.trim().parse().unwrap()
}

fn stdout(output: &Output) -> String {
    assert!(
        output.status.success(),
        "exit {:?}: {}",
        output.status.code(),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A copy of c1-goal with 2 vehicles, in `dir`: a run that costs little CPU beside another.
fn two_vehicles(dir: &Path) -> PathBuf {
    let mut s = scenario("c1-goal");
    s.fleet.count = 2;
    let file = dir.join("c1-goal-2.toml");
    std::fs::write(&file, toml::to_string(&s).unwrap()).unwrap();
    file
}

#[test]
fn a_killed_supervisor_leaves_a_recording_that_recover_rebuilds_and_files_that_clean_removes() {
    let (dir, live_dir) = (temp_dir(), temp_dir());
    let out = dir.path().join("killed");
    // A live run beside the one killed, whose files no clean may touch.
    let live_args = ["--clock", "realtime", "--speed", "1", "--duration", "600"];
    let live = Run::start_file(&two_vehicles(live_dir.path()), live_dir.path(), &live_args);
    let killed = kill_mid_run(
        Run::start("c1-goal", &out, &["--duration", "600"]),
        &out,
        Duration::from_millis(1500),
    );
    assert!(killed.children_gone_after < Duration::from_secs(5));
    let live_run = run_id_of(live_dir.path()).expect("the live run runs");

    // What the kill lost: the ticks the world went past the last frame recovered, in wall
    // time at the run's mean pace (over at most as long as it ticked: the pace is
    // underestimated, the loss overestimated).
    let recording = out.join("run.mcap");
    assert!(!swarm_recorder::is_finished(&recording).unwrap());
    let report = stdout(&swarm().arg("recover").arg(&recording).output().unwrap());
    assert!(report.contains("rebuilt from"), "{report}");
    let mcap = swarm_recorder::inspect(&recording).unwrap();
    assert!(mcap.summary_agrees() && mcap.undecodable() == 0);
    assert!(mcap.frames.consecutive && mcap.frames.first == Some(0));
    let (world, kept) = (world_last_tick(&out), mcap.frames.last.unwrap());
    let ticks_per_s = world as f64 / killed.ran.as_secs_f64();
    let lost_s = world.saturating_sub(kept) as f64 / ticks_per_s;
    eprintln!(
        "killed after {:.2} s at tick {world}; recovered to tick {kept}: {} ticks, {lost_s:.3} s \
         of wall time lost; children gone {:.3} s after the kill\n{report}",
        killed.ran.as_secs_f64(),
        world - kept,
        killed.children_gone_after.as_secs_f64()
    );
    assert!(lost_s <= 1.0, "{lost_s:.3} s lost");
    assert!(backup_path(&recording).exists());

    // Recovering again changes nothing.
    let recovered = std::fs::read(&recording).unwrap();
    let again = stdout(&swarm().arg("recover").arg(&recording).output().unwrap());
    assert!(again.contains("is complete"), "{again}");
    assert_eq!(std::fs::read(&recording).unwrap(), recovered);

    // Another test's run may clean first; either way the dead run's files go and the live
    // run's stay.
    stdout(&swarm().args(["clean", "--dry-run"]).output().unwrap());
    let cleaned = stdout(&swarm().arg("clean").output().unwrap());
    assert_eq!(files_left(&killed.run), Vec::<PathBuf>::new(), "{cleaned}");
    assert!(
        !cleaned.contains(&format!("removed run {live_run}")),
        "{cleaned}"
    );
    let live_files = files_left(&live_run);
    assert!(live_files.contains(&live_run.root_dir()), "{live_files:?}");
    assert!(live_files.len() > 1, "{live_files:?}");

    // The live run is undisturbed; stopped with Ctrl-C, it leaves nothing.
    kill(Pid::from_raw(live.child.id() as i32), Signal::SIGINT).unwrap();
    let summary = live.finish(Duration::from_secs(30), &[1]);
    assert!(
        summary.ticks > 0 && summary.failure.is_none(),
        "{summary:?}"
    );
    assert_eq!(files_left(&live_run), Vec::<PathBuf>::new());
}

#[test]
fn the_next_run_removes_a_dead_runs_files_and_keeps_its_unfinished_recording() {
    let dir = temp_dir();
    let file = two_vehicles(dir.path());
    let out = dir.path().join("out");
    let killed = kill_mid_run(
        Run::start_file(&file, &out, &["--duration", "600"]),
        &out,
        Duration::from_millis(300),
    );
    // The next run into the same directory.
    let output = swarm()
        .arg("run")
        .arg(&file)
        .args(["--duration", "0.5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert_eq!(files_left(&killed.run), Vec::<PathBuf>::new());
    let kept = out.join("run.unfinished.mcap");
    assert!(stderr.contains("kept as"), "{stderr}");
    assert!(!swarm_recorder::is_finished(&kept).unwrap());
    assert!(
        swarm_recorder::inspect(&out.join("run.mcap"))
            .unwrap()
            .summary_agrees()
    );
    let report = stdout(&swarm().arg("recover").arg(&kept).output().unwrap());
    assert!(report.contains("rebuilt from"), "{report}");
    assert!(swarm_recorder::inspect(&kept).unwrap().summary_agrees());
}
