//! [`RecordError`]: why a recording could not be written or read, naming the file.

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created.
    #[error("cannot create recording {file}")]
    Create {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed, mostly because the disk refused bytes.
    #[error("cannot write recording {file}")]
    Write {
        file: String,
        #[source]
        source: mcap::McapError,
    },
    /// A write failed earlier, and the file was left as it was then.
    #[error(
        "recording {file} stopped at a write error: it has no summary or footer \
         (`swarm recover {file}` rebuilds the chunks written before it)"
    )]
    Stopped { file: String },
    /// The file's last bytes could not be flushed to the disk.
    #[error("cannot flush recording {file}")]
    Flush {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// A message could not be encoded as protobuf.
    #[error("cannot encode a {topic} message for recording {file}")]
    Encode {
        file: String,
        topic: &'static str,
        #[source]
        source: prost::EncodeError,
    },
    /// The scenario could not be written as TOML into the metadata.
    #[error("cannot write the scenario as TOML into recording {file}")]
    Scenario {
        file: String,
        #[source]
        source: toml::ser::Error,
    },
    /// The file could not be opened or read.
    #[error("cannot read recording {file}")]
    Open {
        file: String,
        #[source]
        source: std::io::Error,
    },
    /// The file is not a complete, valid MCAP file.
    #[error("recording {file} is damaged")]
    Read {
        file: String,
        #[source]
        source: mcap::McapError,
    },
}
