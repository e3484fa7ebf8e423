//! One run at a time per output directory: `swarm run` holds an exclusive lock on
//! `<out>/.swarm-run.lock` (an advisory `flock`, with its pid written in it) for as long
//! as it runs, so a second run into the same `--out` refuses at once instead of writing
//! over the first one's `run.mcap` and logs. The kernel drops the lock when the process
//! ends, however it ends, so a killed run leaves no stale lock behind.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The lock file's name in an output directory.
pub const LOCK_FILE: &str = ".swarm-run.lock";

/// An output directory held by this process until the value is dropped.
#[derive(Debug)]
pub struct OutputLock {
    _file: File,
}

/// Why the directory could not be held.
#[derive(Debug, thiserror::Error)]
pub enum OutputLockError {
    /// Another run holds it.
    #[error(
        "{} is the output directory of another run{} that is still going (hint: wait for \
         it, or give this one another --out)",
        out.display(),
        holder.map(|pid| format!(" (pid {pid})")).unwrap_or_default()
    )]
    Busy { out: PathBuf, holder: Option<u32> },
    #[error("cannot lock the output directory {}", out.display())]
    Io {
        out: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl OutputLock {
    /// Holds `out` (which exists) for this process, or says who holds it.
    pub fn take(out: &Path) -> Result<OutputLock, OutputLockError> {
        let io = |source| OutputLockError::Io {
            out: out.to_owned(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(out.join(LOCK_FILE))
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(OutputLockError::Busy {
                    out: out.to_owned(),
                    holder: text.trim().parse().ok(),
                });
            }
            Err(TryLockError::Error(source)) => return Err(io(source)),
        }
        file.set_len(0).map_err(io)?;
        file.rewind().map_err(io)?;
        write!(file, "{}", std::process::id()).map_err(io)?;
        Ok(OutputLock { _file: file })
    }
}

#[cfg(test)]
mod tests;
