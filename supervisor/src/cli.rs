//! The `swarm` command line: what a user types, and what each subcommand does with it.
//! Arguments are only parsed here; scenarios are loaded after parsing, so `--help` works
//! whatever state a scenario file is in.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Parser, Subcommand};
use swarm_schemas::Scenario;
use swarm_schemas::summary::{Summary, SwarmMetrics, VehicleChannel};

use std::time::Duration;

use swarm_agent::node::{AgentOptions, run_agents};
use swarm_agent::udp::{UdpAgentOptions, run_udp_agent};
use swarm_schemas::datagram::UdpWait;
use swarm_schemas::services::{RunId, WaitStrategy};
use swarm_world::Clock;
use swarm_world::node::{DEFAULT_DEADLINE, WorldOptions, run_world};

use crate::agent_link::{self, AgentLink};
use crate::bench;
use crate::clean::{self, Report};
use crate::exit_codes;
use crate::figures;
use crate::in_process;
use crate::live::{self, LiveAddr, LiveServer};
use crate::overrides::{LinkChannel, Overrides, non_negative, positive};
use crate::progress::Bar;
use crate::recorder::{self, RecordOptions, Recovery, TopicSet};
use crate::replay;
use crate::supervise;
use crate::sweep::{self, grid, record::Runner};
use crate::verify;

