//! `swarm bench`: lockstep ticks per second of the multi-process runtime against the
//! in-process runner, side by side in one run, for fleets of growing size, with the
//! per-tick round-trip latency; over iceoryx2 shared memory (the runtime of `swarm run`)
//! and, as a baseline, over UDP loopback sockets, each with its wait strategies.
//!
//! Every row is timed over the world's stepping, frame 0 to the final frame (the
//! processes' start-up excluded), and its latency is the world's lockstep round trip
//! (frame out to every command in). The UDP rows run the world's [`Scheduler`] in this
//! process over [`UdpWorld`], with one `swarm bench-udp-agent` process per vehicle; their
//! final states must equal the in-process run's bit for bit. Nothing is recorded: the
//! iceoryx2 runs are `--record none`.
//!
//! The results go to `bench.json`, `bench.png` (ticks/s against fleet size, log-log,
//! one line per transport, mode and wait strategy) and `bench.md` (the table of docs/performance.md)
//! in the output directory.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Serialize;

use swarm_ipc::WaitStrategy;
use swarm_schemas::Scenario;
use swarm_schemas::datagram::UdpWait;
use swarm_schemas::scenario::{External, FormationSpec, StartLayout};
use swarm_schemas::wire::{LatencyStats, WorldStats};

use swarm_recorder::{RecordOptions, TopicSet};
use swarm_supervisor::agent_link::AgentLink;
use swarm_supervisor::in_process;

mod error;
pub mod floor;
mod output;
pub mod realtime;
mod runs;

pub use error::BenchError;
pub use output::markdown;
pub use runs::{first_difference, udp_run};

use error::written;
use output::{commit, plot};
use runs::iceoryx2_run;

/// Files written into the output directory.
pub const BENCH_JSON: &str = "bench.json";
pub const BENCH_PNG: &str = "bench.png";
pub const BENCH_MD: &str = "bench.md";

/// The lockstep deadline of every multi-process run: long, so a slow machine measures
/// slowly rather than missing deadlines.
const DEADLINE: Duration = Duration::from_secs(10);
/// How long the UDP agents have to start and say hello.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(60);

/// The transports a bench measures besides the in-process runner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchTransport {
    /// The runtime of `swarm run`: world, agents and supervisor over iceoryx2.
    Iceoryx2,
    /// The baseline: the world in this process, the agents over UDP loopback sockets.
    Udp,
    /// The runtime of `swarm run --transport zenoh`: the agents through the world's
    /// gateway, over Zenoh on the loopback interface.
    Zenoh,
}

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    pub transports: Vec<BenchTransport>,
    /// The UDP wait strategies, each a row of its own.
    pub udp_waits: Vec<UdpWait>,
    /// The iceoryx2 wait strategies (`swarm run --wait`), each a row of its own.
    pub ipc_waits: Vec<WaitStrategy>,
    /// The iceoryx2 groupings (`swarm run --agents-per-process`), each a row of its own.
    pub agents_per_process: Vec<u32>,
    /// Skip polling strategies where the run has more processes (agents and the world)
    /// than the machine has cores: they take turns on the cores, a spinning process keeps
    /// its core for a whole scheduler time slice, and a run of 2000 ticks takes hours.
    pub skip_oversubscribed_polls: bool,
    /// The same for the iceoryx2 `spin` strategy.
    pub skip_oversubscribed_spins: bool,
    /// A program to fly every vehicle with as an `[external]` agent, over iceoryx2 with
    /// the event wait: one more row per fleet size.
    pub external_agent: Option<PathBuf>,
    /// Recordings to measure besides recording nothing: a row each per fleet size,
    /// iceoryx2, a process per vehicle, the event wait, recording into `run.mcap`.
    pub recordings: Vec<Recording>,
}

/// What a recorded row writes (`swarm run`'s default sampling, or `--full-rate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recording {
    Default,
    FullRate,
}

