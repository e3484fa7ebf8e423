//! What runs left on this machine: [`find_leftovers`] looks at every run's root directory
//! in the temp dir and every run's file in the shared-memory file system and tells which
//! runs are dead; [`LeftoverRun::remove`] removes a dead run's files.
//!
//! Only this tool's files are looked at, and only this user's: directories named
//! `swarm-<16 hex digits>` and shared-memory files named `sw<16 hex digits>_…`
//! ([`RunFiles`]). A run is dead when the owner in its root directory ([`RunOwner`]) has
//! exited, or when it has none (its nodes were made by something other than `swarm run`,
//! e.g. a test) and neither its directory nor its iceoryx2 directories of nodes and
//! services (which a node's coming and going changes) have changed for
//! [`OWNERLESS_GRACE`]. Even a dead run's files stay while iceoryx2 sees one of its nodes
//! alive (an agent started by hand may outlive its supervisor).

use std::collections::BTreeMap;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use super::cleanup::{SHM_DIR, dead_nodes, remove_files};
use super::{CleanupError, RunCleanup, RunFiles, RunOwner};

/// How long a root directory without an owner is taken for a run that is starting: the
/// supervisor writes its owner right after creating it, and a run made of bare nodes (a
/// test) has them alive within moments.
pub const OWNERLESS_GRACE: Duration = Duration::from_secs(10);

/// Every run with files on this machine, and the shared-memory files of no run found here.
#[derive(Debug, Default)]
pub struct Leftovers {
    /// This user's runs with a root directory in the temp dir, live ones included, in name
    /// order.
    pub runs: Vec<LeftoverRun>,
    /// Shared-memory files of runs with no root directory in this temp dir: a run under
    /// another `TMPDIR`, whose state cannot be told from here. They are left alone.
    pub unclaimed: Vec<PathBuf>,
}

/// One run's files and what is known of its owner.
#[derive(Debug)]
pub struct LeftoverRun {
    pub files: RunFiles,
    pub owner: Option<RunOwner>,
    pub state: RunState,
    /// Its files in the shared-memory file system.
    pub shared_memory: Vec<PathBuf>,
}

/// Whether a run's files may go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunState {
    /// Its owner runs.
    Live,
    /// It has no owner and its directories changed within [`OWNERLESS_GRACE`].
    Starting,
    /// Its owner has exited, or it has none and is older than [`OWNERLESS_GRACE`].
    Dead,
}

impl LeftoverRun {
    /// The run id if its owner is known, else the name of its root directory.
    pub fn name(&self) -> String {
        match &self.owner {
            Some(owner) => owner.run.clone(),
            None => self.files.root_dir_name(),
        }
    }

    /// Checks, removing nothing, that [`LeftoverRun::remove`] would not refuse: no node of
    /// the run is alive.
    pub fn check_removable(&self) -> Result<(), CleanupError> {
        dead_nodes(&self.files, &self.name()).map(|_| ())
    }

    /// Removes the run's files: its dead nodes' resources, its shared-memory files and its
    /// root directory. Refuses while a node of it is alive. Only for a dead run.
    pub fn remove(&self) -> Result<RunCleanup, CleanupError> {
        debug_assert_eq!(self.state, RunState::Dead, "only dead runs are removed");
        remove_files(&self.files, &self.name())
    }
}

/// Every run with a root directory in the temp dir, and the shared-memory files of runs
/// without one.
pub fn find_leftovers() -> Leftovers {
    let mut shared_memory: BTreeMap<RunFiles, Vec<PathBuf>> = BTreeMap::new();
    for entry in std::fs::read_dir(SHM_DIR).into_iter().flatten().flatten() {
        if let Some(files) = entry
            .file_name()
            .to_str()
            .and_then(RunFiles::from_file_name)
        {
            shared_memory.entry(files).or_default().push(entry.path());
        }
    }
    let mut leftovers = Leftovers::default();
    let user = nix::unistd::geteuid().as_raw();
    for entry in std::fs::read_dir(std::env::temp_dir())
        .into_iter()
        .flatten()
        .flatten()
    {
        let Some(files) = entry
            .file_name()
            .to_str()
            .and_then(RunFiles::from_root_dir_name)
        else {
            continue;
        };
        // Another user's runs are theirs to clean up: their owner-only files are not this
        // user's to read, let alone remove.
        if entry.metadata().is_ok_and(|m| m.uid() != user) {
            continue;
        }
        let owner = RunOwner::read(&files);
        let state = match &owner {
            Some(owner) if owner.is_alive() => RunState::Live,
            Some(_) => RunState::Dead,
            None => match quiet_for(&files.root_dir()) {
                Some(quiet) if quiet >= OWNERLESS_GRACE => RunState::Dead,
                _ => RunState::Starting,
            },
        };
        leftovers.runs.push(LeftoverRun {
            files,
            owner,
            state,
            shared_memory: shared_memory.remove(&files).unwrap_or_default(),
        });
    }
    leftovers.runs.sort_by_key(|run| run.files);
    leftovers.unclaimed = shared_memory.into_values().flatten().collect();
    leftovers
}

/// How long since anything was added to or removed from the run's root directory or its
/// iceoryx2 directories of nodes and services; `None` if that cannot be told (a time in
/// the future, a file system without times).
fn quiet_for(root: &Path) -> Option<Duration> {
    [root.to_owned(), root.join("nodes"), root.join("services")]
        .iter()
        .filter_map(|dir| std::fs::metadata(dir).ok())
        .map(|m| m.modified().ok()?.elapsed().ok())
        .try_fold(Duration::MAX, |quiet, since| Some(quiet.min(since?)))
}

#[cfg(test)]
mod tests;
