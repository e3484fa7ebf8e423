//! `swarm world` and `swarm agent`: the processes `swarm run` starts, run by hand.

use std::path::{Path, PathBuf};

use anyhow::Context;
use swarm_schemas::Scenario;

use std::time::Duration;

use swarm_ipc::agent_process::{AgentOptions, run_agents};
use swarm_ipc::world_process::{DEFAULT_DEADLINE, WorldOptions, run_world};
use swarm_ipc::{RunId, WaitStrategy};
use swarm_world::Clock;

use crate::run::ClockArg;
use swarm_supervisor::agent_link::{self};
use swarm_supervisor::exit_codes;
use swarm_supervisor::overrides::positive;

#[derive(Debug, clap::Args)]
pub struct WorldArgs {
    /// The run id `swarm run` chose.
    #[arg(long, value_name = "ID")]
    pub run: String,
    /// The scenario file of the run.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    #[arg(long, value_enum, default_value_t = ClockArg::Lockstep)]
    pub clock: ClockArg,
    /// Simulated seconds per wall-clock second (realtime clock only).
    #[arg(long, value_name = "X", value_parser = positive, default_value_t = 1.0)]
    pub speed: f64,
    /// Lockstep wait for an agent's command.
    #[arg(long, value_name = "SECONDS", value_parser = positive, default_value_t = DEFAULT_DEADLINE.as_secs_f64())]
    pub deadline: f64,
    /// How to wait for messages: event, spin[:DURATION] or yield (see `swarm run --help`).
    #[arg(long, value_name = "STRATEGY", default_value = "event", value_parser = WaitStrategy::parse)]
    pub wait: WaitStrategy,
    /// Vehicle ID's agent is started by hand and may not count its answers in the lockstep
    /// tally (a program in another language that only notifies), so the world does not
    /// await its count (repeatable; `swarm run --manual-agent` passes it).
    #[arg(long, value_name = "ID")]
    pub manual_agent: Vec<u32>,
    /// Hold a gateway for agents over Zenoh, listening on ENDPOINT (`swarm run
    /// --transport zenoh` passes it, with the options below).
    #[arg(long, value_name = "ENDPOINT", requires = "keys")]
    pub gateway: Option<String>,
    /// With --gateway: the run's key directory (OUT/keys), whom the gateway admits.
    #[arg(long, value_name = "DIR", requires = "gateway")]
    pub keys: Option<PathBuf>,
    /// With --gateway tls/…: the gateway's certificate (PEM).
    #[arg(long, value_name = "FILE", requires_all = ["gateway", "tls_key"])]
    pub tls_cert: Option<PathBuf>,
    /// With --tls-cert: its private key (PEM).
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// With --gateway beyond the loopback: listen without TLS.
    #[arg(long, requires = "gateway")]
    pub insecure: bool,
}

#[derive(Debug, clap::Args)]
pub struct AgentArgs {
    /// The run id `swarm run` chose.
    #[arg(long, value_name = "ID", required_unless_present = "connect")]
    pub run: Option<String>,
    /// The vehicle this agent controls (the first of them, with --count).
    #[arg(long, value_name = "N")]
    pub id: u32,
    /// Control the vehicles N to N + K - 1 in this one process, each with its own node
    /// and services (`swarm run --agents-per-process`).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub count: u32,
    /// The scenario file of the run.
    #[arg(long, value_name = "FILE", required_unless_present = "connect")]
    pub scenario: Option<PathBuf>,
    /// How to wait for messages: event, spin[:DURATION] or yield (see `swarm run --help`).
    #[arg(long, value_name = "STRATEGY", default_value = "event", value_parser = WaitStrategy::parse)]
    pub wait: WaitStrategy,
    /// Join the run over Zenoh through the world's gateway at ENDPOINT (`tcp/HOST:PORT`,
    /// `HOST:PORT` or `HOST`; `swarm run --transport zenoh` prints it), from this or
    /// another computer. The gateway sends the scenario: no --scenario; --run, if
    /// given, makes sure it is that run.
    #[arg(
        long,
        value_name = "ENDPOINT",
        conflicts_with = "scenario",
        requires = "key"
    )]
    pub connect: Option<String>,
    /// With --connect: the vehicle's key for this run, `OUT/keys/vehicle-N.key` of the
    /// `swarm run` (copy it to the agent's computer; only its owner may read it).
    #[arg(long, value_name = "FILE", requires = "connect")]
    pub key: Option<PathBuf>,
    /// With --connect tls/…: the CA certificate (PEM) that signed the gateway's.
    #[arg(long, value_name = "FILE", requires = "connect")]
    pub tls_ca: Option<PathBuf>,
}

