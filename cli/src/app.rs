//! The command line as clap parses it ([`Cli`], one [`SwarmCommand`] per subcommand) and
//! [`execute`], which hands each subcommand to its handler. Arguments are only parsed
//! here; scenarios are loaded after parsing, so `--help` works whatever state a scenario
//! file is in.

use std::io::Write;
use std::path::PathBuf;

use clap::{Parser, Subcommand};
use swarm_schemas::Scenario;

use crate::bench::{
    BenchArgs, BenchUdpAgentArgs, TransportArg, UdpWaitArg, bench_realtime, bench_udp_agent,
};
use crate::check::check;
use crate::margin::{MarginArgs, margin};
use crate::processes::{AgentArgs, WorldArgs, agent, world};
use crate::recover::{RecoverArgs, recover};
use crate::replay::{REPLAY_HELP, ReplayArgs, VerifyArgs, replay_live};
use crate::report::{ReportArgs, report};
use crate::run::{ClockArg, RunArgs, run};
use crate::sweep::{SHARDS_HELP, SweepArgs, sweep};
use swarm_supervisor::agent_link::{self};
use swarm_supervisor::clean::{self, Verbosity};
use swarm_supervisor::exit_codes;
use swarm_supervisor::replay;
use swarm_supervisor::verify;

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
    pub command: SwarmCommand,
}

