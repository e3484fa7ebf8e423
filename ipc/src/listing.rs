//! What a run has on iceoryx2, read without opening anything: [`list_services`] gives
//! every service's static configuration and the nodes attached to it, and
//! [`write_iox2_config`] puts the run's iceoryx2 configuration where the iceoryx2 tools
//! find it.
//!
//! iceoryx2 0.10 reads its configuration from `config/iceoryx2.toml` below the working
//! directory first, so the run's configuration is written there inside the run's root
//! directory: `iox2` started in that directory sees the run, and the file goes with the
//! directory when the run ends.

use std::path::PathBuf;

use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;
use iceoryx2::service::ServiceDetails;
use iceoryx2::service::static_config::messaging_pattern::MessagingPattern as StaticPattern;

use super::{RunId, ServiceError, config};

/// Why a run's services could not be listed or its configuration written.
#[derive(Debug, thiserror::Error)]
pub enum ListingError {
    #[error(transparent)]
    Service(#[from] ServiceError),
    #[error("cannot list the services of run {run}: {message}")]
    List { run: String, message: String },
    #[error("cannot write {}: {source}", path.display())]
    Config {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// One service of a run, as listed.
#[derive(Debug, Clone, PartialEq)]
pub struct ListedService {
    /// Its full name, `swarm/<run>/<what>`.
    pub name: String,
    /// `publish-subscribe` or `event`.
    pub pattern: &'static str,
    /// Payload type name and size, user header, buffer and port limits.
    pub qos: String,
    /// Names of the nodes attached to it.
    pub nodes: Vec<String>,
}

/// Every service `run` has now, in name order.
pub fn list_services(run: &RunId) -> Result<Vec<ListedService>, ListingError> {
    let config = config(run)?;
    let mut listed = Vec::new();
    ipc::Service::list(&config, |details| {
        listed.push(describe(&details));
        CallbackProgression::Continue
    })
    .map_err(|e| ListingError::List {
        run: run.to_string(),
        message: format!("{e:?}"),
    })?;
    listed.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(listed)
}

fn describe(details: &ServiceDetails<ipc::Service>) -> ListedService {
    let config = &details.static_details;
    let (pattern, qos) = match config.messaging_pattern() {
        StaticPattern::PublishSubscribe(ps) => {
            let types = ps.message_type_details();
            let user_header = types.user_header.type_name().to_string();
            let header = if user_header == "()" {
                String::new()
            } else {
                format!(" + {user_header} header")
            };
            (
                "publish-subscribe",
                format!(
                    "{} ({} B){header}; buffer {}, history {}, {} overflow; \
                     ≤ {} publishers, ≤ {} subscribers",
                    types.payload.type_name(),
                    types.payload.size(),
                    ps.subscriber_max_buffer_size(),
                    ps.history_size(),
                    if ps.has_safe_overflow() { "safe" } else { "no" },
                    ps.max_publishers(),
                    ps.max_subscribers(),
                ),
            )
        }
        StaticPattern::Event(event) => (
            "event",
            format!(
                "≤ {} notifiers, ≤ {} listeners",
                event.max_notifiers(),
                event.max_listeners()
            ),
        ),
        _ => ("other", String::new()),
    };
    let mut nodes: Vec<String> = details
        .dynamic_details
        .iter()
        .flat_map(|d| &d.nodes)
        .filter_map(|node| match node {
            NodeState::Alive(view) => view.details().as_ref().map(|d| d.name().to_string()),
            NodeState::Dead(view) => view
                .details()
                .as_ref()
                .map(|d| format!("{} (dead)", d.name())),
            _ => None,
        })
        .collect();
    nodes.sort();
    ListedService {
        name: config.name().to_string(),
        pattern,
        qos,
        nodes,
    }
}

/// Writes `run`'s iceoryx2 configuration as `config/iceoryx2.toml` in the run's directory,
/// where `iox2` started in that directory finds it; returns the directory.
pub fn write_iox2_config(run: &RunId) -> Result<PathBuf, ListingError> {
    let config = config(run)?;
    let root = run.root_dir();
    let dir = root.join("config");
    let path = dir.join("iceoryx2.toml");
    let text = toml::to_string_pretty(&config).expect("an iceoryx2 config encodes as TOML");
    // Written whole under a name of this process's, then renamed over the file: several
    // processes of a run (its `[external]` agents, each asking `swarm services RUN
    // --config-path`) write it at once, and a reader must never see a truncated file,
    // which iceoryx2 would fill with its defaults (another root: no service found).
    let partial = dir.join(format!("iceoryx2.toml.{}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .and_then(|()| std::fs::write(&partial, text))
        .and_then(|()| std::fs::rename(&partial, &path))
        .map_err(|source| ListingError::Config { path, source })?;
    Ok(root)
}
