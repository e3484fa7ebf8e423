//! `swarm bench --clock realtime`: how well the realtime clock keeps its deadlines on this
//! machine, for fleets of several sizes, beside what the machine itself allows.
//!
//! Each fleet size is measured twice, back to back. First the *timer probe*: one thread
//! of this process sleeps to successive due times one control period apart, as the
//! realtime world does between frames (with its timer slack and, with `--rt-priority`,
//! its policy), for the run's length, and counts how often it
//! woke more than half a period, and more than a whole period, late. Nothing of the
//! swarm runs meanwhile, so that is the machine's floor: a world that wakes that late
//! publishes its frame late, and its agents miss the tick through no fault of theirs.
//! Then the run: `swarm run --clock realtime` with the same fleet, recording nothing,
//! and the world's own counts — ticks without a fresh command (and how many of them
//! followed a frame published more than half a period late), late commands, command
//! age, and how late the world published its frames.
//!
//! The results go to `realtime.json` and `realtime.md` in the output directory.

use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use serde::Serialize;

use swarm_ipc::{WaitStrategy, wake_on_time};
use swarm_network::Histogram;
use swarm_schemas::Scenario;

use super::error::{json as json_text, written};
use super::{BenchError, commit, scaled};
use swarm_recorder::{RecordOptions, TopicSet};
use swarm_supervisor::agent_link::AgentLink;
use swarm_supervisor::supervise;
use swarm_world::Clock;

/// Files written into the output directory.
pub const REALTIME_JSON: &str = "realtime.json";
pub const REALTIME_MD: &str = "realtime.md";

/// What a realtime bench runs.
#[derive(Debug, Clone, Copy)]
pub struct RealtimeOptions {
    /// Simulated seconds per run.
    pub seconds: f64,
    /// Simulated seconds per wall second.
    pub speed: f64,
    /// `swarm run --rt-priority`.
    pub rt_priority: Option<u8>,
    /// `swarm run --wait`.
    pub wait: WaitStrategy,
}

/// How late a thread that sleeps to due times one period apart woke.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Probe {
    pub wakes: u64,
    pub late_p50_us: f64,
    pub late_p99_us: f64,
    pub late_max_us: f64,
    /// Wake-ups more than half a period late.
    pub over_half_period: u64,
    /// Wake-ups more than a whole period late.
    pub over_period: u64,
}

/// One fleet size: the machine's floor, then the run.
#[derive(Debug, Clone, Serialize)]
pub struct RealtimeRow {
    pub vehicles: usize,
    /// Wall time between frames, µs.
    pub period_us: f64,
    pub probe: Probe,
    /// Agent-ticks of the run (vehicles × ticks).
    pub agent_ticks: u64,
    /// Agent-ticks without a fresh command.
    pub missing: u64,
    /// Of `missing`, those after a frame published more than half a period late.
    pub missing_late_frame: u64,
    pub late: u64,
    pub command_age_p99_us: f64,
    pub frame_late_p50_us: f64,
    pub frame_late_p99_us: f64,
    pub frame_late_max_us: f64,
    /// Frames published after the next one was due.
    pub overruns: u64,
}

/// Every row, with what they were measured on.
#[derive(Debug, Clone, Serialize)]
pub struct RealtimeReport {
    pub scenario: String,
    pub seconds: f64,
    pub speed: f64,
    pub rt_priority: Option<u8>,
    pub wait: String,
    pub cores: usize,
    pub commit: Option<String>,
    pub rows: Vec<RealtimeRow>,
}

/// Sleeps to `count` due times `period` apart and measures how late each wake-up was,
/// on a thread of its own with the realtime world's timer slack and, with
/// `rt_priority`, its scheduling policy.
pub fn probe(period: Duration, count: u64, rt_priority: Option<u8>) -> Result<Probe, BenchError> {
    let thread = std::thread::spawn(move || {
        if let Some(priority) = rt_priority {
            swarm_supervisor::rt_priority::enter(priority)?;
        }
        wake_on_time();
        let mut lateness = Histogram::new();
        let (mut over_half, mut over_period) = (0, 0);
        let start = Instant::now();
        for k in 1..=count {
            let due = start + period.mul_f64(k as f64);
            if let Some(left) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(left);
            }
            let late = Instant::now().saturating_duration_since(due);
            lateness.record(late.as_nanos() as u64);
            over_half += u64::from(late > period / 2);
            over_period += u64::from(late > period);
        }
        let stats = lateness.stats();
        Ok::<_, std::io::Error>(Probe {
            wakes: count,
            late_p50_us: stats.p50_ns as f64 * 1e-3,
            late_p99_us: stats.p99_ns as f64 * 1e-3,
            late_max_us: stats.max_ns as f64 * 1e-3,
            over_half_period: over_half,
            over_period,
        })
    });
    let probe = thread.join().expect("the timer probe does not panic");
    probe.map_err(BenchError::Priority)
}

