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
//! one line per transport, mode and wait strategy) and `bench.md` (the README's table)
//! in the output directory.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use anyhow::Context;
use plotters::prelude::*;
use serde::Serialize;

use swarm_network::Network;
use swarm_schemas::Scenario;
use swarm_schemas::datagram::UdpWait;
use swarm_schemas::scenario::{FormationSpec, StartLayout};
use swarm_schemas::services::WaitStrategy;
use swarm_schemas::wire::{LatencyStats, VehicleState, WorldStats};
use swarm_world::udp::UdpWorld;
use swarm_world::{Clock, Scheduler, World};

use crate::agent_link::AgentLink;
use crate::in_process;
use crate::launch::{Children, ProcessKind, describe};
use crate::plotting::{FONT, draw_png, message};
use crate::recorder::{RecordOptions, TopicSet};
use crate::supervise;

pub mod realtime;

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
) -> anyhow::Result<BenchReport> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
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
    )?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    let mut mismatches = Vec::new();
    for &n in sizes {
        let scenario = scaled(base, n, ticks);
        // The processes validate what they load: refuse a bad resize here, with its
        // reason. The file they load is this text.
        let text = toml::to_string(&scenario)?;
        let loaded = Scenario::parse(&text, &scenario.name)?;
        let dir = out.join(&scenario.name);
        std::fs::create_dir_all(&dir)?;
        let local = in_process::run_measured(&scenario, &mut ());
        let mut baseline = row(
            n,
            "loopback",
            "in-process",
            Strategy::None,
            &local.stats,
            1.0,
        );
        baseline.slowdown_vs_in_process = 1.0;
        let baseline_rate = baseline.ticks_per_s;
        print_row(&mut stdout, &baseline)?;
        rows.push(baseline);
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
                                )?;
                                continue;
                            }
                            let link = AgentLink::Iceoryx2;
                            let stats = iceoryx2_run(&scenario, &dir, k, wait, link)?;
                            let mut r =
                                row(n, "iceoryx2", "processes", strategy, &stats, baseline_rate);
                            r.agents_per_process = k;
                            print_row(&mut stdout, &r)?;
                            rows.push(r);
                        }
                    }
                }
                BenchTransport::Zenoh => {
                    let link = AgentLink::Zenoh {
                        endpoint: crate::agent_link::free_endpoint()?,
                    };
                    let wait = WaitStrategy::Event;
                    let stats = iceoryx2_run(&scenario, &dir, 1, wait, link)?;
                    let strategy = Strategy::Ipc(wait);
                    let r = row(n, "zenoh", "processes", strategy, &stats, baseline_rate);
                    print_row(&mut stdout, &r)?;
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
                            )?;
                            continue;
                        }
                        let udp = udp_run(&loaded, &text, &dir, wait)?;
                        let strategy = Strategy::Udp(wait);
                        let mut r = row(n, "udp", "processes", strategy, &udp.0, baseline_rate);
                        let same = first_difference(&local.final_states, &udp.1);
                        r.identical_to_in_process = Some(same.is_none());
                        print_row(&mut stdout, &r)?;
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
        scenario: base.name.clone(),
        ticks,
        cores,
        commit: commit(),
        recording: "none (iceoryx2 runs with --record none; the UDP world records nothing)",
        rows,
        skipped,
    };
    let json = out.join(BENCH_JSON);
    std::fs::write(&json, serde_json::to_string_pretty(&report)? + "\n")
        .with_context(|| format!("cannot write {}", json.display()))?;
    let png = out.join(BENCH_PNG);
    plot(&report, &png)?;
    let md = out.join(BENCH_MD);
    std::fs::write(&md, markdown(&report))
        .with_context(|| format!("cannot write {}", md.display()))?;
    println!(
        "wrote {}, {} and {}",
        json.display(),
        png.display(),
        md.display()
    );
    if !mismatches.is_empty() {
        anyhow::bail!(
            "the UDP loop is not the in-process loop:\n  {}",
            mismatches.join("\n  ")
        );
    }
    Ok(report)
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
    baseline_rate: f64,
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
        slowdown_vs_in_process: baseline_rate / rate,
        latency_p50_us: us(p50_ns),
        latency_p99_us: us(p99_ns),
        latency_max_us: us(max_ns),
        deadline_misses: stats.deadline_misses,
        agents_per_process: 1,
        identical_to_in_process: None,
    }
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
        }
    )
}

