//! `swarm verify`: re-runs the scenario a recording holds (overrides merged, its seed) in
//! this process, through the same [`Scheduler`](swarm_world::Scheduler) the world process
//! uses, and compares every recorded frame with the re-run's, bit for bit.
//!
//! A lockstep run is repeatable: every frame must be identical. Two kinds of run are not,
//! and the verdict says so (exit code [`NOT_REPRODUCIBLE`](exit_codes::NOT_REPRODUCIBLE)
//! when what can be compared matches):
//! - on the realtime clock every command took effect when it arrived on the wall clock,
//!   so only the start (frame 0) is compared exactly; after it the re-run's deviation is
//!   reported as information;
//! - a lockstep run in which an agent missed its deadline (`NOT LOCKSTEP`) went on with
//!   that vehicle's motors cut at a tick that depended on the machine: frames up to that
//!   tick are compared exactly, later ones measured.
//!
//! Frames the recorder lost (a gap in the ticks) are not compared, only counted.
//!
//! A run whose vehicles were flown by `[external]` programs cannot start them again: its
//! re-run's agents send the recorded commands instead (`recorded_commands`), so what is
//! verified is the world — dynamics, admission, links — and the report says so.
//!
//! The re-run is observed through [`Progress::frame`], which the in-process runner calls
//! for every frame anyway, so the runner is neither duplicated nor slowed. Files:
//! `compare` holds the comparison itself.

mod compare;
mod recorded_commands;

pub use compare::{Comparison, Deviation, Divergence, Field, Largest, Mismatch, Quantity};

use std::io::Write;
use std::path::{Path, PathBuf};

use swarm_schemas::wire::{FrameHeader, VehicleState};

use crate::exit_codes;
use crate::in_process;
use crate::progress::Progress;
use crate::reproducibility::{self, Reproducibility};
use compare::FrameComparison;
use swarm_recorder::{ReadError, Recording};

/// Why a recording could not be verified.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    /// The recording does not open (the reader's message says what to do).
    #[error("cannot verify {file}")]
    Read {
        file: String,
        /// Boxed: a result's error stays small.
        #[source]
        source: Box<ReadError>,
    },
    /// The recording has no frame at all.
    #[error("{file} holds no frame to compare (hint: was the run stopped before it began?)")]
    NoFrames { file: String },
    /// The run had `[external]` vehicles, and the recording lacks a command to re-run
    /// the world against.
    #[error(
        "{file} was flown by [external] programs, and holds no command of vehicle \
         {vehicle} for tick {tick}: verify re-runs the world against every recorded \
         command (hint: an agent that was lost or late, or a recording cut short, cannot \
         be verified)"
    )]
    External {
        file: String,
        vehicle: u32,
        tick: u64,
    },
}

/// The outcome of `swarm verify`.
#[derive(Debug, Clone)]
pub struct Verification {
    pub file: PathBuf,
    pub scenario: String,
    pub vehicles: usize,
    /// The recording's clock: `lockstep` or `realtime`.
    pub clock: String,
    /// The version of swarm that recorded it, and this one.
    pub recorded_by: String,
    pub verified_by: &'static str,
    pub limits: Reproducibility,
    /// Frames the re-run has: one per tick and the final one.
    pub rerun_frames: u64,
    pub comparison: Comparison,
    /// Wall time of the re-run, s.
    pub rerun_wall_s: f64,
    /// The re-run's agents sent the recorded commands (a run with `[external]`
    /// vehicles, whose programs it cannot start): the world is verified, not the agents.
    pub recorded_commands: bool,
}

impl Verification {
    /// [`exit_codes::OK`] when every frame is identical, [`exit_codes::NOT_REPRODUCIBLE`]
    /// when the run cannot be repeated exactly but what can be compared is identical,
    /// else [`exit_codes::DIFFERENT`].
    pub fn exit_code(&self) -> i32 {
        if !self.comparison.identical() {
            exit_codes::DIFFERENT
        } else if self.limits.exact_through().is_some() {
            exit_codes::NOT_REPRODUCIBLE
        } else {
            exit_codes::OK
        }
    }
}

/// Verifies the recording at `path` (a `run.mcap`, or the directory holding one).
pub fn verify(path: &Path) -> Result<Verification, VerifyError> {
    let file = reproducibility::locate(path);
    let recording = Recording::open(&file).map_err(|source| VerifyError::Read {
        file: file.display().to_string(),
        source: Box::new(source),
    })?;
    verify_recording(recording, file)
}

