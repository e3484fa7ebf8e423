//! The multi-process runtime, seen from the supervisor: start the world and one agent per
//! vehicle, receive every frame, command, telemetry sample and world event, measure
//! safety, record everything to `run.mcap`, watch the children, and stop them all at the
//! end, on an error or on Ctrl-C.
//!
//! Order matters: the supervisor creates its ports before it starts any child, so the
//! world (which waits for every frame reader before tick 0) cannot publish a frame the
//! supervisor misses; after the final frame it drains every topic before it notifies
//! `shutdown`, the signal for world and agents to drop their publishers and exit.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::Context;
use swarm_schemas::Scenario;
use swarm_schemas::services::{
    self, EventListener, FrameReader, FrameSubscriber, ListenerWaitError, RunId, Services,
    TickSample, TickSubscriber, TopicSubscriber, ZeroCopySend,
};
use swarm_schemas::summary::{CommStats, Percentiles, Summary};
use swarm_schemas::wire::{
    AppliedCommand, Beacon, FrameHeader, LatencyStats, Telemetry, VehicleState, VehicleTruth,
    WorldEvent, WorldEventKind, WorldStats,
};
use swarm_world::Clock;

use crate::launch::{Children, ProcessKind, describe};
use crate::progress::Progress;
use crate::recorder::{EventKind, Level, Recorder, RunMetadata, VerticalCylinder};
use crate::report::{self, RunRecord};
use crate::safety::SafetyMonitor;

/// How a multi-process run is to go.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub clock: Clock,
    /// Lockstep: how long the world waits for an agent's command.
    pub deadline: Duration,
    /// Vehicles whose agents the user starts by hand.
    pub manual_agents: Vec<u32>,
}

/// How long the children get to exit after `shutdown` before they are signalled.
const EXIT_GRACE: Duration = Duration::from_secs(5);
/// How often the loop looks at the children and for Ctrl-C while no frame comes.
const WATCH_PERIOD: Duration = Duration::from_millis(50);
/// Longest wait for frame 0: process start-up plus the world's wait for its readers.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(60);

/// The supervisor's ports: what the world delivered, applied and measured, and each
/// agent's telemetry.
struct Ports {
    frames: FrameSubscriber,
    frame_ready: EventListener,
    applied: TickSubscriber<AppliedCommand>,
    truth: TickSubscriber<VehicleTruth>,
    beacons: TopicSubscriber<Beacon>,
    telemetry: TopicSubscriber<Telemetry>,
    events: TopicSubscriber<WorldEvent>,
    stats: TopicSubscriber<WorldStats>,
}

impl Ports {
    fn open(services: &Services) -> Result<Ports, services::ServiceError> {
        Ok(Ports {
            applied: services.applied_commands_subscriber()?,
            truth: services.truth_subscriber()?,
            beacons: services.delivered_beacon_subscriber(FrameReader::Supervisor)?,
            telemetry: services.telemetry_subscriber()?,
            events: services.world_event_subscriber()?,
            stats: services.world_stats_subscriber()?,
            frame_ready: services.frame_ready_listener(FrameReader::Supervisor)?,
            // Last: the world starts once it sees this one.
            frames: services.frame_subscriber(FrameReader::Supervisor)?,
        })
    }
}

/// Why the loop ended.
#[derive(Debug, Clone, PartialEq)]
enum Ending {
    Completed,
    Interrupted,
    /// The world ended, or fell silent, before the final frame.
    WorldFailed(String),
}

/// What the loop accumulates.
struct Observed {
    safety: SafetyMonitor,
    last_header: FrameHeader,
    last_frame: Vec<VehicleState>,
    frames: u64,
    frames_lost: u64,
    next_tick: u64,
    stats: Option<WorldStats>,
    /// Per vehicle: the time it was declared lost and not since returned.
    lost_at: Vec<Option<f64>>,
    /// The first truth and applied-commands samples of a tick not yet recorded: they are
    /// recorded in tick order with the frames, so log times never go back.
    held_truth: Option<TickSample<VehicleTruth>>,
    held_applied: Option<TickSample<AppliedCommand>>,
}