pub(crate) fn load_run(run: &str, scenario: &Path) -> anyhow::Result<(RunId, Scenario)> {
    let run = RunId::new(run).map_err(|e| anyhow::anyhow!("--run {run}: {e}"))?;
    Ok((run, Scenario::load(scenario)?))
}

pub(crate) fn world(args: &WorldArgs) -> anyhow::Result<i32> {
    let (run, scenario) = load_run(&args.run, &args.scenario)?;
    let clock = match args.clock {
        ClockArg::Lockstep => Clock::Lockstep,
        ClockArg::Realtime => Clock::Realtime { speed: args.speed },
    };
    let options = WorldOptions {
        clock,
        deadline: Duration::from_secs_f64(args.deadline),
        wait: args.wait,
        // Neither a hand-started agent nor an [external] program need count its answer
        // in the lockstep tally (a program in another language only notifies).
        manual_agents: (0..scenario.fleet.count)
            .filter(|&v| {
                args.manual_agent.contains(&(v as u32))
                    || scenario.external.as_ref().is_some_and(|e| e.flies(v))
            })
            .count(),
        ..WorldOptions::default()
    };
    let gateway = match (&args.gateway, &args.keys) {
        (Some(listen), Some(keys)) => {
            let setup = agent_link::GatewaySetup {
                listen,
                keys,
                tls: args.tls_cert.as_deref().zip(args.tls_key.as_deref()),
                insecure: args.insecure,
            };
            Some(agent_link::Gateway::start(
                &scenario, &run, &setup, args.wait,
            )?)
        }
        _ => None,
    };
    let ran = run_world(&scenario, &run, &options).with_context(|| format!("world of run {run}"));
    if let Some(gateway) = gateway {
        gateway.finish()?;
    }
    ran?;
    Ok(exit_codes::OK)
}

pub(crate) fn agent(args: &AgentArgs) -> anyhow::Result<i32> {
    if let Some(connect) = &args.connect {
        if args.count > 1 {
            anyhow::bail!("--connect runs one vehicle's agent: no --count");
        }
        let Some(key) = &args.key else {
            anyhow::bail!("--connect needs --key: the vehicle's key file of the run");
        };
        let setup = agent_link::RemoteAgentSetup {
            connect,
            run: args.run.as_deref(),
            key,
            root_ca: args.tls_ca.as_deref(),
        };
        agent_link::run_remote_agent(args.id, &setup)?;
        return Ok(exit_codes::OK);
    }
    let (Some(run), Some(scenario)) = (&args.run, &args.scenario) else {
        anyhow::bail!("swarm agent needs --run and --scenario, or --connect");
    };
    let (run, scenario) = load_run(run, scenario)?;
    let last = u64::from(args.id) + u64::from(args.count) - 1;
    if last >= scenario.fleet.count as u64 {
        anyhow::bail!(
            "--id {} --count {}: the scenario has vehicles 0 to {}",
            args.id,
            args.count,
            scenario.fleet.count - 1
        );
    }
    let ids = args.id..args.id + args.count;
    let label = match args.count {
        1 => format!("agent {}", args.id),
        _ => format!("agents {} to {last}", args.id),
    };
    let options = AgentOptions {
        wait: args.wait,
        ..AgentOptions::default()
    };
    run_agents(&scenario, &run, ids, &options).with_context(|| format!("{label} of run {run}"))?;
    Ok(exit_codes::OK)
}
