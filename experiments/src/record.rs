//! `sweep.json`: what a sweep ran — the scenario, the runner, the grid, the command line,
//! which shard — and its per-cell aggregates over seeds. `swarm sweep merge` reads the
//! plan and the shard back to put the parts' rows in grid order.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::aggregate::{Cell, Totals};
use super::grid::{Shard, SweepGrid};

/// How each point ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Runner {
    /// All in the sweep's process, several runs at once.
    InProcess,
    /// One multi-process lockstep run at a time.
    Processes,
}

/// What every part of a sweep has in common; parts with different plans do not merge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The scenario's name.
    pub scenario: String,
    /// The whole scenario as loaded (the file with `--duration`), so that a part or a
    /// journal of an edited file with the same name is told apart.
    #[serde(default)]
    pub scenario_settings: serde_json::Value,
    pub runner: Runner,
    /// Simulated time of each run, s.
    pub duration_s: f64,
    pub safety_radius_m: f64,
    /// `expect.final_position_error_m`, against which a run's worst final error is ok.
    pub final_position_error_limit_m: f64,
    pub grid: SweepGrid,
    /// Points of the whole grid.
    pub points: usize,
}

/// The contents of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The scenario file, as given.
    pub scenario_file: PathBuf,
    /// The command line that wrote this directory.
    pub command_line: Vec<String>,
    pub plan: Plan,
    /// The part of the grid in this directory's `results.csv` (0/1: all of it).
    pub shard: Shard,
    /// Merged directories: the command lines of their parts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<Vec<String>>,
    /// Aggregates per latency, jitter and loss over the seeds. Derived from
    /// `results.csv`, so not read back (a NaN error is written as `null`).
    #[serde(skip_deserializing)]
    pub cells: Vec<Cell>,
    /// All the runs here together: the shares collision-free, crash-free, converged and
    /// ok, with their 95 % intervals. Derived from `results.csv`, not read back.
    #[serde(skip_deserializing)]
    pub totals: Option<Totals>,
}
