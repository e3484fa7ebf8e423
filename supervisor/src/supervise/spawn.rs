//! Starting the processes of a run: the world and one agent per vehicle (or the command
//! line that starts a manual agent), each with its log file.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use swarm_ipc::{RunId, WaitStrategy};
use swarm_world::Clock;

use super::{Options, RunError};
use crate::agent_link::AgentLink;
use crate::launch::{Children, ProcessKind};

/// Starts the world and every agent not in `options.manual_agents`, `options.
/// agents_per_process` vehicles to a process, their output in `logs/<process>.log`.
pub(super) fn spawn(
    children: &mut Children,
    run: &RunId,
    scenario_file: &Path,
    logs: &Path,
    count: usize,
    options: &Options,
) -> Result<(), RunError> {
    let exe = std::env::current_exe().map_err(RunError::Executable)?;
    let log = |kind: ProcessKind| log_file(logs, kind, false);
    let mut world = Command::new(&exe);
    world
        .args(["world", "--run", run.as_str(), "--scenario"])
        .arg(scenario_file)
        .args(["--deadline", &options.deadline.as_secs_f64().to_string()]);
    if let Clock::Realtime { speed } = options.clock {
        world.args(["--clock", "realtime", "--speed", &speed.to_string()]);
    }
    for id in &options.manual_agents {
        world.args(["--manual-agent", &id.to_string()]);
    }
    if let AgentLink::Zenoh { endpoint } = &options.agent_link {
        world.args(["--gateway", endpoint]);
    }
    wait_arg(&mut world, options);
    world
        .stdin(Stdio::null())
        .stdout(log(ProcessKind::World)?)
        .stderr(log(ProcessKind::World)?);
    children.spawn(ProcessKind::World, world, options.rt_priority)?;
    let per_process = options.agents_per_process.max(1);
    for first in (0..count as u32).step_by(per_process as usize) {
        let kind = ProcessKind::Agents {
            first,
            count: per_process.min(count as u32 - first),
        };
        // The command line refuses manual agents in a grouped run.
        if options.manual_agents.contains(&first) {
            let agent = Command::new(&exe);
            eprintln!(
                "start agent {first} yourself: {} {}",
                exe.display(),
                agent_args(agent, run, kind, scenario_file, &options.agent_link)
                    .get_args()
                    .map(|a| a.to_string_lossy())
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            continue;
        }
        spawn_agent(children, run, kind, scenario_file, logs, options, false)?;
    }
    Ok(())
}

/// Starts the agent process `kind`; its output goes to its log in `logs`, after what an
/// earlier process of the same agent wrote there if `append` (a restart after it died).
pub(super) fn spawn_agent(
    children: &mut Children,
    run: &RunId,
    kind: ProcessKind,
    scenario_file: &Path,
    logs: &Path,
    options: &Options,
    append: bool,
) -> Result<(), RunError> {
    let exe = std::env::current_exe().map_err(RunError::Executable)?;
    let mut agent = agent_args(
        Command::new(&exe),
        run,
        kind,
        scenario_file,
        &options.agent_link,
    );
    wait_arg(&mut agent, options);
    agent
        .stdin(Stdio::null())
        .stdout(log_file(logs, kind, append)?)
        .stderr(log_file(logs, kind, append)?);
    children.spawn(kind, agent, options.rt_priority)?;
    Ok(())
}

/// `swarm agent` for the vehicles of `kind`.
fn agent_args(
    mut agent: Command,
    run: &RunId,
    kind: ProcessKind,
    scenario_file: &Path,
    link: &AgentLink,
) -> Command {
    let vehicles = kind.vehicles();
    if let AgentLink::Zenoh { endpoint } = link {
        // One vehicle per process (the command line refuses grouping); the gateway
        // sends the scenario, and the run id keeps the agent off another run's gateway.
        let endpoint = AgentLink::local_endpoint(endpoint);
        agent.args([
            "agent",
            "--run",
            run.as_str(),
            "--id",
            &vehicles.start.to_string(),
        ]);
        agent.args(["--connect", &endpoint]);
        return agent;
    }
    agent.args(["agent", "--run", run.as_str()]);
    agent.args(["--id", &vehicles.start.to_string()]);
    if vehicles.len() > 1 {
        agent.args(["--count", &vehicles.len().to_string()]);
    }
    agent.arg("--scenario").arg(scenario_file);
    agent
}

/// `--wait`, when it is not the default.
fn wait_arg(command: &mut Command, options: &Options) {
    if options.wait != WaitStrategy::Event {
        command.args(["--wait", &options.wait.to_string()]);
    }
}

/// `logs/<process>.log`, new or appended to.
fn log_file(logs: &Path, kind: ProcessKind, append: bool) -> Result<Stdio, RunError> {
    let path: PathBuf = logs.join(format!("{kind}.log"));
    let opened = if append {
        OpenOptions::new().append(true).create(true).open(&path)
    } else {
        File::create(&path)
    };
    match opened {
        Ok(file) => Ok(file.into()),
        Err(source) => Err(RunError::Output { path, source }),
    }
}
