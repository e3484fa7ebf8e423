//! `swarm sweep`: one scenario over a grid of link latencies, jitters, losses and seeds.
//! Each point is the scenario with those settings as command-line overrides (validated
//! like `swarm run`'s), run in-process or as a multi-process lockstep run; the sweep
//! writes one CSV row per run, `sweep.json` (the plan and per-cell aggregates) and heat
//! maps. A shard runs every N-th point and writes a partial directory; [`merge`] joins
//! the shards' directories into the directory the whole grid would have written.
//!
//! - [`grid`]: the axes, their product, shards, the command-line lists;
//! - `run`: running the points; [`journal`]: each finished run's row as it finishes, for
//!   `--resume`; [`results`]: `results.csv`; [`record`]: `sweep.json`;
//! - [`aggregate`]: the statistics per cell; [`plot`]: the heat maps; [`table`]: the
//!   table on stdout;
//! - [`margin`]: `swarm margin`, the largest passing value of one link setting, by
//!   bisection over the same runs.

pub mod aggregate;
pub mod grid;
pub mod journal;
pub mod margin;
pub mod plot;
pub mod record;
pub mod results;
mod run;
pub mod table;

use std::path::{Path, PathBuf};
use std::time::Instant;

use swarm_schemas::scenario::ScenarioError;
use swarm_schemas::summary::Summary;

use grid::{Point, Shard, SweepGrid};
use journal::{Finished, Journal};
use record::{Plan, Record, Runner};
use results::Row;
use swarm_figures::plotting::OutputError;
use swarm_schemas::channel::Channel;
use swarm_supervisor::output_lock::{OutputLock, OutputLockError};
use swarm_supervisor::overrides::Overrides;
use swarm_supervisor::supervise;

/// A sweep to run, as the command line asked for it.
#[derive(Debug, Clone)]
pub struct Request {
    pub scenario: PathBuf,
    /// The channels the link axes set; empty: the default ones.
    pub links: Vec<Channel>,
    /// The levels of each axis; `None`: the scenario's own setting.
    pub latency_s: Option<Vec<f64>>,
    pub jitter_s: Option<Vec<f64>>,
    pub loss: Option<Vec<f64>>,
    pub seeds: Option<Vec<u64>>,
    /// Simulated time of each run instead of the scenario's.
    pub duration_s: Option<f64>,
    pub runner: Runner,
    /// In-process runs at once.
    pub jobs: usize,
    /// Output directory; default `out/sweep/<scenario name>` (a shard's under it).
    pub out: Option<PathBuf>,
    pub shard: Shard,
    /// Keep the runs in the output directory's journal and run only the others.
    pub resume: bool,
    /// The command line, recorded in `sweep.json`.
    pub command_line: Vec<String>,
}

/// What a sweep or a merge wrote.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    pub dir: PathBuf,
    pub record: Record,
    /// Each run's point and row, in grid order.
    pub runs: Vec<(Point, Row)>,
    /// The files written, in `dir`.
    pub files: Vec<PathBuf>,
    /// Wall time of the sweep (of the merge, for a merge).
    pub wall_time_s: f64,
    /// Runs taken from the journal of an earlier, stopped sweep (`--resume`).
    pub resumed: usize,
}