/// Formation control of underactuated quadrotors, one process per vehicle.
///
/// A scenario file (TOML, see scenarios/) describes the vehicles, the reference, the
/// controller and its gains, the safety and sensing radii and the timing. Units are SI,
/// the earth frame is NED (z down: an altitude of 10 m is z = -10).
///
/// `swarm run scenarios/c1-goal.toml` flies one and writes out/c1-goal/; `swarm report
/// out/c1-goal` then draws its figures into out/c1-goal/report/ (open index.html).
#[derive(Debug, Parser)]
#[command(name = "swarm", version)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario: the world and one agent per vehicle as separate processes (a
    /// few vehicles to a process with --agents-per-process, or all in this process with
    /// --in-process), then write DIR/summary.json and DIR/run.mcap.
    ///
    /// Exit code 0: the run completed without collision or crash; 2: it completed, but
    /// two vehicles came closer than the safety radius or a vehicle crashed (hit the
    /// ground faster than `crash.landing_speed_m_s`, tipped past 90° or left
    /// `crash.bounds_m`); 1: error, an agent died or the run was interrupted (the outputs
    /// are still written); 3: it completed, but not in lockstep: an agent missed the
    /// lockstep deadline and the world went on without it, so the run depends on the
    /// machine's timing and does not repeat bit for bit.
    Run(RunArgs),
    /// Check scenario files without running them; report every problem found.
    Check {
        /// Scenario files to check.
        #[arg(required = true, value_name = "SCENARIO")]
        scenarios: Vec<PathBuf>,
    },
    /// Measure lockstep ticks per second, one process per vehicle against all in one
    /// process, for fleets of several sizes built from SCENARIO (side by side, one run).
    ///
    /// The processes talk over iceoryx2 (the runtime of `swarm run`, recording nothing),
    /// over UDP loopback sockets (a baseline, each wait strategy a row; its final states
    /// must equal the in-process run's bit for bit) or both (--transport). Prints a row
    /// per run and writes DIR/bench.json (every row, the core count, the commit),
    /// DIR/bench.png (ticks/s against fleet size, log-log) and DIR/bench.md (the table).
    /// Exit code 0; 1: error, or a UDP run that differs from the in-process run.
    ///
    /// With --clock realtime it measures instead how well the realtime clock keeps its
    /// deadlines: per fleet size, a timer probe (a thread sleeping to due times one
    /// control period apart, the machine's floor) and then `swarm run --clock realtime`
    /// (recording nothing) with its missing and late commands, command age and how late
    /// the world published its frames; writes DIR/realtime.json and DIR/realtime.md.
    Bench(BenchArgs),
    /// Run a scenario over a grid of link latencies, jitters, losses and seeds, and write
    /// a CSV row per run, sweep.json and heat maps.
    ///
    /// The grid is the cartesian product of the lists given; an axis not given is the
    /// scenario's own setting. Each point is the scenario with `--latency`, `--jitter`,
    /// `--loss` and `--seed` overrides, validated as `swarm run` validates them. Writes
    /// DIR/results.csv (one row per run in grid order: latency_s, jitter_s, loss, seed,
    /// min_distance_m, collisions, crashed, final_error_max_m, final_error_mean_m, ok),
    /// DIR/sweep.json (the grid, the command line, aggregates per cell over the seeds,
    /// and `totals`) and DIR/min_distance.png, DIR/final_error.png (latency × loss). A run
    /// is ok if no two vehicles came closer than the safety radius, every agent completed
    /// (`crashed` counts those that did not, a crashed or diverged vehicle included) and
    /// the worst final position error is within the scenario's
    /// `expect.final_position_error_m`. The sweep ends with the share of all its runs
    /// collision-free, crash-free, converged (that error within expect) and ok, each with
    /// its count and 95 % Wilson interval (`totals` in sweep.json): a Monte-Carlo over
    /// `--seeds` of a scenario with random starts or a random formation.
    ///
    /// Exit code 0: every run finished, whatever its outcome (the CSV says which are ok);
    /// 1: error.
    #[command(after_help = SHARDS_HELP)]
    Sweep(SweepArgs),
    /// Draw the figures of a recorded run, and a page that shows them with its summary.
    ///
    /// Reads RUN.mcap, or DIR/run.mcap, and writes into report/ beside it (or --out DIR)
    /// PNG figures: trajectories_top.png (north/east) and trajectories_3d.png (altitude
    /// up), with starts and goals (or the reference paths, where they move);
    /// position_error.png and heading_error.png per vehicle over time; min_distance.png,
    /// the closest pair against the safety radius; swarm_metrics.png, the fleet's order,
    /// sensing-graph connectivity and nearest-neighbour distance; for controllers that estimate them,
    /// velocity_estimate.png, velocity_disturbance.png, angular_disturbance.png (against
    /// the truth) and adaptive_parameters.png (1/m, 1/J); with a `[comm]` table,
    /// comm_ages.png (age and share dropped per vehicle and channel). index.html shows
    /// them all with the outcome from summary.json beside the recording, when there is
    /// one.
    ///
    /// An unfinished recording (its run was killed) is refused: `swarm recover` it first.
    /// Exit code 0: the report is written; 1: error.
    Report(ReportArgs),
    /// Make the recording of a killed run readable: rebuild a complete MCAP file from the
    /// intact chunks of FILE.
    ///
    /// A supervisor killed outright (SIGKILL, out of memory) leaves a run.mcap without
    /// summary or footer, which most MCAP readers refuse. The rebuilt file has them, and
    /// its chunk indexes and statistics, anew. Every chunk closed until the kill is intact; the recorder closes one at least every half second, so the rebuilt file
    /// lacks at most about the last half second of the run. The report says how many bytes
    /// were dropped (the chunk the writer had open, and any damaged chunk) and how many
    /// messages were kept, over which time range.
    ///
    /// Without --out FILE is replaced (through a temporary file and a rename) and the
    /// original kept beside it as FILE.damaged. A complete file is left as it is, so
    /// running it twice changes nothing. Exit code 0: FILE was rebuilt or is complete;
    /// 1: error.
    Recover(RecoverArgs),
    /// List the live runs, or the iceoryx2 services of one live run (name, pattern,
    /// payload type and QoS, attached nodes), and point the iceoryx2 tools at it.
    ///
    /// Each run has an iceoryx2 configuration of its own, so `iox2 service list` started
    /// anywhere shows nothing of it. For RUN this writes the run's configuration as
    /// config/iceoryx2.toml in the run's directory, where iceoryx2 looks first, and prints
    /// the `cd DIR && iox2 service list` that shows the run (`iox2 node list`,
    /// `iox2 service details NAME` likewise). The run id is printed by `swarm run`'s
    /// progress line's run, by `--manual-agent`, and here without RUN. Reads only; exit
    /// code 0, or 1 for an unknown run.
    Services {
        /// The run id; without it, every live run of this user.
        #[arg(value_name = "RUN")]
        run: Option<String>,
        /// Write RUN's iceoryx2 configuration and print only its path, for a program that
        /// joins the run (the Python package's `swarm.live` and `swarm.agent`).
        #[arg(long, requires = "run")]
        config_path: bool,
    },
    /// Print the memory layout of every shared-memory message type as JSON: its iceoryx2
    /// type name, size and alignment, and each field's name, offset, size, element type
    /// and count, as this build lays them out. A reader in another language checks its
    /// structures against it (the Python package's tests do).
    WireLayout,
    /// Print the shell completion script for SHELL, e.g. `swarm completions bash >
    /// ~/.local/share/bash-completion/completions/swarm` (bash), or `swarm completions
    /// zsh > ~/.zfunc/_swarm` (zsh, with ~/.zfunc in fpath).
    Completions {
        #[arg(value_enum, value_name = "SHELL")]
        shell: clap_complete::Shell,
    },
    /// Re-run a recording's scenario in this process and compare every frame with the
    /// recorded one, bit for bit.
    ///
    /// The scenario, its overrides and its seed come from the recording; the re-run goes
    /// through the same scheduler, physics, sensing and controllers as the world and agent
    /// processes, so a lockstep run must come out identical. Prints the frames compared,
    /// the vehicles and the ticks; on a difference, the first one (tick, vehicle, field,
    /// recorded and re-run values) and the largest difference of each quantity over the
    /// run. Frames the recorder lost are counted, not compared.
    ///
    /// Two kinds of recording cannot be repeated exactly: a run on the realtime clock
    /// (commands took effect as they arrived on the wall clock), of which only the start
    /// is compared exactly, and a lockstep run whose agents missed their deadline (NOT
    /// LOCKSTEP, seen on /events), compared exactly up to the first miss. After that the
    /// re-run's deviation from the recording is shown over time, as information.
    ///
    /// Exit code 0: every frame identical; 1: a frame differs (or an error, e.g. an
    /// unfinished file: `swarm recover` it first); 3: the run cannot be repeated exactly
    /// and what can be compared is identical.
    Verify(VerifyArgs),
    /// Play a recording back: live, on the services of a new run, for any reader of a live
    /// run; or, with --agent ID, into one vehicle's agent of this build, open loop: a
    /// regression test of a controller.
    ///
    /// Without --agent the replay takes the world's place in a new run, whose id it
    /// prints: it publishes each recorded frame (with the beacons delivered in that tick
    /// and the world's truth) at the recorded rate × --speed, on the services a live run
    /// uses, and notifies `shutdown` at the end. An agent started by hand (`swarm agent
    /// --run ID --id N --scenario FILE`, printed), `swarm services ID`, `iox2` or a script
    /// can read it. A reader that falls behind loses frames rather than slowing the
    /// replay; --wait holds the first frame back until a reader is there. Exit code 0, or
    /// 1 when Ctrl-C stopped it (0 with --loop, which only Ctrl-C ends).
    ///
    /// --agent ID feeds vehicle ID's recorded perception to this build's agent: each
    /// recorded frame through the agent's own sensing layer, exactly as the agent process
    /// reads it, and for a follower the beacons the world delivered to it with that frame
    /// (/beacon). Each command the controller computes is compared, bit for bit, with the
    /// one the world applied for the same tick (/command, by the tick the command answers,
    /// however late a command link delivered it); ticks whose command was lost on its link
    /// or refused have none and are skipped. Prints the ticks compared, zero difference or
    /// the first divergence (tick, field, both values), and the largest absolute
    /// difference per field (thrust, vector x, y, z).
    ///
    /// A run with state channels ([comm.own_state], [comm.neighbour_state]) cannot be
    /// replayed exactly: its agents perceived delayed states that are not recorded, and
    /// the replay perceives the frames instead; it says so and still compares. It says so
    /// too for a realtime run (the replay steps only the frames the agent answered, those
    /// with a recorded command), an agent that missed its deadline, and frames the
    /// recorder lost.
    ///
    /// Exit code 0: every compared command identical; 1: a command differs, or an error.
    #[command(after_help = REPLAY_HELP)]
    Replay(ReplayArgs),
    /// Remove what killed runs left on this machine: iceoryx2 files in /dev/shm and
    /// directories in the temp dir.
    ///
    /// Only this tool's files are touched (`/dev/shm/sw<16 hex digits>_*`,
    /// `$TMPDIR/swarm-<16 hex digits>/`), only this user's, and only those of dead runs: a
    /// run whose supervisor, recorded in its directory, has exited (or, with none recorded,
    /// whose directory has not changed for 10 s) and of which no iceoryx2 node is alive.
    /// `swarm run` does the same before it starts. Names the unfinished recording of each
    /// dead run.
    ///
    /// Exit code 0: every dead run's files are removed (or, with --dry-run, could be);
    /// 1: some could not be.
    Clean {
        /// Say what would be removed, and remove nothing.
        #[arg(long)]
        dry_run: bool,
    },
    /// Run the world process of a run. `swarm run` starts it; run it by hand only to
    /// debug the world.
    World(WorldArgs),
    /// Run the agent process of one vehicle (or of --count vehicles). `swarm run` starts
    /// one per vehicle (or per --agents-per-process vehicles); with `swarm run
    /// --manual-agent ID` it prints this command for you to start by hand.
    Agent(AgentArgs),
    /// One vehicle's agent over UDP, for `swarm bench --transport udp`, which starts it.
    #[command(hide = true)]
    BenchUdpAgent(BenchUdpAgentArgs),
}

/// Which transports `swarm bench` measures beside the in-process runner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TransportArg {
    /// Shared memory: the runtime of `swarm run`.
    Iceoryx2,
    /// UDP loopback sockets, one per agent: a baseline.
    Udp,
    /// Zenoh over the loopback, through the world's gateway (`swarm run --transport
    /// zenoh`; a swarm built with the `zenoh` feature).
    Zenoh,
    /// Every one of them (Zenoh where built in).
    All,
}

