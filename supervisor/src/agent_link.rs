//! How the agents reach the world: iceoryx2 shared memory on this machine (the default),
//! or Zenoh through a gateway in the world's process, so that agents can run on other
//! computers (crate `swarm-remote`, cargo feature `zenoh`).

use std::path::{Path, PathBuf};

use swarm_ipc::{RunId, WaitStrategy};
use swarm_schemas::Scenario;

/// The agents' transport of a run.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum AgentLink {
    #[default]
    Iceoryx2,
    /// Every agent connects to the world's gateway at `endpoint` (over TLS with `tls`;
    /// beyond the loopback without it only if `insecure`), each with its vehicle's key
    /// (`keys/` in the run's output directory, see [`swarm_remote::access`] with the
    /// `zenoh` feature).
    Zenoh {
        endpoint: String,
        tls: Option<TlsFiles>,
        insecure: bool,
    },
}

/// The files of a TLS link (PEM): the gateway's certificate and private key, and the
/// certificate of the CA that signed it, which the agents trust.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    pub certificate: PathBuf,
    pub private_key: PathBuf,
    pub root_ca: PathBuf,
}

/// The directory of a run's vehicle keys, in its output directory.
pub fn keys_dir(out: &Path) -> PathBuf {
    out.join("keys")
}

/// Vehicle `id`'s key file in the key directory `keys`.
pub fn key_file(keys: &Path, id: u32) -> PathBuf {
    keys.join(format!("vehicle-{id}.key"))
}

/// Whether a gateway may listen on `listen`: on the loopback always; elsewhere over TLS
/// (`tls/` with a certificate), or without it if `insecure` says so. The vehicles' keys
/// guard every run; without TLS anyone on the path reads them.
pub fn check_listen(listen: &str, tls: bool, insecure: bool) -> Result<(), String> {
    let is_tls = listen.starts_with("tls/");
    if is_tls != tls {
        return Err(if is_tls {
            format!("--listen {listen}: a TLS endpoint needs --tls-cert, --tls-key and --tls-ca")
        } else {
            format!(
                "--listen {listen}: --tls-cert and --tls-key are for a TLS endpoint (hint: \
                 --listen tls/HOST:PORT)"
            )
        });
    }
    if !tls && !insecure && !is_loopback(listen) {
        return Err(format!(
            "--listen {listen}: beyond the loopback the gateway listens over TLS, or anyone on \
             the path could read the vehicles' keys and command them (hint: --listen \
             tls/{} --tls-cert CERT --tls-key KEY --tls-ca CA; or add --insecure to listen \
             without TLS on a network you trust)",
            listen.split_once('/').map_or(listen, |(_, rest)| rest)
        ));
    }
    if listen.rsplit_once(':').map(|(_, port)| port) == Some("0") {
        return Err(format!(
            "--listen {listen}: port 0 would pick a port the agents cannot know (hint: name a \
             port, or leave --listen out for a free loopback port)"
        ));
    }
    Ok(())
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
/// then may the gateway listen without TLS or `--insecure`.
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
    /// A run's keys could not be written, or an agent's read.
    #[cfg(feature = "zenoh")]
    #[error(transparent)]
    Keys(#[from] swarm_remote::access::KeyError),
    /// The system's random source failed.
    #[error("cannot draw the vehicles' keys")]
    Random(#[source] std::io::Error),
    /// The gateway may not listen there.
    #[error("{0}")]
    Listen(String),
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

/// Writes new keys for the `vehicles` of a run into `dir` (see `swarm_remote::access`).
pub fn write_keys(dir: &Path, vehicles: usize) -> Result<(), AgentLinkError> {
    #[cfg(not(feature = "zenoh"))]
    {
        let _ = (dir, vehicles);
        Err(AgentLinkError::NotBuilt)
    }
    #[cfg(feature = "zenoh")]
    {
        let keys =
            swarm_remote::access::RunKeys::generate(vehicles).map_err(AgentLinkError::Random)?;
        Ok(keys.write(dir)?)
    }
}

/// The world's gateway, while its run lasts.
pub struct Gateway {
    #[cfg(feature = "zenoh")]
    inner: swarm_remote::Gateway,
}

/// Where a gateway listens, and whom it admits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GatewaySetup<'a> {
    pub listen: &'a str,
    /// The run's key directory.
    pub keys: &'a Path,
    /// Its certificate and private key, for a `tls/` endpoint.
    pub tls: Option<(&'a Path, &'a Path)>,
    pub insecure: bool,
}

impl Gateway {
    /// Listens as `setup` says for the agents of `scenario`'s vehicles.
    pub fn start(
        scenario: &Scenario,
        run: &RunId,
        setup: &GatewaySetup<'_>,
        wait: WaitStrategy,
    ) -> Result<Gateway, AgentLinkError> {
        check_listen(setup.listen, setup.tls.is_some(), setup.insecure)
            .map_err(AgentLinkError::Listen)?;
        #[cfg(not(feature = "zenoh"))]
        {
            let _ = (scenario, run, wait);
            Err(AgentLinkError::NotBuilt)
        }
        #[cfg(feature = "zenoh")]
        {
            let options = swarm_remote::GatewayOptions {
                listen: setup.listen.to_owned(),
                keys: setup.keys.to_owned(),
                tls: setup
                    .tls
                    .map(|(certificate, private_key)| swarm_remote::TlsIdentity {
                        certificate: certificate.to_owned(),
                        private_key: private_key.to_owned(),
                    }),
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

/// How a remote agent reaches its gateway and proves whose it is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemoteAgentSetup<'a> {
    pub connect: &'a str,
    /// The run to join; `None`: the one at `connect`.
    pub run: Option<&'a str>,
    /// The vehicle's key file.
    pub key: &'a Path,
    /// For a `tls/` gateway: the CA certificate that signed the gateway's.
    pub root_ca: Option<&'a Path>,
}

/// Runs vehicle `id`'s agent as `setup` says (`swarm agent --connect`).
pub fn run_remote_agent(id: u32, setup: &RemoteAgentSetup<'_>) -> Result<(), AgentLinkError> {
    #[cfg(not(feature = "zenoh"))]
    {
        let _ = (id, setup);
        Err(AgentLinkError::NotBuilt)
    }
    #[cfg(feature = "zenoh")]
    {
        let key = swarm_remote::access::VehicleKey::load(setup.key)?;
        let mut options = swarm_remote::RemoteAgentOptions::new(setup.connect, setup.run, key);
        options.root_ca = setup.root_ca.map(Path::to_owned);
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
    use super::{check_listen, is_loopback};

    #[test]
    fn beyond_the_loopback_a_gateway_listens_over_tls_or_if_insecure() {
        assert!(check_listen("tcp/127.0.0.1:7447", false, false).is_ok());
        assert!(check_listen("tls/0.0.0.0:7447", true, false).is_ok());
        assert!(check_listen("tcp/0.0.0.0:7447", false, true).is_ok());
        let refused = check_listen("tcp/0.0.0.0:7447", false, false).unwrap_err();
        assert!(refused.contains("tls/0.0.0.0:7447"), "{refused}");
        assert!(
            check_listen("tls/0.0.0.0:7447", false, false).is_err(),
            "TLS without files"
        );
        assert!(
            check_listen("tcp/127.0.0.1:7447", true, false).is_err(),
            "files without TLS"
        );
        assert!(
            check_listen("tcp/127.0.0.1:0", false, false).is_err(),
            "port 0"
        );
    }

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
