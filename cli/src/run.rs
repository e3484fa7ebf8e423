//! `swarm run`: its arguments, and the handler that plans the run (overrides, clock,
//! transport, recording), runs it in-process or as processes and writes its outputs.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use swarm_schemas::summary::Summary;

use std::time::Duration;

use swarm_ipc::WaitStrategy;
use swarm_ipc::world_process::DEFAULT_DEADLINE;
use swarm_world::Clock;

use crate::terminal_summary::print_summary;
use swarm_recorder::live::{LiveAddr, LiveServer};
use swarm_recorder::{RecordOptions, TopicSet};
use swarm_supervisor::agent_link::{self, AgentLink, TlsFiles};
use swarm_supervisor::exit_codes;
use swarm_supervisor::in_process;
use swarm_supervisor::overrides::{Overrides, positive};
use swarm_supervisor::progress::Bar;
use swarm_supervisor::supervise;

/// How simulated time advances in a multi-process run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ClockArg {
    /// The world waits for every agent's command before each step: reproducible bit for
    /// bit, as fast as the processes allow.
    Lockstep,
    /// The world runs on the wall clock (times --speed) and applies commands as they
    /// arrive; late and missing commands are counted.
    Realtime,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// Directory for the outputs (default: `out/<scenario name>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// How simulated time advances.
    #[arg(long, value_enum, default_value_t = ClockArg::Lockstep)]
    pub clock: ClockArg,
    /// Simulated seconds per wall-clock second (realtime clock only).
    #[arg(long, value_name = "X", value_parser = positive)]
    pub speed: Option<f64>,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Run world and agents in this one process, without IPC (no run.mcap).
    #[arg(long, conflicts_with_all = ["speed", "manual_agent"])]
    pub in_process: bool,
    /// Wall-clock time the lockstep world waits for an agent's command before it
    /// declares the agent lost and goes on without it.
    #[arg(long, value_name = "SECONDS", value_parser = positive, default_value_t = DEFAULT_DEADLINE.as_secs_f64())]
    pub deadline: f64,
    /// Do not start the agent of vehicle ID; print the command that starts it, for a
    /// terminal of its own (repeatable).
    #[arg(long, value_name = "ID")]
    pub manual_agent: Vec<u32>,
    /// Run the world and agent processes under the SCHED_FIFO real-time policy at this
    /// priority (1–99), for realtime runs on a loaded machine; needs CAP_SYS_NICE or an
    /// RLIMIT_RTPRIO at least as high. The supervisor keeps the normal policy.
    #[arg(long, value_name = "PRIORITY", conflicts_with = "in_process",
          value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// What run.mcap records: `all`, `none` (no run.mcap at all) or a comma-separated
    /// list of topics, with or without the slash: /frame, /tf, /safety, /metrics,
    /// /command, /command_sent, /telemetry, /events, /log, /scene, /truth, /beacon, /comm
    /// (docs/topics.md has every field).
    ///
    /// Every topic is protobuf with its descriptor in the file. /frame has every frame,
    /// bit for bit, whatever the options; the per-tick topics are sampled unless
    /// --full-rate (see --sample-rate, --tf-rate). `--record frame,tf,scene,events,log`
    /// keeps the trajectories and the 3D view.
    #[arg(long, value_name = "TOPICS", default_value = "all", conflicts_with = "in_process",
          value_parser = TopicSet::parse)]
    pub record: TopicSet,
    /// /tf messages (the 3D view's vehicle poses) per simulated second. /frame keeps every
    /// frame whatever the rate; a rate at or above the control rate puts every frame on /tf.
    #[arg(long, value_name = "HZ", value_parser = positive, conflicts_with = "in_process",
          default_value_t = RecordOptions::DEFAULT_TF_RATE_HZ)]
    pub tf_rate: f64,
    /// /telemetry, /command and /command_sent: ticks recorded per simulated second (every
    /// round(control rate / HZ)-th tick, from tick 0, with every agent's telemetry and
    /// command of that tick, sent and applied). At every tick these are most of the file
    /// (c1-goal: 26 of 43 MB); `swarm verify` and `swarm replay --agent` compute them
    /// again from /frame. /safety is kept at 50 Hz and at every frame with a new
    /// collision; a rate at or above the control rate keeps every tick.
    #[arg(long, value_name = "HZ", value_parser = positive, conflicts_with = "in_process",
          default_value_t = RecordOptions::DEFAULT_SAMPLE_RATE_HZ)]
    pub sample_rate: f64,
    /// Record every message of every topic: /telemetry, /command, /command_sent and
    /// /safety at every tick, /tf at every frame (c1-goal: 46 MB instead of 16 MB).
    #[arg(long, conflicts_with_all = ["in_process", "sample_rate", "tf_rate"])]
    pub full_rate: bool,
    /// Start an agent whose process dies before the end again, at most N times per agent
    /// (3 when N is left out). The new process rejoins its vehicle at the next frame it
    /// reads; each restart, how the dead process ended and how long the vehicle went
    /// without a command are in summary.json (`agents[].restarts`), on /events and in
    /// the terminal. A restarted agent that then completes counts as completed. Without
    /// the option a dead agent stays dead: its motors are cut and the run exits 1.
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "3",
          conflicts_with = "in_process")]
    pub restart_agents: Option<u32>,
    /// Run the agents of K vehicles in each agent process (the last may have fewer),
    /// for fleets larger than the cores can wake every tick. Each vehicle keeps its own
    /// ports, sensing and controller, so the world and the results are the same as with
    /// one process per vehicle (the default); the process sleeps and wakes once per
    /// frame for all of them, and a restart (--restart-agents) restarts all of them.
    #[arg(long, value_name = "K", default_value_t = 1, conflicts_with_all = ["in_process", "manual_agent"],
          value_parser = clap::value_parser!(u32).range(1..))]
    pub agents_per_process: u32,
    /// How the world and the agents wait for each other's messages:
    /// `event` (the default) sleeps until notified, using no CPU while it waits;
    /// `spin` or `spin:DURATION` (e.g. `spin:20us`, default 50µs, at most 10ms) polls for
    /// that long first and then sleeps, which saves the wake-up of a message that comes
    /// within it; `yield` polls without ever sleeping. Polling pays only when every
    /// process has a core of its own: on a machine with fewer cores than processes it
    /// takes the CPU the others need. Results are the same with every strategy.
    #[arg(long, value_name = "STRATEGY", default_value = "event", conflicts_with = "in_process",
          value_parser = WaitStrategy::parse)]
    pub wait: WaitStrategy,
    /// How the agents reach the world: `iceoryx2` (shared memory; every process on this
    /// machine) or `zenoh`: the world's process holds a gateway that the agents join over
    /// Zenoh (TCP), so an agent may run on another computer (`--manual-agent ID` prints
    /// its `swarm agent --id ID --connect ENDPOINT`). The run, its recording and its
    /// results are the same; a lockstep run has the same trajectories bit for bit. Needs
    /// a swarm built with the `zenoh` cargo feature.
    #[arg(long, value_enum, default_value_t = AgentTransportArg::Iceoryx2,
          conflicts_with_all = ["in_process", "agents_per_process"])]
    pub transport: AgentTransportArg,
    /// With --transport zenoh: where the gateway listens, e.g. `tls/0.0.0.0:7447` for
    /// agents on other computers (with --tls-cert, --tls-key, --tls-ca; `HOST:PORT` and
    /// `HOST` are read as TCP, port 7447, which beyond the loopback also needs
    /// --insecure). Default: a free port on the loopback interface. Every vehicle gets a
    /// key of its own in OUT/keys/; the gateway admits only sessions with a vehicle's key
    /// and forwards vehicle N's commands only with vehicle N's (docs/multi-host.md).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Option<String>,
    /// With --listen tls/…: the gateway's certificate (PEM, the chain up to the CA); it
    /// must name the address the agents connect to (this machine's agents: 127.0.0.1).
    #[arg(long, value_name = "FILE", requires_all = ["listen", "tls_key", "tls_ca"])]
    pub tls_cert: Option<PathBuf>,
    /// With --tls-cert: its private key (PEM).
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    pub tls_key: Option<PathBuf>,
    /// With --tls-cert: the CA certificate (PEM) that signed it, which the agents trust.
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    pub tls_ca: Option<PathBuf>,
    /// With --listen on anything but the loopback: listen there without TLS, so that
    /// anyone on the path can read the vehicles' keys (and then command them). Only on a
    /// network you trust.
    #[arg(long, requires = "listen")]
    pub insecure: bool,
    /// Serve the run live to the Foxglove app while it runs, over the Foxglove WebSocket
    /// protocol on ADDR (HOST:PORT, default 127.0.0.1:8765; port 0 picks a free port):
    /// every topic of run.mcap, whatever --record keeps, at the file's rates (/tf at
    /// --tf-rate, the sampled topics at --sample-rate, or all at --full-rate).
    ///
    /// The address is printed at the start: open it in Foxglove (Open connection →
    /// Foxglove WebSocket) with the layout docs/foxglove-layout.json. A port in use is an
    /// error before the run starts. The server never holds the run back: a client that
    /// falls behind loses messages, and with no client connected nothing is sent. Needs a
    /// swarm built with the `live` cargo feature (`--features live`, off by default).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = swarm_recorder::live::DEFAULT_ADDR,
          value_parser = LiveAddr::parse, conflicts_with = "in_process")]
    pub live: Option<LiveAddr>,
    /// Print nothing but errors: no progress bar, no summary (the exit code and
    /// DIR/summary.json say how the run went). For scripts.
    #[arg(long, short, conflicts_with = "json")]
    pub quiet: bool,
    /// Print the summary as JSON on stdout (what DIR/summary.json holds) instead of the
    /// text, and no progress bar. For scripts: `swarm run FILE --json | jq .collisions`.
    #[arg(long)]
    pub json: bool,
}