/// Why a sweep failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario file is missing or invalid.
    #[error(transparent)]
    Scenario(ScenarioError),
    /// A point's settings make the scenario invalid.
    #[error("grid point {index} ({point})")]
    Point {
        index: usize,
        point: String,
        #[source]
        source: ScenarioError,
    },
    /// The shard has no point of the grid.
    #[error(
        "shard {shard} has no points: the grid has {points} (hint: use at most {points} shards)"
    )]
    EmptyShard { shard: Shard, points: usize },
    /// A multi-process run could not be carried out.
    #[error("the multi-process run of {point} failed")]
    Run {
        point: String,
        #[source]
        source: supervise::RunError,
    },
    /// Ctrl-C stopped a sweep.
    #[error(
        "interrupted after {done} of {total} runs (the finished runs are in {}; go on \
         with the same command and --resume)",
        runs.display()
    )]
    Interrupted {
        done: usize,
        total: usize,
        runs: PathBuf,
    },
    /// Another sweep or run writes into the output directory.
    #[error(transparent)]
    Busy(#[from] OutputLockError),
    /// `--resume` into a directory of another sweep.
    #[error(
        "cannot resume the sweep in {}: its {what} differs from this command's (hint: \
         give the command that started it, or another --out)",
        dir.display()
    )]
    ResumeMismatch { dir: PathBuf, what: &'static str },
    /// A sweep without `--resume` into the directory of a stopped one.
    #[error(
        "{} holds a sweep that was stopped with {runs} runs finished (its journal.csv) \
         (hint: go on with the same command and --resume, or give another --out, or remove \
         the directory to start again)",
        dir.display()
    )]
    Stopped { dir: PathBuf, runs: usize },
    /// The journal or the plan of the sweep to resume cannot be read.
    #[error("cannot resume from {}: {message}", path.display())]
    ResumeRead { path: PathBuf, message: String },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Why a merge failed.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No directory was given.
    #[error("no directory to merge")]
    NoParts,
    /// A part's `sweep.json` or `results.csv` could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Read { path: PathBuf, message: String },
    /// Two parts come from different sweeps.
    #[error(
        "{} is not a part of the sweep in {}: its {what} differs",
        dir.display(), first.display()
    )]
    Mismatch {
        dir: PathBuf,
        first: PathBuf,
        what: &'static str,
    },
    /// A part's CSV does not hold its shard's rows.
    #[error("{} holds {rows} rows, but shard {shard} of {points} points has {expected}", path.display())]
    RowCount {
        path: PathBuf,
        rows: usize,
        shard: Shard,
        points: usize,
        expected: usize,
    },
    /// Two parts hold the same point.
    #[error("{} and {} both hold grid point {index} (hint: merge each shard once)", a.display(), b.display())]
    Overlap {
        a: PathBuf,
        b: PathBuf,
        index: usize,
    },
    /// Another sweep or merge writes into the output directory.
    #[error(transparent)]
    Busy(#[from] OutputLockError),
    /// The parts do not cover the grid.
    #[error(
        "the parts hold {held} of the {points} grid points; point {first_missing} is missing (hint: give the directory of every shard)"
    )]
    Missing {
        held: usize,
        points: usize,
        first_missing: usize,
    },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Names of the files in a sweep's directory.
pub const RESULTS_CSV: &str = "results.csv";
pub const SWEEP_JSON: &str = "sweep.json";