/// Runs `scenario` with one process per vehicle, writing `out/run.mcap`,
/// `out/scenario.toml` (what the children load) and `out/logs/`.
pub fn run(
    scenario: &Scenario,
    out: &Path,
    options: &Options,
    progress: &mut dyn Progress,
) -> anyhow::Result<Summary> {
    let started = Instant::now();
    let count = scenario.fleet.count;
    let scenario_file = out.join("scenario.toml");
    let text = toml::to_string(scenario).context("cannot write the scenario as TOML")?;
    std::fs::write(&scenario_file, text)
        .with_context(|| format!("cannot write {}", scenario_file.display()))?;
    let logs = out.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;

    let run = RunId::generate();
    let node = services::create_node(&run, "supervisor")?;
    let services = Services::open(&node, &run, count)?;
    let ports = Ports::open(&services)?;
    let clock = match options.clock {
        Clock::Lockstep => "lockstep",
        Clock::Realtime { .. } => "realtime",
    };
    let mut recorder = Recorder::create(
        &out.join("run.mcap"),
        scenario,
        &RunMetadata::new(run.as_str(), clock, scenario),
    )?;
    let cylinders: Vec<VerticalCylinder> = scenario
        .cylinders()
        .iter()
        .map(|c| VerticalCylinder {
            centre_m: c.centre_m,
            radius_m: c.radius_m,
            height_m: c.height_m,
        })
        .collect();
    if !cylinders.is_empty() {
        recorder.obstacles(0, &cylinders)?;
    }
    recorder.event(
        0,
        Level::Info,
        "supervisor",
        &format!("run {run} started: {count} vehicles, {clock} clock"),
    )?;

    let mut children = Children::new();
    let spawned = spawn(&mut children, &run, &scenario_file, &logs, count, options);
    let mut observed = Observed {
        safety: SafetyMonitor::for_scenario(scenario),
        last_header: FrameHeader::default(),
        last_frame: Vec::with_capacity(count),
        frames: 0,
        frames_lost: 0,
        next_tick: 0,
        stats: None,
        lost_at: vec![None; count],
        held_truth: None,
        held_applied: None,
    };
    let ending = match spawned {
        Ok(()) => supervise(
            &ports,
            &mut children,
            &mut recorder,
            &mut observed,
            scenario,
            options,
            progress,
        ),
        Err(e) => Err(e),
    };

    // Whatever happened, tell everyone to go, then make sure they went.
    if let Ok(notifier) = services.shutdown_notifier() {
        let _ = notifier.notify();
    }
    let signalled = children.stop(EXIT_GRACE);
    let time = observed.last_header.sim_time_ns;
    // What the children sent before they went; a port torn down with its process is not
    // an error of the run, so the summary is still written.
    if let Err(e) = drain(&ports, &mut recorder, &mut observed) {
        recorder.event(
            time,
            Level::Warning,
            "supervisor",
            &format!("last messages lost: {e:#}"),
        )?;
    }
    for role in &signalled {
        let message = format!("{role} did not exit in time and was signalled");
        recorder.event(time, Level::Warning, "supervisor", &message)?;
    }
    let failure = match &ending {
        Ok(Ending::WorldFailed(why)) => Some(why.clone()),
        Err(e) => Some(format!("{e:#}")),
        Ok(_) => None,
    };
    if let Some(why) = &failure {
        recorder.event(time, Level::Error, "supervisor", why)?;
    }
    let interrupted = matches!(ending, Ok(Ending::Interrupted));
    let outcomes = outcomes(&children, &mut recorder, &observed, interrupted, count)?;
    recorder.finish()?;
    drop(ports);
    drop(services);
    drop(node);
    if let Err(e) = services::remove_run_resources(&run) {
        eprintln!("warning: run {run} left shared-memory resources behind: {e}");
    }
    if let Some(why) = failure {
        anyhow::bail!("{why} (what was recorded is in {})", out.display());
    }

    Ok(report::summarise(RunRecord {
        scenario,
        clock,
        last_header: observed.last_header,
        last_frame: &observed.last_frame,
        safety: &observed.safety,
        frames_recorded: observed.frames,
        frames_lost: observed.frames_lost,
        commands_rejected: observed.stats.map_or(0, |s| s.commands_rejected),
        comm: observed.stats.as_ref().map(comm_stats),
        outcomes,
        wall_time_s: started.elapsed().as_secs_f64(),
    }))
}