/// [`verify`] of a recording already read from `file`.
pub fn verify_recording(
    mut recording: Recording,
    file: PathBuf,
) -> Result<Verification, VerifyError> {
    if recording.frames.is_empty() {
        return Err(VerifyError::NoFrames {
            file: file.display().to_string(),
        });
    }
    // The recorder writes frames in tick order; a stable sort keeps that for free and
    // leaves a repeated tick in place, where the comparison counts it.
    recording.frames.sort_by_key(|f| f.tick);
    let limits = Reproducibility::of(&recording);
    let scenario = &recording.run.scenario;
    // An [external] run's programs cannot be started again: agents that send what they
    // sent, as recorded.
    let replayed = match scenario.external {
        None => None,
        Some(_) => Some(
            recorded_commands::agents(scenario, &recording).map_err(|m| VerifyError::External {
                file: file.display().to_string(),
                vehicle: m.vehicle,
                tick: m.tick,
            })?,
        ),
    };
    let mut observer = Observer(FrameComparison::new(
        &recording.frames,
        limits.exact_through(),
    ));
    let summary = match replayed {
        None => in_process::run(scenario, &mut observer),
        Some(agents) => in_process::run_agents(scenario, agents, &mut observer).summary,
    };
    Ok(Verification {
        scenario: scenario.name.clone(),
        vehicles: scenario.fleet.count,
        clock: recording.run.clock.clone(),
        recorded_by: recording.run.swarm_version.clone(),
        verified_by: env!("CARGO_PKG_VERSION"),
        rerun_frames: scenario.timing.ticks() + 1,
        comparison: observer.0.finish(),
        rerun_wall_s: summary.wall_time_s,
        recorded_commands: scenario.external.is_some(),
        limits,
        file,
    })
}

/// The re-run's frames, handed to the comparison.
struct Observer<'r>(FrameComparison<'r>);

impl Progress for Observer<'_> {
    fn advance(&mut self, _: u64, _: u64) {}

    fn frame(&mut self, header: &FrameHeader, frame: &[VehicleState]) {
        self.0.observe(header, frame);
    }
}

/// A difference for the reports: 0, or three significant digits.
pub(crate) fn difference(x: f64) -> String {
    if x == 0.0 {
        "0".to_owned()
    } else {
        format!("{x:.3e}")
    }
}

/// `n` of `noun`, e.g. `1 frame`, `3 frames`, `2 deadline misses`.
pub(crate) fn count(n: u64, noun: &str) -> String {
    match (n, noun.ends_with('s')) {
        (1, _) => format!("1 {noun}"),
        (_, true) => format!("{n} {noun}es"),
        (_, false) => format!("{n} {noun}s"),
    }
}

/// Writes the report line `  <n noun> <why>: not compared`, or nothing for `n` = 0.
pub(crate) fn not_compared(
    out: &mut impl Write,
    n: u64,
    noun: &str,
    why: &str,
) -> std::io::Result<()> {
    if n > 0 {
        writeln!(out, "  {} {why}: not compared", count(n, noun))?;
    }
    Ok(())
}

/// Rows of the deviation table of a run that cannot be repeated exactly.
const DEVIATION_ROWS: usize = 10;

/// Writes the human report of `v`.
pub fn write_report(v: &Verification, out: &mut impl Write) -> std::io::Result<()> {
    let c = &v.comparison;
    writeln!(
        out,
        "{}: {}, {} vehicles, {} clock, recorded by swarm {}, re-run in-process by swarm {} in {:.3} s",
        v.file.display(),
        v.scenario,
        v.vehicles,
        v.clock,
        v.recorded_by,
        v.verified_by,
        v.rerun_wall_s
    )?;
    if v.recorded_commands {
        writeln!(
            out,
            "  the vehicles were flown by [external] programs: the world re-ran against \
             the commands they sent, as recorded"
        )?;
    }
    let span = match c.ticks {
        Some((first, last)) => format!("ticks {first} to {last}"),
        None => "no tick".to_owned(),
    };
    writeln!(
        out,
        "  {} of {} compared ({span}) of the re-run's {}",
        count(c.compared, "frame"),
        count(v.vehicles as u64, "vehicle"),
        v.rerun_frames
    )?;
    not_compared(
        out,
        c.missing,
        "frame",
        "missing from the recording (lost by the recorder)",
    )?;
    if c.after_end > 0 {
        writeln!(
            out,
            "  the recording ends {} before the re-run (the run ended early, or the \
             file was recovered): those are not compared",
            count(c.after_end, "frame")
        )?;
    }
    if c.unmatched > 0 {
        writeln!(
            out,
            "  {} without a counterpart in the re-run (a repeated tick, or ticks past \
             its end)",
            count(c.unmatched, "recorded frame")
        )?;
    }
    let exact_through = v.limits.exact_through();
    if let Some(last) = exact_through {
        write_limits(v, last, out)?;
    }
    match &c.first {
        None if c.unmatched == 0 => {
            let what = match exact_through {
                None => "every frame".to_owned(),
                Some(last) => format!("the {} up to tick {last}", count(c.compared_exact, "frame")),
            };
            writeln!(out, "  IDENTICAL: {what} bit for bit")?;
        }
        None => writeln!(out, "  DIFFERENT: the frames do not line up")?,
        Some(d) => write_divergence(d, out)?,
    }
    if !c.identical() || exact_through.is_some() {
        write_largest(c, out)?;
    }
    if exact_through.is_some() {
        write_deviation(&c.deviation, out)?;
    }
    Ok(())
}

