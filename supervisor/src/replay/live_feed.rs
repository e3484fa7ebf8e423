//! `swarm replay … --live`: a recording's messages fed to the live view as the replay's
//! clock reaches them, each channel served as the file declares it (topic, schema, both
//! encodings), so JSON recordings of earlier versions are served too.

use std::collections::BTreeMap;
use std::path::Path;

use crate::replay::publish::Cue;
use swarm_recorder::bounded;
use swarm_recorder::live::{ChannelIndex, ChannelSpec, LiveServer, RETAINED_TOPIC};

/// One recorded message.
struct Recorded {
    channel: ChannelIndex,
    log_time_ns: u64,
    data: Vec<u8>,
}

/// Why a recording could not be loaded for the live view.
#[derive(Debug, thiserror::Error)]
pub enum FeedError {
    #[error("cannot read {}", path.display())]
    Read {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{} is not a readable MCAP file", path.display())]
    Mcap {
        path: std::path::PathBuf,
        #[source]
        source: mcap::McapError,
    },
}

/// Every message of a recording, in log-time order, and how far the replay has fed them.
pub struct Feed {
    channels: Vec<ChannelSpec>,
    messages: Vec<Recorded>,
    /// The next message to publish.
    next: usize,
}

impl Feed {
    /// Reads every message of the recording at `path` (a finished file: the caller opened
    /// it as a [`Recording`](swarm_recorder::Recording) first).
    pub fn load(path: &Path) -> Result<Feed, FeedError> {
        let bytes = std::fs::read(path).map_err(|source| FeedError::Read {
            path: path.to_owned(),
            source,
        })?;
        let mut channels = Vec::new();
        let mut by_id: BTreeMap<u16, ChannelIndex> = BTreeMap::new();
        let mut messages = Vec::new();
        // Bounded like every other reader: a forged length costs at most the file's size.
        bounded::messages(&bytes, |m| {
            let channel = *by_id.entry(m.channel_id).or_insert_with(|| {
                let schema = m.schema.cloned().unwrap_or(bounded::Schema {
                    name: String::new(),
                    encoding: String::new(),
                    data: Vec::new(),
                });
                channels.push(ChannelSpec {
                    topic: m.topic.to_owned(),
                    schema_name: schema.name,
                    schema_encoding: schema.encoding,
                    schema: schema.data,
                    message_encoding: m.encoding.to_owned(),
                });
                channels.len() - 1
            });
            messages.push(Recorded {
                channel,
                log_time_ns: m.log_time,
                data: m.data.to_vec(),
            });
            Ok::<(), std::convert::Infallible>(())
        })
        .map_err(|e| match e {
            bounded::MessagesError::Mcap(source) => FeedError::Mcap {
                path: path.to_owned(),
                source,
            },
            bounded::MessagesError::Message(never) => match never {},
        })?;
        // The recorder writes in log-time order; a stable sort keeps the file's order at
        // equal times.
        messages.sort_by_key(|m| m.log_time_ns);
        Ok(Feed {
            channels,
            messages,
            next: 0,
        })
    }

    /// The channels to serve, in the order [`Feed::advance`] publishes them by.
    pub fn channels(&self) -> Vec<ChannelSpec> {
        self.channels.clone()
    }

    /// Publishes on `server` (started with [`Feed::channels`]) every message logged up to the frame of `cue`. A pass starts
    /// with the messages at its first frame's time; `/scene` messages logged before it (the
    /// vehicles and obstacles, at time 0) go out then too, since what they draw stays.
    pub fn advance(&mut self, server: &LiveServer, cue: Cue) {
        if cue.first_of_pass {
            self.next = self
                .messages
                .partition_point(|m| m.log_time_ns < cue.sim_time_ns);
            let scene = server.channel(RETAINED_TOPIC);
            for m in &self.messages[..self.next] {
                if Some(m.channel) == scene {
                    server.publish(m.channel, cue.sim_time_ns, &m.data);
                }
            }
        }
        while let Some(m) = self
            .messages
            .get(self.next)
            .filter(|m| m.log_time_ns <= cue.sim_time_ns)
        {
            if server.wants(m.channel) {
                server.publish(m.channel, m.log_time_ns, &m.data);
            }
            self.next += 1;
        }
    }
}
