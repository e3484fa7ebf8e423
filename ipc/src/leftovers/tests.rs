use super::*;
use crate::{RunId, Services, claim_run, create_node, shared_memory_files};

fn find(run: &RunId) -> Option<LeftoverRun> {
    find_leftovers()
        .runs
        .into_iter()
        .find(|r| r.files == run.files())
}

#[test]
fn a_run_whose_owner_lives_is_live_and_one_whose_owner_exited_is_dead() {
    let run = RunId::generate();
    claim_run(&run, Path::new("run.mcap")).unwrap();
    let node = create_node(&run, "supervisor").unwrap();
    let services = Services::open(&node, &run, 1).unwrap();
    let found = find(&run).expect("the run is found");
    assert_eq!(
        (found.state, found.name()),
        (RunState::Live, run.to_string())
    );
    assert!(!found.shared_memory.is_empty());

    // The same files with an owner that has exited.
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let owner = RunOwner {
        pid: child.id(),
        ..found.owner.clone().unwrap()
    };
    child.wait().unwrap();
    let dead = LeftoverRun {
        owner: Some(owner),
        state: RunState::Dead,
        ..found
    };
    // Its node is still alive here: neither checked nor removed.
    assert!(matches!(
        dead.check_removable(),
        Err(CleanupError::StillRunning { .. })
    ));
    assert!(dead.remove().is_err());
    assert!(run.root_dir().exists());
    drop(services);
    drop(node);
    dead.check_removable().unwrap();
    dead.remove().unwrap();
    assert!(!run.root_dir().exists());
    assert!(shared_memory_files(&run).is_empty());
}

#[test]
fn a_young_run_without_an_owner_is_taken_for_a_starting_one() {
    let run = RunId::generate();
    let node = create_node(&run, "world").unwrap();
    drop(node);
    let found = find(&run).expect("the run is found");
    assert_eq!(
        (found.owner.as_ref(), found.state),
        (None, RunState::Starting)
    );
    assert_eq!(found.name(), run.files().root_dir_name());
    crate::remove_run_resources(&run).unwrap();
}
