//! A process's way into a run: the run's own iceoryx2 instance ([`config`]) and the
//! process's node in it ([`create_node`]).

use std::os::unix::fs::PermissionsExt;
use std::path::{MAIN_SEPARATOR, PathBuf};

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::prelude::*;

use super::cleanup::files_in_shared_memory;
use super::error::cause;
use super::signals::termination_requested;
use super::{Cause, RunFiles, RunId, ServiceError};

/// The iceoryx2 service type of every swarm service: inter-process, single-threaded ports.
pub type Ipc = ipc::Service;

/// The iceoryx2 configuration of `run`: iceoryx2's defaults, except that every file the
/// run creates starts with [`RunId::file_prefix`] and lives under [`RunId::root_dir`] (or,
/// for shared memory, in the shared-memory file system with that prefix). Two runs with
/// different ids share nothing. Fails if the system temp dir (`TMPDIR`) yields a root
/// directory iceoryx2 does not take.
pub fn config(run: &RunId) -> Result<Config, ServiceError> {
    files_config(&run.files()).map_err(|root| ServiceError::TempDir {
        run: run.clone(),
        root,
    })
}

/// [`config`] for the run whose files are `files`; the error is the root directory
/// iceoryx2 does not take.
pub(super) fn files_config(files: &RunFiles) -> Result<Config, PathBuf> {
    let mut config = Config::default();
    config.global.set_root_path(&root_path(files.root_dir())?);
    // Cannot fail: the prefix is short and of plain characters.
    config.global.prefix = FileName::new(files.file_prefix().as_bytes())
        .expect("a run's file prefix is a valid file name");
    config.global.node.cleanup_dead_nodes_on_creation = true;
    config.global.node.cleanup_dead_nodes_on_destruction = true;
    config.global.service.cleanup_dead_nodes_on_open = true;
    Ok(config)
}

/// `root`, a run's root directory, with a trailing separator as iceoryx2 takes it.
/// iceoryx2 takes at most [`Path::max_len`] bytes of ASCII; the temp dir the system hands
/// out may be longer or of other characters.
fn root_path(root: PathBuf) -> Result<Path, PathBuf> {
    let mut bytes = root.as_os_str().as_encoded_bytes().to_vec();
    bytes.push(MAIN_SEPARATOR as u8);
    Path::new(&bytes).map_err(|_| root)
}

/// Creates the iceoryx2 node `name` of `run` (`world`, `agent-<id>` or `supervisor`), with
/// iceoryx2's SIGINT/SIGTERM handling installed so [`termination_requested`] sees them.
pub fn create_node(run: &RunId, name: &str) -> Result<Node<Ipc>, ServiceError> {
    let node_error = |source: Cause| ServiceError::Node {
        run: run.clone(),
        node: name.to_owned(),
        source,
    };
    let node_name = NodeName::new(name).map_err(|e| node_error(cause(e)))?;
    let config = config(run)?;
    // Installs iceoryx2's handler (it is installed on first use).
    termination_requested();
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(&config)
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<Ipc>()
        .map_err(|e: NodeCreationFailure| node_error(cause(e)))?;
    restrict_to_owner(&run.files());
    Ok(node)
}

/// Makes every shared-memory file of the run readable and writable by its owner only.
/// iceoryx2 0.10 creates the instance's management segment for everyone (mode 0666) and
/// has no setting to change that; every process of a run is one user's. Best effort: a
/// file that went meanwhile, or is another user's, is left as it is.
fn restrict_to_owner(files: &RunFiles) {
    for path in files_in_shared_memory(files) {
        let Ok(metadata) = std::fs::metadata(&path) else {
            continue;
        };
        if metadata.permissions().mode() & 0o077 != 0 {
            let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600));
        }
    }
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn every_shared_memory_file_of_a_run_is_for_its_owner_only() {
        let run = RunId::generate();
        let node = create_node(&run, "world").unwrap();
        let _services = crate::services::Services::open(&node, &run, 1).unwrap();
        let files = crate::services::shared_memory_files(&run);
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
        crate::services::remove_run_resources(&run).unwrap();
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
                "services::node::tests::node_in_an_unusable_temp_dir",
                "--ignored",
            ])
            .env(TMPDIR_ENV, "1")
            .env("TMPDIR", "/tmp/température")
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(4), "the helper process failed");
    }
}