/// How the agents of `swarm run` reach the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AgentTransportArg {
    /// Shared memory, every process on this machine.
    Iceoryx2,
    /// Zenoh over TCP, through a gateway in the world's process.
    Zenoh,
}

pub(crate) fn run(args: &RunArgs) -> anyhow::Result<i32> {
    if args.speed.is_some() && args.clock != ClockArg::Realtime {
        anyhow::bail!("--speed sets the pace of the realtime clock (hint: add --clock realtime)");
    }
    let scenario = args.overrides.load(&args.scenario)?;
    if args.in_process && scenario.external.is_some() {
        anyhow::bail!(
            "the scenario's [external] vehicles are programs of their own, a process each: \
             they do not fly in-process (hint: drop --in-process)"
        );
    }
    if let Some(&id) = args
        .manual_agent
        .iter()
        .find(|&&id| id as usize >= scenario.fleet.count)
    {
        anyhow::bail!(
            "--manual-agent {id}: the scenario has vehicles 0 to {}",
            scenario.fleet.count - 1
        );
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scenario.name));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create output directory {}", out.display()))?;
    // Held until this run ends: a second run into the same directory refuses.
    let _held = swarm_supervisor::output_lock::OutputLock::take(&out)?;
    // An earlier run's summary would stand beside this run's recording if this one
    // cannot write its own (a full disk).
    match std::fs::remove_file(out.join("summary.json")) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(e).with_context(|| {
                format!(
                    "cannot remove the earlier {}",
                    out.join("summary.json").display()
                )
            });
        }
        _ => {}
    }
    let live = match &args.live {
        Some(addr) => {
            let server = LiveServer::start(addr, swarm_recorder::live::run_channels())?;
            eprintln!("{}", swarm_recorder::live::announcement(server.url()));
            Some(server)
        }
        None => None,
    };

    let mut bar = if args.quiet || args.json {
        Bar::hidden()
    } else {
        Bar::new(scenario.timing.ticks(), scenario.timing.control_period_s)
    };
    let print = if args.quiet {
        Print::Nothing
    } else if args.json {
        Print::Json
    } else {
        Print::Text
    };
    let summary = if args.in_process {
        in_process::run(&scenario, &mut bar)
    } else {
        let clock = match args.clock {
            ClockArg::Lockstep => Clock::Lockstep,
            ClockArg::Realtime => Clock::Realtime {
                speed: args.speed.unwrap_or(1.0),
            },
        };
        if let Some(priority) = args.rt_priority {
            swarm_supervisor::rt_priority::check(priority)?;
        }
        let agent_link = match (args.transport, &args.listen) {
            (AgentTransportArg::Iceoryx2, None) => AgentLink::Iceoryx2,
            (AgentTransportArg::Iceoryx2, Some(_)) => {
                anyhow::bail!(
                    "--listen is where the Zenoh gateway listens (hint: add --transport zenoh)"
                )
            }
            (AgentTransportArg::Zenoh, listen) => {
                agent_link::require_zenoh()?;
                let tls = match (&args.tls_cert, &args.tls_key, &args.tls_ca) {
                    (Some(certificate), Some(private_key), Some(root_ca)) => Some(TlsFiles {
                        certificate: std::path::absolute(certificate)?,
                        private_key: std::path::absolute(private_key)?,
                        root_ca: std::path::absolute(root_ca)?,
                    }),
                    _ => None,
                };
                let endpoint = match listen {
                    Some(listen) => {
                        agent_link::check_listen(listen, tls.is_some(), args.insecure)
                            .map_err(anyhow::Error::msg)?;
                        listen.clone()
                    }
                    None => agent_link::free_endpoint()?,
                };
                AgentLink::Zenoh {
                    endpoint,
                    tls,
                    insecure: args.insecure,
                }
            }
        };
        let options = supervise::Options {
            clock,
            deadline: Duration::from_secs_f64(args.deadline),
            manual_agents: args.manual_agent.clone(),
            rt_priority: args.rt_priority,
            record: {
                let record = RecordOptions {
                    topics: args.record,
                    tf_rate_hz: args.tf_rate,
                    sample_rate_hz: Some(args.sample_rate),
                    live: live.clone(),
                    ..RecordOptions::default()
                };
                if args.full_rate {
                    record.full_rate()
                } else {
                    record
                }
            },
            restart_agents: args.restart_agents.unwrap_or(0),
            agents_per_process: args.agents_per_process,
            wait: args.wait,
            agent_link,
        };
        match supervise::run(&scenario, &out, &options, &mut bar) {
            Ok(summary) => summary,
            // The run failed, but what it observed until then is written all the same.
            Err(supervise::RunError::Ended { why, out, summary }) => {
                bar.finish();
                let written = write_outputs(&summary, &out, print);
                let why = format!("{why} (what was recorded is in {})", out.display());
                return Err(match written {
                    Ok(()) => anyhow::anyhow!(why),
                    Err(e) => e.context(why),
                });
            }
            Err(e) => return Err(e.into()),
        }
    };
    bar.finish();
    write_outputs(&summary, &out, print)?;
    Ok(exit_codes::for_summary(&summary))
}

/// What `swarm run` prints of its summary.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Print {
    Text,
    Json,
    Nothing,
}

/// Prints the summary and writes `out/summary.json` (whole or not at all: through a
/// temporary file and a rename, so a full disk leaves no truncated summary).
pub(crate) fn write_outputs(summary: &Summary, out: &Path, print: Print) -> anyhow::Result<()> {
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(summary)? + "\n";
    let printed = match print {
        Print::Text => print_summary(summary, out),
        Print::Json => std::io::stdout().lock().write_all(json.as_bytes()),
        Print::Nothing => Ok(()),
    };
    let partial = out.join("summary.json.partial");
    let written = std::fs::write(&partial, &json).and_then(|()| std::fs::rename(&partial, &path));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written.with_context(|| format!("cannot write {}", path.display()))?;
    // A reader that went away (`swarm run … | head`) is no error of the run.
    match printed {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
