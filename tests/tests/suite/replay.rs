//! `swarm replay --agent`: an unchanged controller replays a fresh recording with zero
//! difference (and `verify.rs` does so for every controller class); a gain change is
//! located at its first tick; what does not fit is refused by name.

use std::ffi::OsStr;

use swarm_tests::{scenario_path, swarm, temp_dir};

use crate::verify::{record, swarm_says};

#[test]
fn an_unchanged_agent_replays_with_zero_difference_and_a_gain_change_is_located() {
    let dir = temp_dir();
    // Every tick's command, to compare them all (the default keeps 10 Hz).
    let run = record("c1-goal", dir.path(), &["--full-rate"], &[0]);
    let replay = |extra: &[&OsStr]| {
        let args = [&["replay".as_ref(), run.as_os_str()], extra].concat();
        swarm_says(&args)
    };
    let (code, text) = replay(&["--agent".as_ref(), "3".as_ref()]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("150 commands compared (ticks 0 to 149)")
            && text.contains("IDENTICAL: every compared command bit for bit (zero difference)")
            && text.contains("thrust     0 N"),
        "{text}"
    );

    let original = std::fs::read_to_string(scenario_path("c1-goal")).unwrap();
    let changed = dir.path().join("k1.toml");
    let text = original.replace("\nk1 = 1.0\n", "\nk1 = 1.2\n");
    assert_ne!(text, original);
    std::fs::write(&changed, text).unwrap();
    let (code, text) = replay(&[
        "--agent".as_ref(),
        "3".as_ref(),
        "--scenario".as_ref(),
        changed.as_os_str(),
    ]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("DIFFERENT: first at tick 0, thrust: recorded "),
        "{text}"
    );
    assert!(!text.contains("thrust     0 N"), "{text}");

    let (code, text) = replay(&["--agent".as_ref(), "12".as_ref()]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("--agent 12: ") && text.contains("has vehicles 0 to 11"),
        "{text}"
    );

    let other = scenario_path("c5-goal");
    let (code, text) = replay(&[
        "--agent".as_ref(),
        "3".as_ref(),
        "--scenario".as_ref(),
        other.as_os_str(),
    ]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("does not fit") && text.contains("`fleet.count` is 16, the recording's 12"),
        "{text}"
    );

    // A file whose writer was killed: the reader's advice.
    let bytes = std::fs::read(run.join("run.mcap")).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (code, text) = swarm_says(&[
        "replay".as_ref(),
        cut.as_os_str(),
        "--agent".as_ref(),
        "3".as_ref(),
    ]);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("swarm recover"), "{text}");
}

/// `swarm replay RUN` without `--agent` publishes the recorded frames on a new run's
/// services: a reader that attaches as a live run's reader gets them, unchanged, and the
/// replay leaves nothing of its run behind.
#[test]
fn a_recording_replays_live_to_a_reader_of_the_printed_run() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    use std::time::{Duration, Instant};

    use swarm_ipc::{self, FrameReader, RunId, Services};
    use swarm_recorder::Recording;

    let dir = temp_dir();
    let out = record("c1-goal", &dir.path().join("run"), &[], &[0]);
    let recording = Recording::open(&out.join("run.mcap")).unwrap();
    let mut replay = KillOnDrop(
        swarm()
            .args(["replay".as_ref(), out.as_os_str()])
            .args(["--wait", "--speed", "0.5"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let replay = &mut replay.0;
    let mut stderr = BufReader::new(replay.stderr.take().unwrap());
    // Past what the start's clean-up of dead runs says.
    let mut line = String::new();
    while !line.starts_with("replaying") {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no announcement");
    }
    let id = line
        .split_whitespace()
        .skip_while(|w| *w != "run")
        .nth(1)
        .and_then(|w| w.strip_suffix(':'))
        .unwrap_or_else(|| panic!("no run id in {line:?}"));
    let run = RunId::new(id).unwrap();

    let node = swarm_ipc::create_node(&run, "reader").unwrap();
    let services = Services::open(&node, &run, recording.vehicles()).unwrap();
    let frames = services.frame_subscriber(FrameReader::Supervisor).unwrap();
    let mut received = Vec::new();
    let give_up = Instant::now() + Duration::from_secs(60);
    while replay.try_wait().unwrap().is_none() && Instant::now() < give_up {
        while let Some(sample) = frames.receive().unwrap() {
            received.push((sample.user_header().tick, sample.payload().to_vec()));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    while let Some(sample) = frames.receive().unwrap() {
        received.push((sample.user_header().tick, sample.payload().to_vec()));
    }
    let status = replay.wait().unwrap();
    assert!(status.success(), "{status:?}");
    // A reader that falls behind loses frames, so under load some may be missing; those
    // that came are the recording's, in order.
    assert!(
        received.len() * 2 >= recording.frames.len(),
        "{} of {} frames",
        received.len(),
        recording.frames.len()
    );
    for (tick, states) in &received {
        let frame = &recording.frames[*tick as usize];
        assert_eq!((frame.tick, &frame.states), (*tick, states));
    }
    assert!(received.windows(2).all(|w| w[0].0 < w[1].0));
    drop(frames);
    drop(services);
    drop(node);
    let _ = swarm_ipc::remove_run_resources(&run);
    assert!(swarm_tests::files_left(&run).is_empty());
}

/// A child that a failing test does not leave behind (a replay with `--wait` would wait
/// for a reader for a day).
struct KillOnDrop(std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        if self.0.try_wait().is_ok_and(|s| s.is_none()) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}
