//! A process's way into a run: its node in the run's own iceoryx2 instance
//! ([`create_node`], with the instance's [`config`](crate::config)).

use std::os::unix::fs::PermissionsExt;

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::prelude::*;

use super::cleanup::files_in_shared_memory;
use super::error::cause;
use super::instance::{Ipc, config};
use super::signals::termination_requested;
use super::{Cause, RunFiles, RunId, ServiceError};

/// Creates the iceoryx2 node `name` of `run` (`world`, `agent-<id>` or `supervisor`), with
/// iceoryx2's SIGINT/SIGTERM handling installed so [`termination_requested`] sees them.
pub fn create_node(run: &RunId, name: &str) -> Result<Node<Ipc>, ServiceError> {
    let node_error = |source: Cause| ServiceError::Node {
        run: run.clone(),
        node: name.to_owned(),
        source,
    };
    let node_name = NodeName::new(name).map_err(|e| node_error(cause(e)))?;
    let config = config(run)?;
    load_global_config_quietly();
    // Installs iceoryx2's handler (it is installed on first use).
    termination_requested();
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(&config)
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<Ipc>()
        .map_err(|e: NodeCreationFailure| node_error(cause(e)))?;
    restrict_to_owner(&run.files());
    Ok(node)
}

/// Has iceoryx2 set up its global config once, without its warning that no config file
/// was loaded: every node of a run is given the run's own [`config`], but iceoryx2 still
/// reads the global one on the way (a node's cleaner lock), and would say so in every
/// process's log. Other iceoryx2 warnings are kept: the level goes back to
/// `IOX2_LOG_LEVEL`, or iceoryx2's default.
fn load_global_config_quietly() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        set_log_level(LogLevel::Error);
        let _ = Config::global_config();
        set_log_level_from_env_or(LogLevel::Info);
    });
}

/// Makes every shared-memory file of the run readable and writable by its owner only.
/// iceoryx2 0.10 creates the instance's management segment for everyone (mode 0666) and
/// has no setting to change that; every process of a run is one user's. Best effort: a
/// file that went meanwhile, or is another user's, is left as it is.
fn restrict_to_owner(files: &RunFiles) {
    for path in files_in_shared_memory(files) {
        let Ok(metadata) = std::fs::metadata(&path) else {
            continue;
        };
        if metadata.permissions().mode() & 0o077 != 0 {
            let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600));
        }
    }
}

#[cfg(test)]
mod tests;
