//! `swarm margin`: the largest value of one link setting — the latency, the jitter width
//! or the loss of the `--links` channels — at which every seed's run is still ok, found
//! by bisection instead of a grid.
//!
//! A run is ok as in a sweep ([`Row::ok`]: no collision, no vehicle crashed or diverged,
//! the worst final position error within `expect.final_position_error_m`). A value
//! passes when every seed's run there is ok. The search probes the range's low end (if it
//! fails there is no margin), its high end (if it passes the margin is at least that),
//! then halves the bracket [largest passing, smallest failing] until it is no wider than
//! the resolution, each probe snapped to the resolution's grid from the low end. A probe
//! runs the seed that failed last first and alone, then the others `jobs` at a time, and
//! stops at the first batch with a failing run: a failing value mostly costs one run.
//!
//! Bisection assumes that a value above a failing one fails too. Where it does not (a
//! controller that passes at 20 ms and fails at 5 ms), it finds one boundary of several,
//! which a grid sweep shows; the probes it made are in `margin.json`.
//!
//! Seeds are independent samples only where the seed changes something (random starts or
//! formations, the links' draws); at loss 0 a scenario without either repeats one run for
//! every seed. So the outcome at the margin is reported as the number of *distinct*
//! outcomes among the seeds' runs (`aggregate::same_outcome`: bit-equal closest
//! approach and final errors, equal collision and crash counts count once), and the share of passing samples is given with its 95 %
//! Wilson interval over that number.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use swarm_figures::plotting::OutputError;
use swarm_schemas::Scenario;
use swarm_schemas::channel::Channel;
use swarm_schemas::scenario::ScenarioError;
use swarm_schemas::summary::Summary;
use swarm_supervisor::output_lock::{OutputLock, OutputLockError};
use swarm_supervisor::overrides::{DEFAULT_CHANNELS, Overrides};

use super::aggregate::{Share, same_outcome};
use super::grid::SweepGrid;
use super::results::Row;
use super::run::{self, Job};
use super::{SweepError, create_dir, write_file};

/// Why a margin search failed.
#[derive(Debug, thiserror::Error)]
pub enum MarginError {
    /// The scenario file is missing or invalid.
    #[error(transparent)]
    Scenario(ScenarioError),
    /// A value of the range makes the scenario invalid.
    #[error(
        "the scenario with {setting} {value} and seed {seed} is invalid (hint: a --range the \
         scenario admits)"
    )]
    Value {
        setting: &'static str,
        value: String,
        seed: u64,
        #[source]
        source: ScenarioError,
    },
    /// The range or the resolution cannot be searched.
    #[error("{0}")]
    Request(String),
    /// Another search, sweep or run writes into the output directory.
    #[error(transparent)]
    Busy(#[from] OutputLockError),
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The runs of a probe could not be carried out.
    #[error(transparent)]
    Run(#[from] SweepError),
    /// Ctrl-C stopped the search (nothing is written).
    #[error(
        "interrupted: the search stopped before it found the margin; margin.json is not written"
    )]
    Interrupted,
}

/// The link setting a margin search varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Varied {
    /// The latency of every link of the channels, s.
    Latency,
    /// The width of a uniform jitter of every link of the channels, s.
    Jitter,
    /// The loss probability of every link of the channels.
    Loss,
}

impl Varied {
    /// Every setting, in the order of `--vary`'s help.
    pub const ALL: [Varied; 3] = [Varied::Latency, Varied::Jitter, Varied::Loss];

    /// The setting named `name` (its [`Varied::name`]).
    pub fn from_name(name: &str) -> Option<Varied> {
        Varied::ALL.into_iter().find(|v| v.name() == name)
    }

    /// Its name in `--vary`, the table and `margin.json`.
    pub fn name(self) -> &'static str {
        match self {
            Varied::Latency => "latency",
            Varied::Jitter => "jitter",
            Varied::Loss => "loss",
        }
    }

    /// The range searched without `--range`: up to 200 ms, or a loss of 1.
    pub fn default_range(self) -> (f64, f64) {
        match self {
            Varied::Latency | Varied::Jitter => (0.0, 0.2),
            Varied::Loss => (0.0, 1.0),
        }
    }

    /// `value` in its unit, e.g. `12 ms` or `0.35`.
    pub fn show(self, value: f64) -> String {
        match self {
            Varied::Latency | Varied::Jitter => super::grid::milliseconds(value),
            Varied::Loss => format!("{value}"),
        }
    }
}

/// A margin search, as the command line asked for it.
#[derive(Debug, Clone)]
pub struct MarginRequest {
    pub scenario: PathBuf,
    pub varied: Varied,
    /// The channels whose links are varied and fixed; empty: command and beacon.
    pub links: Vec<Channel>,
    /// The other settings of those links, held at these values (`None`: the scenario's).
    pub latency_s: Option<f64>,
    pub jitter_s: Option<f64>,
    pub loss: Option<f64>,
    /// The seeds every probe runs; `None`: the scenario's.
    pub seeds: Option<Vec<u64>>,
    /// The searched range, low below high.
    pub range: (f64, f64),
    /// The bracket's width at which the search stops, above 0.
    pub resolution: f64,
    /// Simulated time of each run instead of the scenario's.
    pub duration_s: Option<f64>,
    /// In-process runs at once.
    pub jobs: usize,
    /// Output directory; default `out/margin/<scenario name>`.
    pub out: Option<PathBuf>,
}

