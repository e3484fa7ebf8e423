use super::*;

#[test]
fn run_ids_take_only_lowercase_digits_and_dashes() {
    assert!(RunId::new("c1-goal-2").is_ok());
    assert_eq!(RunId::new(""), Err(RunIdError::Empty));
    assert!(matches!(
        RunId::new("Run"),
        Err(RunIdError::BadCharacter {
            found: 'R',
            index: 0,
            ..
        })
    ));
    assert!(matches!(
        RunId::new("a/b"),
        Err(RunIdError::BadCharacter { found: '/', .. })
    ));
    assert!(RunId::new(&"a".repeat(40)).is_ok());
    assert!(matches!(
        RunId::new(&"a".repeat(41)),
        Err(RunIdError::TooLong { len: 41, .. })
    ));
}

#[test]
fn generated_run_ids_are_valid_and_unique() {
    let (a, b) = (RunId::generate(), RunId::generate());
    assert_ne!(a, b);
    assert_eq!(RunId::new(a.as_str()), Ok(a.clone()));
    assert_eq!(a.service_name("frame"), format!("swarm/{a}/frame"));
}

#[test]
fn run_files_are_found_again_from_their_names_and_nothing_else_matches() {
    let files = RunId::generate().files();
    let root = files.root_dir();
    let name = root.file_name().unwrap().to_str().unwrap();
    assert_eq!(RunFiles::from_root_dir_name(name), Some(files));
    let shm = format!("{}0123_node.0_10_0.global_mgmt", files.file_prefix());
    assert_eq!(RunFiles::from_file_name(&shm), Some(files));
    for other in [
        "swarm-c-final",
        "swarm-test-a1b2c3",
        "swarm-0123456789ABCDEF",
        "swarmbin",
    ] {
        assert_eq!(RunFiles::from_root_dir_name(other), None, "{other}");
    }
    for other in ["iox2_0123456789abcdef_x", "sw0123_x", "sw0123456789abcdef"] {
        assert_eq!(RunFiles::from_file_name(other), None, "{other}");
    }
}
