//! Agents on other computers, over Zenoh (`swarm run --transport zenoh`, `swarm agent
//! --connect`).
//!
//! The world, the supervisor and the recording stay on one machine and on iceoryx2. A
//! [`Gateway`], in the world's process, stands in for the agents there: it holds the
//! ports an agent process would hold (named for each vehicle, so the world and the
//! supervisor see the same run as with local agents) and moves what crosses them over
//! Zenoh. On the other side each vehicle's software runs [`run_remote_agent`]: the same
//! [`swarm_agent::Agent`] and the same calls per frame as the iceoryx2 agent process.
//! The world's scheduler is untouched, so a lockstep run over Zenoh has the in-process
//! trajectories bit for bit: every `f64` crosses as its bits ([`swarm_schemas::datagram`]).
//!
//! The iceoryx2 project's own tunnel over Zenoh would do the gateway's job for any
//! service, but no release of it matches iceoryx2 0.10; this one knows the run's services
//! and moves one message per agent and tick each way.
//!
//! Files: `keys` (the key expressions and the sessions' configuration), `access` (who
//! may fly which vehicle: the vehicles' keys), `gateway` (the world's side), `agent` (a
//! vehicle's side).

pub mod access;
mod agent;
mod gateway;
mod keys;

pub use agent::{RemoteAgentError, RemoteAgentOptions, run_remote_agent};
pub use gateway::{Gateway, GatewayError, GatewayOptions};
pub use keys::{DEFAULT_PORT, TlsIdentity, free_loopback_endpoint};
