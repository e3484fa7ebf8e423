//! Why a bench failed, naming the fleet size, the run or the file.

use std::path::PathBuf;

use swarm_figures::plotting::PlotError;
use swarm_schemas::ScenarioError;
use swarm_supervisor::agent_link::AgentLinkError;
use swarm_supervisor::launch::SpawnError;
use swarm_supervisor::supervise::RunError;
use swarm_world::udp::UdpError;

/// Why `swarm bench` failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The floor's processes or shared memory could not be made.
    #[error("cannot measure the machine's floor (forked agents over a futex)")]
    Floor(#[source] std::io::Error),
    /// An output directory or file could not be made.
    #[error("cannot write {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The table could not be printed (stdout closed).
    #[error("cannot print the bench's table")]
    Print(#[source] std::io::Error),
    /// The scenario resized to a fleet size is not a valid scenario.
    #[error("the scenario resized to {vehicles} vehicles is refused")]
    Resized {
        vehicles: usize,
        #[source]
        source: ScenarioError,
    },
    /// A scenario or report could not be encoded.
    #[error("cannot encode {what}: {why}")]
    Encode { what: &'static str, why: String },
    /// A multi-process run failed.
    #[error("the multi-process run of {vehicles} vehicles failed")]
    Run {
        vehicles: usize,
        #[source]
        source: RunError,
    },
    /// A run's summary lacks what the bench reads from it.
    #[error("the {what} run of {vehicles} vehicles reported no {missing}")]
    Unreported {
        what: &'static str,
        vehicles: usize,
        missing: &'static str,
    },
    /// The Zenoh rows could not be set up.
    #[error(transparent)]
    AgentLink(#[from] AgentLinkError),
    /// A fleet too large for one datagram.
    #[error(
        "{count} vehicles over UDP: a frame of every state must fit one datagram, which \
         holds at most {max} vehicles' (hint: use --transport iceoryx2 for more)"
    )]
    TooManyForUdp { count: usize, max: usize },
    /// The UDP world failed.
    #[error("the UDP world of {vehicles} vehicles failed")]
    UdpWorld {
        vehicles: usize,
        #[source]
        source: UdpError,
    },
    /// This program's own path, which the UDP agents are started from.
    #[error("cannot find the swarm executable")]
    Executable(#[source] std::io::Error),
    /// A UDP agent could not be started.
    #[error("cannot start UDP agent {id}")]
    Spawn {
        id: u32,
        #[source]
        source: SpawnError,
    },
    /// A UDP agent ended badly.
    #[error("UDP agent {id} {how} (see {})", log.display())]
    UdpAgent { id: u32, how: String, log: PathBuf },
    /// The figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A UDP run whose final states differ from the in-process run's.
    #[error("the UDP loop is not the in-process loop:\n  {}", .0.join("\n  "))]
    Mismatch(Vec<String>),
    /// The realtime bench's timer probe could not take the real-time policy.
    #[error("the timer probe cannot take the real-time policy")]
    Priority(#[source] std::io::Error),
}

/// `result` of writing `path`, as a [`BenchError::Write`].
pub(crate) fn written<T>(
    result: std::io::Result<T>,
    path: &std::path::Path,
) -> Result<T, BenchError> {
    result.map_err(|source| BenchError::Write {
        path: path.to_owned(),
        source,
    })
}

/// `value` as pretty JSON, with a newline.
pub(crate) fn json(
    what: &'static str,
    value: &impl serde::Serialize,
) -> Result<String, BenchError> {
    serde_json::to_string_pretty(value)
        .map(|text| text + "\n")
        .map_err(|e| BenchError::Encode {
            what,
            why: e.to_string(),
        })
}
