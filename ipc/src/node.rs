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

/// Creates the iceoryx2 node `name` of `run` (`world`, `supervisor`, a tool), with
/// iceoryx2's SIGINT/SIGTERM handling installed so [`termination_requested`] sees them.
/// It removes what dead nodes of the run left when it is made, when it opens a service
/// and when it goes.
pub fn create_node(run: &RunId, name: &str) -> Result<Node<Ipc>, ServiceError> {
    let node = create(run, name, config(run)?)?;
    restrict_to_owner(&run.files());
    Ok(node)
}

/// [`create_node`] for an agent process (`agent-<id>`, `agents-<first>-<last>`), which
/// leaves dead nodes alone: iceoryx2 finds them by listing every node of the run (and
/// every node of a service it opens), so with a process per vehicle each agent's
/// start-up would cost O(N) and the fleet's O(N²) — the cost that kept 256 processes
/// from starting in time. The supervisor removes a dead agent's node before it starts
/// the agent again, and the run's clean-up removes the rest. Nor does it look for files
/// others could write: the supervisor's node, made before any agent, fixed those.
pub fn create_agent_node(run: &RunId, name: &str) -> Result<Node<Ipc>, ServiceError> {
    let mut config = config(run)?;
    config.global.node.cleanup_dead_nodes_on_creation = false;
    config.global.node.cleanup_dead_nodes_on_destruction = false;
    config.global.service.cleanup_dead_nodes_on_open = false;
    create(run, name, config)
}

fn create(run: &RunId, name: &str, config: Config) -> Result<Node<Ipc>, ServiceError> {
    let node_error = |source: Cause| ServiceError::Node {
        run: run.clone(),
        node: name.to_owned(),
        source,
    };
    let node_name = NodeName::new(name).map_err(|e| node_error(cause(e)))?;
    load_global_config_quietly();
    // Installs iceoryx2's handler (it is installed on first use).
    termination_requested();
    NodeBuilder::new()
        .name(&node_name)
        .config(&config)
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<Ipc>()
        .map_err(|e: NodeCreationFailure| node_error(cause(e)))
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
