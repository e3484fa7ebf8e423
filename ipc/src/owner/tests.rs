use super::*;

#[test]
fn this_process_is_alive_and_an_exited_one_is_not() {
    let run = RunId::generate();
    claim_run(&run, Path::new("out/run.mcap")).unwrap();
    let owner = RunOwner::read(&run.files()).expect("the owner was written");
    assert_eq!(
        (owner.run.as_str(), owner.pid),
        (run.as_str(), std::process::id())
    );
    assert!(owner.recording.as_ref().is_some_and(|p| p.is_absolute()));
    assert!(owner.is_alive());
    assert!(
        matches!(
            claim_run(&run, Path::new("x")),
            Err(ServiceError::Claim { .. })
        ),
        "a run is claimed once"
    );

    let mut child = std::process::Command::new("true").spawn().unwrap();
    let exited = RunOwner {
        pid: child.id(),
        ..owner.clone()
    };
    child.wait().unwrap();
    assert!(!exited.is_alive());
    // The pid of a live process that started at another time: a reused pid.
    let reused = RunOwner {
        started: owner.started.map(|s| s + 1),
        ..owner
    };
    assert!(!reused.is_alive());
    std::fs::remove_dir_all(run.root_dir()).unwrap();
}

#[test]
fn a_zombie_is_gone() {
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let pid = child.id();
    // Not waited for: once it has exited it is a zombie until reaped.
    let exited = (0..500).any(|_| {
        std::thread::sleep(std::time::Duration::from_millis(10));
        matches!(process(pid), Ok(Process::Gone))
    });
    assert!(exited, "the zombie of pid {pid} counts as running");
    child.wait().unwrap();
}
