//! `swarm replay RUN.mcap --agent ID`: one vehicle's agent, of this build, in the loop of a
//! recorded run, open loop. Each recorded frame is perceived by the agent's own sensing
//! layer ([`Agent::step`], exactly as the agent process does), a follower first takes in
//! the beacons the world delivered to it with that frame (`/beacon`), and the command the
//! controller computes is compared with the one the world applied for that tick
//! (`/command`, by `Command.tick`, the frame it answers). Ticks whose command never took
//! effect (lost or still in flight on a command link, refused) have none to compare.
//!
//! The agent is built from the recorded scenario, or with `--scenario FILE` from another
//! file, which must fit the recording ([`fits`]): a gain change is then checked against
//! the recorded flight.
//!
//! What the recording cannot give back makes the replay inexact, and it says so
//! ([`Inexact`]): the states delivered by the state channels, the timing of a realtime
//! run, the frames an agent that missed its deadline never answered, frames the recorder
//! lost.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use swarm_agent::Agent;
use swarm_agent::sensing::{Perception, SensingError};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::comm::ChannelName;
use swarm_schemas::scenario::{ScenarioError, VehicleModel};
use swarm_schemas::wire::{Command, CommandKind, FrameHeader};

use super::compare::{CommandComparison, CommandField, CommandMismatch, kind_name};
use crate::exit_codes;
use crate::reproducibility::{self, Reproducibility};
use crate::verify::{count, difference, not_compared};
use swarm_recorder::{ReadError, Recording};

/// Why an agent could not be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The recording does not open (the reader's message says what to do).
    #[error("cannot replay {file}")]
    Read {
        file: String,
        /// Boxed: a result's error stays small.
        #[source]
        source: Box<ReadError>,
    },
    #[error("--agent {id}: {file} has vehicles 0 to {}", vehicles - 1)]
    UnknownVehicle {
        file: String,
        id: u32,
        vehicles: usize,
    },
    /// `--scenario` does not load.
    #[error("--scenario {file}")]
    Scenario {
        file: String,
        #[source]
        source: ScenarioError,
    },
    /// `--scenario` describes another fleet or timing than the recording's.
    #[error(
        "--scenario {file} does not fit {recording}: {what} (hint: the controller may \
         change, the fleet size, control period, vehicle model and groups must be the \
         recording's)"
    )]
    Mismatch {
        file: String,
        recording: String,
        what: String,
    },
    /// The vehicle's law is a program of the user's (`[external]`), which a replay cannot
    /// run.
    #[error(
        "--agent {id}: {scenario} flies it with an [external] program, which replay cannot \
         run (hint: --scenario FILE replays its perception into a built-in law)"
    )]
    External { id: u32, scenario: String },
    /// A recorded frame lacks the vehicle.
    #[error("{file}: the frame of tick {tick} is unusable for agent {id}")]
    Sensing {
        file: String,
        id: u32,
        tick: u64,
        #[source]
        source: SensingError,
    },
    #[error("{file} holds no command of vehicle {id} to compare with")]
    NothingToCompare { file: String, id: u32 },
}

/// Why a replay cannot be exact, though it still compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inexact {
    /// The agents perceived the states their links delivered, late or not at all, which
    /// the recording does not hold; the replay perceives each frame as integrated.
    StateChannels,
    /// On the realtime clock the agent read the newest frame when it woke, skipping
    /// others; the replay steps the frames with a recorded command, which leaves out
    /// frames it answered with a command that was then lost or refused.
    Realtime,
    /// This agent missed its deadline `count` times, the first at `tick`: it may have
    /// skipped frames the replay steps, or died and been restarted (`--restart-agents`)
    /// with a fresh controller; an agent that dies always misses its deadline first.
    DeadlineMisses { count: usize, tick: u64 },
    /// The recorder lost `count` of the frames the agent answered, the first at `tick`;
    /// the replayed controller's filters miss those steps.
    FramesMissing { count: u64, tick: u64 },
}

/// The outcome of `swarm replay --agent`.
#[derive(Debug, Clone)]
pub struct AgentReplay {
    pub file: PathBuf,
    pub id: u32,
    pub scenario: String,
    /// The controller replayed, and the file it came from with `--scenario`.
    pub controller: &'static str,
    pub controller_file: Option<PathBuf>,
    pub kind: CommandKind,
    /// Frames stepped.
    pub replayed: u64,
    /// Frames not stepped: on the realtime clock, those without a recorded command.
    pub skipped: u64,
    /// Beacons taken in (a follower).
    pub beacons: u64,
    /// Recorded commands of the vehicle for ticks the replay did not step.
    pub not_replayed: u64,
    /// The recording keeps the commands of every this many ticks (1: every tick).
    pub sample_every: u64,
    /// Ticks stepped whose command the recording does not keep: not compared.
    pub unsampled: u64,
    pub inexact: Vec<Inexact>,
    pub comparison: CommandComparison,
}

