//! The [`LiveServer`] of a build without the `live` feature: it never starts.

use super::{ChannelIndex, ChannelSpec, LiveAddr, LiveError};

/// Never constructed: [`LiveServer::start`] always fails with [`LiveError::NotBuilt`].
#[derive(Debug, Clone, PartialEq)]
pub struct LiveServer {
    never: std::convert::Infallible,
}

impl LiveServer {
    /// Fails: this build has no WebSocket server.
    pub fn start(_addr: &LiveAddr, _channels: Vec<ChannelSpec>) -> Result<LiveServer, LiveError> {
        Err(LiveError::NotBuilt)
    }

    pub fn url(&self) -> &str {
        match self.never {}
    }

    pub fn channel(&self, _topic: &str) -> Option<ChannelIndex> {
        match self.never {}
    }

    pub fn wants(&self, _channel: ChannelIndex) -> bool {
        match self.never {}
    }

    pub fn publish(&self, _channel: ChannelIndex, _log_time_ns: u64, _data: &[u8]) {
        match self.never {}
    }

    pub fn clients(&self) -> usize {
        match self.never {}
    }
}