/// The runs at one value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub value: f64,
    /// Every seed's run was ok (a probe stops at its first batch with one that is not).
    pub passed: bool,
    /// The runs made, in the order run (the seed that failed last first).
    pub runs: Vec<ProbeRun>,
    /// The number of distinct outcomes among them (module doc).
    pub distinct_outcomes: usize,
}

/// One run of a probe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeRun {
    pub seed: u64,
    pub min_distance_m: Option<f64>,
    pub collisions: u64,
    pub crashed: u64,
    pub final_error_max_m: f64,
    pub ok: bool,
}

/// What a margin search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margin {
    pub scenario: String,
    pub varied: Varied,
    pub links: Vec<Channel>,
    pub range: (f64, f64),
    pub resolution: f64,
    pub seeds: Vec<u64>,
    /// The largest value probed at which every seed passed; `None` if the low end fails.
    pub margin: Option<f64>,
    /// The smallest value probed at which a seed failed; `None` if the high end passes.
    pub first_failing: Option<f64>,
    /// At the margin: the passing samples among the distinct outcomes, with its 95 %
    /// Wilson interval; `None` without a margin.
    pub passing: Option<Share>,
    /// Every probe, in the order made.
    pub probes: Vec<Probe>,
    /// The runs made in all.
    pub runs: usize,
}

impl Margin {
    /// The margin in words, e.g. `42 ms [44 ms]`, `≥ 200 ms`, `none: 0 ms fails`.
    pub fn describe(&self) -> String {
        let show = |v| self.varied.show(v);
        match (self.margin, self.first_failing) {
            (Some(m), Some(f)) => format!("{} [{}]", show(m), show(f)),
            (Some(m), None) => format!("≥ {}", show(m)),
            (None, Some(f)) => format!("none: {} fails", show(f)),
            (None, None) => "none".to_string(),
        }
    }
}

/// The value midway in (`low`, `high`) on the grid `origin + k · resolution`, strictly
/// inside; `None` when the bracket holds no grid value.
pub fn midpoint(low: f64, high: f64, origin: f64, resolution: f64) -> Option<f64> {
    let k = ((0.5 * (low + high) - origin) / resolution).round();
    let mid = origin + k * resolution;
    let mid = if mid <= low {
        origin + (k + 1.0) * resolution
    } else if mid >= high {
        origin + (k - 1.0) * resolution
    } else {
        mid
    };
    (mid > low && mid < high).then_some(mid)
}

/// Runs the search of `request`; writes `margin.json` to its output directory.
pub fn search(request: &MarginRequest) -> Result<(Margin, PathBuf), MarginError> {
    let base = Overrides {
        duration: request.duration_s,
        ..Overrides::default()
    }
    .load(&request.scenario)
    .map_err(MarginError::Scenario)?;
    let (low, high) = request.range;
    if !(low >= 0.0 && low < high) {
        return Err(MarginError::Request(format!(
            "the range {low} to {high} is not a range of non-negative values, low first"
        )));
    }
    if !(request.resolution > 0.0 && request.resolution.is_finite()) {
        return Err(MarginError::Request(format!(
            "the resolution {} is not a positive number",
            request.resolution
        )));
    }
    let seeds = request.seeds.clone().unwrap_or_else(|| vec![base.seed]);
    if seeds.is_empty() {
        return Err(MarginError::Request("no seeds to run".to_owned()));
    }
    let fixed = match request.varied {
        Varied::Latency => request.latency_s,
        Varied::Jitter => request.jitter_s,
        Varied::Loss => request.loss,
    };
    if fixed.is_some() {
        return Err(MarginError::Request(format!(
            "--{0} is the setting varied; it cannot also be held fixed (hint: leave --{0} out, \
             or vary another setting)",
            request.varied.name()
        )));
    }
    let links = if request.links.is_empty() {
        DEFAULT_CHANNELS.to_vec()
    } else {
        request.links.clone()
    };
    // Every value is validated before the first run: the ends of the range.
    for value in [request.range.0, request.range.1] {
        for &seed in &seeds {
            load(request, &links, value, seed)?;
        }
    }
    let dir = request
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/margin").join(&base.name));
    create_dir(&dir)?;
    let _held = OutputLock::take(&dir)?;
    let mut margin = Margin {
        scenario: base.name.clone(),
        varied: request.varied,
        links: links.clone(),
        range: request.range,
        resolution: request.resolution,
        seeds: seeds.clone(),
        margin: None,
        first_failing: None,
        passing: None,
        probes: Vec::new(),
        runs: 0,
    };
    let limit = base.expect.final_position_error_m;
    // The seeds in the order a probe runs them: the one that failed last first.
    let mut order = seeds.clone();
    let mut probe = |value: f64, margin: &mut Margin| -> Result<bool, MarginError> {
        let made = run_probe(request, &links, &order, value, limit)?;
        margin.runs += made.runs.len();
        let passed = made.passed;
        if let Some(failed) = made.runs.iter().find(|r| !r.ok) {
            let at = order
                .iter()
                .position(|s| *s == failed.seed)
                .expect("a seed of the probe");
            order[..=at].rotate_right(1);
        }
        margin.probes.push(made);
        Ok(passed)
    };
    if !probe(low, &mut margin)? {
        margin.first_failing = Some(low);
    } else if probe(high, &mut margin)? {
        margin.margin = Some(high);
    } else {
        let (mut passing, mut failing) = (low, high);
        while let Some(mid) = midpoint(passing, failing, low, request.resolution) {
            if probe(mid, &mut margin)? {
                passing = mid;
            } else {
                failing = mid;
            }
        }
        margin.margin = Some(passing);
        margin.first_failing = Some(failing);
    }
    margin.passing = margin.margin.and_then(|m| {
        let at = margin.probes.iter().find(|p| p.value == m)?;
        Some(Share::new(at.distinct_outcomes, at.distinct_outcomes))
    });
    let json = serde_json::to_string_pretty(&margin).expect("a margin serialises");
    write_file(&dir.join("margin.json"), &(json + "\n"))?;
    Ok((margin, dir))
}