/// Runs the points of `request`'s shard of the grid and writes the results.
pub fn run(request: &Request) -> Result<SweepOutcome, SweepError> {
    let started = Instant::now();
    let base = Overrides {
        duration: request.duration_s,
        ..Overrides::default()
    }
    .load(&request.scenario)
    .map_err(SweepError::Scenario)?;
    let grid = SweepGrid::new(
        &base,
        &request.links,
        request.latency_s.clone(),
        request.jitter_s.clone(),
        request.loss.clone(),
        request.seeds.clone(),
    );
    let points = grid.point_count();
    let plan = Plan {
        scenario: base.name.clone(),
        scenario_settings: serde_json::to_value(&base).expect("a scenario serialises"),
        runner: request.runner,
        duration_s: base.timing.duration_s,
        safety_radius_m: base.avoidance.safety_radius_m,
        final_position_error_limit_m: base.expect.final_position_error_m,
        grid,
        points,
    };
    let dir = request
        .out
        .clone()
        .unwrap_or_else(|| default_dir(&plan.scenario, request.shard));
    create_dir(&dir)?;
    let _held = OutputLock::take(&dir)?;
    let mut finished = if request.resume {
        resumable(&dir, &plan, request.shard)?
    } else {
        refuse_stopped(&dir)?;
        Finished::new()
    };
    let resumed = finished.len();
    let grid = &plan.grid;
    let jobs = request
        .shard
        .indices(points)
        .filter(|index| !finished.contains_key(index))
        .map(|index| {
            let point = grid.point(index);
            let label = grid.describe(&point);
            let scenario = grid
                .overrides(&point, request.duration_s)
                .load(&request.scenario)
                .map_err(|source| SweepError::Point {
                    index,
                    point: label.clone(),
                    source,
                })?;
            Ok(run::Job {
                index,
                point,
                scenario,
                label,
                dir_name: grid.dir_name(&point),
            })
        })
        .collect::<Result<Vec<_>, SweepError>>()?;
    if jobs.is_empty() && resumed == 0 {
        return Err(SweepError::EmptyShard {
            shard: request.shard,
            points,
        });
    }
    let mut record = Record {
        scenario_file: request.scenario.clone(),
        command_line: request.command_line.clone(),
        cells: Vec::new(),
        totals: None,
        plan,
        shard: request.shard,
        merged_from: Vec::new(),
    };
    // Nothing in the directory changes before every point is validated. Then the
    // journal (fresh, or the rows kept), so that no plan is ever beside another
    // sweep's rows; an earlier sweep's results, which would not match it; and the plan,
    // against which a sweep stopped half-way is resumed.
    let mut journal = Journal::start(&dir, &finished)?;
    remove_file(&dir.join(RESULTS_CSV))?;
    write_record(&dir, &record)?;
    let limit = record.plan.final_position_error_limit_m;
    let mut done = |job: &run::Job, summary: &Summary| -> Result<(), OutputError> {
        let row = Row::new(&record.plan.grid, &job.point, summary, limit);
        journal.append(job.index, &row)?;
        finished.insert(job.index, row);
        Ok(())
    };
    match request.runner {
        Runner::InProcess => run::in_process(
            &jobs,
            request.jobs,
            &mut done,
            &dir.join(journal::JOURNAL_CSV),
        )?,
        Runner::Processes => run::processes(&jobs, &dir, &mut done)?,
    }
    let runs: Vec<(Point, Row)> = finished
        .into_iter()
        .map(|(index, row)| (record.plan.grid.point(index), row))
        .collect();
    record.cells = aggregate::cells(&record.plan.grid, &runs, limit);
    record.totals = aggregate::totals(&runs, limit);
    let mut outcome = write_outcome(dir, record, runs, started)?;
    outcome.resumed = resumed;
    Ok(outcome)
}

/// Refuses to start afresh over the journal of a stopped sweep (one without its
/// `results.csv`), which `--resume` would go on with.
fn refuse_stopped(dir: &Path) -> Result<(), SweepError> {
    if dir.join(RESULTS_CSV).exists() {
        return Ok(());
    }
    match journal::read(dir) {
        Ok(finished) if !finished.is_empty() => Err(SweepError::Stopped {
            dir: dir.to_path_buf(),
            runs: finished.len(),
        }),
        // Nothing finished, or a journal too damaged to resume from: nothing to keep.
        _ => Ok(()),
    }
}