#[derive(Debug, Subcommand)]
pub enum SwarmCommand {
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
    /// machine's timing and does not repeat bit for bit; 4 (--transport zenoh): it
    /// completed, but the gateway refused messages that claimed a vehicle without its key.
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
    /// must equal the in-process run's bit for bit) or both (--transport). Each fleet size
    /// also gets the machine's floor (forked processes that do no work, one futex wake per
    /// tick), and each multi-process row its ticks/s over the floor including the work,
    /// 1/(1/floor + 1/in-process). Prints a row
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
    /// Find how far one link setting can go before a run fails: the largest latency
    /// (jitter width, loss) of the `--links` channels at which every seed's run is ok, by
    /// bisection, and write DIR/margin.json with every probe.
    ///
    /// A run is ok as in `swarm sweep` (no collision, no crash, final error within the
    /// scenario's expect). The search probes the range's ends, then halves the bracket
    /// between the largest passing and the smallest failing value to `--resolution`,
    /// running the seeds of a probe `--jobs` at a time and stopping it at the first batch
    /// with a failing run. It prints the margin with the first failing value in brackets
    /// (`42 ms [44 ms]`), how many distinct outcomes the seeds gave (seeds that change
    /// nothing in the scenario are one sample, not several) with a 95 % Wilson interval,
    /// and the probes. Bisection assumes that above a failing value everything fails;
    /// where that is not so it finds one boundary of several: a `swarm sweep` over the
    /// range shows them all. E.g. `swarm margin scenarios/c5-goal.toml --links
    /// command,beacon --seeds 1-3`, `swarm margin scenarios/c1-goal.toml --loss 0.1`,
    /// `swarm margin scenarios/c4-one-leader.toml --per-channel`.
    ///
    /// Exit code 0: the search finished, whatever the margin; 1: error.
    Margin(MarginArgs),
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
    WireLayout {
        /// Print them as a C header instead: a struct per type, with a static assertion
        /// of every size, alignment and offset (what `sdk/include/swarm_wire.h` holds).
        #[arg(long)]
        c_header: bool,
    },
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
    /// difference per field the command kind uses (thrust, vector x, y, z; attitude w, x, y, z
    /// for thrust-attitude setpoints; yaw for velocity and position setpoints).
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

/// Executes a parsed command line; the result is the process's exit code.
pub fn execute(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        SwarmCommand::Run(args) => run(&args),
        SwarmCommand::Check { scenarios } => check(&scenarios),
        SwarmCommand::Bench(args) if args.clock == ClockArg::Realtime => bench_realtime(&args),
        SwarmCommand::Bench(args) => {
            let scenario = Scenario::load(&args.scenario)?;
            let transports = match args.transport {
                TransportArg::Iceoryx2 => vec![swarm_bench::BenchTransport::Iceoryx2],
                TransportArg::Udp => vec![swarm_bench::BenchTransport::Udp],
                TransportArg::Zenoh => {
                    agent_link::require_zenoh()?;
                    vec![swarm_bench::BenchTransport::Zenoh]
                }
                TransportArg::All => {
                    let mut all = vec![
                        swarm_bench::BenchTransport::Iceoryx2,
                        swarm_bench::BenchTransport::Udp,
                    ];
                    if agent_link::WITH_ZENOH {
                        all.push(swarm_bench::BenchTransport::Zenoh);
                    }
                    all
                }
            };
            let options = swarm_bench::BenchOptions {
                transports,
                udp_waits: args.udp_wait.waits(),
                ipc_waits: args.wait.clone(),
                agents_per_process: args.agents_per_process.clone(),
                skip_oversubscribed_polls: args.udp_wait == UdpWaitArg::All,
                skip_oversubscribed_spins: args.wait.len() > 1,
                external_agent: args.agent_cmd.clone(),
                recordings: args.record.iter().map(|r| r.recording()).collect(),
            };
            let sizes = args
                .vehicles
                .clone()
                .unwrap_or_else(|| vec![1, 12, 50, 100]);
            swarm_bench::run(&scenario, &sizes, args.ticks, &args.out, &options)?;
            Ok(exit_codes::OK)
        }
        SwarmCommand::Sweep(args) => sweep(args),
        SwarmCommand::Margin(args) => margin(args),
        SwarmCommand::Report(args) => report(&args),
        SwarmCommand::Recover(args) => recover(&args),
        SwarmCommand::Completions { shell } => {
            let mut command = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut command, "swarm", &mut std::io::stdout());
            Ok(exit_codes::OK)
        }
        SwarmCommand::Services { run, config_path } => {
            let mut out = std::io::stdout();
            match (run, config_path) {
                (Some(run), true) => {
                    swarm_supervisor::service_listing::config_path(&run, &mut out)?
                }
                (run, _) => swarm_supervisor::service_listing::show(run.as_deref(), &mut out)?,
            }
            Ok(exit_codes::OK)
        }
        SwarmCommand::WireLayout { c_header: true } => {
            let header =
                swarm_schemas::wire_layout::c_header(&swarm_schemas::wire_layout::layouts());
            print_to_stdout(|out| out.write_all(header.as_bytes()))?;
            Ok(exit_codes::OK)
        }
        SwarmCommand::WireLayout { c_header: false } => {
            let layouts = swarm_schemas::wire_layout::layouts();
            print_to_stdout(|out| {
                serde_json::to_writer_pretty(&mut *out, &layouts).map_err(std::io::Error::from)?;
                writeln!(out)
            })?;
            Ok(exit_codes::OK)
        }
        SwarmCommand::Verify(args) => {
            let verification = verify::verify(&args.recording)?;
            print_to_stdout(|out| verify::write_report(&verification, out))?;
            Ok(verification.exit_code())
        }
        SwarmCommand::Replay(args) => match args.agent {
            Some(agent) => {
                let replay =
                    replay::agent::replay(&args.recording, agent, args.scenario.as_deref())?;
                print_to_stdout(|out| replay::agent::write_report(&replay, out))?;
                Ok(replay.exit_code())
            }
            None => replay_live(&args),
        },
        SwarmCommand::Clean { dry_run } => {
            let cleaned = clean::clean(dry_run, Verbosity::Everything, &mut std::io::stdout())?;
            Ok(if cleaned.failed == 0 {
                exit_codes::OK
            } else {
                exit_codes::ERROR
            })
        }
        SwarmCommand::World(args) => world(&args),
        SwarmCommand::Agent(args) => agent(&args),
        SwarmCommand::BenchUdpAgent(args) => bench_udp_agent(&args),
    }
}

/// Writes a report to stdout; a reader that went away (`swarm verify … | head`) is no
/// error, the verdict is in the exit code.
pub(crate) fn print_to_stdout(
    write: impl FnOnce(&mut std::io::StdoutLock<'static>) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    match write(&mut std::io::stdout().lock()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}
