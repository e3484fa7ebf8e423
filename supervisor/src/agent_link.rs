//! How the agents reach the world: iceoryx2 shared memory on this machine (the default),
//! or Zenoh through a gateway in the world's process, so that agents can run on other
//! computers (crate `swarm-remote`, cargo feature `zenoh`).

use swarm_ipc::{RunId, WaitStrategy};
use swarm_schemas::Scenario;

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

/// Whether `listen` (`tcp/HOST:PORT`, `HOST:PORT` or `HOST`, as `--listen` takes it) is
/// an address of the loopback interface only: 127.0.0.0/8, `::1` or `localhost`. Only
/// then may the gateway, which has no TLS or authentication yet, listen without
/// `--insecure`.
pub fn is_loopback(listen: &str) -> bool {
    let address = listen.split_once('/').map_or(listen, |(_, rest)| rest);
    if let Ok(ip) = address.parse::<std::net::IpAddr>() {
        // A bare address, IPv6 ones included (`::1` has colons of its own).
        return ip.is_loopback();
    }
    let host = match address.rsplit_once(':') {
        Some((host, port)) if port.parse::<u16>().is_ok() && !host.is_empty() => host,
        _ => address,
    };
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host.eq_ignore_ascii_case("localhost")
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// Why the agents' Zenoh link could not be had.
#[derive(Debug, thiserror::Error)]
pub enum AgentLinkError {
    /// `--transport zenoh`, `--connect` in a `swarm` built without the feature.
    #[error(
        "this swarm was built without Zenoh (hint: cargo build --release -p swarm \
         --features zenoh, or cargo install --path cli --features zenoh)"
    )]
    NotBuilt,
    /// No free loopback port for a gateway.
    #[error("cannot find a free loopback port for the Zenoh gateway")]
    NoFreePort(#[source] std::io::Error),
    /// The world's gateway failed to start or to end.
    #[cfg(feature = "zenoh")]
    #[error(transparent)]
    Gateway(#[from] swarm_remote::GatewayError),
    /// A remote agent failed.
    #[cfg(feature = "zenoh")]
    #[error(transparent)]
    RemoteAgent(#[from] swarm_remote::RemoteAgentError),
}

/// Zenoh's own runtimes (receive, send, accept, network), each a thread pool of its own by
/// default, handed over to its one application thread, unless `ZENOH_RUNTIME` says
/// otherwise: a lockstep tick then wakes fewer threads per process (measured in
/// docs/multi-host.md).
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
pub fn require_zenoh() -> Result<(), AgentLinkError> {
    #[cfg(not(feature = "zenoh"))]
    return Err(AgentLinkError::NotBuilt);
    #[cfg(feature = "zenoh")]
    Ok(())
}

/// A free `tcp/127.0.0.1:PORT` for a run whose agents all share this machine.
pub fn free_endpoint() -> Result<String, AgentLinkError> {
    #[cfg(not(feature = "zenoh"))]
    return Err(AgentLinkError::NotBuilt);
    #[cfg(feature = "zenoh")]
    swarm_remote::free_loopback_endpoint().map_err(AgentLinkError::NoFreePort)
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
    ) -> Result<Gateway, AgentLinkError> {
        #[cfg(not(feature = "zenoh"))]
        {
            let _ = (scenario, run, listen, wait);
            Err(AgentLinkError::NotBuilt)
        }
        #[cfg(feature = "zenoh")]
        {
            let options = swarm_remote::GatewayOptions {
                listen: listen.to_owned(),
                stall_timeout: swarm_ipc::qos::STALL_TIMEOUT,
                wait,
            };
            Ok(Gateway {
                inner: swarm_remote::Gateway::start(scenario, run, &options)?,
            })
        }
    }

    /// Ends it, once the world's run is over.
    pub fn finish(self) -> Result<(), AgentLinkError> {
        #[cfg(feature = "zenoh")]
        self.inner.finish()?;
        Ok(())
    }
}

/// Runs vehicle `id`'s agent of run `run` (or of the one run there) against the gateway at
/// `connect` (`swarm agent --connect`).
pub fn run_remote_agent(id: u32, connect: &str, run: Option<&str>) -> Result<(), AgentLinkError> {
    #[cfg(not(feature = "zenoh"))]
    {
        let _ = (id, connect, run);
        Err(AgentLinkError::NotBuilt)
    }
    #[cfg(feature = "zenoh")]
    {
        let options = swarm_remote::RemoteAgentOptions::new(connect, run);
        match swarm_remote::run_remote_agent(id, &options)? {
            swarm_agent::AgentExit::Completed { commands, .. } => {
                tracing::info!("agent {id}: final frame after {commands} commands");
            }
            swarm_agent::AgentExit::Stopped { commands, .. } => {
                tracing::info!("agent {id}: the run stopped after {commands} commands");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::is_loopback;

    #[test]
    fn only_loopback_addresses_are_loopback() {
        for listen in [
            "tcp/127.0.0.1:7447",
            "127.0.0.1",
            "127.1.2.3:9000",
            "localhost:7447",
            "tcp/[::1]:7447",
            "::1",
        ] {
            assert!(is_loopback(listen), "{listen}");
        }
        for listen in [
            "tcp/0.0.0.0:7447",
            "0.0.0.0",
            "tcp/192.168.1.5:7447",
            "10.0.0.1",
            "tcp/[::]:7447",
            "example.org:7447",
        ] {
            assert!(!is_loopback(listen), "{listen}");
        }
    }
}
