//! What others on the machine can do to a live run: every file and directory the run
//! makes in `/dev/shm` and in its temp directory is writable by its owner alone (group and
//! others may at most read). iceoryx2 has no access control between one user's processes,
//! so this is the whole of the boundary (docs/recording.md).

use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;
use std::time::Duration;

use swarm_tests::{
    eventually, files_left, recording_frames, run_id_of, scenario_path, swarm, temp_dir,
};

/// Every path under `roots` (directories walked), with its mode.
fn modes(roots: &[PathBuf]) -> Vec<(PathBuf, u32)> {
    let mut found = Vec::new();
    let mut todo = roots.to_vec();
    while let Some(path) = todo.pop() {
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue; // gone meanwhile
        };
        if meta.is_dir()
            && let Ok(entries) = std::fs::read_dir(&path)
        {
            todo.extend(entries.flatten().map(|e| e.path()));
        }
        found.push((path, meta.permissions().mode() & 0o7777));
    }
    found
}

/// The paths of `modes` that group or others may write.
fn writable_by_others(modes: &[(PathBuf, u32)]) -> Vec<String> {
    modes
        .iter()
        .filter(|(_, mode)| mode & 0o022 != 0)
        .map(|(path, mode)| format!("{} {mode:o}", path.display()))
        .collect()
}

#[test]
fn a_live_runs_files_are_writable_by_their_owner_alone() {
    let dir = temp_dir();
    let out = dir.path().join("out");
    let mut run = swarm()
        .arg("run")
        .arg(scenario_path("c1-goal"))
        .args(["--quiet", "--out"])
        .arg(&out)
        .spawn()
        .unwrap();
    let live = eventually(Duration::from_secs(60), || recording_frames(&out));
    let id = run_id_of(&out);
    let files = id
        .as_ref()
        .map(|id| modes(&files_left(id)))
        .unwrap_or_default();
    // Ctrl-C: the run stops cleanly and takes its files with it.
    let pid = nix::unistd::Pid::from_raw(run.id() as i32);
    let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT);
    let _ = run.wait();
    assert!(live && id.is_some(), "the run never got going");
    assert!(
        files_left(id.as_ref().unwrap()).is_empty(),
        "the stopped run left files"
    );
    assert!(
        files
            .iter()
            .filter(|(p, _)| p.starts_with("/dev/shm"))
            .count()
            > 10,
        "{files:?}"
    );
    let open = writable_by_others(&files);
    assert!(
        open.is_empty(),
        "writable by group or others:\n{}",
        open.join("\n")
    );
}

#[test]
fn the_check_finds_a_file_others_can_write() {
    // The negative control: a file made 0666 and a directory 0777 are reported.
    let dir = temp_dir();
    let file = dir.path().join("open");
    std::fs::write(&file, "x").unwrap();
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o666)).unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    std::fs::set_permissions(&sub, std::fs::Permissions::from_mode(0o777)).unwrap();
    let open = writable_by_others(&modes(&[dir.path().to_owned()]));
    assert_eq!(open.len(), 2, "{open:?}");
    assert!(open.iter().any(|l| l.ends_with("open 666")), "{open:?}");
}
