//! `swarm run --restart-agents N`: an agent process that dies before the end of the run is
//! started again, up to N times per process (vehicles that share a process restart
//! together). The new process subscribes to the frames and
//! answers the next one it reads, so its vehicle goes without a command for a few ticks
//! (in lockstep the world waits its deadline for the dead process first, which cuts the
//! motors for a tick, as for any lost agent); each restart, the dead process's exit and
//! that downtime end up in the summary.

use std::process::ExitStatus;
use std::time::Duration;

use swarm_ipc::{Ipc, Node};

use swarm_schemas::summary::Restart;

use super::RunError;
use super::intake::Observed;
use super::spawn::Launcher;
use crate::launch::{Children, ProcessKind, describe};
use swarm_recorder::{Level, Recorder};

/// How long the removal of a dead agent's node waits for another process removing it.
const NODE_CLEANUP_TIMEOUT: Duration = Duration::from_millis(500);

/// Starts dead agents again and keeps what became of each restart.
pub(super) struct Restarter<'a> {
    launcher: &'a Launcher<'a>,
    /// The supervisor's node, which removes a dead agent's node (agents' nodes do not
    /// look for dead ones: [`swarm_ipc::create_agent_node`]).
    node: &'a Node<Ipc>,
    /// Every restart so far, with its vehicle, in order.
    restarts: Vec<(u32, Restart)>,
}

impl<'a> Restarter<'a> {
    pub(super) fn new(launcher: &'a Launcher<'a>, node: &'a Node<Ipc>) -> Self {
        Restarter {
            launcher,
            node,
            restarts: Vec::new(),
        }
    }

    /// Starts the agent process `kind`, which ended with `status`, again if it has
    /// restarts left; returns whether it did. Its vehicles restart together.
    pub(super) fn restart(
        &mut self,
        children: &mut Children,
        recorder: &mut Recorder,
        observed: &mut Observed,
        kind: ProcessKind,
        status: &ExitStatus,
    ) -> Result<bool, RunError> {
        let limit = self.launcher.options.restart_agents;
        let first = kind.vehicles().start;
        let done = self.restarts.iter().filter(|(v, _)| *v == first).count();
        if done >= limit as usize {
            return Ok(false);
        }
        // The dead process's ports hold places on the services its new one needs.
        self.node.blocking_cleanup_dead_nodes(NODE_CLEANUP_TIMEOUT);
        let append = true;
        self.launcher.spawn_agent(children, kind, append)?;
        let time = observed.last_header.sim_time_ns;
        for id in kind.vehicles() {
            let vehicle = id as usize;
            let since = observed.last_command_ns[vehicle].unwrap_or(time);
            observed.rejoining[vehicle] = Some((self.restarts.len(), since));
            self.restarts.push((
                id,
                Restart {
                    exit: describe(status),
                    at_s: time as f64 * 1e-9,
                    downtime_s: None,
                },
            ));
        }
        let message = format!("{kind} restarted ({} of {limit})", done + 1);
        recorder.event(time, Level::Warning, "supervisor", &message)?;
        Ok(true)
    }

    /// Each vehicle's restarts, in order, with the downtime of those that rejoined.
    pub(super) fn finish(mut self, observed: &Observed, vehicles: usize) -> Vec<Vec<Restart>> {
        for &(index, downtime_ns) in &observed.rejoined {
            self.restarts[index].1.downtime_s = Some(downtime_ns as f64 * 1e-9);
        }
        let mut per_vehicle = vec![Vec::new(); vehicles];
        for (id, restart) in self.restarts {
            per_vehicle[id as usize].push(restart);
        }
        per_vehicle
    }
}