/// `scenario` as `swarm run` runs it, `agents_per_process` agents to a process, waiting
/// with `wait`, recording nothing; the world's stats.
fn iceoryx2_run(
    scenario: &Scenario,
    dir: &Path,
    agents_per_process: u32,
    wait: WaitStrategy,
    agent_link: AgentLink,
) -> anyhow::Result<WorldStats> {
    let run_dir = dir.join(match agent_link {
        AgentLink::Iceoryx2 => "iceoryx2",
        AgentLink::Zenoh { .. } => "zenoh",
    });
    let options = supervise::Options {
        clock: Clock::Lockstep,
        deadline: DEADLINE,
        manual_agents: Vec::new(),
        rt_priority: None,
        record: RecordOptions {
            topics: TopicSet::NONE,
            ..RecordOptions::default()
        },
        restart_agents: 0,
        agents_per_process,
        wait,
        agent_link,
    };
    std::fs::create_dir_all(&run_dir)?;
    let summary = supervise::run(scenario, &run_dir, &options, &mut ())?;
    let comm = summary
        .comm
        .context("the multi-process run reported no world stats")?;
    let wall_ns = (comm.stepping_wall_time_s * 1e9) as u64;
    let l = comm.latency_ns;
    Ok(WorldStats {
        ticks: summary.ticks,
        wall_time_ns: wall_ns,
        deadline_misses: comm.deadline_misses,
        lockstep_latency: LatencyStats {
            count: l.count,
            p50_ns: l.p50,
            p99_ns: l.p99,
            max_ns: l.max,
        },
        ..WorldStats::default()
    })
}

/// `scenario` (as loaded from `text`) with the world's scheduler in this process over
/// UDP and one `swarm bench-udp-agent` process per vehicle, waiting by `wait`; the
/// world's stats and the final states. Agents' output goes to
/// `dir/udp-<wait>/logs/agent-<id>.log`.
pub fn udp_run(
    scenario: &Scenario,
    text: &str,
    dir: &Path,
    wait: UdpWait,
) -> anyhow::Result<(WorldStats, Vec<VehicleState>)> {
    let count = scenario.fleet.count;
    let max = swarm_schemas::datagram::max_vehicles();
    if count > max {
        anyhow::bail!(
            "{count} vehicles over UDP: a frame of every state must fit one datagram, which \
             holds at most {max} vehicles' (use --transport iceoryx2 for more)"
        );
    }
    let run_dir = dir.join(format!("udp-{}", wait.name()));
    let logs = run_dir.join("logs");
    std::fs::create_dir_all(&logs)?;
    let file = run_dir.join("scenario.toml");
    std::fs::write(&file, text)?;
    let mut world = UdpWorld::bind(count, wait)?;
    let address = world.local_addr()?;
    let exe = std::env::current_exe().context("cannot find the swarm executable")?;
    let mut children = Children::new();
    for id in 0..count as u32 {
        let log = |logs: &Path| -> anyhow::Result<Stdio> {
            let path = logs.join(format!("agent-{id}.log"));
            let file = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            Ok(file.into())
        };
        let mut agent = Command::new(&exe);
        agent
            .args(["bench-udp-agent", "--id", &id.to_string(), "--world"])
            .arg(address.to_string())
            .args(["--wait", wait.name(), "--scenario"])
            .arg(&file)
            .stdin(Stdio::null())
            .stdout(log(&logs)?)
            .stderr(log(&logs)?);
        children.spawn(ProcessKind::agent(id), agent, None)?;
    }
    world.wait_for_agents(STARTUP_TIMEOUT)?;
    let ticks = scenario.timing.ticks();
    let network = Network::new(scenario);
    let mut scheduler = Scheduler::new(World::new(scenario), network, ticks, Clock::Lockstep);
    scheduler.run(&mut world, DEADLINE)?;
    let stats = scheduler.publish_final(&mut world, |_, _| Ok(()))?;
    children.stop(Duration::from_secs(5));
    for id in 0..count as u32 {
        let kind = ProcessKind::agent(id);
        if let Some(status) = children.agent_status(id)
            && !status.success()
        {
            anyhow::bail!(
                "UDP agent {id} {} (see {})",
                describe(&status),
                logs.join(format!("{kind}.log")).display()
            );
        }
    }
    Ok((stats, world.final_states().to_vec()))
}

