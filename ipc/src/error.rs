//! [`ServiceError`], why a node, service or port of a run could not be made, and the helpers
//! that wrap iceoryx2's errors into it.

use std::path::PathBuf;

use iceoryx2::prelude::*;

use super::RunId;

/// A boxed iceoryx2 error, kept as the cause of a [`ServiceError`].
pub type Cause = Box<dyn std::error::Error + Send + Sync>;

/// Why a node, service or port of a run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// The system temp dir, which holds every run's iceoryx2 files, yields a root
    /// directory iceoryx2 does not take: not plain ASCII, or too long.
    #[error(
        "the temp dir cannot hold the files of run {run}: iceoryx2 takes a root directory \
         of at most {max} ASCII bytes, not {} (hint: set TMPDIR to a short ASCII path such \
         as /tmp)",
        root.display(),
        max = Path::max_len()
    )]
    TempDir { run: RunId, root: PathBuf },
    /// The run's root directory could not be created with its owner in it.
    #[error("the root directory {} of run {run} could not be created", root.display())]
    Claim {
        run: RunId,
        root: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The iceoryx2 node of a process could not be created.
    #[error("node `{node}` of run {run} could not be created")]
    Node {
        run: RunId,
        node: String,
        #[source]
        source: Cause,
    },
    /// A service could not be opened or created, e.g. because a stale service of another
    /// configuration has the name.
    #[error("service `{service}` could not be opened")]
    Open {
        service: String,
        #[source]
        source: Cause,
    },
    /// The run's rendezvous page (the lockstep tally and bells) could not be made or
    /// mapped, or it has another layout.
    #[error("the rendezvous page `{name}` of run {run} could not be mapped")]
    Rendezvous {
        run: RunId,
        name: String,
        #[source]
        source: nix::Error,
    },
    /// A port of a service could not be created, e.g. because the service is full.
    #[error("the {port} of service `{service}` could not be created")]
    Port {
        service: String,
        port: String,
        #[source]
        source: Cause,
    },
}

pub(super) fn open_error(service: &str) -> impl FnOnce(Cause) -> ServiceError + '_ {
    move |source| ServiceError::Open {
        service: service.to_owned(),
        source,
    }
}

pub(super) fn port_error(
    service: &ServiceName,
    port: String,
) -> impl FnOnce(Cause) -> ServiceError + '_ {
    move |source| ServiceError::Port {
        service: service.as_str().to_owned(),
        port,
        source,
    }
}

pub(super) fn cause<E: std::error::Error + Send + Sync + 'static>(e: E) -> Cause {
    Box::new(e)
}