/// How the UDP world and agents of `swarm bench` wait for a datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UdpWaitArg {
    /// A blocking recv with a timeout.
    Blocking,
    /// A non-blocking recv in a loop.
    BusyPoll,
    /// A non-blocking recv in a loop, yielding the core after each empty one.
    Yield,
    /// Each of them, one row apiece; busy-poll only where every process of the run has a
    /// core of its own (else it takes hours).
    All,
}

impl UdpWaitArg {
    fn waits(self) -> Vec<UdpWait> {
        match self {
            UdpWaitArg::Blocking => vec![UdpWait::Blocking],
            UdpWaitArg::BusyPoll => vec![UdpWait::BusyPoll],
            UdpWaitArg::Yield => vec![UdpWait::Yield],
            UdpWaitArg::All => UdpWait::ALL.to_vec(),
        }
    }
}

#[derive(Debug, clap::Args)]
pub struct BenchUdpAgentArgs {
    /// The vehicle this agent controls.
    #[arg(long, value_name = "N")]
    pub id: u32,
    /// The scenario file of the run.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// The world's socket.
    #[arg(long, value_name = "ADDRESS")]
    pub world: std::net::SocketAddr,
    #[arg(long, value_enum, default_value_t = UdpWaitArg::Blocking)]
    pub wait: UdpWaitArg,
}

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
    /// With --transport zenoh: where the gateway listens, e.g. `tcp/0.0.0.0:7447` for
    /// agents on other computers (`HOST:PORT` and `HOST` are read as TCP, port 7447).
    /// Default: a free port on the loopback interface.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Option<String>,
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
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = live::DEFAULT_ADDR,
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

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// The scenario whose fleet is resized.
    #[arg(value_name = "SCENARIO", default_value = "scenarios/c1-goal.toml")]
    pub scenario: PathBuf,
    /// Fleet sizes to measure [default: 1,12,50,100; with --clock realtime: 2,12].
    #[arg(long, value_name = "N,...", value_delimiter = ',', value_parser = fleet_size)]
    pub vehicles: Option<Vec<usize>>,
    /// `lockstep`: ticks per second against the in-process runner; `realtime`: missed
    /// deadlines of the realtime clock beside the machine's timer floor.
    #[arg(long, value_enum, default_value_t = ClockArg::Lockstep)]
    pub clock: ClockArg,
    /// With --clock realtime: simulated seconds per fleet size.
    #[arg(long, value_name = "SECONDS", value_parser = positive, default_value_t = 10.0,
          conflicts_with = "ticks")]
    pub seconds: f64,
    /// With --clock realtime: simulated seconds per wall-clock second.
    #[arg(long, value_name = "X", value_parser = positive, default_value_t = 1.0)]
    pub speed: f64,
    /// With --clock realtime: `swarm run --rt-priority` (SCHED_FIFO for world and agents).
    #[arg(long, value_name = "PRIORITY", value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// Control ticks per run.
    #[arg(long, value_name = "TICKS", default_value_t = 2000)]
    pub ticks: u64,
    /// Directory for the runs' outputs, bench.json and bench.png.
    #[arg(long, value_name = "DIR", default_value = "out/bench")]
    pub out: PathBuf,
    /// The multi-process transport measured beside the in-process runner: iceoryx2
    /// (shared memory, the runtime of `swarm run`), udp (a baseline: the same lockstep
    /// loop over UDP loopback sockets, one per agent, whose final states must equal the
    /// in-process run's bit for bit) or all.
    #[arg(long, value_enum, default_value_t = TransportArg::Iceoryx2)]
    pub transport: TransportArg,
    /// With udp: how world and agents wait for a datagram; all gives a row per strategy.
    #[arg(long, value_enum, default_value_t = UdpWaitArg::All)]
    pub udp_wait: UdpWaitArg,
    /// With iceoryx2: the wait strategies (`swarm run --wait`), a row each, e.g.
    /// `event,spin,yield`. With more than one, spin is skipped where there are more
    /// processes than cores (else it takes hours).
    #[arg(long, value_name = "STRATEGY,...", value_delimiter = ',', default_value = "event",
          value_parser = WaitStrategy::parse)]
    pub wait: Vec<WaitStrategy>,
    /// With iceoryx2: the groupings (`swarm run --agents-per-process`), a row each,
    /// e.g. `1,4`.
    #[arg(long, value_name = "K,...", value_delimiter = ',', default_value = "1",
          value_parser = clap::value_parser!(u32).range(1..))]
    pub agents_per_process: Vec<u32>,
}

const SHARDS_HELP: &str = r#"Sharding over a cluster:
  --shard I/N runs the points whose index modulo N is I and writes a partial directory
  (results.csv and sweep.json, no heat maps); `swarm sweep merge` joins the N parts into
  the directory the whole grid would have written, heat maps included.

  A Slurm job array with task ids 0 to N-1, `sbatch --array=0-9 sweep.sh`, whose
  sweep.sh runs
    swarm sweep scenarios/c1-goal.toml --latency 0,5ms,10ms,20ms --loss 0,0.1,0.3 \
      --seeds 1-10 --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT \
      --out results/shard-$SLURM_ARRAY_TASK_ID
  then, once every task has finished (e.g. sbatch --dependency=afterok:<job id>):
    swarm sweep merge results/shard-* --out results/c1-goal

  An indexed Kubernetes Job (completionMode: Indexed, completions: 10), every pod with
  the same volume at /results, whose container runs swarm with (Kubernetes expands
  $(VAR) in args)
    args: ["sweep", "scenarios/c1-goal.toml", "--latency", "0,5ms,10ms,20ms",
           "--loss", "0,0.1,0.3", "--seeds", "1-10",
           "--shard", "$(JOB_COMPLETION_INDEX)/10",
           "--out", "/results/shard-$(JOB_COMPLETION_INDEX)"]
  then: swarm sweep merge /results/shard-* --out /results/c1-goal"#;

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The scenario file.
    #[arg(value_name = "SCENARIO", required = true)]
    pub scenario: Option<PathBuf>,
    /// Latencies of every link of the `--links` channels, e.g. `0,2ms,5ms,10ms,20ms` (a
    /// bare number is seconds) [default: the scenario's].
    #[arg(long, value_name = "DURATION,...", value_parser = grid::duration_list)]
    pub latency: Option<grid::Levels>,
    /// Widths of a uniform jitter of every link of the `--links` channels, e.g. `0,1ms`
    /// [default: the scenario's].
    #[arg(long, value_name = "DURATION,...", value_parser = grid::duration_list)]
    pub jitter: Option<grid::Levels>,
    /// Loss probabilities of every link of the `--links` channels, e.g. `0,0.1,0.3`
    /// [default: the scenario's].
    #[arg(long, value_name = "P,...", value_parser = grid::probability_list)]
    pub loss: Option<grid::Levels>,
    /// The channels whose links `--latency`, `--jitter` and `--loss` set [default:
    /// command,beacon]; `own_state`, `neighbour_state` sweep the delay of what the agents
    /// perceive.
    #[arg(long, value_name = "CHANNEL,...", value_delimiter = ',')]
    pub links: Vec<LinkChannel>,
    /// Seeds: a range `1-10`, a list `1,4,7` or both `1-3,7` [default: the scenario's].
    #[arg(long, value_name = "SEEDS", value_parser = grid::seed_list)]
    pub seeds: Option<grid::Seeds>,
    /// Simulated time of each run instead of the scenario's duration.
    #[arg(long, value_name = "SECONDS", value_parser = positive)]
    pub duration: Option<f64>,
    /// In-process runs at once [default: the available parallelism].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Run each point as a multi-process lockstep run (world and agent processes), one
    /// at a time, each in `DIR/runs/<point>/` with its summary.json and run.mcap.
    #[arg(long, conflicts_with = "jobs")]
    pub processes: bool,
    /// Directory for the outputs (default: `out/sweep/<scenario name>`, a shard's in
    /// `shard-<I>-of-<N>/` under it).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only the points whose index modulo N is I (0-based), e.g. `0/4`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<grid::Shard>,
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Join the directories of a sweep's shards into one and draw its heat maps;
    /// results.csv is then exactly the one the unsharded sweep writes.
    Merge {
        /// The shards' output directories.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Directory for the merged outputs (default: `out/sweep/<scenario name>`).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The recording, e.g. out/c1-goal/run.mcap, or the run's directory, e.g. out/c1-goal.
    #[arg(value_name = "RUN.mcap|DIR")]
    pub input: PathBuf,
    /// Write the report here instead of report/ beside the recording.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct RecoverArgs {
    /// The recording, e.g. out/c1-goal/run.mcap.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Write the rebuilt recording here and leave FILE as it is.
    #[arg(long, value_name = "OUT")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// The recording, or the run's output directory holding run.mcap.
    #[arg(value_name = "RUN.mcap|DIR")]
    pub recording: PathBuf,
}