impl Recording {
    fn mode(self) -> &'static str {
        match self {
            Recording::Default => "recorded",
            Recording::FullRate => "full-rate",
        }
    }

    fn options(self) -> RecordOptions {
        match self {
            Recording::Default => RecordOptions::default(),
            Recording::FullRate => RecordOptions::default().full_rate(),
        }
    }
}

/// How the agents and the world of a row wait for each other.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Strategy {
    /// In-process: nobody waits.
    None,
    Ipc(WaitStrategy),
    Udp(UdpWait),
}

impl Strategy {
    fn name(self) -> &'static str {
        match self {
            Strategy::None => "none",
            Strategy::Ipc(WaitStrategy::Event) => "event",
            Strategy::Ipc(WaitStrategy::Spin { .. }) => "spin",
            Strategy::Ipc(WaitStrategy::Yield) => "yield",
            Strategy::Udp(wait) => wait.name(),
        }
    }

    /// Whether it keeps its core while it waits (yielding gives it away).
    fn polls(self) -> bool {
        match self {
            Strategy::Ipc(WaitStrategy::Spin { .. }) => true,
            Strategy::Udp(wait) => wait.spins(),
            _ => false,
        }
    }
}

/// One measured run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    pub vehicles: usize,
    /// `loopback` (in-process), `iceoryx2`, `zenoh` or `udp`.
    pub transport: &'static str,
    /// `in-process` or `processes`.
    pub mode: &'static str,
    /// `none`, `event`, `spin` or `yield` (iceoryx2), `blocking`, `busy-poll` or `yield`
    /// (UDP).
    pub strategy: &'static str,
    /// iceoryx2: how many vehicles' agents share a process; 1 otherwise.
    pub agents_per_process: u32,
    pub ticks: u64,
    /// Wall time of the world's stepping, frame 0 to the final frame.
    pub stepping_wall_time_s: f64,
    pub ticks_per_s: f64,
    /// In-process ticks/s over this row's, measured beside it: how many times slower.
    pub slowdown_vs_in_process: f64,
    /// The lockstep round trip: frame out to every command in.
    pub latency_p50_us: f64,
    pub latency_p99_us: f64,
    pub latency_max_us: f64,
    pub deadline_misses: u64,
    /// UDP rows: whether the final states equal the in-process run's bit for bit.
    pub identical_to_in_process: Option<bool>,
    /// Multi-process rows: ticks/s over the floor including the work, 1/(1/floor +
    /// 1/in-process), both measured beside it (module [`floor`]).
    pub of_floor: Option<f64>,
}

/// What `bench.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchReport {
    pub scenario: String,
    pub ticks: u64,
    /// Logical cores of this machine (`available_parallelism`).
    pub cores: usize,
    /// `git rev-parse --short HEAD` where the bench ran, if it could tell.
    pub commit: Option<String>,
    pub recording: &'static str,
    /// What the `futex` floor rows are, and what `of_floor` divides by.
    pub floor: &'static str,
    pub rows: Vec<Row>,
    /// Runs left out, and why.
    pub skipped: Vec<Skipped>,
}

/// A run the bench left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Skipped {
    pub vehicles: usize,
    pub transport: &'static str,
    pub strategy: &'static str,
    pub reason: String,
}

/// `base` resized to `vehicles` on a square-ish grid, with the formation circle widened
/// so that neighbours on it stay outside each other's avoidance radius.
pub fn scaled(base: &Scenario, vehicles: usize, ticks: u64) -> Scenario {
    let mut s = base.clone();
    let columns = (vehicles as f64).sqrt().ceil() as usize;
    s.fleet.count = vehicles;
    s.fleet.start = StartLayout::Grid {
        rows: vehicles.div_ceil(columns),
        columns,
        spacing_m: 1.5,
        origin_m: [0.0; 3],
    };
    let spacing = 1.2 * s.avoidance.outer_radius_m;
    // A lone vehicle has no neighbour on the circle (and sin π is ~1e-16).
    let radius = match vehicles {
        0 | 1 => 5.0,
        n => (spacing / (2.0 * (std::f64::consts::PI / n as f64).sin())).max(5.0),
    };
    s.reference.formation = FormationSpec::Ellipse {
        semi_x_m: radius,
        semi_y_m: radius,
        jitter_m: 0.0,
    };
    s.timing.duration_s = ticks as f64 * s.timing.control_period_s;
    s.name = format!("{}-x{vehicles}", base.name);
    s
}

