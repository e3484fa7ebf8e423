//! The multi-process runtime, seen from the supervisor: start the world and one agent per
//! vehicle, receive every frame, command, telemetry sample and world event, measure
//! safety, record everything to `run.mcap`, watch the children, and stop them all at the
//! end, on an error or on Ctrl-C.
//!
//! Before anything else the supervisor removes what dead runs left on the machine (see
//! [`clean`]) and claims the run's root directory, so that a cleaner can tell this run is
//! alive and, should it be killed, whose files are left.
//!
//! Order matters: the supervisor creates its ports before it starts any child, so the
//! world (which waits for every frame reader before tick 0) cannot publish a frame the
//! supervisor misses; after the final frame it drains every topic before it notifies
//! `shutdown`, the signal for world and agents to drop their publishers and exit.

mod intake;
mod outcome;
mod restart;
mod spawn;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use swarm_ipc::footprint::{self, CapacityError};
use swarm_ipc::{
    self, ListenerWaitError, ReceiveError, RunId, ServiceError, Services, WaitStrategy,
};
use swarm_schemas::Scenario;
use swarm_schemas::summary::Summary;
use swarm_world::Clock;

use crate::clean;
use crate::error_chain::chain;
use crate::launch::{Children, ProcessKind, SpawnError, describe};
use crate::progress::Progress;
use crate::run_summary::{self, RunRecord};
use intake::{Observed, Ports, drain};
use swarm_recorder::{
    EventKind, Level, RecordError, RecordOptions, Recorder, RunMetadata, VerticalCylinder,
    is_finished,
};

use crate::agent_link::AgentLink;
use outcome::{comm_stats, outcomes};
use restart::Restarter;

