use super::*;
use crate::{FrameReader, Services, create_node, qos};
use swarm_schemas::wire::{Command, VehicleState};

#[test]
fn cleanup_refuses_while_a_node_of_the_run_lives() {
    let run = RunId::generate();
    let node = create_node(&run, "supervisor").unwrap();
    let _services = Services::open(&node, &run, 1).unwrap();
    let refused = remove_run_resources(&run);
    assert!(
        matches!(&refused, Err(CleanupError::StillRunning { alive, .. }) if alive.len() == 1),
        "{refused:?}"
    );
    assert!(refused.unwrap_err().to_string().contains("`supervisor`"));
    drop(_services);
    drop(node);
    remove_run_resources(&run).unwrap();
    assert!(!run.root_dir().exists());
}

const CRASH_ENV: &str = "SWARM_TEST_CRASH_RUN";

/// Run by `a_crashed_run_is_cleaned_up_completely` in a child process: opens a run
/// with ports and a sample in flight, then exits without running any destructor.
#[test]
#[ignore = "a helper process of a_crashed_run_is_cleaned_up_completely"]
fn crashing_process() {
    let Ok(run) = std::env::var(CRASH_ENV) else {
        return;
    };
    let run = RunId::new(&run).unwrap();
    let node = create_node(&run, "world").unwrap();
    let services = Services::open(&node, &run, 2).unwrap();
    let _frames = services.frame_subscriber(FrameReader::Supervisor).unwrap();
    let _listener = services
        .frame_ready_listener(FrameReader::Supervisor)
        .unwrap();
    let publisher = services.frame_publisher(qos::STALL_TIMEOUT).unwrap();
    let commands = services.command_publisher(0, qos::STALL_TIMEOUT).unwrap();
    let _command_reader = services.command_subscriber().unwrap();
    let sample = publisher.loan_slice_uninit(2).unwrap();
    sample
        .write_from_fn(|_| VehicleState::default())
        .send()
        .unwrap();
    commands.send_copy(Command::force(0, 0, [0.0; 3])).unwrap();
    services.frame_ready_notifier().unwrap().notify().unwrap();
    std::process::exit(3);
}

#[test]
fn a_crashed_run_is_cleaned_up_completely() {
    let run = RunId::generate();
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "cleanup::tests::crashing_process", "--ignored"])
        .env(CRASH_ENV, run.as_str())
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(3), "the helper process failed");
    assert!(!shared_memory_files(&run).is_empty());
    let cleanup = remove_run_resources(&run).unwrap();
    assert_eq!(cleanup.dead_nodes, 1);
    assert!(!run.root_dir().exists());
    assert!(shared_memory_files(&run).is_empty());
}
