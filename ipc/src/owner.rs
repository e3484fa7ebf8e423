//! The owner of a run, [`RunOwner`]: the supervisor process that claimed the run's root
//! directory ([`claim_run`]) before any iceoryx2 file of the run existed. What tells a dead
//! run's leftovers from a live run's files.

use std::io::ErrorKind;
use std::os::unix::fs::DirBuilderExt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{RunFiles, RunId, ServiceError};

/// The file in a run's root directory that names its owner.
const OWNER_FILE: &str = "owner.toml";

/// The supervisor of a run, as [`claim_run`] wrote it into the run's root directory.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunOwner {
    /// The run id.
    pub run: String,
    /// The supervisor's process id.
    pub pid: u32,
    /// When that process started, in clock ticks after boot (`/proc/<pid>/stat`): a process
    /// that was later given the same pid does not pass for the owner.
    pub started: Option<u64>,
    /// The recording the run writes, as an absolute path.
    pub recording: Option<PathBuf>,
}

impl RunOwner {
    /// The owner recorded in the root directory of `files`, if there is a readable one.
    pub fn read(files: &RunFiles) -> Option<RunOwner> {
        let text = std::fs::read_to_string(files.root_dir().join(OWNER_FILE)).ok()?;
        toml::from_str(&text).ok()
    }

    /// Whether the owner still runs. A process that cannot be looked at counts as alive:
    /// a run's files are only ever removed when its owner is known to be gone.
    pub fn is_alive(&self) -> bool {
        match process(self.pid) {
            Ok(Process::Gone) => false,
            Ok(Process::Running { started }) => self.started.is_none_or(|s| s == started),
            Err(_) => true,
        }
    }
}

/// Creates the root directory of `run`, owner-only, and writes this process into it as the
/// run's owner, before iceoryx2 creates any file of the run. `recording` is the run's
/// recording, for a cleaner to name should the run die. Fails if the directory exists.
pub fn claim_run(run: &RunId, recording: &Path) -> Result<(), ServiceError> {
    let root = run.root_dir();
    let error = |source| ServiceError::Claim {
        run: run.clone(),
        root: root.clone(),
        source,
    };
    std::fs::DirBuilder::new()
        .mode(0o700)
        .create(&root)
        .map_err(error)?;
    let pid = std::process::id();
    let owner = RunOwner {
        run: run.as_str().to_owned(),
        pid,
        started: match process(pid) {
            Ok(Process::Running { started }) => Some(started),
            _ => None,
        },
        recording: std::path::absolute(recording).ok(),
    };
    let text = toml::to_string(&owner).expect("an owner is plain TOML");
    // Written aside and renamed, so a reader never sees half an owner.
    let partial = root.join(format!("{OWNER_FILE}.partial"));
    std::fs::write(&partial, text).map_err(error)?;
    std::fs::rename(&partial, root.join(OWNER_FILE)).map_err(error)
}

/// What `/proc` says of a process.
enum Process {
    /// No such process, or only its zombie.
    Gone,
    Running {
        /// Clock ticks after boot.
        started: u64,
    },
}

fn process(pid: u32) -> std::io::Result<Process> {
    let stat = match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => stat,
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(Process::Gone),
        Err(e) => return Err(e),
    };
    // `pid (comm) state ppid ...`: comm may hold spaces and parentheses, so the fields are
    // counted from the last `)`; the state is field 3, the start time field 22.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest.split_whitespace().collect())
        .unwrap_or_default();
    match (fields.first(), fields.get(19).and_then(|f| f.parse().ok())) {
        (Some(&("Z" | "X")), _) => Ok(Process::Gone),
        (Some(_), Some(started)) => Ok(Process::Running { started }),
        _ => Err(std::io::Error::new(
            ErrorKind::InvalidData,
            format!("/proc/{pid}/stat is not as expected"),
        )),
    }
}

#[cfg(test)]
mod tests;
