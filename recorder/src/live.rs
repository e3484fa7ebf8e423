//! The live view, `swarm run … --live [ADDR]` and `swarm replay … --live [ADDR]`: the
//! recording's topics served while the run goes, over the Foxglove WebSocket protocol
//! (the Foxglove SDK's server), so that the Foxglove app shows the swarm flying. Every
//! channel is the recording's: the same topic, schema and protobuf encoding (see the
//! [`recorder`](crate) doc), so a layout made for a recording works live too.
//!
//! # Cost to the run
//! The server runs on a tokio runtime of one worker thread of its own. Publishing never
//! blocks the caller: a message goes, as one copy, into the queue of each client that
//! subscribed to its channel, and a client whose queue is full (1024 messages) loses its
//! oldest ones instead of holding the run back. A channel no client subscribed to costs
//! a lock-free check of its subscribers per message and is not even encoded (see
//! [`LiveServer::wants`]), so with no client connected the run does what it does
//! without `--live`. `/tf` goes at the recording's `--tf-rate`.
//!
//! # `/scene`
//! The vehicles and obstacles are written once at the start; the server keeps those
//! messages and sends them again to each client that subscribes to `/scene` later, so a
//! Foxglove window opened in the middle of a run still draws them.
//!
//! # Without the `live` feature
//! The server needs the SDK's `websocket` feature (tokio and a WebSocket stack). A
//! `swarm` built without the supervisor's `live` cargo feature still parses `--live`,
//! and refuses it with [`LiveError::NotBuilt`] before anything starts.

use std::fmt;

/// The address `--live` serves on when given no ADDR.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Where the live view listens: a host (name or address) and a port, 0 for any free one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LiveAddr {
    pub host: String,
    pub port: u16,
}

impl LiveAddr {
    /// Parses `HOST:PORT`, `[IPv6]:PORT`, `:PORT` or `PORT` (both on 127.0.0.1), for
    /// `value_parser`.
    pub fn parse(text: &str) -> Result<LiveAddr, String> {
        let text = text.trim();
        let not_an_address = || {
            format!(
                "`{text}` is not an address HOST:PORT (e.g. {DEFAULT_ADDR}, or 127.0.0.1:0 \
                 for any free port); with --live before the scenario or recording, write \
                 --live=ADDR or put --live after it"
            )
        };
        let (host, port) = match text.rsplit_once(':') {
            Some((host, port)) => (host, port),
            None => ("", text),
        };
        let port: u16 = port.parse().map_err(|_| not_an_address())?;
        let host = if host.is_empty() { "127.0.0.1" } else { host };
        if host.contains(['/', ' ']) || (host.contains(':') && !host.starts_with('[')) {
            return Err(not_an_address());
        }
        Ok(LiveAddr {
            host: host.to_owned(),
            port,
        })
    }
}

impl fmt::Display for LiveAddr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.host, self.port)
    }
}

/// A channel the live view serves: the recording's topic, schema and encodings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelSpec {
    pub topic: String,
    pub schema_name: String,
    /// `protobuf` (or `jsonschema` for the JSON recordings of earlier versions).
    pub schema_encoding: String,
    pub schema: Vec<u8>,
    /// `protobuf` (or `json`).
    pub message_encoding: String,
}

/// The topic whose messages the server keeps and sends again to each new subscriber.
pub const RETAINED_TOPIC: &str = "/scene";

/// Why the live view could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error(
        "cannot serve the live view on {addr}: {source} (is another `swarm … --live` or a \
         Foxglove bridge using it? choose another with --live HOST:PORT, or --live \
         127.0.0.1:0 for any free port)"
    )]
    Bind {
        addr: LiveAddr,
        source: std::io::Error,
    },
    #[error("cannot start the live view on {addr}: {message}")]
    Server { addr: LiveAddr, message: String },
    #[error(
        "this swarm was built without its live view (the `live` cargo feature, off by \
         default): build it with `cargo build --release -p swarm --features \
         live`, or install it with `cargo install --path cli --features live`"
    )]
    NotBuilt,
}

/// A channel of a [`LiveServer`], by its index in the list it was started with.
pub type ChannelIndex = usize;

#[cfg(feature = "live")]
mod server;
#[cfg(feature = "live")]
pub use server::LiveServer;

#[cfg(not(feature = "live"))]
mod absent;
#[cfg(not(feature = "live"))]
pub use absent::LiveServer;

/// The channels of a live run: every topic a recording can have, as the recorder writes
/// it, whatever `--record` keeps in the file.
pub fn run_channels() -> Vec<ChannelSpec> {
    use crate::Topic;
    Topic::ALL
        .iter()
        .map(|t| ChannelSpec {
            topic: t.name().to_owned(),
            schema_name: t.schema_name().to_owned(),
            schema_encoding: Topic::ENCODING.to_owned(),
            schema: t.schema(),
            message_encoding: Topic::ENCODING.to_owned(),
        })
        .collect()
}

/// The line that tells the user where the live view is.
pub fn announcement(url: &str) -> String {
    format!(
        "live view: {url} — open it in Foxglove (Open connection → Foxglove WebSocket); \
         layout: docs/foxglove-layout.json"
    )
}

#[cfg(test)]
mod tests;
