//! What the supervisor takes in: its ports on the run's services, and the recording of
//! every frame, command (sent and applied), truth sample, beacon, telemetry sample, world
//! event and crash, with the safety measurement and what the world said of each agent.

use swarm_ipc::{
    self, FrameReader, FrameSubscriber, ReceiveError, Rendezvous, Services, TickSample,
    TickSubscriber, TopicSubscriber, ZeroCopySend,
};
use swarm_schemas::Scenario;
use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Crash, FrameHeader, SentCommand, Telemetry,
    VehicleState, VehicleTruth, WorldEvent, WorldEventKind, WorldStats,
};

use super::RunError;
use crate::run_summary::{crash_outcome, diverged};
use swarm_measure::safety::SafetyMonitor;
use swarm_measure::swarm_metrics::MetricsMonitor;
use swarm_recorder::{EventKind, Level, Recorder};

/// The supervisor's ports: what the world delivered, applied and measured, and each
/// agent's telemetry.
pub(super) struct Ports {
    frames: FrameSubscriber,
    /// The run's bells: the supervisor sleeps on `observed`, rung every few frames.
    pub(super) rendezvous: Rendezvous,
    applied: TickSubscriber<AppliedCommand>,
    sent: TickSubscriber<SentCommand>,
    truth: TickSubscriber<VehicleTruth>,
    link_stats: TickSubscriber<AgentLinkStats>,
    beacons: TickSubscriber<Beacon>,
    telemetry: TopicSubscriber<Telemetry>,
    events: TopicSubscriber<WorldEvent>,
    crashes: TopicSubscriber<Crash>,
    stats: TopicSubscriber<WorldStats>,
}

impl Ports {
    /// The ports, and the world paced by this log (the rendezvous module), before the
    /// world starts.
    pub(super) fn open(services: &Services) -> Result<Ports, swarm_ipc::ServiceError> {
        let rendezvous = Rendezvous::join(&services.run)?;
        rendezvous.pace_world();
        Ok(Ports {
            applied: services.applied_commands_subscriber()?,
            sent: services.sent_commands_subscriber()?,
            truth: services.truth_subscriber()?,
            link_stats: services.link_stats_subscriber()?,
            beacons: services.delivered_beacon_subscriber(FrameReader::Supervisor)?,
            telemetry: services.telemetry_subscriber()?,
            events: services.world_event_subscriber()?,
            crashes: services.crash_subscriber()?,
            stats: services.world_stats_subscriber()?,
            rendezvous,
            // Last: the world starts once it sees this one.
            frames: services.frame_subscriber(FrameReader::Supervisor)?,
        })
    }
}

/// What the loop accumulates.
pub(super) struct Observed {
    pub(super) safety: SafetyMonitor,
    pub(super) metrics: MetricsMonitor,
    pub(super) last_header: FrameHeader,
    pub(super) last_frame: Vec<VehicleState>,
    pub(super) frames: u64,
    pub(super) frames_lost: u64,
    /// Per vehicle: messages the Zenoh gateway refused that claimed it.
    pub(super) uplinks_refused: Vec<u64>,
    pub(super) next_tick: u64,
    pub(super) stats: Option<WorldStats>,
    /// Per vehicle: the time it was declared lost and not since returned.
    pub(super) lost_at: Vec<Option<f64>>,
    /// Per vehicle: its agent had not connected at frame 0 and has not answered since.
    pub(super) never_connected: Vec<bool>,
    /// The world's crash reports, in the order they came.
    pub(super) crashes: Vec<Crash>,
    /// The world's `NOT_FINITE` events, one per vehicle at most.
    pub(super) non_finite: Vec<WorldEvent>,
    /// The first truth, sent- and applied-commands, link-count and delivered-beacon samples of a
    /// tick not yet recorded: they are recorded in tick order with the frames, each at its
    /// own frame's time, so log times never go back.
    pub(super) held_truth: Option<TickSample<VehicleTruth>>,
    pub(super) held_applied: Option<TickSample<AppliedCommand>>,
    pub(super) held_sent: Option<TickSample<SentCommand>>,
    pub(super) held_links: Option<TickSample<AgentLinkStats>>,
    pub(super) held_beacons: Option<TickSample<Beacon>>,
    /// The newest per-vehicle link counts (runs with `[comm]`).
    pub(super) links: Vec<AgentLinkStats>,
    /// Per vehicle: when the world last applied one of its commands, ns.
    pub(super) last_command_ns: Vec<Option<u64>>,
    /// Per vehicle whose agent was restarted and has not commanded it since: the index of
    /// the restart and the time of its last command before the death.
    pub(super) rejoining: Vec<Option<(usize, u64)>>,
    /// Restarts whose new process commanded its vehicle: the index of the restart and
    /// the simulated time the vehicle went without a command, ns.
    pub(super) rejoined: Vec<(usize, u64)>,
}

