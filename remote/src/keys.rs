//! The Zenoh key expressions of a run and the configuration of its sessions.
//!
//! Per vehicle `N` of run `RUN`:
//! * `swarm/RUN/join/N`: the gateway's queryable; an agent's query is its hello, and the
//!   reply carries the scenario the world runs, so a remote machine needs no file;
//! * `swarm/RUN/frame/N`: gateway to agent, one frame datagram per tick (or the stop);
//! * `swarm/RUN/uplink/N`: agent to gateway, its uplink (beacon, command), then its
//!   telemetry.
//!
//! The gateway is a Zenoh peer that listens; agents are clients that connect to it.
//! Multicast scouting is off on both sides: a run meets only the endpoints it is given.

use std::net::{Ipv4Addr, TcpListener};
use std::path::{Path, PathBuf};
use std::time::Duration;

use swarm_ipc::RunId;

use crate::access::{self, VehicleKey};

/// Zenoh's usual port, for `--listen` and `--connect` without one.
pub const DEFAULT_PORT: u16 = 7447;

pub fn join(run: &RunId, id: u32) -> String {
    format!("swarm/{run}/join/{id}")
}

/// Vehicle `id`'s join on run `run`, or on any run at the endpoint: an agent started by
/// hand may not know the run id.
pub fn join_of(run: Option<&str>, id: u32) -> String {
    format!("swarm/{}/join/{id}", run.unwrap_or("*"))
}

pub fn joins(run: &RunId) -> String {
    format!("swarm/{run}/join/*")
}

pub fn frame(run: &RunId, id: u32) -> String {
    format!("swarm/{run}/frame/{id}")
}

pub fn frame_of(run: Option<&str>, id: u32) -> String {
    format!("swarm/{}/frame/{id}", run.unwrap_or("*"))
}

pub fn uplink(run: &str, id: u32) -> String {
    format!("swarm/{run}/uplink/{id}")
}

pub fn uplinks(run: &RunId) -> String {
    format!("swarm/{run}/uplink/*")
}

/// The run and the vehicle of a `swarm/RUN/<kind>/N` key.
pub fn parse(key: &str) -> Option<(&str, u32)> {
    let mut parts = key.split('/');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some("swarm"), Some(run), Some(_), Some(id)) if parts.next().is_none() => {
            Some((run, id.parse().ok()?))
        }
        _ => None,
    }
}

/// `tcp/127.0.0.1:PORT` on a port free now, for a run whose agents all share the machine.
pub fn free_loopback_endpoint() -> std::io::Result<String> {
    let port = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))?
        .local_addr()?
        .port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

/// An endpoint as given on the command line: `HOST:PORT` or `HOST` gets `tcp/` (and the
/// default port).
pub fn endpoint(given: &str) -> String {
    let with_port = |e: &str| match e.rsplit_once(':') {
        Some((_, port)) if port.parse::<u16>().is_ok() => e.to_owned(),
        _ => format!("{e}:{DEFAULT_PORT}"),
    };
    match given.split_once('/') {
        Some((_, _)) => given.to_owned(),
        None => format!("tcp/{}", with_port(given)),
    }
}

/// A TLS identity: the certificate (PEM, the chain up to the CA) and its private key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsIdentity {
    pub certificate: PathBuf,
    pub private_key: PathBuf,
}

/// The gateway's session: a peer listening on `listen` that admits only the users of
/// `users` (the run's Zenoh user dictionary, see [`crate::access`]), with `tls` as its
/// identity on a `tls/` endpoint.
pub fn gateway_config(
    listen: &str,
    users: &Path,
    tls: Option<&TlsIdentity>,
) -> Result<zenoh::Config, String> {
    let mut config = zenoh::Config::default();
    let endpoints = format!("[{:?}]", endpoint(listen));
    set(&mut config, "mode", "\"peer\"")?;
    set(&mut config, "listen/endpoints", &endpoints)?;
    set(&mut config, "scouting/multicast/enabled", "false")?;
    set(
        &mut config,
        "transport/auth/usrpwd/dictionary_file",
        &quoted(users),
    )?;
    if let Some(tls) = tls {
        set(
            &mut config,
            "transport/link/tls/listen_certificate",
            &quoted(&tls.certificate),
        )?;
        set(
            &mut config,
            "transport/link/tls/listen_private_key",
            &quoted(&tls.private_key),
        )?;
    }
    Ok(config)
}

/// An agent's session: a client of the gateway at `connect`, trying for `timeout` before
/// it gives up, authenticated as vehicle `id` with `key`; on a `tls/` endpoint it trusts
/// the gateway's certificate if `root_ca` (PEM) signed it.
pub fn agent_config(
    connect: &str,
    timeout: Duration,
    id: u32,
    key: &VehicleKey,
    root_ca: Option<&Path>,
) -> Result<zenoh::Config, String> {
    let mut config = zenoh::Config::default();
    let endpoints = format!("[{:?}]", endpoint(connect));
    set(&mut config, "mode", "\"client\"")?;
    set(&mut config, "connect/endpoints", &endpoints)?;
    set(
        &mut config,
        "connect/timeout_ms",
        &timeout.as_millis().to_string(),
    )?;
    set(&mut config, "scouting/multicast/enabled", "false")?;
    set(
        &mut config,
        "transport/auth/usrpwd/user",
        &format!("{:?}", access::user(id)),
    )?;
    set(
        &mut config,
        "transport/auth/usrpwd/password",
        &format!("{:?}", key.to_hex()),
    )?;
    if let Some(ca) = root_ca {
        set(
            &mut config,
            "transport/link/tls/root_ca_certificate",
            &quoted(ca),
        )?;
    }
    Ok(config)
}

/// `path` as a JSON5 string.
fn quoted(path: &Path) -> String {
    format!("{:?}", path.display().to_string())
}

fn set(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), String> {
    config
        .insert_json5(key, value)
        .map_err(|e| format!("{key} = {value}: {e}"))
}

#[cfg(test)]
mod tests;
