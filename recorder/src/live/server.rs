//! The [`LiveServer`] itself, on the Foxglove SDK's WebSocket server.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServer};

use super::{ChannelIndex, ChannelSpec, LiveAddr, LiveError, RETAINED_TOPIC};

/// How long the end of a run waits for the server to close its connections.
const STOP_GRACE: Duration = Duration::from_millis(500);

/// A running live view; clones share it, and the last one dropped stops it.
#[derive(Clone)]
pub struct LiveServer {
    inner: Arc<Inner>,
}

struct Inner {
    shared: Arc<Shared>,
    url: String,
    /// Dropped last: the server's tasks run on it.
    runtime: Mutex<Option<tokio::runtime::Runtime>>,
    handle: Mutex<Option<foxglove::WebSocketServerHandle>>,
    /// Kept so that the channels stay advertised for the server's life.
    _context: Arc<Context>,
}

/// What the publishing side and the server's subscription callback share.
struct Shared {
    channels: Vec<Arc<RawChannel>>,
    /// The index of [`RETAINED_TOPIC`]'s channel, if served.
    retained_channel: Option<ChannelIndex>,
    /// Every message published on it, sent again to each new subscriber.
    retained: Mutex<Vec<Vec<u8>>>,
    /// Latest log time published, ns: what a retained message is sent again at.
    latest_ns: AtomicU64,
}

impl LiveServer {
    /// Binds `addr` and starts serving `channels`. A port in use is an error here, before
    /// anything of the run starts.
    pub fn start(addr: &LiveAddr, channels: Vec<ChannelSpec>) -> Result<LiveServer, LiveError> {
        let server_err = |message: String| LiveError::Server {
            addr: addr.clone(),
            message,
        };
        let context = Context::new();
        let mut raw = Vec::with_capacity(channels.len());
        for c in channels {
            let channel = context
                .channel_builder(c.topic.clone())
                .message_encoding(c.message_encoding)
                .schema(Schema::new(c.schema_name, c.schema_encoding, c.schema))
                .build_raw()
                .map_err(|e| server_err(format!("channel {}: {e}", c.topic)))?;
            raw.push(channel);
        }
        let shared = Arc::new(Shared {
            retained_channel: raw.iter().position(|c| c.topic() == RETAINED_TOPIC),
            channels: raw,
            retained: Mutex::new(Vec::new()),
            latest_ns: AtomicU64::new(0),
        });
        // One worker: the world and the agents need the cores more, and with no client the
        // server only waits for one.
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("swarm-live")
            .enable_all()
            .build()
            .map_err(|e| server_err(format!("cannot start its runtime: {e}")))?;
        let server = WebSocketServer::new()
            .name(format!("swarm {}", env!("CARGO_PKG_VERSION")))
            .bind(addr.host.clone(), addr.port)
            .context(&context)
            .listener(Arc::new(Resender(shared.clone())));
        let handle = runtime.block_on(server.start()).map_err(|e| match e {
            foxglove::FoxgloveError::Bind(source) => LiveError::Bind {
                addr: addr.clone(),
                source,
            },
            other => server_err(other.to_string()),
        })?;
        let host = if addr.host.contains(':') && !addr.host.starts_with('[') {
            format!("[{}]", addr.host)
        } else {
            addr.host.clone()
        };
        let url = format!("ws://{host}:{}", handle.port());
        Ok(LiveServer {
            inner: Arc::new(Inner {
                shared,
                url,
                runtime: Mutex::new(Some(runtime)),
                handle: Mutex::new(Some(handle)),
                _context: context,
            }),
        })
    }

    /// `ws://HOST:PORT`, with the port actually bound (for a requested port 0).
    pub fn url(&self) -> &str {
        &self.inner.url
    }

    /// The index of the channel on `topic`, if it is served.
    pub fn channel(&self, topic: &str) -> Option<ChannelIndex> {
        self.inner
            .shared
            .channels
            .iter()
            .position(|c| c.topic() == topic)
    }

    /// Whether a message on `channel` goes anywhere: a client subscribed to it, or it is
    /// the retained `/scene`. Lock-free (an `ArcSwap` load); callers skip encoding when
    /// false.
    pub fn wants(&self, channel: ChannelIndex) -> bool {
        let shared = &self.inner.shared;
        shared.retained_channel == Some(channel) || shared.channels[channel].has_sinks()
    }

    /// Sends `data` on `channel` at `log_time_ns` to every subscribed client, without
    /// waiting for any (see the [module](super) doc); a `/scene` message is also kept for
    /// later subscribers.
    pub fn publish(&self, channel: ChannelIndex, log_time_ns: u64, data: &[u8]) {
        let shared = &self.inner.shared;
        shared.latest_ns.fetch_max(log_time_ns, Ordering::Relaxed);
        if shared.retained_channel == Some(channel) {
            let mut retained = shared.retained.lock().unwrap_or_else(|e| e.into_inner());
            // A replay's passes publish the same scene again.
            if !retained.iter().any(|r| r == data) {
                retained.push(data.to_vec());
            }
        }
        let metadata = PartialMetadata {
            log_time: Some(log_time_ns),
        };
        shared.channels[channel].log_with_meta(data, metadata);
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        let handle = self.inner.handle.lock().unwrap_or_else(|e| e.into_inner());
        handle.as_ref().map_or(0, |h| h.client_count())
    }
}

impl std::fmt::Debug for LiveServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveServer")
            .field("url", &self.inner.url)
            .finish_non_exhaustive()
    }
}

/// Two options are equal when they name the same server.
impl PartialEq for LiveServer {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner)
    }
}

impl Drop for Inner {
    /// Closes the connections (for at most [`STOP_GRACE`]) and stops the runtime.
    fn drop(&mut self) {
        let handle = self
            .handle
            .get_mut()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        let runtime = self
            .runtime
            .get_mut()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        if let (Some(handle), Some(runtime)) = (handle, runtime) {
            let stopping = handle.stop();
            runtime.block_on(async {
                let _ = tokio::time::timeout(STOP_GRACE, stopping.wait()).await;
            });
            runtime.shutdown_timeout(STOP_GRACE);
        }
    }
}

/// Sends the retained `/scene` messages to a client that subscribes to it.
struct Resender(Arc<Shared>);

impl ServerListener for Resender {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let shared = &self.0;
        let Some(index) = shared.retained_channel else {
            return;
        };
        let raw = &shared.channels[index];
        if channel.id() != raw.id() {
            return;
        }
        let Some(sink) = client.sink_id() else {
            return;
        };
        let metadata = PartialMetadata {
            log_time: Some(shared.latest_ns.load(Ordering::Relaxed)),
        };
        let retained = shared.retained.lock().unwrap_or_else(|e| e.into_inner());
        for data in retained.iter() {
            raw.log_with_meta_to_sink(data, metadata, Some(sink));
        }
    }
}
