//! Starting the processes of a run: the world and one agent per vehicle (or the command
//! line that starts a manual agent), each with its log file.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use swarm_schemas::services::RunId;
use swarm_world::Clock;

use super::{Options, RunError};
use crate::launch::{Children, ProcessKind};

/// Starts the world and every agent not in `options.manual_agents`, their output in
/// `logs/<process>.log`.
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
    world
        .stdin(Stdio::null())
        .stdout(log(ProcessKind::World)?)
        .stderr(log(ProcessKind::World)?);
    children.spawn(ProcessKind::World, world, options.rt_priority)?;
    for id in 0..count as u32 {
        if options.manual_agents.contains(&id) {
            let agent = Command::new(&exe);
            eprintln!(
                "start agent {id} yourself: {} {}",
                exe.display(),
                agent_args(agent, run, id, scenario_file)
                    .get_args()
                    .map(|a| a.to_string_lossy())
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            continue;
        }
        spawn_agent(children, run, id, scenario_file, logs, options, false)?;
    }
    Ok(())
}

/// Starts the agent of vehicle `id` again after its process died; its output goes on in
/// the same log, after what the dead process wrote.
pub(super) fn respawn_agent(
    children: &mut Children,
    run: &RunId,
    id: u32,
    scenario_file: &Path,
    logs: &Path,
    options: &Options,
) -> Result<(), RunError> {
    spawn_agent(children, run, id, scenario_file, logs, options, true)
}

fn spawn_agent(
    children: &mut Children,
    run: &RunId,
    id: u32,
    scenario_file: &Path,
    logs: &Path,
    options: &Options,
    append: bool,
) -> Result<(), RunError> {
    let exe = std::env::current_exe().map_err(RunError::Executable)?;
    let role = ProcessKind::Agent(id);
    let mut agent = agent_args(Command::new(&exe), run, id, scenario_file);
    agent
        .stdin(Stdio::null())
        .stdout(log_file(logs, role, append)?)
        .stderr(log_file(logs, role, append)?);
    children.spawn(role, agent, options.rt_priority)?;
    Ok(())
}

fn agent_args(mut agent: Command, run: &RunId, id: u32, scenario_file: &Path) -> Command {
    agent
        .args(["agent", "--run", run.as_str(), "--id", &id.to_string()])
        .arg("--scenario")
        .arg(scenario_file);
    agent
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