/// Replays agent `id` of the recording at `path` (a `run.mcap` or its directory), with
/// the controller of `controller_file` if given.
pub fn replay(
    path: &Path,
    id: u32,
    controller_file: Option<&Path>,
) -> Result<AgentReplay, ReplayError> {
    let file = reproducibility::locate(path);
    let name = file.display().to_string();
    let mut recording = Recording::open(&file).map_err(|source| ReplayError::Read {
        file: name.clone(),
        source: Box::new(source),
    })?;
    let recorded = &recording.run.scenario;
    if id as usize >= recorded.fleet.count {
        return Err(ReplayError::UnknownVehicle {
            file: name,
            id,
            vehicles: recorded.fleet.count,
        });
    }
    let controller = match controller_file {
        None => recorded.clone(),
        Some(path) => {
            let scenario = Scenario::load(path).map_err(|source| ReplayError::Scenario {
                file: path.display().to_string(),
                source,
            })?;
            fits(recorded, &scenario).map_err(|what| ReplayError::Mismatch {
                file: path.display().to_string(),
                recording: name.clone(),
                what,
            })?;
            scenario
        }
    };
    if controller
        .external
        .as_ref()
        .is_some_and(|e| e.flies(id as usize))
    {
        return Err(ReplayError::External {
            id,
            scenario: controller_file.map_or(name, |p| p.display().to_string()),
        });
    }
    recording.frames.sort_by_key(|f| f.tick);
    let limits = Reproducibility::of(&recording);
    let replayed =
        run(&recording, id, &controller, limits.realtime).map_err(|(tick, source)| {
            ReplayError::Sensing {
                file: name.clone(),
                id,
                tick,
                source,
            }
        })?;
    if replayed.comparison.compared == 0 {
        return Err(ReplayError::NothingToCompare { file: name, id });
    }
    let mut inexact = Vec::new();
    if limits.state_channels {
        inexact.push(Inexact::StateChannels);
    }
    if limits.realtime {
        inexact.push(Inexact::Realtime);
    }
    let misses: Vec<u64> = limits
        .deadline_misses
        .iter()
        .filter(|m| m.agent == id)
        .map(|m| m.tick)
        .collect();
    if let Some(&tick) = misses.iter().min() {
        inexact.push(Inexact::DeadlineMisses {
            count: misses.len(),
            tick,
        });
    }
    if let Some(tick) = replayed.first_missing {
        inexact.push(Inexact::FramesMissing {
            count: replayed.missing,
            tick,
        });
    }
    Ok(AgentReplay {
        file,
        id,
        scenario: recording.run.scenario.name.clone(),
        controller: controller.controller.name(),
        controller_file: controller_file.map(Path::to_owned),
        // What the agent commanded (a setpoint with `sends = "thrust_attitude"`), else
        // what the model's actuators take.
        kind: replayed
            .comparison
            .kind
            .unwrap_or(match controller.fleet.model {
                VehicleModel::Quadrotor(_) => CommandKind::THRUST_TORQUE,
                VehicleModel::PointMass(_) => CommandKind::FORCE,
            }),
        replayed: replayed.steps,
        skipped: replayed.skipped,
        beacons: replayed.beacons,
        not_replayed: replayed.recorded - replayed.comparison.compared,
        sample_every: recording.run.sample_every,
        unsampled: replayed.unsampled,
        inexact,
        comparison: replayed.comparison,
    })
}

/// Whether `candidate` can drive a vehicle of the run `recorded` describes: the frames and
/// beacons fed to its agent are the recording's, so the fleet, the control period, the
/// vehicle model (its commands' kind) and the groups (who hears whose beacons) must be the
/// same. Everything else — gains, limits, reference, sensing and avoidance radii — may
/// differ. The mismatch, if any, in words.
pub fn fits(recorded: &Scenario, candidate: &Scenario) -> Result<(), String> {
    let (r, c) = (&recorded.fleet, &candidate.fleet);
    if r.count != c.count {
        return Err(format!(
            "`fleet.count` is {}, the recording's {}",
            c.count, r.count
        ));
    }
    let (rp, cp) = (
        recorded.timing.control_period_s,
        candidate.timing.control_period_s,
    );
    if rp != cp {
        return Err(format!(
            "`timing.control_period_s` is {cp} s, the recording's {rp} s"
        ));
    }
    let kind = |m: &VehicleModel| match m {
        VehicleModel::Quadrotor(_) => "quadrotor",
        VehicleModel::PointMass(_) => "point_mass",
    };
    if kind(&r.model) != kind(&c.model) {
        return Err(format!(
            "`fleet.model.kind` is {}, the recording's {}",
            kind(&c.model),
            kind(&r.model)
        ));
    }
    let groups = |s: &Scenario| {
        s.fleet
            .groups
            .iter()
            .map(|g| (g.leader, g.followers.clone()))
            .collect::<Vec<_>>()
    };
    if groups(recorded) != groups(candidate) {
        return Err("`fleet.groups` name other leaders or followers".to_owned());
    }
    Ok(())
}

