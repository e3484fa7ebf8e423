//! The `swarm` command line: what a user types, and what each subcommand does with it.
//! Arguments are only parsed here; scenarios are loaded after parsing, so `--help` works
//! whatever state a scenario file is in.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Parser, Subcommand};
use swarm_schemas::Scenario;
use swarm_schemas::summary::Summary;

use crate::exit_codes;
use crate::in_process;

/// Formation control of underactuated quadrotors, one process per vehicle.
///
/// A scenario file (TOML, see scenarios/) describes the vehicles, the reference, the
/// controller and its gains, the safety and sensing radii and the timing. Units are SI,
/// the earth frame is NED (z down: an altitude of 10 m is z = -10).
#[derive(Debug, Parser)]
#[command(name = "swarm", version)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario and write DIR/summary.json.
    ///
    /// Exit code 0: the run completed without collision; 2: it completed, but two
    /// vehicles came closer than the safety radius; 1: error.
    Run(RunArgs),
    /// Check scenario files without running them; report every problem found.
    Check {
        /// Scenario files to check.
        #[arg(required = true, value_name = "SCENARIO")]
        scenarios: Vec<PathBuf>,
    },
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scenario file.
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// Directory for the outputs [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Simulated time to run instead of the scenario's duration.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    pub duration: Option<f64>,
    /// Seed instead of the scenario's.
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Run world and agents in this one process. This is the only runtime so far, so it
    /// is also what happens without the flag.
    #[arg(long)]
    pub in_process: bool,
}

fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        Ok(s) => Err(format!("must be a positive number of seconds, got {s}")),
        Err(e) => Err(e.to_string()),
    }
}

/// Executes a parsed command line; the result is the process's exit code.
pub fn execute(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Run(args) => run(&args),
        Command::Check { scenarios } => check(&scenarios),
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
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(duration) = args.duration {
        scenario.timing.duration_s = duration;
    }
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scenario.name));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create output directory {}", out.display()))?;

    let summary = in_process::run(&scenario, &mut ());
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(&path, json + "\n")
        .with_context(|| format!("cannot write {}", path.display()))?;
    print_summary(&summary, &path)?;
    Ok(if summary.collisions == 0 {
        exit_codes::OK
    } else {
        exit_codes::SAFETY_VIOLATION
    })
}

fn print_summary(s: &Summary, path: &Path) -> std::io::Result<()> {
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
    writeln!(
        out,
        "  min distance {:.3} m (vehicles {} and {} at t = {:.2} s), safety radius {} m: {}",
        s.min_inter_agent_distance_m,
        s.min_distance_pair[0],
        s.min_distance_pair[1],
        s.min_distance_time_s,
        s.safety_radius_m,
        if s.collisions == 0 {
            "no collision".to_owned()
        } else {
            format!("{} COLLISIONS", s.collisions)
        }
    )?;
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
    writeln!(out, "  summary: {}", path.display())
}
