//! `swarm replay --agent`: an unchanged controller replays a fresh recording with zero
//! difference (and `verify.rs` does so for every controller class); a gain change is
//! located at its first tick; what does not fit is refused by name.

use std::ffi::OsStr;

use swarm_tests::{scenario_path, temp_dir};

use crate::verify::{record, swarm_says};

#[test]
fn an_unchanged_agent_replays_with_zero_difference_and_a_gain_change_is_located() {
    let dir = temp_dir();
    let run = record("c1-goal", dir.path(), &[], &[0]);
    let replay = |extra: &[&OsStr]| {
        let args = [&["replay".as_ref(), run.as_os_str()], extra].concat();
        swarm_says(&args)
    };
    let (code, text) = replay(&["--agent".as_ref(), "3".as_ref()]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("150 commands compared (ticks 0 to 149)")
            && text.contains("IDENTICAL: every compared command bit for bit (zero difference)")
            && text.contains("thrust    0 N"),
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
    assert!(!text.contains("thrust    0 N"), "{text}");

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