/// Measures every fleet size (probe, then run), prints a row each and writes the
/// report into `out`.
pub fn run(
    base: &Scenario,
    sizes: &[usize],
    out: &Path,
    options: &RealtimeOptions,
) -> Result<RealtimeReport, BenchError> {
    written(std::fs::create_dir_all(out), out)?;
    let ticks = (options.seconds / base.timing.control_period_s)
        .round()
        .max(1.0) as u64;
    let period = Duration::from_secs_f64(base.timing.control_period_s / options.speed);
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "{:>8} │ {:>21} │ {:>22} {:>7} {:>12} {:>19}",
        "vehicles",
        "timer probe: late >½T",
        "missing (world late)",
        "late",
        "age p99 µs",
        "frames late p99 µs"
    )
    .map_err(BenchError::Print)?;
    let mut rows = Vec::new();
    for &n in sizes {
        let scenario = scaled(base, n, ticks);
        let probe = probe(period, ticks, options.rt_priority)?;
        let dir = out.join(&scenario.name);
        written(std::fs::create_dir_all(&dir), &dir)?;
        let run = supervise::Options {
            clock: Clock::Realtime {
                speed: options.speed,
            },
            rt_priority: options.rt_priority,
            wait: options.wait,
            record: RecordOptions {
                topics: TopicSet::NONE,
                ..RecordOptions::default()
            },
            agent_link: AgentLink::Iceoryx2,
            deadline: super::DEADLINE,
            manual_agents: Vec::new(),
            restart_agents: 0,
            agents_per_process: 1,
        };
        let summary =
            supervise::run(&scenario, &dir, &run, &mut ()).map_err(|source| BenchError::Run {
                vehicles: n,
                source,
            })?;
        let unreported = |missing| BenchError::Unreported {
            what: "realtime",
            vehicles: n,
            missing,
        };
        let comm = summary.comm.ok_or(unreported("world stats"))?;
        let timing = comm.realtime.ok_or(unreported("clock timing"))?;
        let us = |ns: u64| ns as f64 * 1e-3;
        let row = RealtimeRow {
            vehicles: n,
            period_us: period.as_secs_f64() * 1e6,
            probe,
            agent_ticks: summary.ticks * n as u64,
            missing: comm.commands_missing,
            missing_late_frame: timing.commands_missing_late_frame,
            late: comm.commands_late,
            command_age_p99_us: us(comm.latency_ns.p99),
            frame_late_p50_us: us(timing.frame_lateness_ns.p50),
            frame_late_p99_us: us(timing.frame_lateness_ns.p99),
            frame_late_max_us: us(timing.frame_lateness_ns.max),
            overruns: timing.overruns,
        };
        writeln!(
            stdout,
            "{:>8} │ {:>11} of {:>6} │ {:>7} of {:>6} ({:>4}) {:>7} {:>12.0} {:>19.0}",
            n,
            row.probe.over_half_period,
            row.probe.wakes,
            row.missing,
            row.agent_ticks,
            row.missing_late_frame,
            row.late,
            row.command_age_p99_us,
            row.frame_late_p99_us
        )
        .map_err(BenchError::Print)?;
        rows.push(row);
    }
    let report = RealtimeReport {
        scenario: base.name.clone(),
        seconds: options.seconds,
        speed: options.speed,
        rt_priority: options.rt_priority,
        wait: options.wait.to_string(),
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        commit: commit(),
        rows,
    };
    let json = out.join(REALTIME_JSON);
    written(
        std::fs::write(&json, json_text("realtime.json", &report)?),
        &json,
    )?;
    let md = out.join(REALTIME_MD);
    written(std::fs::write(&md, markdown(&report)), &md)?;
    writeln!(
        stdout,
        "wrote {} and {}",
        out.join(REALTIME_JSON).display(),
        out.join(REALTIME_MD).display()
    )
    .map_err(BenchError::Print)?;
    Ok(report)
}

/// The report as a Markdown table.
pub fn markdown(report: &RealtimeReport) -> String {
    let mut md = format!(
        "{}, {} s at speed {} per fleet size, wait {}{}, {} cores:\n\n\
         | vehicles | timer probe: wakes > ½ period late | > 1 period | probe p99 | \
         missing commands | of them after a late frame | late commands | command age p99 | \
         frames out p50 / p99 / max after due |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        report.scenario,
        report.seconds,
        report.speed,
        report.wait,
        report
            .rt_priority
            .map(|p| format!(", SCHED_FIFO {p}"))
            .unwrap_or_default(),
        report.cores,
    );
    for r in &report.rows {
        md.push_str(&format!(
            "| {} | {} of {} | {} | {:.0} µs | {} of {} ({:.2} %) | {} | {} | {:.0} µs | \
             {:.0} / {:.0} / {:.0} µs |\n",
            r.vehicles,
            r.probe.over_half_period,
            r.probe.wakes,
            r.probe.over_period,
            r.probe.late_p99_us,
            r.missing,
            r.agent_ticks,
            100.0 * r.missing as f64 / r.agent_ticks.max(1) as f64,
            r.missing_late_frame,
            r.late,
            r.command_age_p99_us,
            r.frame_late_p50_us,
            r.frame_late_p99_us,
            r.frame_late_max_us,
        ));
    }
    md
}

#[cfg(test)]
mod tests;