/// Why a multi-process run failed. What was recorded until then is in the output
/// directory either way.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// An output file or directory could not be written.
    #[error("cannot write {}", path.display())]
    Output {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The scenario could not be written for the children.
    #[error("cannot write the scenario as TOML")]
    ScenarioToml(#[from] toml::ser::Error),
    /// The `swarm` executable to start the children from is not known.
    #[error("cannot find the swarm executable")]
    Executable(#[source] std::io::Error),
    #[error(transparent)]
    Spawn(#[from] SpawnError),
    /// The scenario's `[external]` vehicles with an option they cannot have; nothing was
    /// started.
    #[error(
        "the scenario's [external] vehicles run a program each over shared memory: \
         {option} is not for them"
    )]
    ExternalWith { option: &'static str },
    /// `--agents-per-process` would put built-in and `[external]` vehicles in one process.
    #[error(
        "--agents-per-process {per_process} puts vehicles {first} to {last} in one process, \
         but only some of them are [external] (hint: a value whose groups are all [external] \
         or all built-in, or `[external] vehicles` that fill whole groups)"
    )]
    ExternalGroup {
        per_process: u32,
        first: u32,
        last: u32,
    },
    /// This machine cannot hold the run's services or processes; nothing was started.
    #[error(transparent)]
    Capacity(#[from] CapacityError),
    /// The run's shared memory could not be set up.
    #[error("cannot set up the run's services")]
    Services(#[from] ServiceError),
    /// Waiting for frames failed.
    #[error("cannot wait for frames")]
    Wait(#[source] ListenerWaitError),
    /// Receiving on a service failed.
    #[error("cannot receive on `{service}`")]
    Receive {
        service: &'static str,
        #[source]
        source: ReceiveError,
    },
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The vehicles' keys of a run over Zenoh could not be written.
    #[error("the vehicles' keys")]
    Keys(#[source] crate::agent_link::AgentLinkError),
    /// The world failed or fell silent, or the run itself failed, before the end; the
    /// summary of what was observed until then says so in `failure`.
    #[error("{why} (what was recorded is in {})", out.display())]
    Ended {
        why: String,
        out: PathBuf,
        summary: Box<Summary>,
    },
}

/// How a multi-process run is to go.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub clock: Clock,
    /// Lockstep: how long the world waits for an agent's command.
    pub deadline: Duration,
    /// Vehicles whose agents the user starts by hand.
    pub manual_agents: Vec<u32>,
    /// Run the world and the agents under SCHED_FIFO at this priority (checked by the
    /// caller with [`crate::rt_priority::check`]).
    pub rt_priority: Option<u8>,
    /// What `run.mcap` records; with no topic there is no `run.mcap`.
    pub record: RecordOptions,
    /// Start an agent whose process died again, at most this many times (0: never).
    pub restart_agents: u32,
    /// How many vehicles' agents share a process (1: one process per vehicle).
    pub agents_per_process: u32,
    /// How the world and the agents wait for messages.
    pub wait: WaitStrategy,
    /// How the agents reach the world.
    pub agent_link: AgentLink,
}

/// How long the children get to exit after `shutdown` before they are signalled.
const EXIT_GRACE: Duration = Duration::from_secs(5);
/// How often the loop looks at the children and for Ctrl-C while no frame comes.
const WATCH_PERIOD: Duration = Duration::from_millis(50);
/// Longest wait for frame 0: process start-up plus the world's wait for its readers.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(60);

/// Why the loop ended.
#[derive(Debug, Clone, PartialEq)]
enum Ending {
    Completed,
    Interrupted,
    /// The world ended, or fell silent, before the final frame, or an agent process
    /// ended before the first one (and was not restarted).
    Failed(String),
}

/// Runs `scenario` with one process per vehicle, writing `out/run.mcap`,
/// `out/scenario.toml` (what the children load) and `out/logs/`.
pub fn run(
    scenario: &Scenario,
    out: &Path,
    options: &Options,
    progress: &mut dyn Progress,
) -> Result<Summary, RunError> {
    let started = Instant::now();
    if let Some(external) = &scenario.external {
        let per_process = options.agents_per_process.max(1);
        for first in (0..scenario.fleet.count as u32).step_by(per_process as usize) {
            let last = (first + per_process).min(scenario.fleet.count as u32) - 1;
            let flown = (first..=last)
                .filter(|&id| external.flies(id as usize))
                .count();
            if flown != 0 && flown != (last - first + 1) as usize {
                return Err(RunError::ExternalGroup {
                    per_process,
                    first,
                    last,
                });
            }
        }
        if options.agent_link != AgentLink::Iceoryx2 {
            return Err(RunError::ExternalWith {
                option: "--transport zenoh",
            });
        }
    }
    // Before anything is set up: the world and the built-in agents are this program.
    let exe = std::env::current_exe().map_err(RunError::Executable)?;
    let count = scenario.fleet.count;
    let states = scenario.comm.as_ref().is_some_and(|c| c.models_states());
    let processes = count.div_ceil(options.agents_per_process.max(1) as usize);
    footprint::check_capacity(count, processes, states)?;
    let scenario_file = out.join("scenario.toml");
    let text = toml::to_string(scenario)?;
    std::fs::write(&scenario_file, text).map_err(|source| RunError::Output {
        path: scenario_file.clone(),
        source,
    })?;
    let logs = out.join("logs");
    std::fs::create_dir_all(&logs).map_err(|source| RunError::Output {
        path: logs.clone(),
        source,
    })?;

    if let AgentLink::Zenoh { .. } = options.agent_link {
        // New keys for every run: a key of an earlier run in this directory flies nothing.
        let keys = crate::agent_link::keys_dir(out);
        if keys.exists() {
            std::fs::remove_dir_all(&keys).map_err(|source| RunError::Output {
                path: keys.clone(),
                source,
            })?;
        }
        crate::agent_link::write_keys(&keys, count).map_err(RunError::Keys)?;
    }
    let recording = out.join("run.mcap");
    keep_unfinished(&recording);
    clean::before_run();
    let run = RunId::generate();
    swarm_ipc::claim_run(&run, &recording)?;
    let node = swarm_ipc::create_node(&run, "supervisor")?;
    let services = Services::open(&node, &run, count)?;
    let ports = Ports::open(&services)?;
    let clock = match options.clock {
        Clock::Lockstep => "lockstep",
        Clock::Realtime { .. } => "realtime",
    };
    // What an external program commanded cannot be computed again from the frames, as
    // a built-in agent's can: its commands are kept at every tick, for `swarm verify`.
    let record = match scenario.external {
        Some(_) => RecordOptions {
            sample_rate_hz: None,
            ..options.record.clone()
        },
        None => options.record.clone(),
    };
    let mut recorder = Recorder::create(
        &recording,
        scenario,
        &RunMetadata::new(run.as_str(), clock, scenario),
        &record,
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
    let launcher = spawn::Launcher {
        exe,
        run: &run,
        scenario_file: &scenario_file,
        out,
        logs: &logs,
        options,
        external: scenario.external.as_ref(),
    };
    let spawned = launcher.spawn(&mut children, count);
    let mut observed = Observed::new(scenario);
    let mut restarter = Restarter::new(&launcher, &node);
    let ending = match spawned {
        Ok(()) => supervise(
            &ports,
            &mut Watched {
                children: &mut children,
                restarter: &mut restarter,
            },
            &mut recorder,
            &mut observed,
            scenario,
            options,
            progress,
        ),
        Err(e) => Err(e),
    };

    // Whatever happened, tell everyone to go, then make sure they went.
    // Asked again while they go: an agent still starting may not have listened yet. The
    // notifier goes with this block, before the run's resources are removed.
    let signalled = {
        let notifier = services.shutdown_notifier().ok();
        let ask = || {
            ports.rendezvous.ask_to_stop();
            if let Some(n) = &notifier {
                let _ = n.notify();
            }
        };
        ask();
        children.stop_asking(EXIT_GRACE, ask)
    };
    let time = observed.last_header.sim_time_ns;
    // From here on a recording error (the disk filling up now) does not cut the ending
    // short: the first one is kept and ends the run below, after the summary.
    let mut late: Option<RecordError> = None;
    let mut keep = |result: Result<(), RecordError>| {
        if let Err(e) = result {
            late.get_or_insert(e);
        }
    };
    // What the children sent before they went; a port torn down with its process is not
    // an error of the run, so the summary is still written.
    if let Err(e) = drain(&ports, &mut recorder, &mut observed) {
        keep(recorder.event(
            time,
            Level::Warning,
            "supervisor",
            &format!("last messages lost: {}", chain(&e)),
        ));
    }
    for role in &signalled {
        let message = format!("{role} did not exit in time and was signalled");
        keep(recorder.event(time, Level::Warning, "supervisor", &message));
    }
    let mut failure = match &ending {
        Ok(Ending::Failed(why)) => Some(why.clone()),
        Err(e @ RunError::Record(r)) => Some(with_recover_hint(r, chain(e))),
        Err(e) => Some(chain(e)),
        Ok(_) => None,
    };
    if let Some(why) = &failure {
        keep(recorder.event(time, Level::Error, "supervisor", why));
    }
    // An agent that exited cleanly did not complete a run that ended early.
    let cut_short = match (&ending, &failure) {
        (Ok(Ending::Interrupted), _) => Some("interrupted"),
        (_, Some(_)) => Some("stopped: the run failed"),
        _ => None,
    };
    let (outcomes, recorded) = outcomes(&children, &mut recorder, &observed, cut_short, count);
    keep(recorded);
    // A recording that stopped at a write error (a full disk) ends the run with that
    // error, which the summary then gives; the run's resources still go below.
    keep(recorder.finish().map(drop));
    if let Some(e) = late {
        failure.get_or_insert_with(|| with_recover_hint(&e, chain(&e)));
    }
    let restarts = restarter.finish(&observed, count);
    drop(ports);
    drop(services);
    drop(node);
    if let Err(e) = swarm_ipc::remove_run_resources(&run) {
        tracing::warn!("run {run} left shared-memory resources behind: {e}");
    }
    let mut summary = run_summary::summarise(RunRecord {
        scenario,
        clock,
        last_header: observed.last_header,
        last_frame: &observed.last_frame,
        safety: &observed.safety,
        metrics: observed.metrics.summary(),
        frames_recorded: observed.frames,
        frames_lost: observed.frames_lost,
        commands_rejected: observed.stats.map_or(0, |s| s.commands_rejected),
        comm: observed.stats.as_ref().map(comm_stats),
        world_stats: observed.stats,
        links: &observed.links,
        crashes: &observed.crashes,
        non_finite: &observed.non_finite,
        outcomes,
        wall_time_s: started.elapsed().as_secs_f64(),
    });
    for (agent, restarts) in summary.agents.iter_mut().zip(restarts) {
        agent.restarts = restarts;
    }
    summary.uplinks_refused = observed.uplinks_refused.iter().sum();
    match failure {
        None => Ok(summary),
        Some(why) => {
            summary.failure = Some(why.clone());
            Err(RunError::Ended {
                why,
                out: out.to_path_buf(),
                summary: Box::new(summary),
            })
        }
    }
}

/// `message` about recording error `e`, with how to rebuild the file after a write error.
fn with_recover_hint(e: &RecordError, message: String) -> String {
    match e {
        RecordError::Write { file, .. } => {
            format!("{message} (`swarm recover {file}` rebuilds what was written before)")
        }
        _ => message,
    }
}

/// Keeps the unfinished recording that an earlier run into the same directory left (its
/// supervisor was killed) as `run.unfinished.mcap`, rather than overwriting it.
fn keep_unfinished(recording: &Path) {
    if !is_finished(recording).is_ok_and(|finished| !finished) {
        return;
    }
    let kept = recording.with_file_name("run.unfinished.mcap");
    match std::fs::rename(recording, &kept) {
        Ok(()) => tracing::warn!(
            "{} of an earlier run was never finished; it is kept as {1} \
             (`swarm recover {1}` makes it readable)",
            recording.display(),
            kept.display()
        ),
        Err(e) => tracing::warn!(
            "{} of an earlier run was never finished and is overwritten: it could \
             not be renamed ({e})",
            recording.display()
        ),
    }
}

/// The processes the loop watches, and what starts a dead agent again.
struct Watched<'a, 'b> {
    children: &'a mut Children,
    restarter: &'a mut Restarter<'b>,
}

/// The loop: until the final frame, Ctrl-C, or the world's end.
fn supervise(
    ports: &Ports,
    watched: &mut Watched<'_, '_>,
    recorder: &mut Recorder,
    observed: &mut Observed,
    scenario: &Scenario,
    options: &Options,
    progress: &mut dyn Progress,
) -> Result<Ending, RunError> {
    let ticks = scenario.timing.ticks();
    let silence_limit = options.deadline + Duration::from_secs(10);
    let mut last_frame_at = Instant::now();
    let mut last_reaped = Instant::now();
    let observed_bell = ports.rendezvous.observed();
    let mut ticket = observed_bell.ticket();
    loop {
        // Every few frames (the world rings `observed`), or at the watch period. A signal
        // cuts the wait short; the check for it follows the drain.
        match observed_bell.sleep_past(ticket, WATCH_PERIOD) {
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
            Err(e) => return Err(RunError::Wait(e)),
        }
        // Taken before the drain: a ring while it drains ends the next sleep at once.
        ticket = observed_bell.ticket();
        let received = drain(ports, recorder, observed)?;
        recorder.flush_if_due()?;
        if received > 0 {
            last_frame_at = Instant::now();
            progress.advance(observed.last_header.tick.min(ticks), ticks);
        }
        if observed.last_header.is_final() {
            return Ok(Ending::Completed);
        }
        if swarm_ipc::termination_requested() {
            let time = observed.last_header.sim_time_ns;
            recorder.event(
                time,
                Level::Warning,
                "supervisor",
                "interrupted: stopping every process",
            )?;
            return Ok(Ending::Interrupted);
        }
        // Each reap asks every child (a system call each): at the watch period, not at
        // every batch of frames.
        if last_reaped.elapsed() < WATCH_PERIOD {
            continue;
        }
        last_reaped = Instant::now();
        for (role, status) in watched.children.reap() {
            let time = observed.last_header.sim_time_ns;
            let message = format!("{role} {} before the end of the run", describe(&status));
            match role {
                ProcessKind::World => {
                    return Ok(Ending::Failed(format!(
                        "the world process {}",
                        describe(&status)
                    )));
                }
                ProcessKind::Agents { .. } => {
                    for agent in role.vehicles() {
                        recorder.event_with_kind(
                            time,
                            Level::Error,
                            "supervisor",
                            &message,
                            &EventKind::AgentExit {
                                agent,
                                code: status.code(),
                                signal: std::os::unix::process::ExitStatusExt::signal(&status),
                            },
                        )?;
                    }
                    let restarted = watched.restarter.restart(
                        watched.children,
                        recorder,
                        observed,
                        role,
                        &status,
                    )?;
                    // Before the first frame nothing of it ran: a program that cannot
                    // start (an [external] command, a bad build) ends the run at once
                    // rather than leaving its vehicles motorless for the whole run.
                    if !restarted && observed.frames == 0 {
                        return Ok(Ending::Failed(format!(
                            "{role} {} before the first frame (its output: logs/{role}.log)",
                            describe(&status)
                        )));
                    }
                }
            }
        }
        let limit = if observed.frames == 0 {
            STARTUP_TIMEOUT
        } else {
            silence_limit
        };
        if last_frame_at.elapsed() > limit {
            return Ok(Ending::Failed(format!(
                "no frame from the world for {:.0} s",
                limit.as_secs_f64()
            )));
        }
    }
}