const REPLAY_HELP: &str = r#"Checking a gain change against a recorded flight:
  swarm run scenarios/c1-goal.toml
  sed 's/^k1 = 1.0/k1 = 1.2/' scenarios/c1-goal.toml > c1-goal-k1.toml
  swarm replay out/c1-goal --agent 3 --scenario c1-goal-k1.toml

  --scenario FILE takes vehicle ID's controller from FILE: gains, limits, filters,
  reference, formation, sensing and avoidance radii may all differ from the recording's.
  The frames and beacons fed are the recording's, so FILE must have the recording's
  fleet.count, timing.control_period_s, fleet.model kind (quadrotor or point_mass) and
  fleet.groups (the same leaders and followers); otherwise replay refuses it."#;

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recording, or the run's output directory holding run.mcap.
    #[arg(value_name = "RUN.mcap|DIR")]
    pub recording: PathBuf,
    /// Agent-in-the-loop mode: replay vehicle ID's agent on its recorded perception and
    /// compare its commands with the recorded ones.
    #[arg(long, value_name = "ID")]
    pub agent: Option<u32>,
    /// Take the agent's controller from this scenario file instead of the recording
    /// (see below for what must match).
    #[arg(long, value_name = "FILE", requires = "agent")]
    pub scenario: Option<PathBuf>,
    /// Live mode: simulated seconds per wall-clock second.
    #[arg(long, value_name = "X", value_parser = positive, default_value_t = 1.0,
          conflicts_with = "agent")]
    pub speed: f64,
    /// Live mode: start at this simulated time, s.
    #[arg(long, value_name = "S", value_parser = non_negative, conflicts_with = "agent")]
    pub from: Option<f64>,
    /// Live mode: end at this simulated time, s.
    #[arg(long, value_name = "S", value_parser = non_negative, conflicts_with = "agent")]
    pub to: Option<f64>,
    /// Live mode: start again after the last frame, until Ctrl-C.
    #[arg(long = "loop", conflicts_with = "agent")]
    pub repeat: bool,
    /// Live mode: hold frame one back until a first reader subscribes to the frames (or
    /// Ctrl-C), so a consumer started after the replay sees the whole run.
    #[arg(long, conflicts_with = "agent")]
    pub wait: bool,
    /// Live mode: also serve the recording to the Foxglove app as it is replayed, over the
    /// Foxglove WebSocket protocol on ADDR (HOST:PORT, default 127.0.0.1:8765; port 0 picks
    /// a free port, printed): every recorded topic at the replay's pace, as `swarm run
    /// --live` serves a run (needs the `live` cargo feature, as that does).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = live::DEFAULT_ADDR,
          value_parser = LiveAddr::parse, conflicts_with = "agent")]
    pub live: Option<LiveAddr>,
}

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
    /// --transport zenoh` passes it).
    #[arg(long, value_name = "ENDPOINT")]
    pub gateway: Option<String>,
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
    #[arg(long, value_name = "ENDPOINT", conflicts_with = "scenario")]
    pub connect: Option<String>,
}

/// Executes a parsed command line; the result is the process's exit code.
pub fn execute(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Run(args) => run(&args),
        Command::Check { scenarios } => check(&scenarios),
        Command::Bench(args) if args.clock == ClockArg::Realtime => bench_realtime(&args),
        Command::Bench(args) => {
            let scenario = Scenario::load(&args.scenario)?;
            let transports = match args.transport {
                TransportArg::Iceoryx2 => vec![bench::BenchTransport::Iceoryx2],
                TransportArg::Udp => vec![bench::BenchTransport::Udp],
                TransportArg::Zenoh => {
                    agent_link::require_zenoh()?;
                    vec![bench::BenchTransport::Zenoh]
                }
                TransportArg::All => {
                    let mut all = vec![bench::BenchTransport::Iceoryx2, bench::BenchTransport::Udp];
                    if agent_link::WITH_ZENOH {
                        all.push(bench::BenchTransport::Zenoh);
                    }
                    all
                }
            };
            let options = bench::BenchOptions {
                transports,
                udp_waits: args.udp_wait.waits(),
                ipc_waits: args.wait.clone(),
                agents_per_process: args.agents_per_process.clone(),
                skip_oversubscribed_polls: args.udp_wait == UdpWaitArg::All,
                skip_oversubscribed_spins: args.wait.len() > 1,
            };
            let sizes = args
                .vehicles
                .clone()
                .unwrap_or_else(|| vec![1, 12, 50, 100]);
            bench::run(&scenario, &sizes, args.ticks, &args.out, &options)?;
            Ok(exit_codes::OK)
        }
        Command::Sweep(args) => sweep(args),
        Command::Report(args) => report(&args),
        Command::Recover(args) => recover(&args),
        Command::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "swarm", &mut std::io::stdout());
            Ok(exit_codes::OK)
        }
        Command::Services { run, config_path } => {
            let mut out = std::io::stdout();
            match (run, config_path) {
                (Some(run), true) => crate::live_services::config_path(&run, &mut out)?,
                (run, _) => crate::live_services::show(run.as_deref(), &mut out)?,
            }
            Ok(exit_codes::OK)
        }
        Command::WireLayout => {
            let layouts = swarm_schemas::wire_layout::layouts();
            print_to_stdout(|out| {
                serde_json::to_writer_pretty(&mut *out, &layouts).map_err(std::io::Error::from)?;
                writeln!(out)
            })?;
            Ok(exit_codes::OK)
        }
        Command::Verify(args) => {
            let verification = verify::verify(&args.recording)?;
            print_to_stdout(|out| verify::write_report(&verification, out))?;
            Ok(verification.exit_code())
        }
        Command::Replay(args) => match args.agent {
            Some(agent) => {
                let replay =
                    replay::agent::replay(&args.recording, agent, args.scenario.as_deref())?;
                print_to_stdout(|out| replay::agent::write_report(&replay, out))?;
                Ok(replay.exit_code())
            }
            None => replay_live(&args),
        },
        Command::Clean { dry_run } => {
            let cleaned = clean::clean(dry_run, Report::Everything, &mut std::io::stdout())?;
            Ok(if cleaned.failed == 0 {
                exit_codes::OK
            } else {
                exit_codes::ERROR
            })
        }
        Command::World(args) => world(&args),
        Command::Agent(args) => agent(&args),
        Command::BenchUdpAgent(args) => bench_udp_agent(&args),
    }
}