fn spawn(
    children: &mut Children,
    run: &RunId,
    scenario_file: &Path,
    logs: &Path,
    count: usize,
    options: &Options,
) -> anyhow::Result<()> {
    let exe = std::env::current_exe().context("cannot find the swarm executable")?;
    let log = |kind: ProcessKind| -> anyhow::Result<Stdio> {
        let path: PathBuf = logs.join(format!("{kind}.log"));
        Ok(File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?
            .into())
    };
    let mut world = Command::new(&exe);
    world
        .args(["world", "--run", run.as_str(), "--scenario"])
        .arg(scenario_file)
        .args(["--deadline", &options.deadline.as_secs_f64().to_string()]);
    if let Clock::Realtime { speed } = options.clock {
        world.args(["--clock", "realtime", "--speed", &speed.to_string()]);
    }
    world
        .stdin(Stdio::null())
        .stdout(log(ProcessKind::World)?)
        .stderr(log(ProcessKind::World)?);
    children.spawn(ProcessKind::World, world)?;
    for id in 0..count as u32 {
        let role = ProcessKind::Agent(id);
        let args = [
            "agent",
            "--run",
            run.as_str(),
            "--id",
            &id.to_string(),
            "--scenario",
        ];
        if options.manual_agents.contains(&id) {
            eprintln!(
                "start agent {id} yourself: {} {} {}",
                exe.display(),
                args.join(" "),
                scenario_file.display()
            );
            continue;
        }
        let mut agent = Command::new(&exe);
        agent.args(args).arg(scenario_file);
        agent
            .stdin(Stdio::null())
            .stdout(log(role)?)
            .stderr(log(role)?);
        children.spawn(role, agent)?;
    }
    Ok(())
}

/// The loop: until the final frame, Ctrl-C, or the world's end.
fn supervise(
    ports: &Ports,
    children: &mut Children,
    recorder: &mut Recorder,
    observed: &mut Observed,
    scenario: &Scenario,
    options: &Options,
    progress: &mut dyn Progress,
) -> anyhow::Result<Ending> {
    let ticks = scenario.timing.ticks();
    let silence_limit = options.deadline + Duration::from_secs(10);
    let mut last_frame_at = Instant::now();
    loop {
        // A signal cuts the wait short; the check for it follows the drain.
        match services::timed_wait(&ports.frame_ready, WATCH_PERIOD) {
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
            Err(e) => return Err(e).context("cannot wait for frames"),
        }
        let received = drain(ports, recorder, observed)?;
        if received > 0 {
            last_frame_at = Instant::now();
            progress.advance(observed.last_header.tick.min(ticks), ticks);
        }
        if observed.last_header.is_final() {
            return Ok(Ending::Completed);
        }
        if services::termination_requested() {
            let time = observed.last_header.sim_time_ns;
            recorder.event(
                time,
                Level::Warning,
                "supervisor",
                "interrupted: stopping every process",
            )?;
            return Ok(Ending::Interrupted);
        }
        for (role, status) in children.reap() {
            let time = observed.last_header.sim_time_ns;
            let message = format!("{role} {} before the end of the run", describe(&status));
            match role {
                ProcessKind::World => {
                    return Ok(Ending::WorldFailed(format!(
                        "the world process {}",
                        describe(&status)
                    )));
                }
                ProcessKind::Agent(agent) => recorder.event_with_kind(
                    time,
                    Level::Error,
                    "supervisor",
                    &message,
                    &EventKind::AgentExit {
                        agent,
                        code: status.code(),
                        signal: std::os::unix::process::ExitStatusExt::signal(&status),
                    },
                )?,
            }
        }
        let limit = if observed.frames == 0 {
            STARTUP_TIMEOUT
        } else {
            silence_limit
        };
        if last_frame_at.elapsed() > limit {
            return Ok(Ending::WorldFailed(format!(
                "no frame from the world for {:.0} s",
                limit.as_secs_f64()
            )));
        }
    }
}

