//! Starting the processes of a run: the world and one agent per vehicle (or the command
//! line that starts a manual agent), each with its log file.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use swarm_ipc::{RunId, WaitStrategy};
use swarm_schemas::scenario::External;
use swarm_schemas::scenario::external::id_list;
use swarm_world::Clock;

use super::{Options, RunError};
use crate::agent_link::{AgentLink, key_file, keys_dir};
use crate::launch::{Children, ProcessKind};

/// What starting a run's processes needs: where the run's files are, its options, and
/// which vehicles fly a program of the user's (`[external]`).
pub(super) struct Launcher<'a> {
    /// This `swarm` executable: the world's and the built-in agents' program.
    pub exe: PathBuf,
    pub run: &'a RunId,
    /// `out/scenario.toml`, what the children load.
    pub scenario_file: &'a Path,
    /// The run's output directory.
    pub out: &'a Path,
    /// `out/logs`.
    pub logs: &'a Path,
    pub options: &'a Options,
    pub external: Option<&'a External>,
}

impl Launcher<'_> {
    /// Starts the world and every agent not in `options.manual_agents`,
    /// `options.agents_per_process` vehicles to a process (a group of external vehicles
    /// in one run of their program), their output in `logs/<process>.log`.
    pub(super) fn spawn(&self, children: &mut Children, count: usize) -> Result<(), RunError> {
        let options = self.options;
        let log = |kind: ProcessKind| log_file(self.logs, kind, false);
        let mut world = Command::new(&self.exe);
        world
            .args(["world", "--run", self.run.as_str(), "--scenario"])
            .arg(self.scenario_file)
            .args(["--deadline", &options.deadline.as_secs_f64().to_string()]);
        if let Clock::Realtime { speed } = options.clock {
            world.args(["--clock", "realtime", "--speed", &speed.to_string()]);
        }
        for id in &options.manual_agents {
            world.args(["--manual-agent", &id.to_string()]);
        }
        if let AgentLink::Zenoh {
            endpoint,
            tls,
            insecure,
        } = &options.agent_link
        {
            world
                .args(["--gateway", endpoint])
                .arg("--keys")
                .arg(keys_dir(self.out));
            if let Some(tls) = tls {
                world.arg("--tls-cert").arg(&tls.certificate);
                world.arg("--tls-key").arg(&tls.private_key);
            }
            if *insecure {
                world.arg("--insecure");
            }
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
                let agent = self.agent_command(kind);
                eprintln!(
                    "start agent {first} yourself: {} {}",
                    agent.get_program().to_string_lossy(),
                    agent
                        .get_args()
                        .map(|a| a.to_string_lossy())
                        .collect::<Vec<_>>()
                        .join(" ")
                );
                continue;
            }
            self.spawn_agent(children, kind, false)?;
        }
        Ok(())
    }

    /// Starts the agent process `kind`; its output goes to its log in `logs`, after what
    /// an earlier process of the same agent wrote there if `append` (a restart after it
    /// died).
    pub(super) fn spawn_agent(
        &self,
        children: &mut Children,
        kind: ProcessKind,
        append: bool,
    ) -> Result<(), RunError> {
        let mut agent = self.agent_command(kind);
        agent
            .stdin(Stdio::null())
            .stdout(log_file(self.logs, kind, append)?)
            .stderr(log_file(self.logs, kind, append)?);
        children.spawn(kind, agent, self.options.rt_priority)?;
        Ok(())
    }

    /// The command of the agent process `kind`: the user's program for an external
    /// vehicle, else `swarm agent`.
    fn agent_command(&self, kind: ProcessKind) -> Command {
        let vehicles = kind.vehicles();
        // A group is all external or all built-in (`supervise::run` checks).
        match self.external.filter(|e| e.flies(vehicles.start as usize)) {
            Some(external) => self.external_command(external, vehicles),
            None => {
                let mut agent = agent_args(
                    Command::new(&self.exe),
                    self.run,
                    kind,
                    self.scenario_file,
                    &self.options.agent_link,
                    &keys_dir(self.out),
                );
                wait_arg(&mut agent, self.options);
                agent
            }
        }
    }

    /// `[external] command` for the vehicles `ids` (one, or a group), its placeholders
    /// replaced, with the same in the environment: the contract of
    /// docs/external-agents.md.
    fn external_command(&self, external: &External, ids: std::ops::Range<u32>) -> Command {
        let scenario = self.scenario_file.to_string_lossy();
        let out = self.out.to_string_lossy();
        let words = external.command_for(ids.clone(), self.run.as_str(), &scenario, &out);
        let mut command = Command::new(&words[0]);
        command
            .args(&words[1..])
            .env("SWARM_VEHICLE", ids.start.to_string())
            .env("SWARM_VEHICLES", id_list(ids))
            .env("SWARM_RUN", self.run.as_str())
            .env("SWARM_SCENARIO", self.scenario_file)
            .env("SWARM_OUT", self.out)
            .env("SWARM_WAIT", self.options.wait.to_string());
        // The Python package asks the binary for the run's iceoryx2 configuration.
        command.env("SWARM_BIN", &self.exe);
        command
    }
}

/// `swarm agent` for the vehicles of `kind`.
fn agent_args(
    mut agent: Command,
    run: &RunId,
    kind: ProcessKind,
    scenario_file: &Path,
    link: &AgentLink,
    keys: &Path,
) -> Command {
    let vehicles = kind.vehicles();
    if let AgentLink::Zenoh { endpoint, tls, .. } = link {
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
        agent.arg("--key").arg(key_file(keys, vehicles.start));
        if let Some(tls) = tls {
            agent.arg("--tls-ca").arg(&tls.root_ca);
        }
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
