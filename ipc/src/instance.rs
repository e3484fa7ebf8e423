//! A run's own iceoryx2 instance: the service type every swarm service uses ([`Ipc`]) and
//! the configuration that keeps a run's files apart from every other run's ([`config`]).

use std::path::{MAIN_SEPARATOR, PathBuf};

use iceoryx2::prelude::*;

use super::{RunFiles, RunId, ServiceError};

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

#[cfg(test)]
mod tests;