fn write_limits(v: &Verification, last: u64, out: &mut impl Write) -> std::io::Result<()> {
    let limits = &v.limits;
    if limits.realtime {
        writeln!(
            out,
            "  NOT REPRODUCIBLE: on the realtime clock each command took effect when it \
             arrived on the wall clock; the re-run is lockstep, so only the start (tick 0) \
             can be compared exactly, the rest is measured"
        )?;
    }
    if let Some(miss) = limits.deadline_misses.iter().min_by_key(|m| m.tick) {
        let agents = {
            let mut ids: Vec<u32> = limits.deadline_misses.iter().map(|m| m.agent).collect();
            ids.sort_unstable();
            ids.dedup();
            ids.iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            out,
            "  NOT LOCKSTEP: {} on /events (agents {agents}), the first by \
             agent {} at tick {}: the world went on with its motors cut when the machine's \
             timing said so, so frames up to tick {last} are compared exactly, the rest is \
             measured",
            count(limits.deadline_misses.len() as u64, "deadline miss"),
            miss.agent,
            miss.tick
        )?;
    }
    Ok(())
}

fn write_divergence(d: &Divergence, out: &mut impl Write) -> std::io::Result<()> {
    let at = format!("tick {} (t = {:.3} s)", d.tick, d.sim_time_ns as f64 * 1e-9);
    match &d.mismatch {
        Mismatch::Value {
            vehicle,
            field,
            recorded,
            rerun,
        } => writeln!(
            out,
            "  DIFFERENT: first at {at}, vehicle {vehicle}, {field}: recorded {recorded:?}, \
             re-run {rerun:?} (difference {})",
            difference(rerun - recorded)
        ),
        Mismatch::Frame(what) => writeln!(out, "  DIFFERENT: first at {at}: {what}"),
    }
}

fn write_largest(c: &Comparison, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(out, "  largest differences over the compared frames:")?;
    for (quantity, largest) in Quantity::ALL.iter().zip(&c.largest) {
        let Some(l) = largest else { continue };
        writeln!(
            out,
            "    {:<16} {} {} ({} at tick {}, vehicle {})",
            quantity.name(),
            difference(l.difference),
            quantity.unit(),
            l.field,
            l.tick,
            l.vehicle
        )?;
    }
    Ok(())
}

/// About [`DEVIATION_ROWS`] evenly spaced frames of `deviation`, its last and its largest.
fn write_deviation(deviation: &[Deviation], out: &mut impl Write) -> std::io::Result<()> {
    let distance = |i: &usize| deviation[*i].distance_m;
    let Some(worst) = (0..deviation.len()).max_by(|a, b| distance(a).total_cmp(&distance(b)))
    else {
        return Ok(());
    };
    writeln!(
        out,
        "  deviation of the re-run's positions from the recorded ones (the farthest vehicle):"
    )?;
    let step = deviation.len().div_ceil(DEVIATION_ROWS);
    let mut rows: Vec<usize> = (0..deviation.len())
        .step_by(step)
        .chain([deviation.len() - 1, worst])
        .collect();
    rows.sort_unstable();
    rows.dedup();
    for i in rows {
        let d = &deviation[i];
        let note = if i == worst { "  (largest)" } else { "" };
        writeln!(
            out,
            "    t = {:>8.3} s  {} m  vehicle {}{note}",
            d.sim_time_ns as f64 * 1e-9,
            difference(d.distance_m),
            d.vehicle
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
