//! `journal.csv`: every finished run's row with its grid index, appended the moment the
//! run finishes, so a sweep that is killed (Ctrl-C, SIGKILL, a cluster's time limit) keeps
//! each run it finished and `swarm sweep --resume` runs only the others. `results.csv`,
//! `sweep.json` and the heat maps are written once every point has run, from these rows.
//!
//! The file is `index,` and the columns of `results.csv`, one line per run in the order
//! the runs finished. A line is written with one `write` of the whole line, so a kill
//! leaves at most the last line cut short; reading drops a last line without its newline
//! (that run is run again) and refuses any other damage, naming the line.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use swarm_figures::plotting::OutputError;

use super::results::{self, Row};

/// The journal's name in a sweep's directory.
pub const JOURNAL_CSV: &str = "journal.csv";

/// The rows of the finished runs by grid index.
pub type Finished = BTreeMap<usize, Row>;

/// The journal of a sweep in progress, open for appending.
#[derive(Debug)]
pub struct Journal {
    file: File,
    path: PathBuf,
}

impl Journal {
    /// A journal in `dir` that holds `finished` (written afresh, so a line a kill cut
    /// short is gone) and takes the rows of the runs still to come.
    pub fn start(dir: &Path, finished: &Finished) -> Result<Journal, OutputError> {
        let path = dir.join(JOURNAL_CSV);
        let fail = |source| OutputError::Write {
            path: path.clone(),
            source,
        };
        let mut text = format!("index,{}\n", results::HEADER);
        for (index, row) in finished {
            text.push_str(&line(*index, row));
        }
        let partial = dir.join(format!("{JOURNAL_CSV}.partial"));
        std::fs::write(&partial, text).map_err(fail)?;
        std::fs::rename(&partial, &path).map_err(fail)?;
        let file = OpenOptions::new().append(true).open(&path).map_err(fail)?;
        Ok(Journal { file, path })
    }

    /// Adds the row of the run of grid point `index`.
    pub fn append(&mut self, index: usize, row: &Row) -> Result<(), OutputError> {
        self.file
            .write_all(line(index, row).as_bytes())
            .map_err(|source| OutputError::Write {
                path: self.path.clone(),
                source,
            })
    }
}

fn line(index: usize, row: &Row) -> String {
    format!("{index},{}\n", row.to_line())
}

/// The finished runs in `dir`'s journal; an empty map when there is none. The error
/// names the line.
pub fn read(dir: &Path) -> Result<Finished, String> {
    let path = dir.join(JOURNAL_CSV);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Finished::new()),
        Err(e) => return Err(e.to_string()),
    };
    // Everything after the last newline is a line a kill cut short.
    let complete = &text[..text.rfind('\n').map_or(0, |end| end + 1)];
    let mut lines = complete.lines();
    let header = format!("index,{}", results::HEADER);
    match lines.next() {
        Some(first) if first == header => {}
        // A kill before the header was complete: nothing finished.
        None => return Ok(Finished::new()),
        Some(_) => return Err(format!("line 1 is not the header `{header}`")),
    }
    let mut finished = Finished::new();
    for (n, text) in lines.enumerate() {
        let at = |e: String| format!("line {}: {e}", n + 2);
        let (index, row) = text
            .split_once(',')
            .ok_or_else(|| at("no index".to_owned()))?;
        let index: usize = index
            .parse()
            .map_err(|_| at(format!("index `{index}` is not a count")))?;
        let row = Row::from_line(row).map_err(at)?;
        if finished.insert(index, row).is_some() {
            return Err(at(format!("grid point {index} is in the journal twice")));
        }
    }
    Ok(finished)
}

#[cfg(test)]
mod tests;
