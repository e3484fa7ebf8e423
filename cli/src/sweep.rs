//! `swarm sweep` and `swarm sweep merge`: their arguments and handler over crate
//! `swarm-experiments`.

use std::path::PathBuf;

use clap::Subcommand;

use swarm_experiments::{self, grid, record::Runner};
use swarm_schemas::channel::Channel;
use swarm_supervisor::exit_codes;
use swarm_supervisor::overrides::{channel_parser, positive};

pub(crate) const SHARDS_HELP: &str = r#"Sharding over a cluster (scripts to copy for Slurm: sweeps/slurm/):
  --shard I/N runs the points whose index modulo N is I and writes a partial directory
  (results.csv and sweep.json, no heat maps); `swarm sweep merge` joins the N parts into
  the directory the whole grid would have written, heat maps included.

  A Slurm job array with task ids 0 to N-1, `sbatch --array=0-9 sweep.sh`, whose
  sweep.sh runs
    swarm sweep scenarios/c1-goal.toml --latency 0,5ms,10ms,20ms --loss 0,0.1,0.3 \
      --seeds 1-10 --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT \
      --out results/shard-$SLURM_ARRAY_TASK_ID
  (add --resume, and a task that is requeued after preemption or a time limit keeps
  the runs it had finished) then, once every task has finished (e.g. sbatch
  --dependency=afterok:<job id>):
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
    #[arg(long, value_name = "CHANNEL,...", value_delimiter = ',', value_parser = channel_parser())]
    pub links: Vec<Channel>,
    #[command(flatten)]
    pub runs: RunsArgs,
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
    /// Go on with a sweep that was stopped (Ctrl-C, killed, a cluster's time limit) in the
    /// same output directory: the runs in its journal.csv are kept, not run again, and
    /// the others run. The scenario, grid, duration, runner and shard must be the ones
    /// it was started with; without a journal the sweep starts from the first point.
    #[arg(long)]
    pub resume: bool,
}

/// The runs of a sweep or a margin search: their seeds, duration and parallelism.
#[derive(Debug, clap::Args)]
pub struct RunsArgs {
    /// Seeds: a range `1-10`, a list `1,4,7` or both `1-3,7` [default: the scenario's].
    #[arg(long, value_name = "SEEDS", value_parser = grid::seed_list)]
    pub seeds: Option<grid::Seeds>,
    /// Simulated time of each run instead of the scenario's duration.
    #[arg(long, value_name = "SECONDS", value_parser = positive)]
    pub duration: Option<f64>,
    /// In-process runs at once [default: the available parallelism].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
}

impl RunsArgs {
    /// `--jobs`, or the available parallelism.
    pub fn jobs(&self) -> usize {
        match self.jobs {
            Some(n) => n as usize,
            None => std::thread::available_parallelism().map_or(1, usize::from),
        }
    }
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

pub(crate) fn sweep(args: SweepArgs) -> anyhow::Result<i32> {
    let command_line = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let outcome = match args.command {
        Some(SweepCommand::Merge { dirs, out }) => {
            swarm_experiments::merge(&dirs, out.as_deref(), command_line)?
        }
        None => {
            let scenario = args
                .scenario
                .ok_or_else(|| anyhow::anyhow!("SCENARIO is missing"))?;
            let jobs = args.runs.jobs();
            let request = swarm_experiments::Request {
                scenario,
                links: args.links,
                latency_s: args.latency.map(|l| l.0),
                jitter_s: args.jitter.map(|l| l.0),
                loss: args.loss.map(|l| l.0),
                seeds: args.runs.seeds.map(|s| s.0),
                duration_s: args.runs.duration,
                runner: if args.processes {
                    Runner::Processes
                } else {
                    Runner::InProcess
                },
                jobs,
                out: args.out,
                shard: args.shard.unwrap_or(grid::Shard::ALL),
                resume: args.resume,
                command_line,
            };
            swarm_experiments::run(&request)?
        }
    };
    if let Err(e) = swarm_experiments::table::write(&mut std::io::stdout().lock(), &outcome)
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        return Err(e.into());
    }
    Ok(exit_codes::OK)
}