/// What stepping the agent through the recording gave.
struct Replayed {
    steps: u64,
    /// Frames not stepped: not answered on the realtime clock.
    skipped: u64,
    /// Frames stepped whose tick the recording's sampled commands leave out.
    unsampled: u64,
    beacons: u64,
    /// Recorded commands of the vehicle.
    recorded: u64,
    /// Frames before the final one that the recording lacks, and the first of them.
    missing: u64,
    first_missing: Option<u64>,
    comparison: CommandComparison,
}

/// Steps agent `id`, built from `controller`, through every recorded frame but the final
/// one (which no agent answers); frames sorted by tick. With `answered_only` (the
/// realtime clock, on which an agent reads the newest frame when it wakes and skips the
/// others), only through the frames it answered, as far as the recording shows: those
/// with a recorded command, among the ticks whose commands the recording keeps (the
/// others are stepped). The commands are compared at those ticks. The error: the tick of
/// an unusable frame.
fn run(
    recording: &Recording,
    id: u32,
    controller: &Scenario,
    answered_only: bool,
) -> Result<Replayed, (u64, SensingError)> {
    let mut agent = Agent::new(&perceiving_frames(controller), id);
    let mut perception = Perception::with_capacity(controller.fleet.count);
    let mut commands: BTreeMap<u64, Command> = BTreeMap::new();
    for c in recording.commands.iter().filter(|c| c.message.id == id) {
        commands.entry(c.message.tick).or_insert(c.message);
    }
    // The leader stamps its beacon with the time of the frame it answered (`role.rs`:
    // the perception's seconds rounded back to whole nanoseconds, which is that frame's
    // time for any run up to the longest valid duration); `/beacon` keeps only its tick.
    let period_ns = recording
        .frames
        .iter()
        .find(|f| f.tick > 0)
        .map_or(0, |f| f.sim_time_ns / f.tick);
    let mut beacons = recording
        .beacons
        .iter()
        .filter(|b| b.message.recipient == id)
        .peekable();
    let final_tick = recording.run.scenario.timing.ticks();
    let every = recording.run.sample_every;
    let mut out = Replayed {
        steps: 0,
        skipped: 0,
        unsampled: 0,
        beacons: 0,
        recorded: commands.len() as u64,
        missing: 0,
        first_missing: None,
        comparison: CommandComparison::default(),
    };
    let mut next_tick = 0;
    for frame in recording.frames.iter().filter(|f| f.tick < final_tick) {
        if frame.tick > next_tick {
            out.missing += frame.tick - next_tick;
            out.first_missing.get_or_insert(next_tick);
        }
        next_tick = frame.tick + 1;
        // Each beacon is logged at the time of the frame it was delivered with.
        while let Some(b) = beacons.next_if(|b| b.time_ns <= frame.sim_time_ns) {
            let mut beacon = b.message;
            beacon.sim_time_ns = beacon.tick * period_ns;
            agent.receive_beacon(beacon);
            out.beacons += 1;
        }
        let recorded = commands.get(&frame.tick);
        let kept = frame.tick.is_multiple_of(every);
        if answered_only && kept && recorded.is_none() {
            out.skipped += 1;
            continue;
        }
        let header = FrameHeader {
            tick: frame.tick,
            sim_time_ns: frame.sim_time_ns,
            flags: 0,
        };
        let step = agent
            .step(&header, &frame.states, &mut perception)
            .map_err(|e| (frame.tick, e))?;
        out.steps += 1;
        if kept {
            out.comparison.observe(frame.tick, &step.command, recorded);
        } else {
            out.unsampled += 1;
        }
    }
    Ok(out)
}

/// `scenario` without its state channels, so its agent perceives each frame as the world
/// integrated it: the states its links delivered are not in the recording, and an agent
/// waiting for them would perceive its start for ever.
fn perceiving_frames(scenario: &Scenario) -> Scenario {
    let mut scenario = scenario.clone();
    if let Some(comm) = &mut scenario.comm {
        let state =
            |c: ChannelName| matches!(c, ChannelName::OwnState | ChannelName::NeighbourState);
        comm.own_state = None;
        comm.neighbour_state = None;
        comm.overrides.retain(|o| !state(o.channel));
        comm.blackouts.retain(|b| !state(b.channel));
    }
    scenario
}

