//! A run whose disk fills up: the recorder's first write error stops the run cleanly
//! (exit 1, every process gone), the error says what and where, the recording's closed
//! chunks are recoverable, and no truncated summary.json is left. The disk is a small
//! tmpfs mounted in a private mount namespace (`unshare -rm`), so no root is needed and
//! nothing is left mounted.

use std::path::Path;
use std::process::Command;

use swarm_tests::{scenario_path, swarm, temp_dir};

/// Mounts a tmpfs of `size` at `<dir>/disk` in a namespace of its own, runs
/// `swarm run c1-goal --out <dir>/disk/out` there, and copies what it wrote to
/// `<dir>/out` with its stdout, stderr and exit code; `None` where this kernel or
/// sandbox lets no user namespace be made.
fn run_on_a_disk_of(size: &str, dir: &Path) -> Option<(i32, String, String)> {
    if !Command::new("unshare")
        .args(["-rm", "true"])
        .status()
        .is_ok_and(|s| s.success())
    {
        return None;
    }
    let script = r#"
        mount -t tmpfs -o "size=$5" tmpfs "$1/disk" || exit 97
        "$2" run "$3" --out "$1/disk/out" >"$1/stdout" 2>"$1/stderr"
        echo $? >"$1/code"
        cp -r "$1/disk/out" "$1/out"
    "#;
    std::fs::create_dir(dir.join("disk")).unwrap();
    let status = Command::new("unshare")
        .args(["-rm", "sh", "-c", script, "sh"])
        .arg(dir)
        .arg(swarm().get_program())
        .arg(scenario_path("c1-goal"))
        .arg("unused")
        .arg(size)
        .status()
        .unwrap();
    assert!(status.success(), "the namespace's script failed: {status}");
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    Some((
        read("code").trim().parse().unwrap(),
        read("stdout"),
        read("stderr"),
    ))
}

#[test]
fn a_full_disk_stops_the_run_with_exit_1_and_a_recoverable_recording() {
    let dir = temp_dir();
    let Some((code, stdout, stderr)) = run_on_a_disk_of("256k", dir.path()) else {
        eprintln!("skipped: no user namespace can be made here (unshare -rm)");
        return;
    };
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    assert!(
        stderr.contains("cannot write recording")
            && stderr.contains("No space left on device")
            && stderr.contains("swarm recover"),
        "{stderr}"
    );
    // The terminal summary is printed all the same, with the reason.
    assert!(
        stdout.contains("the run failed: cannot write recording"),
        "{stdout}"
    );
    let out = dir.path().join("out");
    assert!(stderr.contains("cannot write") && stderr.contains("summary.json"));
    assert!(!out.join("summary.json").exists() && !out.join("summary.json.partial").exists());
    // The chunks closed before the disk filled are rebuilt into a readable file.
    let rebuilt = dir.path().join("rebuilt.mcap");
    let recovered = swarm()
        .arg("recover")
        .arg(out.join("run.mcap"))
        .arg("--out")
        .arg(&rebuilt)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&recovered.stdout);
    assert_eq!(recovered.status.code(), Some(0), "{report}");
    let messages: u64 = report
        .split(": ")
        .nth(2)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no message count in {report}"));
    assert!(messages > 0, "{report}");
    let inspected = swarm().arg("verify").arg(&out).output().unwrap();
    assert_ne!(
        inspected.status.code(),
        Some(0),
        "an incomplete recording is not verified"
    );
}

#[test]
fn the_same_run_on_a_disk_with_room_completes() {
    // The negative control: only the disk's size differs.
    let dir = temp_dir();
    let Some((code, stdout, stderr)) = run_on_a_disk_of("64m", dir.path()) else {
        eprintln!("skipped: no user namespace can be made here (unshare -rm)");
        return;
    };
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(dir.path().join("out/summary.json").exists());
}
