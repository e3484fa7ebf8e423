//! The id of a run, [`RunId`], and what is derived from it: service names and the
//! [`RunFiles`] (file prefix and root directory) that keep one run's iceoryx2 files apart
//! from another's.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// The id of one run: 1 to 40 characters of `a-z`, `0-9` and `-`. Every service and file
/// of the run carries it.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunId(String);

/// Why a string is not a run id.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunIdError {
    /// The id is empty.
    #[error("run id is empty (it takes 1 to {max} characters of a-z, 0-9 and -)", max = RunId::MAX_LEN)]
    Empty,
    /// The id is longer than [`RunId::MAX_LEN`].
    #[error("run id `{id}` has {len} characters, at most {max} are allowed", max = RunId::MAX_LEN)]
    TooLong { id: String, len: usize },
    /// The id has a character other than `a-z`, `0-9` and `-`.
    #[error("run id `{id}` has {found:?} at position {index}; only a-z, 0-9 and - are allowed")]
    BadCharacter {
        id: String,
        found: char,
        index: usize,
    },
}

impl RunId {
    /// The longest run id.
    pub const MAX_LEN: usize = 40;

    /// Checks `id` and makes it a run id.
    pub fn new(id: &str) -> Result<RunId, RunIdError> {
        if id.is_empty() {
            return Err(RunIdError::Empty);
        }
        let len = id.chars().count();
        if len > Self::MAX_LEN {
            return Err(RunIdError::TooLong {
                id: id.to_owned(),
                len,
            });
        }
        if let Some((index, found)) = id
            .chars()
            .enumerate()
            .find(|(_, c)| !matches!(c, 'a'..='z' | '0'..='9' | '-'))
        {
            return Err(RunIdError::BadCharacter {
                id: id.to_owned(),
                found,
                index,
            });
        }
        Ok(RunId(id.to_owned()))
    }

    /// A run id no other run on this machine has: process id, wall time in nanoseconds and
    /// a per-process counter, in hex.
    pub fn generate() -> RunId {
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let count = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        RunId(format!("{:x}-{nanos:x}-{count:x}", std::process::id()))
    }

    /// The id as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The full name of one of the run's services, `swarm/<run>/<what>`.
    pub fn service_name(&self, what: &str) -> String {
        format!("swarm/{}/{what}", self.0)
    }

    /// Where the run's files are: [`RunFiles::file_prefix`] and [`RunFiles::root_dir`].
    pub fn files(&self) -> RunFiles {
        // FNV-1a, 64 bits: the same in every process and build.
        let hash = self.0.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        RunFiles { hash }
    }

    /// The prefix of every file of the run (see [`RunFiles::file_prefix`]).
    pub fn file_prefix(&self) -> String {
        self.files().file_prefix()
    }

    /// The run's iceoryx2 root directory (see [`RunFiles::root_dir`]).
    pub fn root_dir(&self) -> PathBuf {
        self.files().root_dir()
    }
}

/// Where one run's files are, named by a 64-bit hash of its id: all that a file name tells
/// of its run, and all that removing a dead run's files takes. A hash rather than the id
/// itself, because iceoryx2 puts event sockets at `<root>/<prefix><39-digit port id>.event`
/// and a Unix socket path has at most 107 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunFiles {
    hash: u64,
}

impl RunFiles {
    /// The prefix of every file of the run, in its root directory and in the shared-memory
    /// file system: `sw<hash>_`, the hash in 16 hex digits.
    pub fn file_prefix(&self) -> String {
        format!("sw{:016x}_", self.hash)
    }

    /// The run's iceoryx2 root directory: `swarm-<hash>` in the system temp dir.
    pub fn root_dir(&self) -> PathBuf {
        std::env::temp_dir().join(self.root_dir_name())
    }

    /// The name of [`RunFiles::root_dir`], which also names the run where its id is unknown.
    pub fn root_dir_name(&self) -> String {
        format!("swarm-{:016x}", self.hash)
    }

    /// The run whose root directory is called `name`, if it is one.
    pub fn from_root_dir_name(name: &str) -> Option<RunFiles> {
        name.strip_prefix("swarm-").and_then(Self::from_hex)
    }

    /// The run whose file in the shared-memory file system is called `name`, if it is one.
    pub fn from_file_name(name: &str) -> Option<RunFiles> {
        let (hex, _) = name.strip_prefix("sw")?.split_once('_')?;
        Self::from_hex(hex)
    }

    /// Exactly 16 lowercase hex digits, as written: nothing else of the temp dir matches.
    fn from_hex(hex: &str) -> Option<RunFiles> {
        let lower_hex = |c: char| c.is_ascii_digit() || ('a'..='f').contains(&c);
        (hex.len() == 16 && hex.chars().all(lower_hex))
            .then(|| u64::from_str_radix(hex, 16).ok())
            .flatten()
            .map(|hash| RunFiles { hash })
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl FromStr for RunId {
    type Err = RunIdError;

    fn from_str(s: &str) -> Result<RunId, RunIdError> {
        RunId::new(s)
    }
}

#[cfg(test)]
mod tests;