impl Observed {
    pub(super) fn new(scenario: &Scenario) -> Observed {
        let count = scenario.fleet.count;
        Observed {
            safety: SafetyMonitor::for_scenario(scenario),
            metrics: MetricsMonitor::for_scenario(scenario),
            last_header: FrameHeader::default(),
            last_frame: Vec::with_capacity(count),
            frames: 0,
            frames_lost: 0,
            uplinks_refused: vec![0; count],
            next_tick: 0,
            stats: None,
            lost_at: vec![None; count],
            never_connected: vec![false; count],
            crashes: Vec::with_capacity(count),
            non_finite: Vec::new(),
            held_truth: None,
            held_applied: None,
            held_sent: None,
            held_links: None,
            held_beacons: None,
            links: Vec::new(),
            last_command_ns: vec![None; count],
            rejoining: vec![None; count],
            rejoined: Vec::new(),
        }
    }
}

/// Receives everything waiting on every topic; returns the number of frames.
pub(super) fn drain(
    ports: &Ports,
    recorder: &mut Recorder,
    observed: &mut Observed,
) -> Result<u64, RunError> {
    let mut frames = 0;
    while let Some(sample) = ports.frames.receive().map_err(received("frame"))? {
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
        if let Some(sample) =
            observed
                .metrics
                .observe(header.tick, states, closest.map(|c| c.distance))
        {
            recorder.metrics(header.sim_time_ns, &sample)?;
        }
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
        record_deliveries(ports, recorder, observed, header.tick)?;
    }
    let last = observed.last_header.tick;
    record_truth(ports, recorder, observed, last)?;
    record_deliveries(ports, recorder, observed, last)?;
    let time = observed.last_header.sim_time_ns;
    while let Some(t) = ports.telemetry.receive().map_err(received("telemetry"))? {
        recorder.telemetry(time, t.payload())?;
    }
    while let Some(e) = ports.events.receive().map_err(received("world-events"))? {
        world_event(recorder, observed, e.payload())?;
    }
    while let Some(c) = ports.crashes.receive().map_err(received("crashes"))? {
        crash(recorder, observed, c.payload())?;
    }
    while let Some(s) = ports.stats.receive().map_err(received("world-stats"))? {
        observed.stats = Some(*s.payload());
    }
    // Everything before the next tick is taken in: the world may run on.
    ports.rendezvous.logged(observed.next_tick);
    Ok(frames)
}

