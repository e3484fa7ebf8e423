use super::*;

#[test]
fn every_shared_memory_file_of_a_run_is_for_its_owner_only() {
    let run = RunId::generate();
    let node = create_node(&run, "world").unwrap();
    let _services = crate::Services::open(&node, &run, 1).unwrap();
    let files = crate::shared_memory_files(&run);
    assert!(
        files
            .iter()
            .any(|f| f.to_string_lossy().ends_with(".global_mgmt"))
    );
    for file in files {
        let mode = std::fs::metadata(&file).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600, "{}", file.display());
    }
    drop(_services);
    drop(node);
    crate::remove_run_resources(&run).unwrap();
}

const TMPDIR_ENV: &str = "SWARM_TEST_UNUSABLE_TMPDIR";

/// Run by `create_node_reports_a_temp_dir_iceoryx2_does_not_take` in a child process
/// whose TMPDIR iceoryx2 does not take; exits with 4 once the error is the right one.
#[test]
#[ignore = "a helper process of create_node_reports_a_temp_dir_iceoryx2_does_not_take"]
fn node_in_an_unusable_temp_dir() {
    if std::env::var_os(TMPDIR_ENV).is_none() {
        return;
    }
    let run = RunId::generate();
    let error = create_node(&run, "world").unwrap_err();
    assert!(matches!(error, ServiceError::TempDir { .. }), "{error:?}");
    std::process::exit(4);
}

#[test]
fn create_node_reports_a_temp_dir_iceoryx2_does_not_take() {
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "node::tests::node_in_an_unusable_temp_dir",
            "--ignored",
        ])
        .env(TMPDIR_ENV, "1")
        .env("TMPDIR", "/tmp/température")
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(4), "the helper process failed");
}