/// The first difference between two final frames, bit for bit; `None` if identical.
pub fn first_difference(a: &[VehicleState], b: &[VehicleState]) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} states against {}", a.len(), b.len()));
    }
    let bits = |s: &VehicleState| -> Vec<u64> {
        let mut v: Vec<u64> = [
            &s.position[..],
            &s.velocity[..],
            &s.attitude[..],
            &s.angular_velocity[..],
        ]
        .concat()
        .iter()
        .map(|x| x.to_bits())
        .collect();
        v.push(u64::from(s.id));
        v
    };
    a.iter().zip(b).enumerate().find_map(|(i, (x, y))| {
        (bits(x) != bits(y)).then(|| {
            format!(
                "vehicle {i}: position {:?} velocity {:?} against {:?} {:?}",
                x.position, x.velocity, y.position, y.velocity
            )
        })
    })
}

/// The series' name of a row: its transport, mode and strategy. Grouped runs
/// (`--agents-per-process`) of a strategy make one series, the best grouping of each
/// fleet size.
fn series_name(r: &Row) -> String {
    match (r.mode, r.agents_per_process) {
        ("in-process", _) => "in-process".to_owned(),
        (_, 1) => format!("{} processes, {}", r.transport, r.strategy),
        (_, _) => format!("{} grouped, {}", r.transport, r.strategy),
    }
}

/// The row of series `name` at `vehicles`: the fastest, for grouped runs.
fn best_row<'a>(rows: &'a [Row], vehicles: usize, name: &str) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| r.vehicles == vehicles && series_name(r) == name)
        .max_by(|a, b| a.ticks_per_s.total_cmp(&b.ticks_per_s))
}

/// `report` as the Markdown table of the README: a line per fleet size, a column per
/// series (ticks/s, and the p50 round trip), and the iceoryx2 tick over the best UDP
/// tick.
pub fn markdown(report: &BenchReport) -> String {
    let names: Vec<String> = series(&report.rows).into_iter().map(|(n, _)| n).collect();
    let mut sizes: Vec<usize> = report.rows.iter().map(|r| r.vehicles).collect();
    sizes.dedup();
    let mut text = format!(
        "`swarm bench --transport all` on {} cores{}, c1-goal resized, {} lockstep ticks: \
         ticks/s (p50 round trip µs).\n\n| vehicles |",
        report.cores,
        report
            .commit
            .as_ref()
            .map_or(String::new(), |c| format!(" at {c}")),
        report.ticks
    );
    for name in &names {
        text += &format!(" {name} |");
    }
    text += " iceoryx2 tick / best UDP tick |\n|---:|";
    text += &"---:|".repeat(names.len() + 1);
    text += "\n";
    for n in sizes {
        text += &format!("| {n} |");
        let of = |name: &str| best_row(&report.rows, n, name);
        for name in &names {
            let skipped = report.skipped.iter().any(|k| {
                k.vehicles == n && format!("{} processes, {}", k.transport, k.strategy) == *name
            });
            text += &match of(name) {
                Some(r) if r.agents_per_process > 1 => format!(
                    " {:.0} ({:.1}; {} per process) |",
                    r.ticks_per_s, r.latency_p50_us, r.agents_per_process
                ),
                Some(r) => format!(" {:.0} ({:.1}) |", r.ticks_per_s, r.latency_p50_us),
                None if skipped => " skipped |".to_owned(),
                None => " – |".to_owned(),
            };
        }
        let best = |transport: &str| {
            report
                .rows
                .iter()
                .filter(|r| r.vehicles == n && r.transport == transport)
                .map(|r| r.ticks_per_s)
                .fold(None, |best: Option<f64>, v| {
                    Some(best.map_or(v, |b| b.max(v)))
                })
        };
        text += &match (best("iceoryx2"), best("udp")) {
            (Some(ipc), Some(udp)) => format!(" {:.2} |\n", udp / ipc),
            _ => " – |\n".to_owned(),
        };
    }
    text
}

/// `git rev-parse --short HEAD`, if git is there and this is a checkout.
fn commit() -> Option<String> {
    let output = Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .stderr(Stdio::null())
        .output()
        .ok()?;
    let hash = String::from_utf8(output.stdout).ok()?.trim().to_owned();
    (output.status.success() && !hash.is_empty()).then_some(hash)
}

/// The series of the figure: one per transport, mode and strategy, in first-seen order.
fn series(rows: &[Row]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in rows {
        let name = series_name(r);
        let point = (r.vehicles as f64, r.ticks_per_s);
        match series.iter_mut().find(|(n, _)| *n == name) {
            // A grouped series keeps the best grouping of each size.
            Some((_, points)) => match points.iter_mut().find(|p| p.0 == point.0) {
                Some(p) => p.1 = p.1.max(point.1),
                None => points.push(point),
            },
            None => series.push((name, vec![point])),
        }
    }
    series
}