/// The finished runs of the sweep in `dir` that `plan`'s `shard` resumes: none without a
/// journal; refused when the directory's plan or shard is not this one.
fn resumable(dir: &Path, plan: &Plan, shard: Shard) -> Result<Finished, SweepError> {
    let path = dir.join(journal::JOURNAL_CSV);
    let finished = journal::read(dir).map_err(|message| SweepError::ResumeRead {
        path: path.clone(),
        message,
    })?;
    if finished.is_empty() {
        return Ok(finished);
    }
    let path = dir.join(SWEEP_JSON);
    let record: Record = std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|text| serde_json::from_str(&text).map_err(|e| e.to_string()))
        .map_err(|message| SweepError::ResumeRead { path, message })?;
    let what = difference(plan, &record.plan).or((record.shard != shard).then_some("shard"));
    if let Some(what) = what {
        return Err(SweepError::ResumeMismatch {
            dir: dir.to_path_buf(),
            what,
        });
    }
    if let Some(index) = finished
        .keys()
        .find(|&&i| i >= plan.points || i % shard.count != shard.index)
    {
        return Err(SweepError::ResumeRead {
            path: dir.join(journal::JOURNAL_CSV),
            message: format!("grid point {index} is not one of shard {shard}'s"),
        });
    }
    // Each row is its point's: the same link settings and seed.
    let grid = &plan.grid;
    if let Some((index, _)) = finished.iter().find(|(i, row)| {
        let p = grid.point(**i);
        (row.latency_s, row.jitter_s, row.loss, row.seed)
            != (
                grid.latency_s.value(p.latency),
                grid.jitter_s.value(p.jitter),
                grid.loss.value(p.loss),
                grid.seeds[p.seed],
            )
    }) {
        return Err(SweepError::ResumeRead {
            path: dir.join(journal::JOURNAL_CSV),
            message: format!("the row of grid point {index} is not that point's settings"),
        });
    }
    Ok(finished)
}

/// Joins the directories of a sweep's shards into one, as the whole grid run at once
/// would have written it; `out` defaults to `out/sweep/<scenario name>`.
pub fn merge(
    dirs: &[PathBuf],
    out: Option<&Path>,
    command_line: Vec<String>,
) -> Result<SweepOutcome, MergeError> {
    let started = Instant::now();
    let parts = dirs
        .iter()
        .map(|dir| read_part(dir))
        .collect::<Result<Vec<_>, _>>()?;
    let (Some(first_dir), Some((first, _))) = (dirs.first(), parts.first()) else {
        return Err(MergeError::NoParts);
    };
    let plan = first.plan.clone();
    // Every part checked against the plan before anything is allocated for the grid:
    // the rows each holds bound what the grid may claim.
    for (dir, (record, rows)) in dirs.iter().zip(&parts) {
        if let Some(what) = difference(&plan, &record.plan) {
            return Err(MergeError::Mismatch {
                dir: dir.clone(),
                first: first_dir.clone(),
                what,
            });
        }
        let expected = record.shard.len(plan.points);
        if rows.len() != expected {
            return Err(MergeError::RowCount {
                path: dir.join(RESULTS_CSV),
                rows: rows.len(),
                shard: record.shard,
                points: plan.points,
                expected,
            });
        }
    }
    // The rows by index: as many entries as the parts hold rows, whatever the grid claims.
    let mut slots: std::collections::BTreeMap<usize, (Row, &Path)> = Default::default();
    for (dir, (record, rows)) in dirs.iter().zip(&parts) {
        for (index, row) in record.shard.indices(plan.points).zip(rows) {
            if let Some((_, other)) = slots.get(&index) {
                return Err(MergeError::Overlap {
                    a: other.to_path_buf(),
                    b: dir.clone(),
                    index,
                });
            }
            slots.insert(index, (row.clone(), dir));
        }
    }
    let held = slots.len();
    if held != plan.points {
        let first_missing = (0..).find(|i| !slots.contains_key(i)).unwrap_or(held);
        return Err(MergeError::Missing {
            held,
            points: plan.points,
            first_missing,
        });
    }
    let runs: Vec<(Point, Row)> = slots
        .into_iter()
        .map(|(index, (row, _))| (plan.grid.point(index), row))
        .collect();
    let record = Record {
        scenario_file: first.scenario_file.clone(),
        command_line,
        cells: aggregate::cells(&plan.grid, &runs, plan.final_position_error_limit_m),
        totals: aggregate::totals(&runs, plan.final_position_error_limit_m),
        shard: Shard::ALL,
        merged_from: parts.iter().map(|(r, _)| r.command_line.clone()).collect(),
        plan,
    };
    let dir = out.map_or_else(
        || default_dir(&record.plan.scenario, Shard::ALL),
        Path::to_path_buf,
    );
    create_dir(&dir)?;
    let _held = OutputLock::take(&dir)?;
    Ok(write_outcome(dir, record, runs, started)?)
}

