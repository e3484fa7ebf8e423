//! `swarm verify` on fresh lockstep recordings of the real processes, one short run per
//! controller class, and on copies altered frame by frame (rewritten through the
//! recorder, so the test holds whatever the recording's encoding); each class's run is
//! also replayed agent by agent (`swarm replay --agent`, see `replay.rs` for its negative
//! controls).

use std::path::{Path, PathBuf};
use std::process::Output;

use swarm_recorder::{
    EventKind, Level, RecordOptions, RecordedFrame, Recorder, Recording, RunMetadata,
};
use swarm_tests::{scenario_path, swarm, temp_dir};

/// Records `swarm run NAME --duration 0.3 EXTRA` into `dir`, which must exit with one of
/// `codes`; returns the directory.
pub(crate) fn record(name: &str, dir: &Path, extra: &[&str], codes: &[i32]) -> PathBuf {
    let output = swarm()
        .arg("run")
        .arg(scenario_path(name))
        .args(["--duration", "0.3", "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        output.status.code().is_some_and(|c| codes.contains(&c)),
        "swarm run {name}: {:?}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    dir.to_owned()
}

/// `swarm ARGS...`: its exit code and its stdout and stderr together.
pub(crate) fn swarm_says(args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = swarm().args(args).output().unwrap();
    let text = String::from_utf8_lossy(&stdout).into_owned() + &String::from_utf8_lossy(&stderr);
    (status.code(), text)
}

fn verify(path: &Path) -> (Option<i32>, String) {
    swarm_says(&["verify".as_ref(), path.as_os_str()])
}

/// Writes the frames of `recording` (as `edit` leaves them; `None` drops one) to `to`,
/// with `events`: all `swarm verify` reads.
fn rewrite(
    recording: &Recording,
    to: &Path,
    events: &[EventKind],
    mut edit: impl FnMut(RecordedFrame) -> Option<RecordedFrame>,
) {
    let scenario = &recording.run.scenario;
    let metadata = RunMetadata::new("rewritten", recording.run.clock.clone(), scenario);
    let mut recorder =
        Recorder::create(to, scenario, &metadata, &RecordOptions::default()).unwrap();
    for kind in events {
        recorder
            .event_with_kind(0, Level::Error, "world", "test", kind)
            .unwrap();
    }
    for frame in recording.frames.iter().cloned().filter_map(&mut edit) {
        let header = swarm_schemas::wire::FrameHeader {
            tick: frame.tick,
            sim_time_ns: frame.sim_time_ns,
            flags: 0,
        };
        recorder.frame(&header, &frame.states).unwrap();
    }
    recorder.finish().unwrap();
}

/// `x` moved by the smallest step there is.
fn next_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

#[test]
fn c1_goal_verifies_and_an_altered_frame_is_located_by_tick() {
    let dir = temp_dir();
    let run = record("c1-goal", dir.path(), &[], &[0]);
    let (code, text) = verify(&run);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("151 frames of 12 vehicles compared (ticks 0 to 150)")
            && text.contains("IDENTICAL: every frame bit for bit"),
        "{text}"
    );

    let recording = Recording::open(&run.join("run.mcap")).unwrap();
    let altered = dir.path().join("altered.mcap");
    let bump = |tick: u64| {
        move |mut f: RecordedFrame| {
            if f.tick == tick {
                f.states[4].position[2] = next_up(f.states[4].position[2]);
            }
            Some(f)
        }
    };
    rewrite(&recording, &altered, &[], bump(57));
    let (code, text) = verify(&altered);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("DIFFERENT: first at tick 57 (t = 0.114 s), vehicle 4, position.z"),
        "{text}"
    );
    // A single altered frame: nothing else differs.
    assert!(text.contains("velocity         0 m/s"), "{text}");

    // Frames the recorder lost are counted, the rest still compared.
    let gaps = dir.path().join("gaps.mcap");
    rewrite(&recording, &gaps, &[], |f| {
        (!(20..23).contains(&f.tick) && f.tick < 140).then_some(f)
    });
    let (code, text) = verify(&gaps);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("137 frames of 12 vehicles compared")
            && text.contains("3 frames missing from the recording")
            && text.contains("ends 11 frames before the re-run"),
        "{text}"
    );

    // A deadline miss at tick 100 leaves frames up to 100 exact, the rest measured.
    let miss = [EventKind::DeadlineMiss {
        agent: 2,
        tick: 100,
    }];
    let late = dir.path().join("late.mcap");
    rewrite(&recording, &late, &miss, bump(101));
    let (code, text) = verify(&late);
    assert_eq!(code, Some(3), "{text}");
    assert!(
        text.contains("NOT LOCKSTEP: 1 deadline miss on /events (agents 2)")
            && text.contains("IDENTICAL: the 101 frames up to tick 100 bit for bit")
            && text.contains("deviation of the re-run's positions"),
        "{text}"
    );
    rewrite(&recording, &late, &miss, bump(100));
    let (code, text) = verify(&late);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("first at tick 100"), "{text}");
}