/// Receives everything waiting on every topic; returns the number of frames.
fn drain(ports: &Ports, recorder: &mut Recorder, observed: &mut Observed) -> anyhow::Result<u64> {
    let mut frames = 0;
    while let Some(sample) = ports.frames.receive().context("cannot receive a frame")? {
        let header = *sample.user_header();
        let states = sample.payload();
        if header.tick > observed.next_tick {
            observed.frames_lost += header.tick - observed.next_tick;
        }
        observed.next_tick = header.tick + 1;
        let time_s = header.sim_time_ns as f64 * 1e-9;
        let (closest, entered) = observed.safety.observe(time_s, states);
        record_truth(ports, recorder, observed, header.tick)?;
        recorder.frame(&header, states)?;
        recorder.safety(&header, closest, entered)?;
        if entered > 0 {
            let c = closest.expect("a collision needs two vehicles");
            recorder.event_with_kind(
                header.sim_time_ns,
                Level::Error,
                "supervisor",
                &format!(
                    "collision: vehicles {} and {} within {:.3} m",
                    c.pair[0], c.pair[1], c.distance
                ),
                &EventKind::Collision {
                    pair: c.pair,
                    distance_m: c.distance,
                },
            )?;
        }
        observed.last_header = header;
        observed.last_frame.clear();
        observed.last_frame.extend_from_slice(states);
        observed.frames += 1;
        frames += 1;
        record_applied(ports, recorder, observed, header.tick)?;
    }
    let last = observed.last_header.tick;
    record_truth(ports, recorder, observed, last)?;
    record_applied(ports, recorder, observed, last)?;
    let time = observed.last_header.sim_time_ns;
    while let Some(t) = ports
        .telemetry
        .receive()
        .context("cannot receive telemetry")?
    {
        recorder.telemetry(time, t.payload())?;
    }
    while let Some(b) = ports.beacons.receive().context("cannot receive a beacon")? {
        recorder.beacon(b.payload())?;
    }
    while let Some(e) = ports
        .events
        .receive()
        .context("cannot receive a world event")?
    {
        world_event(recorder, observed, e.payload())?;
    }
    while let Some(s) = ports
        .stats
        .receive()
        .context("cannot receive the world's statistics")?
    {
        observed.stats = Some(*s.payload());
    }
    Ok(frames)
}

/// The next sample of `subscriber` (or the one `held`) if its tick is at most `tick`; a
/// later one is held for the next call.
fn next_through<T: std::fmt::Debug + ZeroCopySend>(
    subscriber: &TickSubscriber<T>,
    held: &mut Option<TickSample<T>>,
    tick: u64,
) -> anyhow::Result<Option<TickSample<T>>> {
    let sample = match held.take() {
        Some(sample) => sample,
        None => match subscriber
            .receive()
            .context("cannot receive from the world")?
        {
            Some(sample) => sample,
            None => return Ok(None),
        },
    };
    if sample.user_header().tick > tick {
        *held = Some(sample);
        return Ok(None);
    }
    Ok(Some(sample))
}

/// Records the world's truth at every frame up to `tick`.
fn record_truth(
    ports: &Ports,
    recorder: &mut Recorder,
    observed: &mut Observed,
    tick: u64,
) -> anyhow::Result<()> {
    while let Some(sample) = next_through(&ports.truth, &mut observed.held_truth, tick)? {
        recorder.truth(sample.user_header(), sample.payload())?;
    }
    Ok(())
}