/// `out/sweep/<scenario>`, and a shard's `shard-<I>-of-<N>` under it.
fn default_dir(scenario: &str, shard: Shard) -> PathBuf {
    let dir = Path::new("out").join("sweep").join(scenario);
    if shard.is_all() {
        dir
    } else {
        dir.join(format!("shard-{}-of-{}", shard.index, shard.count))
    }
}

/// A part's record and rows.
fn read_part(dir: &Path) -> Result<(Record, Vec<Row>), MergeError> {
    let path = dir.join(SWEEP_JSON);
    let read = |message: String| MergeError::Read {
        path: path.clone(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| read(e.to_string()))?;
    let record: Record = serde_json::from_str(&text).map_err(|e| read(e.to_string()))?;
    if !record.shard.is_valid() {
        return Err(read(format!(
            "shard {} is not a part of a grid",
            record.shard
        )));
    }
    let points = record.plan.grid.checked_point_count();
    if points != Some(record.plan.points) {
        return Err(read(match points {
            None => "an axis of its grid has no level".to_owned(),
            Some(n) => format!("its grid has {n} points, not {}", record.plan.points),
        }));
    }
    let path = dir.join(RESULTS_CSV);
    let rows = results::read_csv(&path).map_err(|message| MergeError::Read { path, message })?;
    Ok((record, rows))
}

/// What differs between two parts' plans, if anything.
fn difference(a: &Plan, b: &Plan) -> Option<&'static str> {
    [
        (
            a.scenario != b.scenario || a.scenario_settings != b.scenario_settings,
            "scenario",
        ),
        (a.runner != b.runner, "runner"),
        (a.duration_s != b.duration_s, "duration"),
        (a.safety_radius_m != b.safety_radius_m, "safety radius"),
        (
            a.final_position_error_limit_m != b.final_position_error_limit_m,
            "expected final error",
        ),
        (a.grid != b.grid || a.points != b.points, "grid"),
    ]
    .into_iter()
    .find_map(|(differs, what)| differs.then_some(what))
}

/// Writes `results.csv`, `sweep.json` and, for the whole grid, the heat maps.
/// Writes the outputs of a sweep or a merge into `dir`: what it wrote, and how long it took
/// since `started`.
fn write_outcome(
    dir: PathBuf,
    record: Record,
    runs: Vec<(Point, Row)>,
    started: std::time::Instant,
) -> Result<SweepOutcome, OutputError> {
    let files = write(&dir, &record, &runs)?;
    Ok(SweepOutcome {
        dir,
        record,
        runs,
        files,
        wall_time_s: started.elapsed().as_secs_f64(),
        resumed: 0,
    })
}

fn write(dir: &Path, record: &Record, runs: &[(Point, Row)]) -> Result<Vec<PathBuf>, OutputError> {
    let rows: Vec<Row> = runs.iter().map(|(_, row)| row.clone()).collect();
    let csv = dir.join(RESULTS_CSV);
    write_file(&csv, &results::to_csv(&rows))?;
    let json = write_record(dir, record)?;
    let mut files = vec![csv, json];
    if record.shard.is_all() {
        files.extend(plot::heat_maps(dir, &record.plan, runs)?);
    }
    Ok(files)
}

/// Writes `sweep.json`.
fn write_record(dir: &Path, record: &Record) -> Result<PathBuf, OutputError> {
    let json = dir.join(SWEEP_JSON);
    let text = serde_json::to_string_pretty(record).expect("a record serialises");
    write_file(&json, &(text + "\n"))?;
    Ok(json)
}

fn remove_file(path: &Path) -> Result<(), OutputError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(OutputError::Write {
            path: path.to_path_buf(),
            source: e,
        }),
        _ => Ok(()),
    }
}

fn create_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Write {
        path: dir.to_path_buf(),
        source,
    })
}

fn write_file(path: &Path, contents: &str) -> Result<(), OutputError> {
    std::fs::write(path, contents).map_err(|source| OutputError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests;