impl AgentReplay {
    /// [`exit_codes::OK`] when every compared command is identical, else
    /// [`exit_codes::DIFFERENT`].
    pub fn exit_code(&self) -> i32 {
        if self.comparison.identical() {
            exit_codes::OK
        } else {
            exit_codes::DIFFERENT
        }
    }
}

/// Writes the human report of `r`.
pub fn write_report(r: &AgentReplay, out: &mut impl Write) -> std::io::Result<()> {
    let c = &r.comparison;
    let from = match &r.controller_file {
        Some(file) => format!("controller {} of {}", r.controller, file.display()),
        None => format!("its recorded controller {}", r.controller),
    };
    writeln!(
        out,
        "{}: vehicle {} of {}, replayed open loop with {from}",
        r.file.display(),
        r.id,
        r.scenario
    )?;
    let span = match c.ticks {
        Some((first, last)) => format!(" (ticks {first} to {last})"),
        None => String::new(),
    };
    let beacons = match r.beacons {
        0 => String::new(),
        n => format!(", {} taken in", count(n, "beacon")),
    };
    writeln!(
        out,
        "  {} stepped{beacons}; {} compared{span}",
        count(r.replayed, "frame"),
        count(c.compared, "command")
    )?;
    if r.skipped > 0 {
        writeln!(
            out,
            "  {} without a recorded command, skipped by the agent on the realtime \
             clock: not stepped",
            count(r.skipped, "frame")
        )?;
    }
    let unsampled = format!(
        "whose commands the recording does not keep (it keeps the ticks that are multiples \
         of {}; `swarm run --full-rate` keeps every tick)",
        r.sample_every
    );
    not_compared(out, r.unsampled, "replayed tick", &unsampled)?;
    not_compared(
        out,
        c.unrecorded,
        "replayed tick",
        "without a recorded command (lost or still in flight on the command link, refused, \
         or late)",
    )?;
    not_compared(
        out,
        r.not_replayed,
        "recorded command",
        "answering frames the recording lacks",
    )?;
    for inexact in &r.inexact {
        let why = match inexact {
            Inexact::StateChannels => "the run had state channels ([comm.own_state] or \
                 [comm.neighbour_state]): the agent perceived the states its links delivered, \
                 late or not at all, and those are not recorded; the replay perceives each \
                 frame as the world integrated it"
                .to_owned(),
            Inexact::Realtime => "the run was on the realtime clock: the agent read the \
                 newest frame whenever it woke, skipping others, so the replay steps only the \
                 frames it answered as far as the recording shows (those with a recorded \
                 command, and every frame between the ticks whose commands it keeps), which \
                 leaves out any whose command was lost or refused"
                .to_owned(),
            Inexact::DeadlineMisses { count: n, tick } => format!(
                "agent {} missed its deadline ({}), the first at tick {tick}: it may have \
                 skipped frames the replay steps, or died and been restarted with its \
                 controller started afresh",
                r.id,
                count(*n as u64, "time")
            ),
            Inexact::FramesMissing { count: n, tick } => format!(
                "{} missing from the recording, the first at tick {tick}: the replayed \
                 controller misses those steps",
                count(*n, "frame")
            ),
        };
        writeln!(out, "  NOT EXACT: {why}")?;
    }
    match &c.first {
        None => writeln!(
            out,
            "  IDENTICAL: every compared command bit for bit (zero difference)"
        )?,
        Some(d) => {
            let what = match d.mismatch {
                CommandMismatch::Kind { recorded, replayed } => format!(
                    "kind: recorded {}, replayed {}",
                    kind_name(recorded),
                    kind_name(replayed)
                ),
                CommandMismatch::Value {
                    field,
                    recorded,
                    replayed,
                } => format!(
                    "{field}: recorded {recorded:?}, replayed {replayed:?} (difference {})",
                    difference(replayed - recorded)
                ),
            };
            writeln!(out, "  DIFFERENT: first at tick {}, {what}", d.tick)?;
        }
    }
    // Only the fields the command kind uses: a point mass's force has no thrust.
    writeln!(out, "  largest absolute difference per field:")?;
    for (field, largest) in CommandField::ALL.iter().zip(c.largest) {
        let Some(unit) = field.unit(r.kind) else {
            continue;
        };
        writeln!(
            out,
            "    {:<10} {} {unit}",
            field.to_string(),
            difference(largest)
        )?;
    }
    Ok(())
}
