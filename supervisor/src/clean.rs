//! Removing what runs that died left on this machine — their iceoryx2 files in `/dev/shm`
//! and their directories in the temp dir — with `swarm clean`, and at the start of every
//! multi-process run. Which runs are dead, and why only this tool's files of dead runs are
//! touched, is [`swarm_ipc::find_leftovers`]'s to say.

use std::io::Write;
use std::path::Path;

use swarm_ipc::{LeftoverRun, OWNERLESS_GRACE, RunState, find_leftovers};

use crate::error_chain::chain;
use swarm_recorder::is_finished;

/// What a clean did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cleaned {
    /// Dead runs whose files were removed (or, in a dry run, would be).
    pub removed: usize,
    /// Dead runs whose files could not be removed.
    pub failed: usize,
}

/// Which lines a clean writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verbosity {
    /// Every run found, kept ones with the reason.
    Everything,
    /// Only what was removed or failed.
    Removals,
}

/// Removes the files of every dead run (with `dry_run`, removes nothing and says what it
/// would remove), writing a line per run to `out` and, for a dead run whose recording was
/// never finished, how to recover it.
pub fn clean(dry_run: bool, report: Verbosity, out: &mut dyn Write) -> std::io::Result<Cleaned> {
    let leftovers = find_leftovers();
    let mut cleaned = Cleaned::default();
    for run in &leftovers.runs {
        let name = run.name();
        match run.state {
            RunState::Dead => {}
            RunState::Live if report == Verbosity::Everything => {
                let pid = run.owner.as_ref().map_or(0, |o| o.pid);
                writeln!(
                    out,
                    "kept run {name}: its supervisor (pid {pid}) is running"
                )?;
                continue;
            }
            RunState::Starting if report == Verbosity::Everything => {
                writeln!(
                    out,
                    "kept run {name}: no owner recorded and changed within the last {} s, so \
                     it may be starting",
                    OWNERLESS_GRACE.as_secs()
                )?;
                continue;
            }
            RunState::Live | RunState::Starting => continue,
        }
        let why = dead_because(run);
        let outcome = if dry_run {
            run.check_removable().map(|()| "would remove")
        } else {
            run.remove().map(|_| "removed")
        };
        match outcome {
            Ok(done) => writeln!(
                out,
                "{done} run {name} ({why}): {} and {} file(s) in /dev/shm",
                run.files.root_dir().display(),
                run.shared_memory.len()
            )?,
            Err(e) => {
                cleaned.failed += 1;
                writeln!(out, "kept run {name} ({why}): {}", chain(&e))?;
                continue;
            }
        }
        cleaned.removed += 1;
        if let Some(recording) = run.owner.as_ref().and_then(|o| o.recording.as_deref()) {
            recovery_hint(recording, out)?;
        }
    }
    if report == Verbosity::Everything {
        if !leftovers.unclaimed.is_empty() {
            writeln!(
                out,
                "left {} file(s) in /dev/shm of runs with no directory in {} (runs under \
                 another TMPDIR?)",
                leftovers.unclaimed.len(),
                std::env::temp_dir().display()
            )?;
        }
        if leftovers.runs.is_empty() && leftovers.unclaimed.is_empty() {
            writeln!(out, "nothing to clean")?;
        }
    }
    Ok(cleaned)
}

/// At the start of a run: removes the files of dead runs, saying so on stderr only when
/// there was something to remove.
pub fn before_run() {
    let _ = clean(false, Verbosity::Removals, &mut std::io::stderr().lock());
}

fn dead_because(run: &LeftoverRun) -> String {
    match &run.owner {
        Some(owner) => format!("its supervisor, pid {}, has exited", owner.pid),
        None => format!(
            "no owner recorded, unchanged for {} s or more",
            OWNERLESS_GRACE.as_secs()
        ),
    }
}

/// Says how to recover `recording`, the file of a dead run, if it is there and unfinished.
fn recovery_hint(recording: &Path, out: &mut dyn Write) -> std::io::Result<()> {
    if is_finished(recording).is_ok_and(|finished| !finished) {
        writeln!(
            out,
            "  its recording {0} was never finished: `swarm recover {0}` makes it readable",
            recording.display()
        )?;
    }
    Ok(())
}