/// Ten, so that every series of `--transport all --wait event,spin,yield` with groupings
/// has a colour of its own.
const COLOURS: [RGBColor; 10] = [
    RGBColor(40, 40, 40),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Ticks/s against fleet size, log-log, one line per series.
fn plot(report: &BenchReport, path: &Path) -> anyhow::Result<PathBuf> {
    let series = series(&report.rows);
    let finite = |v: f64| v.is_finite() && v > 0.0;
    let xs = report
        .rows
        .iter()
        .map(|r| r.vehicles as f64)
        .filter(|&v| finite(v));
    let ys = report
        .rows
        .iter()
        .map(|r| r.ticks_per_s)
        .filter(|&v| finite(v));
    let range = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if lo > hi {
            (1.0, 10.0)
        } else {
            (lo / 1.5, hi * 1.5)
        }
    };
    let (x0, x1) = range(&mut { xs });
    let (y0, y1) = range(&mut { ys });
    let title = format!(
        "swarm bench: {} lockstep, {} ticks, {} cores{}",
        report.scenario,
        report.ticks,
        report.cores,
        report
            .commit
            .as_ref()
            .map_or(String::new(), |c| format!(", {c}"))
    );
    draw_png(path, (1000, 650), |pixels| {
        let root = BitMapBackend::with_buffer(pixels, (1000, 650)).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 22))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(90)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(message)?;
        chart
            .configure_mesh()
            .x_desc("vehicles")
            .y_desc("ticks per second")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw()
            .map_err(message)?;
        for (i, (name, points)) in series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let style = colour.stroke_width(3);
            let points: Vec<_> = points.iter().copied().filter(|p| finite(p.1)).collect();
            chart
                .draw_series(LineSeries::new(points.clone(), style))
                .map_err(message)?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))
                .map_err(message)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font((FONT, 16))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(message)?;
        root.present().map_err(message)
    })?;
    Ok(path.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every fleet size the bench offers is a valid scenario (a lone vehicle's circle
    /// radius used to come out at 1e16 m).
    #[test]
    fn scaled_fleets_are_valid_scenarios() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/c1-goal.toml");
        let base = Scenario::load(Path::new(path)).unwrap();
        for n in [1, 2, 12, 100, 256] {
            let s = scaled(&base, n, 100);
            let text = toml::to_string(&s).unwrap();
            if let Err(e) = Scenario::parse(&text, &s.name) {
                panic!("{n} vehicles: {e}");
            }
        }
    }

    #[test]
    fn states_differing_in_one_bit_differ() {
        let a = vec![VehicleState::default(); 3];
        let mut b = a.clone();
        assert_eq!(first_difference(&a, &b), None);
        b[1].velocity[2] = -0.0;
        assert!(first_difference(&a, &b).unwrap().starts_with("vehicle 1:"));
    }

    #[test]
    fn the_figure_has_one_line_per_transport_mode_and_strategy() {
        let stats = WorldStats {
            ticks: 100,
            wall_time_ns: 1_000_000,
            ..WorldStats::default()
        };
        let mut rows = Vec::new();
        for n in [1, 12] {
            rows.push(row(
                n,
                "loopback",
                "in-process",
                Strategy::None,
                &stats,
                1.0,
            ));
            rows.push(row(
                n,
                "iceoryx2",
                "processes",
                Strategy::Ipc(WaitStrategy::Event),
                &stats,
                1.0,
            ));
            for wait in UdpWait::ALL {
                rows.push(row(n, "udp", "processes", Strategy::Udp(wait), &stats, 1.0));
            }
        }
        let names: Vec<_> = series(&rows)
            .into_iter()
            .map(|(n, p)| (n, p.len()))
            .collect();
        assert_eq!(
            names,
            [
                ("in-process".to_owned(), 2),
                ("iceoryx2 processes, event".to_owned(), 2),
                ("udp processes, blocking".to_owned(), 2),
                ("udp processes, busy-poll".to_owned(), 2),
                ("udp processes, yield".to_owned(), 2),
            ]
        );
        let dir = tempfile::tempdir().unwrap();
        let report = BenchReport {
            scenario: "test".to_owned(),
            ticks: 100,
            cores: 2,
            commit: None,
            recording: "none",
            rows,
            skipped: Vec::new(),
        };
        let table = markdown(&report);
        assert!(table.contains("| 12 | 100000 (0.0) |"), "{table}");
        assert!(table.contains(" 1.00 |"), "{table}");
        let png = plot(&report, &dir.path().join(BENCH_PNG)).unwrap();
        assert!(std::fs::metadata(png).unwrap().len() > 1000);
    }
}