/// The scenario of `request` with the varied setting at `value` and the seed `seed`.
fn load(
    request: &MarginRequest,
    links: &[Channel],
    value: f64,
    seed: u64,
) -> Result<Scenario, MarginError> {
    let mut overrides = Overrides {
        duration: request.duration_s,
        seed: Some(seed),
        latency: request.latency_s,
        jitter: request.jitter_s,
        loss: request.loss,
        links: links.to_vec(),
        agent_cmd: None,
    };
    match request.varied {
        Varied::Latency => overrides.latency = Some(value),
        Varied::Jitter => overrides.jitter = Some(value),
        Varied::Loss => overrides.loss = Some(value),
    }
    overrides
        .load(&request.scenario)
        .map_err(|source| MarginError::Value {
            setting: request.varied.name(),
            value: request.varied.show(value),
            seed,
            source,
        })
}

/// Every seed's run at `value`, in the order of `seeds`: the first alone, then
/// `request.jobs` at a time, until a batch has a failing run; `seeds` not empty.
fn run_probe(
    request: &MarginRequest,
    links: &[Channel],
    seeds: &[u64],
    value: f64,
    limit_m: f64,
) -> Result<Probe, MarginError> {
    let grid = SweepGrid::new(
        &load(request, links, value, seeds[0])?,
        links,
        None,
        None,
        None,
        None,
    );
    let point = grid.point(0);
    let mut runs = Vec::with_capacity(seeds.len());
    let mut rows: Vec<Row> = Vec::with_capacity(seeds.len());
    // The first seed alone (a failing value then costs one run), the others `jobs` at a
    // time.
    let (first, rest) = seeds.split_at(1);
    let batches = std::iter::once(first).chain(rest.chunks(request.jobs.max(1)));
    for batch in batches {
        let jobs = batch
            .iter()
            .map(|&seed| {
                Ok(Job {
                    index: 0,
                    point,
                    scenario: load(request, links, value, seed)?,
                    label: format!(
                        "{} {}, seed {seed}",
                        request.varied.name(),
                        request.varied.show(value)
                    ),
                    dir_name: String::new(),
                })
            })
            .collect::<Result<Vec<_>, MarginError>>()?;
        let mut made: Vec<(u64, Summary)> = Vec::with_capacity(jobs.len());
        let mut keep = |job: &Job, summary: &Summary| {
            made.push((job.scenario.seed, summary.clone()));
            Ok(())
        };
        match run::in_process(&jobs, request.jobs, &mut keep, Path::new("")) {
            Err(SweepError::Interrupted { .. }) => return Err(MarginError::Interrupted),
            outcome => outcome?,
        }
        made.sort_by_key(|(seed, _)| *seed);
        let before = runs.len();
        rows.extend(
            made.iter()
                .map(|(_, s)| Row::new(&grid, &point, s, limit_m)),
        );
        runs.extend(
            made.iter()
                .zip(&rows[before..])
                .map(|((seed, _), row)| ProbeRun {
                    seed: *seed,
                    min_distance_m: row.min_distance_m,
                    collisions: row.collisions,
                    crashed: row.crashed,
                    final_error_max_m: row.final_error_max_m,
                    ok: row.ok,
                }),
        );
        if runs[before..].iter().any(|r| !r.ok) {
            break;
        }
    }
    // Rows that are the same outcome as an earlier one count once.
    let distinct_outcomes = (0..rows.len())
        .filter(|&i| !rows[..i].iter().any(|r| same_outcome(r, &rows[i])))
        .count();
    Ok(Probe {
        value,
        passed: runs.len() == seeds.len() && runs.iter().all(|r| r.ok),
        runs,
        distinct_outcomes,
    })
}

#[cfg(test)]
mod tests;
