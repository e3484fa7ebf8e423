//! How the agents reach the world: iceoryx2 shared memory on this machine (the default),
//! or Zenoh through a gateway in the world's process, so that agents can run on other
//! computers (crate `swarm-remote`, cargo feature `zenoh`).

use swarm_schemas::Scenario;
use swarm_schemas::services::{RunId, WaitStrategy};

/// The agents' transport of a run.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum AgentLink {
    #[default]
    Iceoryx2,
    /// Every agent connects to the world's gateway at `endpoint`.
    Zenoh { endpoint: String },
}

impl AgentLink {
    /// The endpoint agents started on this machine connect to: the loopback for a
    /// gateway listening on every interface.
    pub fn local_endpoint(listen: &str) -> String {
        listen.replace("0.0.0.0", "127.0.0.1")
    }
}

/// What `--transport zenoh` says in a `swarm` built without the feature.
#[cfg(not(feature = "zenoh"))]
fn absent() -> anyhow::Error {
    anyhow::anyhow!(
        "this swarm was built without Zenoh (hint: cargo build --release -p swarm-supervisor \
         --features zenoh, or cargo install --path supervisor --features zenoh)"
    )
}

/// Zenoh's own runtimes (receive, send, accept, network), each a thread pool of its own by
/// default, handed over to its one application thread, unless `ZENOH_RUNTIME` says
/// otherwise: a lockstep tick then wakes fewer threads per process. c1-goal, 12 agents
/// over the loopback on 2 cores, 2000 ticks, alternated: 739 and 682 ticks/s with the
/// default pools, 1 112 and 988 with this.
///
/// Call it first in `main`, before any thread exists: the environment may only change
/// then.
pub fn configure_zenoh_runtime() {
    const ENV: &str = "ZENOH_RUNTIME";
    if WITH_ZENOH && std::env::var_os(ENV).is_none() {
        // SAFETY: called at the start of `main`, while no other thread runs that could
        // read the environment.
        unsafe {
            std::env::set_var(
                ENV,
                "(rx: (handover: app), acc: (handover: app), tx: (handover: app), net: (handover: app))",
            )
        };
    }
}

/// Whether this build has the Zenoh transport.
pub const WITH_ZENOH: bool = cfg!(feature = "zenoh");

/// Fails with a hint when this build has no Zenoh.
pub fn require_zenoh() -> anyhow::Result<()> {
    #[cfg(not(feature = "zenoh"))]
    return Err(absent());
    #[cfg(feature = "zenoh")]
    Ok(())
}

/// A free `tcp/127.0.0.1:PORT` for a run whose agents all share this machine.
pub fn free_endpoint() -> anyhow::Result<String> {
    #[cfg(not(feature = "zenoh"))]
    return Err(absent());
    #[cfg(feature = "zenoh")]
    Ok(swarm_remote::free_loopback_endpoint()?)
}

/// The world's gateway, while its run lasts.
pub struct Gateway {
    #[cfg(feature = "zenoh")]
    inner: swarm_remote::Gateway,
}

impl Gateway {
    /// Listens on `listen` for the agents of `scenario`'s vehicles.
    pub fn start(
        scenario: &Scenario,
        run: &RunId,
        listen: &str,
        wait: WaitStrategy,
    ) -> anyhow::Result<Gateway> {
        #[cfg(not(feature = "zenoh"))]
        {
            let _ = (scenario, run, listen, wait);
            Err(absent())
        }
        #[cfg(feature = "zenoh")]
        {
            let options = swarm_remote::GatewayOptions {
                listen: listen.to_owned(),
                stall_timeout: swarm_schemas::services::qos::STALL_TIMEOUT,
                wait,
            };
            Ok(Gateway {
                inner: swarm_remote::Gateway::start(scenario, run, &options)?,
            })
        }
    }

    /// Ends it, once the world's run is over.
    pub fn finish(self) -> anyhow::Result<()> {
        #[cfg(feature = "zenoh")]
        self.inner.finish()?;
        Ok(())
    }
}

/// Runs vehicle `id`'s agent of run `run` (or of the one run there) against the gateway at
/// `connect` (`swarm agent --connect`).
pub fn run_remote_agent(id: u32, connect: &str, run: Option<&str>) -> anyhow::Result<()> {
    #[cfg(not(feature = "zenoh"))]
    {
        let _ = (id, connect, run);
        Err(absent())
    }
    #[cfg(feature = "zenoh")]
    {
        let options = swarm_remote::RemoteAgentOptions::new(connect, run);
        match swarm_remote::run_remote_agent(id, &options)? {
            swarm_remote::RemoteExit::Completed { commands } => {
                tracing::info!("agent {id}: final frame after {commands} commands");
            }
            swarm_remote::RemoteExit::Stopped { commands } => {
                tracing::info!("agent {id}: the run stopped after {commands} commands");
            }
        }
        Ok(())
    }
}
