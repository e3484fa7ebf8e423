//! `swarm services [RUN]`: what a live run has on iceoryx2, and how to point the iceoryx2
//! tools at it.
//!
//! Every run has an iceoryx2 configuration of its own (a root directory and a file prefix,
//! so runs never meet), which the iceoryx2 tools do not know: `iox2 service list` run
//! anywhere shows nothing of a run. This lists a run's services
//! ([`swarm_ipc::list_services`]: it creates and sends nothing, so it looks at a run without
//! disturbing it) and writes the run's configuration where `iox2` finds it
//! ([`swarm_ipc::write_iox2_config`]).

use std::io::Write;

use swarm_ipc::{self, Leftovers, RunId, RunState};

/// Why a run's services could not be shown.
#[derive(Debug, thiserror::Error)]
pub enum ServicesError {
    #[error("no live run {run} on this machine{}", live_runs(.live))]
    NoSuchRun { run: String, live: Vec<String> },
    #[error("run id {run}")]
    BadRunId {
        run: String,
        #[source]
        source: swarm_ipc::RunIdError,
    },
    #[error("cannot list the services of run {run}")]
    Listing {
        run: String,
        #[source]
        source: swarm_ipc::ListingError,
    },
    #[error("cannot print the listing")]
    Print(#[from] std::io::Error),
}

fn live_runs(live: &[String]) -> String {
    if live.is_empty() {
        " (none is running)".to_owned()
    } else {
        format!(" (live runs: {})", live.join(", "))
    }
}

/// The runs of this user whose supervisor is alive, by run id.
pub fn live() -> Vec<String> {
    let Leftovers { runs, .. } = swarm_ipc::find_leftovers();
    runs.iter()
        .filter(|r| r.state == RunState::Live)
        .map(|r| r.name())
        .collect()
}

/// `swarm services RUN --config-path`: writes the live run's iceoryx2 configuration and
/// prints the file's path alone.
pub fn config_path(run: &str, out: &mut dyn Write) -> Result<(), ServicesError> {
    let id = live_run(run)?;
    let root = write_config(run, &id)?;
    writeln!(out, "{}", root.join("config/iceoryx2.toml").display())?;
    Ok(())
}

/// The id of `run`, which must be live.
fn live_run(run: &str) -> Result<RunId, ServicesError> {
    let live = live();
    if !live.iter().any(|r| r == run) {
        return Err(ServicesError::NoSuchRun {
            run: run.to_owned(),
            live,
        });
    }
    RunId::new(run).map_err(|source| ServicesError::BadRunId {
        run: run.to_owned(),
        source,
    })
}

/// Writes `id`'s iceoryx2 configuration where `iox2` finds it; the directory.
fn write_config(run: &str, id: &RunId) -> Result<std::path::PathBuf, ServicesError> {
    swarm_ipc::write_iox2_config(id).map_err(|source| ServicesError::Listing {
        run: run.to_owned(),
        source,
    })
}

/// `swarm services [RUN]`: without a run, the live runs; with one, its services and the
/// way to point `iox2` at it.
pub fn show(run: Option<&str>, out: &mut dyn Write) -> Result<(), ServicesError> {
    let live = live();
    let Some(run) = run else {
        if live.is_empty() {
            writeln!(out, "no run is live on this machine")?;
        }
        for run in &live {
            writeln!(out, "{run}")?;
        }
        return Ok(());
    };
    let id = live_run(run)?;
    let listed = swarm_ipc::list_services(&id).map_err(|source| ServicesError::Listing {
        run: run.to_owned(),
        source,
    })?;
    writeln!(out, "run {run}: {} services", listed.len())?;
    for s in &listed {
        writeln!(out, "  {} [{}] {}", s.name, s.pattern, s.qos)?;
    }
    let mut nodes: Vec<&str> = listed
        .iter()
        .flat_map(|s| s.nodes.iter().map(String::as_str))
        .collect();
    // agent-2 before agent-10.
    nodes.sort_by_key(|n| {
        let prefix = n.trim_end_matches(|c: char| c.is_ascii_digit());
        (prefix, n[prefix.len()..].parse::<u64>().ok())
    });
    nodes.dedup();
    writeln!(out, "  nodes ({}): {}", nodes.len(), nodes.join(", "))?;
    let root = write_config(run, &id)?;
    writeln!(
        out,
        "\nThe run's iceoryx2 configuration is in {}/config/iceoryx2.toml; the iceoryx2 \
         tools read it from the directory they start in, e.g.\n  cd {} && iox2 service list",
        root.display(),
        root.display()
    )?;
    Ok(())
}
