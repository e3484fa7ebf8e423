use super::*;

#[test]
fn a_second_holder_is_refused_and_told_the_first_ones_pid_until_it_lets_go() {
    let dir = tempfile::tempdir().unwrap();
    let first = OutputLock::take(dir.path()).unwrap();
    // flock locks belong to the open file: a second open in this process contends like
    // another process's would.
    let error = OutputLock::take(dir.path()).unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(error, OutputLockError::Busy { holder: Some(pid), .. } if pid == std::process::id()),
        "{message}"
    );
    assert!(message.contains("another --out"), "{message}");
    drop(first);
    OutputLock::take(dir.path()).expect("free again once the first lets go");
}