/// Runs every fleet size every way, prints one table row per run, writes `bench.json`
/// and `bench.png` into `out`. A UDP run whose final states differ from the in-process
/// run's is an error (after every row is measured and written).
pub fn run(
    base: &Scenario,
    sizes: &[usize],
    ticks: u64,
    out: &Path,
    options: &BenchOptions,
) -> Result<BenchReport, BenchError> {
    written(std::fs::create_dir_all(out), out)?;
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "{:>8} {:>9} {:>10} {:>9} {:>11} {:>9} {:>9} {:>9} {:>10}",
        "vehicles",
        "transport",
        "mode",
        "wait",
        "ticks/s",
        "slowdown",
        "p50 µs",
        "p99 µs",
        "max µs"
    )
    .map_err(BenchError::Print)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    let mut mismatches = Vec::new();
    for &n in sizes {
        let scenario = scaled(base, n, ticks);
        // The processes validate what they load: refuse a bad resize here, with its
        // reason. The file they load is this text.
        let text = toml::to_string(&scenario).map_err(|e| BenchError::Encode {
            what: "the resized scenario",
            why: e.to_string(),
        })?;
        let loaded =
            Scenario::parse(&text, &scenario.name).map_err(|source| BenchError::Resized {
                vehicles: n,
                source,
            })?;
        let dir = out.join(&scenario.name);
        written(std::fs::create_dir_all(&dir), &dir)?;
        let local = in_process::run_measured(&scenario, &mut ());
        let mut baseline = row(
            n,
            "loopback",
            "in-process",
            Strategy::None,
            &local.stats,
            Rates {
                in_process: 1.0,
                floor_with_work: 1.0,
            },
        );
        baseline.slowdown_vs_in_process = 1.0;
        baseline.of_floor = None;
        let baseline_rate = baseline.ticks_per_s;
        print_row(&mut stdout, &baseline).map_err(BenchError::Print)?;
        rows.push(baseline);
        let measured = floor::measure(n, ticks).map_err(BenchError::Floor)?;
        let floor_row = Row {
            vehicles: n,
            transport: "futex",
            mode: "floor",
            strategy: "event",
            agents_per_process: 1,
            ticks: measured.ticks,
            stepping_wall_time_s: measured.wall_time_s,
            ticks_per_s: measured.ticks_per_s,
            slowdown_vs_in_process: baseline_rate / measured.ticks_per_s,
            latency_p50_us: measured.p50_us,
            latency_p99_us: measured.p99_us,
            latency_max_us: measured.max_us,
            deadline_misses: 0,
            identical_to_in_process: None,
            of_floor: None,
        };
        print_row(&mut stdout, &floor_row).map_err(BenchError::Print)?;
        rows.push(floor_row);
        let rates = Rates {
            in_process: baseline_rate,
            floor_with_work: floor::including_work(measured.ticks_per_s, baseline_rate),
        };
        if let Some(program) = &options.external_agent {
            let mut external = scenario.clone();
            external.external = Some(External {
                command: vec![program.to_string_lossy().into_owned()],
                vehicles: Vec::new(),
            });
            let wait = WaitStrategy::Event;
            let stats = iceoryx2_run(&external, &dir, 1, wait, AgentLink::Iceoryx2, nothing())?;
            let strategy = Strategy::Ipc(wait);
            let r = row(n, "iceoryx2", "external", strategy, &stats, rates);
            print_row(&mut stdout, &r).map_err(BenchError::Print)?;
            rows.push(r);
        }
        for &recording in &options.recordings {
            let wait = WaitStrategy::Event;
            let link = AgentLink::Iceoryx2;
            let stats = iceoryx2_run(&scenario, &dir, 1, wait, link, recording.options())?;
            let r = row(
                n,
                "iceoryx2",
                recording.mode(),
                Strategy::Ipc(wait),
                &stats,
                rates,
            );
            print_row(&mut stdout, &r).map_err(BenchError::Print)?;
            rows.push(r);
        }
        for &transport in &options.transports {
            match transport {
                BenchTransport::Iceoryx2 => {
                    let mut groupings: Vec<u32> = Vec::new();
                    for &k in &options.agents_per_process {
                        // A grouping of as many processes as one measured is the same run.
                        let k = k.min(n as u32).max(1);
                        if groupings
                            .iter()
                            .any(|&g| n.div_ceil(g as usize) == n.div_ceil(k as usize))
                        {
                            continue;
                        }
                        groupings.push(k);
                        for &wait in &options.ipc_waits {
                            let strategy = Strategy::Ipc(wait);
                            let processes = n.div_ceil(k as usize) + 1;
                            if strategy.polls()
                                && options.skip_oversubscribed_spins
                                && processes > cores
                            {
                                let reason = format!(
                                    "{processes} spinning processes (world and agents) on {cores} cores"
                                );
                                skip(
                                    &mut stdout,
                                    &mut skipped,
                                    (n, k),
                                    "iceoryx2",
                                    strategy,
                                    reason,
                                )
                                .map_err(BenchError::Print)?;
                                continue;
                            }
                            let link = AgentLink::Iceoryx2;
                            let stats = iceoryx2_run(&scenario, &dir, k, wait, link, nothing())?;
                            let mut r = row(n, "iceoryx2", "processes", strategy, &stats, rates);
                            r.agents_per_process = k;
                            print_row(&mut stdout, &r).map_err(BenchError::Print)?;
                            rows.push(r);
                        }
                    }
                }
                BenchTransport::Zenoh => {
                    let link = AgentLink::Zenoh {
                        endpoint: swarm_supervisor::agent_link::free_endpoint()?,
                        tls: None,
                        insecure: false,
                    };
                    let wait = WaitStrategy::Event;
                    let stats = iceoryx2_run(&scenario, &dir, 1, wait, link, nothing())?;
                    let strategy = Strategy::Ipc(wait);
                    let r = row(n, "zenoh", "processes", strategy, &stats, rates);
                    print_row(&mut stdout, &r).map_err(BenchError::Print)?;
                    rows.push(r);
                }
                BenchTransport::Udp => {
                    for &wait in &options.udp_waits {
                        if wait.spins() && options.skip_oversubscribed_polls && n + 1 > cores {
                            let reason = format!(
                                "{} spinning processes (world and agents) on {cores} cores",
                                n + 1
                            );
                            skip(
                                &mut stdout,
                                &mut skipped,
                                (n, 1),
                                "udp",
                                Strategy::Udp(wait),
                                reason,
                            )
                            .map_err(BenchError::Print)?;
                            continue;
                        }
                        let udp = udp_run(&loaded, &text, &dir, wait)?;
                        let strategy = Strategy::Udp(wait);
                        let mut r = row(n, "udp", "processes", strategy, &udp.0, rates);
                        let same = first_difference(&local.final_states, &udp.1);
                        r.identical_to_in_process = Some(same.is_none());
                        print_row(&mut stdout, &r).map_err(BenchError::Print)?;
                        if let Some(why) = same {
                            let what = format!(
                                "{n} vehicles over UDP ({}): the final states differ from the \
                                 in-process run's: {why}",
                                wait.name()
                            );
                            eprintln!("error: {what}");
                            mismatches.push(what);
                        }
                        rows.push(r);
                    }
                }
            }
        }
    }
    drop(stdout);
    let report = BenchReport {
        floor: "futex: a process per vehicle doing no work, one FUTEX_WAKE per tick, the last \
                agent waking the world (bench/src/floor.rs); of_floor = ticks/s over \
                1/(1/floor + 1/in-process)",
        scenario: base.name.clone(),
        ticks,
        cores,
        commit: commit(),
        recording: "none (iceoryx2 runs with --record none, but the `recorded` rows; the UDP \
                    world records nothing)",
        rows,
        skipped,
    };
    let json = out.join(BENCH_JSON);
    written(
        std::fs::write(&json, error::json("bench.json", &report)?),
        &json,
    )?;
    let png = out.join(BENCH_PNG);
    plot(&report, &png)?;
    let md = out.join(BENCH_MD);
    written(std::fs::write(&md, markdown(&report)), &md)?;
    println!(
        "wrote {}, {} and {}",
        json.display(),
        png.display(),
        md.display()
    );
    if !mismatches.is_empty() {
        return Err(BenchError::Mismatch(mismatches));
    }
    Ok(report)
}