/// The next sample of `subscriber` (of service `what`) (or the one `held`) if its tick is at most `tick`; a
/// later one is held for the next call.
fn next_through<T: std::fmt::Debug + ZeroCopySend>(
    what: &'static str,
    subscriber: &TickSubscriber<T>,
    held: &mut Option<TickSample<T>>,
    tick: u64,
) -> Result<Option<TickSample<T>>, RunError> {
    let sample = match held.take() {
        Some(sample) => sample,
        None => match subscriber.receive().map_err(received(what))? {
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

/// Hands `each` the samples of `subscriber` (of service `what`) through `tick`, in order;
/// the first later one is held for the next call.
fn each_through<T: std::fmt::Debug + ZeroCopySend>(
    what: &'static str,
    subscriber: &TickSubscriber<T>,
    held: &mut Option<TickSample<T>>,
    tick: u64,
    mut each: impl FnMut(&TickSample<T>) -> Result<(), RunError>,
) -> Result<(), RunError> {
    while let Some(sample) = next_through(what, subscriber, held, tick)? {
        each(&sample)?;
    }
    Ok(())
}

/// Records the world's truth at every frame up to `tick`.
fn record_truth(
    ports: &Ports,
    recorder: &mut Recorder,
    observed: &mut Observed,
    tick: u64,
) -> Result<(), RunError> {
    each_through("truth", &ports.truth, &mut observed.held_truth, tick, |s| {
        Ok(recorder.truth(s.user_header(), s.payload())?)
    })
}

/// Records, for every tick up to `tick`: the beacons the world delivered, at that frame's
/// time (drained after the frames instead, they would be logged at the newest frame's time,
/// since log times never go back, and a replay would hand them to a follower frames too
/// late); the commands it took in (runs with `[comm]`), at the time each was taken in,
/// before the tick's applied ones; the commands it applied, at the time each took effect;
/// and the link counts, keeping the newest.
fn record_deliveries(
    ports: &Ports,
    recorder: &mut Recorder,
    observed: &mut Observed,
    tick: u64,
) -> Result<(), RunError> {
    each_through(
        "delivered-beacons",
        &ports.beacons,
        &mut observed.held_beacons,
        tick,
        |s| {
            for beacon in s.payload() {
                recorder.beacon(s.user_header().sim_time_ns, beacon)?;
            }
            Ok(())
        },
    )?;
    each_through(
        "sent-commands",
        &ports.sent,
        &mut observed.held_sent,
        tick,
        |s| {
            for sent in s.payload() {
                recorder.command_sent(sent)?;
            }
            Ok(())
        },
    )?;
    each_through(
        "applied-commands",
        &ports.applied,
        &mut observed.held_applied,
        tick,
        |s| {
            for applied in s.payload() {
                let time = applied.applied_time_ns;
                recorder.command(time, &applied.command)?;
                let id = applied.command.id as usize;
                if let Some(last) = observed.last_command_ns.get_mut(id) {
                    *last = Some(time);
                }
                if let Some(Some((restart, since))) = observed.rejoining.get(id).copied()
                    && time > since
                {
                    observed.rejoining[id] = None;
                    observed.rejoined.push((restart, time - since));
                    let message = format!(
                        "agent-{id} rejoined: its vehicle went {:.3} s without a command",
                        (time - since) as f64 * 1e-9
                    );
                    recorder.event(time, Level::Info, "supervisor", &message)?;
                }
            }
            Ok(())
        },
    )?;
    each_through(
        "link-stats",
        &ports.link_stats,
        &mut observed.held_links,
        tick,
        |s| {
            recorder.comm(s.user_header(), s.payload())?;
            observed.links.clear();
            observed.links.extend_from_slice(s.payload());
            Ok(())
        },
    )
}

fn world_event(
    recorder: &mut Recorder,
    observed: &mut Observed,
    e: &WorldEvent,
) -> Result<(), RunError> {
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
            if let Some(absent) = observed.never_connected.get_mut(agent as usize) {
                *absent = false;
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
        WorldEventKind::NOT_FINITE => {
            observed.non_finite.push(*e);
            recorder.event(
                time,
                Level::Error,
                "world",
                &format!("vehicle {agent} {}", diverged(e)),
            )?;
        }
        WorldEventKind::AGENT_ABSENT_AT_START => {
            if let Some(absent) = observed.never_connected.get_mut(agent as usize) {
                *absent = true;
            }
            recorder.event(
                time,
                Level::Warning,
                "world",
                &format!(
                    "agent {agent} had not connected after {:.0} s (hint: a large fleet \
                     starts much faster with --agents-per-process, e.g. 16)",
                    e.value
                ),
            )?
        }
        WorldEventKind::UPLINK_REFUSED => {
            let count = e.value as u64;
            let first = observed
                .uplinks_refused
                .get_mut(agent as usize)
                .map(|seen| std::mem::replace(seen, count.max(*seen)) == 0);
            // The first refusal is an event; later counts only grow the summary's.
            if first == Some(true) {
                recorder.event(
                    time,
                    Level::Error,
                    "gateway",
                    &format!(
                        "refused messages claiming vehicle {agent} without its key (a \
                         stranger, or another vehicle's agent)"
                    ),
                )?;
            }
        }
        other => recorder.event(
            time,
            Level::Info,
            "world",
            &format!("world event {} for agent {agent}", other.0),
        )?,
    }
    Ok(())
}

fn crash(recorder: &mut Recorder, observed: &mut Observed, c: &Crash) -> Result<(), RunError> {
    observed.crashes.push(*c);
    recorder.event_with_kind(
        c.sim_time_ns,
        Level::Error,
        "world",
        &format!("vehicle {} {}", c.id, crash_outcome(c)),
        &EventKind::Crash {
            agent: c.id,
            cause: c.cause.name(),
            tick: c.tick,
            speed_m_s: c.speed_m_s,
            position_m: c.position,
        },
    )?;
    Ok(())
}

/// The error of a failed receive on service `what`.
fn received(what: &'static str) -> impl FnOnce(ReceiveError) -> RunError {
    move |source| RunError::Receive {
        service: what,
        source,
    }
}
