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
mod tests {
    use prost::Message as _;

    use super::*;
    use crate::{ENU_FRAME, Topic};

    /// The fields of `topic`'s message, from the descriptor its channel carries.
    fn fields(topic: Topic) -> Vec<String> {
        let set = prost_types::FileDescriptorSet::decode(topic.schema().as_slice()).unwrap();
        let name = topic.schema_name().rsplit('.').next().unwrap();
        let message = set
            .file
            .iter()
            .flat_map(|f| &f.message_type)
            .find(|m| m.name() == name)
            .unwrap_or_else(|| panic!("no {name} in {}'s schema", topic.name()));
        message.field.iter().map(|f| f.name().to_owned()).collect()
    }

    /// docs/foxglove-layout.json is JSON whose 3D panel follows the root frame and shows
    /// `/scene`, and whose plots read fields the recorded messages have.
    #[test]
    fn the_shipped_layout_reads_recorded_topics_and_fields() {
        let text = include_str!("../../docs/foxglove-layout.json");
        let layout: serde_json::Value = serde_json::from_str(text).unwrap();
        let panels = layout["configById"].as_object().unwrap();
        let three_d = &panels["3D!swarm"];
        assert_eq!(three_d["followTf"], ENU_FRAME);
        assert_eq!(three_d["topics"][RETAINED_TOPIC]["visible"], true);
        let mut plotted = Vec::new();
        for (id, panel) in panels.iter().filter(|(id, _)| id.starts_with("Plot!")) {
            for path in panel["paths"].as_array().unwrap() {
                let value = path["value"].as_str().unwrap();
                if value.parse::<f64>().is_ok() {
                    continue; // a reference line
                }
                // `/topic{filter==n}.field.@modifier` or `/topic.field`.
                let (topic, rest) = value.split_at(value.find(['{', '.']).unwrap());
                let topic = Topic::from_name(topic).unwrap_or_else(|| panic!("{id}: {value}"));
                let known = fields(topic);
                let rest = match rest.strip_prefix('{') {
                    Some(filtered) => {
                        let (filter, rest) = filtered.split_once('}').unwrap();
                        let field = filter.split("==").next().unwrap();
                        assert!(known.iter().any(|f| f == field), "{id}: {value}");
                        rest
                    }
                    None => rest,
                };
                let field = rest[1..].split('.').next().unwrap();
                assert!(known.iter().any(|f| f == field), "{id}: {value}");
                plotted.push(format!("{}.{field}", topic.name()));
            }
        }
        assert!(plotted.contains(&"/telemetry.position_error".to_owned()));
        assert!(plotted.contains(&"/safety.min_distance_m".to_owned()));
    }

    #[test]
    fn addresses_parse_with_the_loopback_as_default_host() {
        let parse = |t| LiveAddr::parse(t).map(|a| a.to_string());
        assert_eq!(parse("127.0.0.1:8765").unwrap(), "127.0.0.1:8765");
        assert_eq!(parse("0.0.0.0:9000").unwrap(), "0.0.0.0:9000");
        assert_eq!(parse("localhost:0").unwrap(), "localhost:0");
        assert_eq!(parse("[::1]:8765").unwrap(), "[::1]:8765");
        assert_eq!(parse(":9001").unwrap(), "127.0.0.1:9001");
        assert_eq!(parse("9002").unwrap(), "127.0.0.1:9002");
        for bad in [
            "scenarios/c1-goal.toml",
            "out/c1-goal",
            "host:99999",
            "::1:80",
            "",
        ] {
            let err = LiveAddr::parse(bad).unwrap_err();
            assert!(err.contains("is not an address HOST:PORT"), "{bad}: {err}");
        }
    }
}