/// The recording of the unrecorded rows.
fn nothing() -> RecordOptions {
    RecordOptions {
        topics: TopicSet::NONE,
        ..RecordOptions::default()
    }
}

/// Prints and keeps a row not measured, with why.
fn skip(
    out: &mut impl Write,
    skipped: &mut Vec<Skipped>,
    (vehicles, agents_per_process): (usize, u32),
    transport: &'static str,
    strategy: Strategy,
    reason: String,
) -> std::io::Result<()> {
    let name = strategy.name();
    let mode = match agents_per_process {
        1 => "processes".to_owned(),
        k => format!("{k}/process"),
    };
    writeln!(
        out,
        "{vehicles:>8} {transport:>9} {mode:>10} {name:>9}  skipped: {reason}"
    )?;
    skipped.push(Skipped {
        vehicles,
        transport,
        strategy: name,
        reason,
    });
    Ok(())
}

fn row(
    vehicles: usize,
    transport: &'static str,
    mode: &'static str,
    strategy: Strategy,
    stats: &WorldStats,
    rates: Rates,
) -> Row {
    let wall = stats.wall_time_ns as f64 * 1e-9;
    let rate = stats.ticks as f64 / wall.max(1e-9);
    let us = |ns: u64| ns as f64 * 1e-3;
    let LatencyStats {
        p50_ns,
        p99_ns,
        max_ns,
        ..
    } = stats.lockstep_latency;
    Row {
        vehicles,
        transport,
        mode,
        strategy: strategy.name(),
        ticks: stats.ticks,
        stepping_wall_time_s: wall,
        ticks_per_s: rate,
        slowdown_vs_in_process: rates.in_process / rate,
        latency_p50_us: us(p50_ns),
        latency_p99_us: us(p99_ns),
        latency_max_us: us(max_ns),
        deadline_misses: stats.deadline_misses,
        agents_per_process: 1,
        identical_to_in_process: None,
        of_floor: Some(rate / rates.floor_with_work),
    }
}

/// The rates a multi-process row is set against, measured beside it: the in-process
/// run's and the floor including the work (ticks/s).
#[derive(Debug, Clone, Copy)]
struct Rates {
    in_process: f64,
    floor_with_work: f64,
}

fn print_row(out: &mut impl Write, r: &Row) -> std::io::Result<()> {
    writeln!(
        out,
        "{:>8} {:>9} {:>10} {:>9} {:>11.0} {:>8.1}× {:>9.1} {:>9.1} {:>10.1}{}",
        r.vehicles,
        r.transport,
        match r.agents_per_process {
            1 => r.mode.to_owned(),
            k => format!("{k}/process"),
        },
        r.strategy,
        r.ticks_per_s,
        r.slowdown_vs_in_process,
        r.latency_p50_us,
        r.latency_p99_us,
        r.latency_max_us,
        match (r.deadline_misses, r.identical_to_in_process) {
            (0, Some(false)) => "  DIFFERS from in-process".to_owned(),
            (0, _) => String::new(),
            (m, _) => format!("  {m} deadline misses"),
        } + &r
            .of_floor
            .map_or(String::new(), |e| format!("  {e:.2} of the floor"))
    )
}

#[cfg(test)]
mod tests;