/// `swarm replay RUN.mcap` without `--agent`: the recording published again on the
/// services of a new run, for live readers.
fn replay_live(args: &ReplayArgs) -> anyhow::Result<i32> {
    let path = crate::reproducibility::locate(&args.recording);
    let recording = crate::recorder::Recording::open(&path)?;
    let mut view = match &args.live {
        Some(addr) => {
            let feed = live::Feed::load(&path)
                .with_context(|| format!("cannot read the messages of {}", path.display()))?;
            let server = LiveServer::start(addr, feed.channels())?;
            eprintln!("{}", live::announcement(server.url()));
            Some((server, feed))
        }
        None => None,
    };
    clean::before_run();
    let run = RunId::generate();
    swarm_schemas::services::claim_run(&run, &path)?;
    let options = replay::publish::ReplayOptions {
        speed: args.speed,
        from_s: args.from,
        to_s: args.to,
        repeat: args.repeat,
        // Until Ctrl-C: the wait checks for it.
        wait_for_reader: args.wait.then_some(std::time::Duration::from_secs(86_400)),
    };
    let result = replay::publish::replay(
        &recording,
        &run,
        &options,
        &mut |a| {
            eprintln!(
                "replaying {} as run {}: {} frames of {} vehicles at {}× the recorded rate{}",
                path.display(),
                a.run,
                a.frames,
                a.vehicles,
                args.speed,
                if args.wait {
                    ", once a reader subscribes"
                } else {
                    ""
                }
            );
            eprintln!("  its services: swarm services {}", a.run);
            eprintln!(
                "  an agent in the loop: swarm agent --run {} --id N --scenario {}",
                a.run,
                a.scenario_file.display()
            );
        },
        &mut |cue| {
            if let Some((server, feed)) = view.as_mut() {
                feed.advance(server, cue);
            }
        },
    );
    if let Err(e) = swarm_schemas::services::remove_run_resources(&run) {
        tracing::warn!("run {run} left shared-memory resources behind: {e}");
    }
    let replayed = result?;
    println!(
        "replayed {} frames in {} pass(es){}",
        replayed.frames,
        replayed.passes,
        if replayed.interrupted {
            ", stopped by a signal"
        } else {
            ""
        }
    );
    // With --loop, Ctrl-C is the way a replay ends.
    Ok(if replayed.interrupted && !args.repeat {
        exit_codes::ERROR
    } else {
        exit_codes::OK
    })
}

/// Writes a report to stdout; a reader that went away (`swarm verify … | head`) is no
/// error, the verdict is in the exit code.
fn print_to_stdout(
    write: impl FnOnce(&mut std::io::StdoutLock<'static>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    match write(&mut std::io::stdout().lock()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn check(paths: &[PathBuf]) -> anyhow::Result<i32> {
    let mut failed = 0;
    for path in paths {
        match Scenario::load(path) {
            Ok(s) => println!(
                "{}: ok ({}, {} vehicles)",
                path.display(),
                s.name,
                s.fleet.count
            ),
            Err(e) => {
                eprintln!("error: {e}");
                failed += 1;
            }
        }
    }
    Ok(if failed == 0 {
        exit_codes::OK
    } else {
        exit_codes::ERROR
    })
}

fn run(args: &RunArgs) -> anyhow::Result<i32> {
    if args.speed.is_some() && args.clock != ClockArg::Realtime {
        anyhow::bail!("--speed sets the pace of the realtime clock (hint: add --clock realtime)");
    }
    let scenario = args.overrides.load(&args.scenario)?;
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
    let live = match &args.live {
        Some(addr) => {
            let server = LiveServer::start(addr, live::run_channels())?;
            eprintln!("{}", live::announcement(server.url()));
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
            crate::rt_priority::check(priority)?;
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
                let endpoint = match listen {
                    Some(listen) => listen.clone(),
                    None => agent_link::free_endpoint()?,
                };
                AgentLink::Zenoh { endpoint }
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
                write_outputs(&summary, &out, print)?;
                anyhow::bail!("{why} (what was recorded is in {})", out.display());
            }
            Err(e) => return Err(e.into()),
        }
    };
    bar.finish();
    write_outputs(&summary, &out, print)?;
    Ok(exit_code(&summary))
}

/// What `swarm run` prints of its summary.
#[derive(Debug, Clone, Copy)]
enum Print {
    Text,
    Json,
    Nothing,
}

