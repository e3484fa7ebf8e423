//! Removing what a run left behind ([`remove_run_resources`]): the stale resources of its
//! dead nodes, its files in the shared-memory file system and its root directory.

use std::path::PathBuf;
use std::time::Duration;

use iceoryx2::node::DeadNodeView;
use iceoryx2::prelude::*;

use super::error::cause;
use super::instance::files_config;
use super::{Cause, Ipc, RunFiles, RunId};

/// What [`remove_run_resources`] removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunCleanup {
    /// Dead nodes whose stale resources iceoryx2 removed.
    pub dead_nodes: u64,
    /// Files and directories removed afterwards.
    pub files: usize,
}

/// Why the resources of a run could not be removed. `run` is the run id, or the name of
/// its root directory where the id is not known.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    /// Processes of the run are still alive; removing their files would break them.
    #[error("run {run} is still running: node(s) {} alive", alive.join(", "))]
    StillRunning { run: String, alive: Vec<String> },
    /// iceoryx2 could not list or clean the run's nodes.
    #[error("the nodes of run {run} could not be cleaned up")]
    Nodes {
        run: String,
        #[source]
        source: Cause,
    },
    /// A file of the run could not be removed.
    #[error("{} of run {run} could not be removed", path.display())]
    Remove {
        run: String,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// How long to wait for another process that is cleaning up the same dead node.
const CLEANUP_TIMEOUT: Duration = Duration::from_secs(1);

/// Removes everything a finished or crashed run left: the stale resources of its dead
/// nodes (through iceoryx2, which also takes them out of every service), then any file of
/// the run still in the shared-memory file system and the run's root directory. Refuses,
/// and removes nothing, while a node of the run is alive.
pub fn remove_run_resources(run: &RunId) -> Result<RunCleanup, CleanupError> {
    remove_files(&run.files(), run.as_str())
}

/// [`remove_run_resources`] for the run whose files are `files`, called `label` in errors.
pub(super) fn remove_files(files: &RunFiles, label: &str) -> Result<RunCleanup, CleanupError> {
    let root = files.root_dir();
    let mut cleanup = RunCleanup::default();
    if root.exists() {
        let dead = match dead_nodes(files, label) {
            // Removed meanwhile by another cleaner.
            Err(CleanupError::Nodes { .. }) if !root.exists() => Vec::new(),
            other => other?,
        };
        for view in dead {
            view.blocking_remove_stale_resources(CLEANUP_TIMEOUT)
                .map_err(|e| nodes_error(label, cause(e)))?;
            cleanup.dead_nodes += 1;
        }
    }
    // Another cleaner may be removing the same files: what is gone is no error.
    let remove = |path: PathBuf, result: std::io::Result<()>| match result {
        Ok(()) => Ok(1),
        Err(_) if !path.exists() => Ok(0),
        Err(source) => Err(CleanupError::Remove {
            run: label.to_owned(),
            path,
            source,
        }),
    };
    for path in files_in_shared_memory(files) {
        cleanup.files += remove(path.clone(), std::fs::remove_file(&path))?;
    }
    if root.exists() {
        cleanup.files += remove(root.clone(), std::fs::remove_dir_all(&root))?;
    }
    Ok(cleanup)
}

/// The run's dead nodes, or [`CleanupError::StillRunning`] if any node is alive (or in a
/// state iceoryx2 cannot tell).
pub(super) fn dead_nodes(
    files: &RunFiles,
    label: &str,
) -> Result<Vec<DeadNodeView<Ipc>>, CleanupError> {
    let config = files_config(files).map_err(|root| {
        let why = format!("iceoryx2 does not take {} as a root", root.display());
        nodes_error(label, cause(std::io::Error::other(why)))
    })?;
    let mut alive = Vec::new();
    let mut dead = Vec::new();
    Node::<Ipc>::list(&config, |state| {
        match state {
            NodeState::Alive(view) => alive.push(node_label(&view)),
            NodeState::Dead(view) => dead.push(view),
            NodeState::Inaccessible(id) | NodeState::Undefined(id) => {
                alive.push(format!("{id:?} (state unknown)"))
            }
        }
        CallbackProgression::Continue
    })
    .map_err(|e| nodes_error(label, cause(e)))?;
    if alive.is_empty() {
        Ok(dead)
    } else {
        Err(CleanupError::StillRunning {
            run: label.to_owned(),
            alive,
        })
    }
}

fn nodes_error(label: &str, source: Cause) -> CleanupError {
    CleanupError::Nodes {
        run: label.to_owned(),
        source,
    }
}

fn node_label<V: iceoryx2::node::NodeView>(view: &V) -> String {
    match view.details() {
        Some(details) => format!(
            "`{}` (pid {})",
            details.name().as_str(),
            details.process_id().value()
        ),
        None => format!("{:?}", view.id()),
    }
}

/// The run's files in the shared-memory file system (POSIX shared memory on Linux).
pub fn shared_memory_files(run: &RunId) -> Vec<PathBuf> {
    files_in_shared_memory(&run.files())
}

pub(super) fn files_in_shared_memory(files: &RunFiles) -> Vec<PathBuf> {
    let prefix = files.file_prefix();
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    entries
        .filter_map(Result::ok)
        .filter(|entry| entry.file_name().to_string_lossy().starts_with(&prefix))
        .map(|entry| entry.path())
        .collect()
}

/// Where Linux keeps POSIX shared memory objects.
pub(crate) const SHM_DIR: &str = "/dev/shm";

#[cfg(test)]
mod tests;
