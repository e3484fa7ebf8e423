//! Starting the processes of a run: the world and one agent per vehicle (or the command
//! line that starts a manual agent), each with its log file.

use std::fs::File;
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
    let log = |kind: ProcessKind| -> Result<Stdio, RunError> {
        let path: PathBuf = logs.join(format!("{kind}.log"));
        match File::create(&path) {
            Ok(file) => Ok(file.into()),
            Err(source) => Err(RunError::Output { path, source }),
        }
    };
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
        let role = ProcessKind::Agent(id);
        let args = [
            "agent",
            "--run",
            run.as_str(),
            "--id",
            &id.to_string(),
            "--scenario",
        ];
        if options.manual_agents.contains(&id) {
            eprintln!(
                "start agent {id} yourself: {} {} {}",
                exe.display(),
                args.join(" "),
                scenario_file.display()
            );
            continue;
        }
        let mut agent = Command::new(&exe);
        agent.args(args).arg(scenario_file);
        agent
            .stdin(Stdio::null())
            .stdout(log(role)?)
            .stderr(log(role)?);
        children.spawn(role, agent, options.rt_priority)?;
    }
    Ok(())
}