/// Writes `out/summary.json` and prints the summary.
fn write_outputs(summary: &Summary, out: &Path, print: Print) -> anyhow::Result<()> {
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(summary)? + "\n";
    std::fs::write(&path, &json).with_context(|| format!("cannot write {}", path.display()))?;
    let printed = match print {
        Print::Text => print_summary(summary, out),
        Print::Json => std::io::stdout().lock().write_all(json.as_bytes()),
        Print::Nothing => Ok(()),
    };
    // A reader that went away (`swarm run … | head`) is no error of the run: the outputs
    // are already written.
    match printed {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// 2 for a safety violation (a collision or a crash), 1 when an agent did not complete,
/// 3 when a lockstep deadline was missed, else 0.
pub fn exit_code(summary: &Summary) -> i32 {
    if summary.collisions > 0 || !summary.crashes.is_empty() {
        exit_codes::SAFETY_VIOLATION
    } else if summary.agents.iter().any(|a| a.outcome != "completed") {
        exit_codes::ERROR
    } else if summary.comm.as_ref().is_some_and(|c| c.lockstep_broken) {
        exit_codes::NOT_REPRODUCIBLE
    } else {
        exit_codes::OK
    }
}

fn sweep(args: SweepArgs) -> anyhow::Result<i32> {
    let command_line = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let outcome = match args.command {
        Some(SweepCommand::Merge { dirs, out }) => {
            sweep::merge(&dirs, out.as_deref(), command_line)?
        }
        None => {
            let scenario = args
                .scenario
                .ok_or_else(|| anyhow::anyhow!("SCENARIO is missing"))?;
            let jobs = match args.jobs {
                Some(n) => n as usize,
                None => std::thread::available_parallelism().map_or(1, usize::from),
            };
            let request = sweep::Request {
                scenario,
                links: args.links,
                latency_s: args.latency.map(|l| l.0),
                jitter_s: args.jitter.map(|l| l.0),
                loss: args.loss.map(|l| l.0),
                seeds: args.seeds.map(|s| s.0),
                duration_s: args.duration,
                runner: if args.processes {
                    Runner::Processes
                } else {
                    Runner::InProcess
                },
                jobs,
                out: args.out,
                shard: args.shard.unwrap_or(grid::Shard::ALL),
                command_line,
            };
            sweep::run(&request)?
        }
    };
    if let Err(e) = sweep::table::write(&mut std::io::stdout().lock(), &outcome)
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        return Err(e.into());
    }
    Ok(exit_codes::OK)
}

fn report(args: &ReportArgs) -> anyhow::Result<i32> {
    let started = std::time::Instant::now();
    let report = figures::write(&args.input, args.out.as_deref())?;
    for warning in &report.warnings {
        eprintln!("warning: {warning}: the page shows no summary");
    }
    let print = || -> std::io::Result<()> {
        let mut out = std::io::stdout().lock();
        writeln!(
            out,
            "{}: {} figures and index.html in {:.2} s",
            report.dir.display(),
            report.figures.len(),
            started.elapsed().as_secs_f64()
        )?;
        for f in &report.figures {
            writeln!(out, "  {}  {}", f.file, f.title)?;
        }
        match &report.summary {
            Some(summary) => writeln!(out, "  with the summary in {}", summary.display())?,
            None if report.warnings.is_empty() => {
                writeln!(out, "  without a summary: none beside the recording")?
            }
            None => writeln!(out, "  without a summary")?,
        }
        writeln!(out, "open {}", report.index.display())
    };
    // A reader that went away (`swarm report … | head`) is no error: the report is written.
    match print() {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(exit_codes::OK),
    }
}

fn recover(args: &RecoverArgs) -> anyhow::Result<i32> {
    let file = args.file.display();
    if let Some(out) = &args.out
        && let (Ok(a), Ok(b)) = (
            std::fs::canonicalize(out),
            std::fs::canonicalize(&args.file),
        )
        && a == b
    {
        anyhow::bail!(
            "--out {} is {file} itself (hint: leave --out away to recover in place)",
            out.display()
        );
    }
    let seconds = |range: Option<(u64, u64)>| match range {
        Some((first, last)) => format!(
            "{:.3} s to {:.3} s",
            first as f64 * 1e-9,
            last as f64 * 1e-9
        ),
        None => "no time".to_owned(),
    };
    let mut out = std::io::stdout().lock();
    match recorder::recover(&args.file, args.out.as_deref())? {
        Recovery::Complete {
            messages,
            log_time_range_ns,
        } => writeln!(
            out,
            "{file} is complete ({messages} messages, {}): nothing to do",
            seconds(log_time_range_ns)
        )?,
        Recovery::Rebuilt(r) => {
            writeln!(
                out,
                "{}: rebuilt from {} intact chunk(s) of {file}: {} messages, log time {}",
                r.written.display(),
                r.chunks,
                r.messages,
                seconds(r.log_time_range_ns)
            )?;
            writeln!(
                out,
                "  dropped {} of {} bytes",
                r.dropped_bytes, r.original_bytes
            )?;
            if let Some(end) = &r.end {
                writeln!(out, "  from byte {} on: {}", end.offset, end.reason)?;
            }
            if r.damaged_chunks > 0 {
                writeln!(out, "  skipped {} damaged chunk(s)", r.damaged_chunks)?;
            }
            if r.orphaned_messages > 0 {
                writeln!(
                    out,
                    "  dropped {} messages whose channel was in a damaged chunk",
                    r.orphaned_messages
                )?;
            }
            if let Some(backup) = &r.backup {
                writeln!(out, "  the original is kept as {}", backup.display())?;
            }
        }
    }
    Ok(exit_codes::OK)
}

fn load_run(run: &str, scenario: &Path) -> anyhow::Result<(RunId, Scenario)> {
    let run = RunId::new(run).map_err(|e| anyhow::anyhow!("--run {run}: {e}"))?;
    Ok((run, Scenario::load(scenario)?))
}

fn world(args: &WorldArgs) -> anyhow::Result<i32> {
    let (run, scenario) = load_run(&args.run, &args.scenario)?;
    let clock = match args.clock {
        ClockArg::Lockstep => Clock::Lockstep,
        ClockArg::Realtime => Clock::Realtime { speed: args.speed },
    };
    let options = WorldOptions {
        clock,
        deadline: Duration::from_secs_f64(args.deadline),
        wait: args.wait,
        manual_agents: args.manual_agent.len(),
        ..WorldOptions::default()
    };
    let gateway = match &args.gateway {
        Some(listen) => Some(agent_link::Gateway::start(
            &scenario, &run, listen, args.wait,
        )?),
        None => None,
    };
    let ran = run_world(&scenario, &run, &options).with_context(|| format!("world of run {run}"));
    if let Some(gateway) = gateway {
        gateway.finish()?;
    }
    ran?;
    Ok(exit_codes::OK)
}

fn agent(args: &AgentArgs) -> anyhow::Result<i32> {
    if let Some(connect) = &args.connect {
        if args.count > 1 {
            anyhow::bail!("--connect runs one vehicle's agent: no --count");
        }
        agent_link::run_remote_agent(args.id, connect, args.run.as_deref())?;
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

/// A fleet size for the bench, for `value_parser`: at least one vehicle (the scenario's
/// validation bounds it from above).
fn fleet_size(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(0) => Err("a fleet has at least one vehicle".to_owned()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

/// `swarm bench --clock realtime`.
fn bench_realtime(args: &BenchArgs) -> anyhow::Result<i32> {
    let lockstep_only = [
        (args.transport != TransportArg::Iceoryx2, "--transport"),
        (args.agents_per_process != [1], "--agents-per-process"),
    ];
    if let Some((_, flag)) = lockstep_only.iter().find(|(given, _)| *given) {
        anyhow::bail!(
            "{flag} is for the lockstep bench; --clock realtime runs `swarm run`'s processes over iceoryx2"
        );
    }
    let [wait] = args.wait[..] else {
        anyhow::bail!(
            "--clock realtime measures one wait strategy at a time, got {}",
            args.wait.len()
        );
    };
    if let Some(priority) = args.rt_priority {
        crate::rt_priority::check(priority)?;
    }
    let scenario = Scenario::load(&args.scenario)?;
    let sizes = args.vehicles.clone().unwrap_or_else(|| vec![2, 12]);
    let options = bench::realtime::RealtimeOptions {
        seconds: args.seconds,
        speed: args.speed,
        rt_priority: args.rt_priority,
        wait,
    };
    bench::realtime::run(&scenario, &sizes, &args.out, &options)?;
    Ok(exit_codes::OK)
}

fn bench_udp_agent(args: &BenchUdpAgentArgs) -> anyhow::Result<i32> {
    let scenario = Scenario::load(&args.scenario)?;
    let [wait] = args.wait.waits()[..] else {
        anyhow::bail!("--wait: blocking, busy-poll or yield");
    };
    let options = UdpAgentOptions {
        world: args.world,
        wait,
        idle_timeout: Duration::from_secs(60),
    };
    run_udp_agent(&scenario, args.id, &options)
        .with_context(|| format!("UDP agent {}", args.id))?;
    Ok(exit_codes::OK)
}

/// The swarm metrics in one line of the terminal summary.
fn metrics_line(m: &SwarmMetrics) -> String {
    let order = match m.order.mean {
        Some(o) => format!(
            "order {o:.2} while moving ({:.0} % of the run)",
            100.0 * m.order.moving_fraction
        ),
        None => "never moving".to_owned(),
    };
    let g = &m.sensing_graph;
    let lambda = g
        .algebraic_connectivity_min
        .map(|l| format!(" (λ₂ ≥ {l:.2})"))
        .unwrap_or_default();
    let margin = m
        .safety_margin_m
        .map(|s| {
            format!(
                ", closest pair beyond the safety radius by {:.2} m (p5 {:.2} m)",
                s.min, s.p5
            )
        })
        .unwrap_or_default();
    let nearest = m
        .nearest_neighbour_mean_m
        .map(|d| format!(", nearest neighbour {d:.2} m on average"))
        .unwrap_or_default();
    let parts = if g.components_max > 1 {
        format!(", in up to {} parts", g.components_max)
    } else {
        String::new()
    };
    format!(
        "swarm: {order}; sensing graph connected {:.0} % of the run{lambda}{parts}{nearest}{margin}",
        100.0 * g.connected_fraction,
    )
}

fn print_summary(s: &Summary, dir: &Path) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: {} vehicles with controller {}, {:.1} s simulated in {:.2} s ({} clock, {:.0}× real time)",
        s.scenario,
        s.vehicles,
        s.controller,
        s.sim_time_s,
        s.wall_time_s,
        s.clock,
        s.sim_time_s / s.wall_time_s.max(1e-9)
    )?;
    let verdict = if s.collisions == 0 {
        "no collision".to_owned()
    } else {
        format!("{} COLLISIONS", s.collisions)
    };
    match (
        s.min_inter_agent_distance_m,
        s.min_distance_pair,
        s.min_distance_time_s,
    ) {
        (Some(d), Some([i, j]), Some(t)) => writeln!(
            out,
            "  min distance {d:.3} m (vehicles {i} and {j} at t = {t:.2} s), safety radius {} m: {verdict}",
            s.safety_radius_m
        )?,
        _ => writeln!(out, "  a single vehicle: no inter-agent distance")?,
    }
    if !s.crashes.is_empty() {
        let ids: Vec<String> = s.crashes.iter().map(|c| c.vehicle.to_string()).collect();
        let vehicles = if ids.len() == 1 {
            "vehicle"
        } else {
            "vehicles"
        };
        writeln!(
            out,
            "  {} {vehicles} CRASHED: {} (see the agents below)",
            ids.len(),
            ids.join(", ")
        )?;
    }
    if let Some(d) = s.min_obstacle_distance_m {
        writeln!(out, "  closest approach to an obstacle's surface {d:.3} m")?;
    }
    if let Some(m) = &s.metrics
        && s.vehicles > 1
    {
        writeln!(out, "  {}", metrics_line(m))?;
    }
    if let Some(r) = &s.leader_range {
        let away = match r.out_of_range_follower {
            None => "none ever out of its leader's sensing range".to_owned(),
            Some(f) => format!(
                "vehicle {f} out of its leader's sensing range for {:.2} s in all",
                r.out_of_range_s
            ),
        };
        writeln!(
            out,
            "  followers: widest {:.2} m from their leader (vehicle {}); {away}",
            r.widest_m, r.widest_follower
        )?;
    }
    writeln!(
        out,
        "  final position error max {:.4} m, mean {:.4} m; heading error max {:.4} rad",
        s.final_position_error_m.max, s.final_position_error_m.mean, s.final_heading_error_rad.max
    )?;
    if s.commands_rejected > 0 {
        writeln!(
            out,
            "  {} commands rejected (not finite)",
            s.commands_rejected
        )?;
    }
    if let Some(comm) = &s.comm {
        let l = &comm.latency_ns;
        writeln!(
            out,
            "  {} ({} samples): p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; {} late, {} missing, {} deadline misses",
            comm.latency_kind,
            l.count,
            l.p50 as f64 * 1e-3,
            l.p99 as f64 * 1e-3,
            l.max as f64 * 1e-3,
            comm.commands_late,
            comm.commands_missing,
            comm.deadline_misses
        )?;
        if let Some(r) = &comm.realtime {
            let f = &r.frame_lateness_ns;
            writeln!(
                out,
                "  world's clock: frames out p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs after \
                 their due time; {} overruns; {} of the missing after a frame more than \
                 half a period late",
                f.p50 as f64 * 1e-3,
                f.p99 as f64 * 1e-3,
                f.max as f64 * 1e-3,
                r.overruns,
                r.commands_missing_late_frame
            )?;
        }
        if comm.lockstep_broken {
            writeln!(
                out,
                "  NOT LOCKSTEP: the world went on without agents that missed the deadline \
                 (their motors cut), so this run depends on the machine's timing and does \
                 not repeat bit for bit"
            )?;
        }
    }
    if let Some(n) = &s.network {
        let channels = [
            ("commands", "command", Some(&n.command)),
            ("beacons", "beacon", Some(&n.beacon)),
            ("own states", "own_state", n.own_state.as_ref()),
            (
                "neighbour states",
                "neighbour_state",
                n.neighbour_state.as_ref(),
            ),
        ];
        for (name, key, c) in channels {
            let Some(c) = c.filter(|c| c.sent > 0) else {
                continue;
            };
            writeln!(
                out,
                "  links, {name}: {} sent, {} delivered, {} lost, {} above the rate, {} in blackouts; age p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
                c.sent,
                c.delivered,
                c.lost,
                c.rate_limited,
                c.blackout,
                c.age_ns.p50 as f64 * 1e-6,
                c.age_ns.p99 as f64 * 1e-6,
                c.age_ns.max as f64 * 1e-6
            )?;
            // Messages still in flight at the end are not a loss: judge what was dropped.
            let dropped = |v: &VehicleChannel| v.lost + v.rate_limited + v.blackout;
            let dropped_share = |v: &&VehicleChannel| dropped(v) as f64 / v.sent as f64;
            let worst = n
                .vehicles
                .iter()
                .filter(|v| v.channel == key && v.sent > 0)
                .max_by(|a, b| dropped_share(a).total_cmp(&dropped_share(b)));
            if let Some(w) = worst.filter(|w| dropped(w) > 0) {
                writeln!(
                    out,
                    "    worst vehicle {}: {} of {} dropped, age mean {:.2} ms, max {:.2} ms",
                    w.vehicle,
                    dropped(w),
                    w.sent,
                    w.age_mean_ns as f64 * 1e-6,
                    w.age_max_ns as f64 * 1e-6
                )?;
            }
        }
        if n.failsafes > 0 {
            writeln!(out, "  the command failsafe acted {} times", n.failsafes)?;
        }
    }
    if let Some(why) = &s.failure {
        writeln!(out, "  the run failed: {why}")?;
    }
    for a in s.agents.iter().filter(|a| a.outcome != "completed") {
        writeln!(out, "  agent {}: {}", a.id, a.outcome)?;
    }
    for a in &s.agents {
        for r in &a.restarts {
            let down = match r.downtime_s {
                Some(d) => format!("its vehicle went {d:.3} s without a command"),
                None => "it never commanded its vehicle again".to_owned(),
            };
            writeln!(
                out,
                "  agent {}: {} at t = {:.3} s and was restarted; {down}",
                a.id, r.exit, r.at_s
            )?;
        }
    }
    writeln!(out, "  outputs: {}", dir.display())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parses(line: &str) -> bool {
        Cli::try_parse_from(line.split_whitespace()).is_ok()
    }

    #[test]
    fn command_lines() {
        let valid = [
            "swarm run s.toml",
            "swarm run s.toml --out dir --duration 2.5 --seed 7",
            "swarm run s.toml --clock realtime --speed 2",
            "swarm run s.toml --in-process",
            "swarm run s.toml --manual-agent 3 --manual-agent 4 --deadline 5",
            "swarm run s.toml --record none",
            "swarm run s.toml --record /frame,tf,scene --tf-rate 10",
            "swarm run s.toml --record all --tf-rate 0.5",
            "swarm run s.toml --sample-rate 50 --tf-rate 25",
            "swarm run s.toml --full-rate --record frame,telemetry",
            "swarm bench --clock realtime",
            "swarm bench --clock realtime --vehicles 2 --seconds 3 --speed 0.5 --rt-priority 10",
            "swarm run s.toml --restart-agents",
            "swarm run s.toml --restart-agents 5 --duration 3",
            "swarm check a.toml b.toml",
            "swarm world --run r1 --scenario s.toml --clock realtime --speed 0.5",
            "swarm agent --run r1 --id 3 --scenario s.toml",
            "swarm sweep s.toml",
            "swarm sweep s.toml --latency 0,2ms,5ms --jitter 0,1ms --loss 0,0.1 --seeds 1-10",
            "swarm sweep s.toml --seeds 1,4,7 --duration 2 --jobs 2 --out dir --shard 1/3",
            "swarm sweep s.toml --processes --latency 5ms",
            "swarm sweep merge a b --out c",
            "swarm recover out/run.mcap",
            "swarm recover out/run.mcap --out fixed.mcap",
            "swarm report out/c1-goal",
            "swarm report out/c1-goal/run.mcap --out figures",
            "swarm clean",
            "swarm clean --dry-run",
            "swarm verify out/c1-goal",
            "swarm verify out/c1-goal/run.mcap",
            "swarm replay out/c1-goal --agent 3",
            "swarm replay out/c1-goal/run.mcap --agent 0 --scenario s.toml",
            "swarm replay out/c1-goal",
            "swarm replay out/c1-goal --speed 2 --from 1 --to 3 --loop --wait",
        ];
        let invalid = [
            "swarm",
            "swarm run",
            "swarm run s.toml --duration -1",
            "swarm run s.toml --duration nan",
            "swarm run s.toml --clock sometimes",
            "swarm run s.toml --in-process --manual-agent 2",
            "swarm run s.toml --in-process --restart-agents",
            "swarm run s.toml --restart-agents -1",
            "swarm run s.toml --in-process --speed 2",
            "swarm run s.toml --record /frame,/nothing",
            "swarm run s.toml --record frame,",
            "swarm run s.toml --tf-rate 0",
            "swarm run s.toml --in-process --record none",
            "swarm run s.toml --sample-rate 0",
            "swarm run s.toml --full-rate --sample-rate 50",
            "swarm run s.toml --full-rate --tf-rate 10",
            "swarm run s.toml --in-process --full-rate",
            "swarm bench --clock realtime --seconds 0",
            "swarm bench --clock realtime --seconds 2 --ticks 100",
            "swarm bench --rt-priority 0",
            "swarm bench --vehicles 0",
            "swarm bench --clock realtime --vehicles 2,0",
            "swarm check",
            "swarm agent --run r1 --scenario s.toml",
            "swarm agent --run r1 --id -1 --scenario s.toml",
            "swarm sweep",
            "swarm sweep s.toml --latency 0,,5ms",
            "swarm sweep s.toml --latency 5min",
            "swarm sweep s.toml --loss 0,1.5",
            "swarm sweep s.toml --seeds 5-3",
            "swarm sweep s.toml --shard 2/2",
            "swarm sweep s.toml --shard 2",
            "swarm sweep s.toml --jobs 0",
            "swarm sweep s.toml --processes --jobs 2",
            "swarm sweep merge",
            "swarm sweep merge a --latency 5ms",
            "swarm recover",
            "swarm report",
            "swarm report a b",
            "swarm report out --out",
            "swarm clean out/run.mcap",
            "swarm verify",
            "swarm verify a b",
            "swarm replay",
            "swarm replay out/c1-goal --agent 1 --speed 2",
            "swarm replay out/c1-goal --from -1",
            "swarm replay out/c1-goal --speed 0",
            "swarm replay out/c1-goal --agent -1",
            "swarm replay out/c1-goal --scenario s.toml",
            "swarm replay out/c1-goal --agent 1 --scenario",
        ];
        for line in valid {
            assert!(parses(line), "should parse: {line}");
        }
        for line in invalid {
            assert!(!parses(line), "should be refused: {line}");
        }
    }

    #[test]
    fn the_record_help_names_every_topic() {
        use clap::CommandFactory;
        let cli = Cli::command();
        let run = cli.find_subcommand("run").unwrap();
        let record = run
            .get_arguments()
            .find(|a| a.get_id() == "record")
            .unwrap();
        let help = record.get_long_help().unwrap().to_string();
        for topic in crate::recorder::Topic::ALL {
            assert!(
                help.contains(topic.name()),
                "{} not in: {help}",
                topic.name()
            );
        }
    }
}
