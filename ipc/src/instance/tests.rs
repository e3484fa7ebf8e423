use std::ffi::OsStr;
use std::os::unix::ffi::OsStrExt;

use super::*;

#[test]
fn a_temp_dir_iceoryx2_does_not_take_is_an_error_naming_tmpdir() {
    // Regression: `config` panicked on such a TMPDIR.
    let run = RunId::generate();
    let unusable = [
        PathBuf::from("/tmp/température/swarm-0"),
        PathBuf::from(OsStr::from_bytes(b"/tmp/\xff/swarm-0")),
        PathBuf::from(format!("/{}/swarm-0", "t".repeat(Path::max_len()))),
    ];
    for root in unusable {
        let error = root_path(root.clone())
            .map_err(|root| ServiceError::TempDir {
                run: run.clone(),
                root,
            })
            .unwrap_err();
        assert!(
            matches!(&error, ServiceError::TempDir { root: named, .. } if *named == root),
            "{error:?}"
        );
        let message = error.to_string();
        assert!(message.contains("(hint: set TMPDIR"), "{message}");
        assert!(message.contains(run.as_str()), "{message}");
    }
    let root = root_path(PathBuf::from("/tmp/swarm-0")).unwrap();
    assert_eq!(root.as_bytes(), b"/tmp/swarm-0/");
}