/// The realtime clock cannot be re-run exactly: the start is compared, exit code 3.
#[test]
fn a_realtime_recording_is_compared_at_its_start_only() {
    let dir = temp_dir();
    let run = record("c1-goal", dir.path(), &["--clock", "realtime"], &[0, 2]);
    let (code, text) = verify(&run);
    assert_eq!(code, Some(3), "{text}");
    assert!(
        text.contains("NOT REPRODUCIBLE: on the realtime clock")
            && text.contains("IDENTICAL: the 1 frame up to tick 0 bit for bit"),
        "{text}"
    );
}

/// A deadline far below any round trip makes every agent miss it: the run is no longer
/// lockstep, which `swarm verify` finds on `/events`.
#[test]
fn a_run_with_deadline_misses_is_compared_up_to_the_first() {
    let dir = temp_dir();
    let run = record(
        "c1-goal",
        dir.path(),
        &["--deadline", "0.00001"],
        &[1, 2, 3],
    );
    let (code, text) = verify(&run);
    assert_eq!(code, Some(3), "{text}");
    assert!(
        text.contains("NOT LOCKSTEP: ") && text.contains("IDENTICAL: the "),
        "{text}"
    );
}

/// A fresh lockstep recording of `name` verifies, and agent `id` replays identically.
fn verifies_and_replays(name: &str, extra: &[&str], codes: &[i32], id: u32) -> Recording {
    let dir = temp_dir();
    let run = record(name, dir.path(), extra, codes);
    let (code, text) = verify(&run);
    assert_eq!(code, Some(0), "{name}: {text}");
    assert!(
        text.contains("IDENTICAL: every frame bit for bit"),
        "{text}"
    );
    let (code, text) = swarm_says(&[
        "replay".as_ref(),
        run.as_os_str(),
        "--agent".as_ref(),
        id.to_string().as_ref(),
    ]);
    assert_eq!(code, Some(0), "{name}: {text}");
    assert!(text.contains("IDENTICAL: every compared command"), "{text}");
    Recording::open(&run.join("run.mcap")).unwrap()
}

#[test]
fn c2_sine_verifies_and_replays() {
    verifies_and_replays("c2-sine", &[], &[0], 4);
}

#[test]
fn c3_sine_verifies_and_replays() {
    verifies_and_replays("c3-sine", &[], &[0], 2);
}

/// A follower's commands depend on its leader's beacons, delayed and lost by a link
/// model here: the replay feeds it those the world delivered, when it delivered them.
#[test]
fn c4_one_leader_verifies_and_a_follower_replays_on_its_delivered_beacons() {
    let links = ["--latency", "4ms", "--jitter", "2ms", "--loss", "0.1"];
    verifies_and_replays("c4-one-leader", &links, &[0, 2], 5);
}

/// Without a beacon link, a beacon answering frame n is delivered with frame n + 1, and
/// the recording logs it at that frame's time, however far the supervisor lagged.
#[test]
fn c5_goal_verifies_and_its_beacons_are_logged_at_delivery() {
    let recording = verifies_and_replays("c5-goal", &[], &[0], 9);
    let period_ns = recording.frames[1].sim_time_ns;
    assert!(!recording.beacons.is_empty());
    for b in &recording.beacons {
        assert_eq!(b.time_ns, (b.message.tick + 1) * period_ns, "{b:?}");
    }
}