/// Records the commands the world applied in every tick up to `tick`, at the time each
/// took effect.
fn record_applied(
    ports: &Ports,
    recorder: &mut Recorder,
    observed: &mut Observed,
    tick: u64,
) -> anyhow::Result<()> {
    while let Some(sample) = next_through(&ports.applied, &mut observed.held_applied, tick)? {
        for applied in sample.payload() {
            recorder.command(applied.applied_time_ns, &applied.command)?;
        }
    }
    Ok(())
}

fn world_event(
    recorder: &mut Recorder,
    observed: &mut Observed,
    e: &WorldEvent,
) -> anyhow::Result<()> {
    let (agent, time) = (e.agent, e.sim_time_ns);
    let lost = observed.lost_at.get_mut(agent as usize);
    match e.kind {
        WorldEventKind::DEADLINE_MISS => {
            if let Some(lost) = lost {
                lost.get_or_insert(time as f64 * 1e-9);
            }
            recorder.event_with_kind(
                time,
                Level::Error,
                "world",
                &format!(
                    "agent {agent} sent no command within {:.1} s; its vehicle's motors are cut",
                    e.value
                ),
                &EventKind::DeadlineMiss {
                    agent,
                    tick: e.tick,
                },
            )?;
        }
        WorldEventKind::AGENT_RETURNED => {
            if let Some(lost) = lost {
                *lost = None;
            }
            recorder.event(
                time,
                Level::Warning,
                "world",
                &format!("agent {agent} answers again after {} ticks", e.value),
            )?;
        }
        WorldEventKind::COMMAND_REJECTED => recorder.event_with_kind(
            time,
            Level::Warning,
            "world",
            &format!("command of agent {agent} rejected (reason {})", e.value),
            &EventKind::CommandRejected {
                agent,
                tick: e.tick,
            },
        )?,
        WorldEventKind::AGENT_ABSENT_AT_START => recorder.event(
            time,
            Level::Warning,
            "world",
            &format!("agent {agent} had not connected after {:.0} s", e.value),
        )?,
        other => recorder.event(
            time,
            Level::Info,
            "world",
            &format!("world event {} for agent {agent}", other.0),
        )?,
    }
    Ok(())
}

/// Each vehicle's outcome, from its agent's exit and the world's view of it.
fn outcomes(
    children: &Children,
    recorder: &mut Recorder,
    observed: &Observed,
    interrupted: bool,
    count: usize,
) -> anyhow::Result<Vec<String>> {
    let time = observed.last_header.sim_time_ns;
    let mut outcomes = Vec::with_capacity(count);
    for id in 0..count as u32 {
        // A manual agent has no exit status: the world's view is all there is.
        let exit = children
            .status(ProcessKind::Agent(id))
            .map(|s| describe(&s));
        let outcome = match (exit, observed.lost_at[id as usize]) {
            (Some(exit), _) if exit != "completed" => exit,
            (_, Some(at)) => format!("lost: no command since t = {at:.3} s"),
            _ if interrupted => "interrupted".to_owned(),
            _ => "completed".to_owned(),
        };
        if outcome != "completed" {
            recorder.event(time, Level::Warning, &format!("agent-{id}"), &outcome)?;
        }
        outcomes.push(outcome);
    }
    Ok(outcomes)
}

fn percentiles(l: &LatencyStats) -> Percentiles {
    Percentiles {
        count: l.count,
        p50: l.p50_ns,
        p99: l.p99_ns,
        max: l.max_ns,
    }
}

fn comm_stats(s: &WorldStats) -> CommStats {
    let (latency_kind, latency) = if s.clock == WorldStats::REALTIME {
        ("command age at application (simulated)", &s.command_age)
    } else {
        (
            "lockstep round trip: frame out to every command in (wall)",
            &s.lockstep_latency,
        )
    };
    CommStats {
        stepping_wall_time_s: s.wall_time_ns as f64 * 1e-9,
        commands_applied: s.commands_applied,
        commands_late: s.commands_late,
        commands_missing: s.commands_missing,
        deadline_misses: s.deadline_misses,
        latency_kind: latency_kind.to_owned(),
        latency_ns: percentiles(latency),
    }
}
