//! `swarm replay RUN.mcap`: a recorded run, published again on the iceoryx2 services a
//! live run uses, under a new run id, at the recorded rate × `speed`. Whatever reads a live
//! run — an agent started by hand, a script, a viewer — can be fed a recording.
//!
//! The replay takes the world's place: it publishes each recorded frame on `frame`, rings
//! the run's `frames` bell and notifies `frame-ready`, with the beacons delivered in that tick on `delivered-beacons`
//! and the world's truth on `truth`; at the end it notifies `shutdown`, as a supervisor
//! does. It reads nothing: commands an agent sends go nowhere. Every reader is fed as a
//! late reader of a live run is: frames are dropped for a reader whose buffer is full
//! rather than holding the replay back, so a slow consumer never slows the clock.
//!
//! Frames go out on the wall clock: frame k at `(t_k − t_from) / speed` after the start,
//! slept for (never spun), so its timing is that of the recording, not of the machine.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use swarm_ipc::{self, RunId, Services, TickPublisher};
use swarm_schemas::wire::{Beacon, FrameHeader, VehicleTruth};

use swarm_recorder::{RecordedFrame, Recording};

/// What to replay and how fast.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// Simulated seconds per wall-clock second.
    pub speed: f64,
    /// Simulated time of the first frame to publish, s.
    pub from_s: Option<f64>,
    /// Simulated time of the last frame to publish, s.
    pub to_s: Option<f64>,
    /// Start again from `from_s` after the last frame, until interrupted.
    pub repeat: bool,
    /// Wait this long for a first frame reader before publishing frame one (readers that
    /// come later join the broadcast where it is).
    pub wait_for_reader: Option<Duration>,
}

/// Why a replay stopped early.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("--from {from} s is after --to {to} s")]
    EmptyRange { from: f64, to: f64 },
    #[error(
        "the recording has no frame between {from} s and {to} s (it spans {first} to {last} s)"
    )]
    NoFrames {
        from: f64,
        to: f64,
        first: f64,
        last: f64,
    },
    #[error(transparent)]
    Setup(#[from] swarm_ipc::ServiceError),
    #[error("cannot write the scenario for hand-started agents to {path}: {source}")]
    Scenario {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("publishing frame {tick} on `{service}` failed: {reason}")]
    Send {
        tick: u64,
        service: &'static str,
        reason: String,
    },
}

/// How a replay ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Replayed {
    /// Frames published, over every pass.
    pub frames: u64,
    /// Passes begun (more than one with `repeat`).
    pub passes: u64,
    /// Whether Ctrl-C (or SIGTERM) ended it.
    pub interrupted: bool,
}

/// The frames to publish: those inside `[from_s, to_s]`.
pub fn frame_range(
    recording: &Recording,
    from_s: Option<f64>,
    to_s: Option<f64>,
) -> Result<std::ops::Range<usize>, ReplayError> {
    let frames = &recording.frames;
    let seconds = |f: &RecordedFrame| f.sim_time_ns as f64 * 1e-9;
    let (first, last) = match (frames.first(), frames.last()) {
        (Some(a), Some(b)) => (seconds(a), seconds(b)),
        _ => (0.0, 0.0),
    };
    let from = from_s.unwrap_or(f64::NEG_INFINITY);
    let to = to_s.unwrap_or(f64::INFINITY);
    if from > to {
        return Err(ReplayError::EmptyRange { from, to });
    }
    let start = frames.partition_point(|f| seconds(f) < from);
    let end = frames.partition_point(|f| seconds(f) <= to);
    if start >= end {
        return Err(ReplayError::NoFrames {
            from: from.max(first),
            to: to.min(last),
            first,
            last,
        });
    }
    Ok(start..end)
}

/// A frame about to be published, for [`replay`]'s `each_frame` (the live view's feed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cue {
    pub sim_time_ns: u64,
    /// The first frame of a pass: the replay starts (again) here.
    pub first_of_pass: bool,
}

/// Publishes `recording` under `run` (already claimed by this process), telling the user
/// how to attach through `announce`, and calls `each_frame` just before each frame goes
/// out. The run's services are removed by the caller.
pub fn replay(
    recording: &Recording,
    run: &RunId,
    options: &ReplayOptions,
    announce: &mut dyn FnMut(&Announcement),
    each_frame: &mut dyn FnMut(Cue),
) -> Result<Replayed, ReplayError> {
    let range = frame_range(recording, options.from_s, options.to_s)?;
    let vehicles = recording.vehicles();
    let scenario_file = run.root_dir().join("scenario.toml");
    let toml = toml::to_string(&recording.run.scenario).expect("a scenario encodes as TOML");
    std::fs::write(&scenario_file, toml).map_err(|source| ReplayError::Scenario {
        path: scenario_file.clone(),
        source,
    })?;

    let node = swarm_ipc::create_node(run, "replay")?;
    let services = Services::open(&node, run, vehicles)?;
    // Frames hold the replay back for no reader: every one is fed as a late reader.
    let stall = Duration::ZERO;
    let frames = services.frame_publisher(stall)?;
    let frame_ready = services.frame_ready_notifier()?;
    // The bells a built-in agent started by hand sleeps on; nothing waits for answers.
    let rendezvous = swarm_ipc::Rendezvous::host(run, false)?;
    let beacons = services.delivered_beacon_publisher(stall)?;
    let truth = services.truth_publisher(stall)?;
    let shutdown = services.shutdown_notifier()?;
    services.fix_lossless_readers();
    announce(&Announcement {
        run: run.clone(),
        scenario_file: &scenario_file,
        vehicles,
        frames: range.len(),
    });
    if let Some(wait) = options.wait_for_reader {
        wait_for_a_reader(&services, wait);
    }

    let mut out = Replayed {
        frames: 0,
        passes: 0,
        interrupted: false,
    };
    let publisher = Publishers {
        frames: &frames,
        beacons: &beacons,
        truth: &truth,
        frame_ready: &frame_ready,
        rendezvous: &rendezvous,
    };
    loop {
        out.passes += 1;
        if !publish_pass(
            recording,
            range.clone(),
            options.speed,
            &publisher,
            &services,
            each_frame,
            &mut out,
        )? {
            out.interrupted = true;
            break;
        }
        if !options.repeat {
            break;
        }
    }
    let _ = shutdown.notify();
    Ok(out)
}

/// What a user needs to attach to a replay.
pub struct Announcement<'a> {
    pub run: RunId,
    /// The recorded scenario, for `swarm agent --scenario`.
    pub scenario_file: &'a Path,
    pub vehicles: usize,
    /// Frames in one pass.
    pub frames: usize,
}

struct Publishers<'a> {
    frames: &'a swarm_ipc::FramePublisher,
    beacons: &'a TickPublisher<Beacon>,
    truth: &'a TickPublisher<VehicleTruth>,
    frame_ready: &'a swarm_ipc::EventNotifier,
    rendezvous: &'a swarm_ipc::Rendezvous,
}

/// Sleeps in short steps until a frame reader is there, `wait` passes or a signal comes.
fn wait_for_a_reader(services: &Services, wait: Duration) {
    let until = Instant::now() + wait;
    let mut present = vec![false; services.vehicles];
    while Instant::now() < until && !swarm_ipc::termination_requested() {
        let other = services.connected_frame_readers(&mut present);
        if other || present.iter().any(|&p| p) {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// One pass over `range`; false when a signal ended it.
fn publish_pass(
    recording: &Recording,
    range: std::ops::Range<usize>,
    speed: f64,
    publishers: &Publishers<'_>,
    services: &Services,
    each_frame: &mut dyn FnMut(Cue),
    out: &mut Replayed,
) -> Result<bool, ReplayError> {
    let frames = &recording.frames[range];
    let t0 = frames[0].sim_time_ns;
    let started = Instant::now();
    // Beacons and truth are matched to frames by time and tick, both in file order.
    let mut beacon = recording.beacons.partition_point(|b| b.time_ns < t0);
    let mut truth = recording.truth.partition_point(|t| t.tick < frames[0].tick);
    let mut delivered: Vec<Beacon> = Vec::new();
    for (k, frame) in frames.iter().enumerate() {
        let due = started + Duration::from_secs_f64((frame.sim_time_ns - t0) as f64 * 1e-9 / speed);
        if !sleep_until(due) {
            return Ok(false);
        }
        each_frame(Cue {
            sim_time_ns: frame.sim_time_ns,
            first_of_pass: k == 0,
        });
        let header = FrameHeader {
            tick: frame.tick,
            sim_time_ns: frame.sim_time_ns,
            flags: 0,
        };
        let send = |service: &'static str, result: Result<(), swarm_ipc::SendError>| {
            result.map_err(|e| ReplayError::Send {
                tick: frame.tick,
                service,
                reason: e.to_string(),
            })
        };
        delivered.clear();
        while let Some(b) = recording
            .beacons
            .get(beacon)
            .filter(|b| b.time_ns <= frame.sim_time_ns)
        {
            delivered.push(b.message);
            beacon += 1;
        }
        for chunk in delivered.chunks(services.delivered_beacons_per_sample()) {
            send(
                "delivered-beacons",
                swarm_ipc::send_slice(publishers.beacons, &header, chunk),
            )?;
        }
        while let Some(t) = recording.truth.get(truth).filter(|t| t.tick <= frame.tick) {
            if t.tick == frame.tick {
                // `truth` blocks for a full reader: a slow one loses the sample instead.
                match swarm_ipc::send_slice(publishers.truth, &header, &t.vehicles) {
                    Err(swarm_ipc::SendError::UnableToDeliver) => {}
                    other => send("truth", other)?,
                }
            }
            truth += 1;
        }
        send(
            "frame",
            swarm_ipc::send_slice(publishers.frames, &header, &frame.states),
        )?;
        publishers.rendezvous.ring_frame(&header);
        publishers
            .frame_ready
            .notify()
            .map_err(|e| ReplayError::Send {
                tick: frame.tick,
                service: "frame-ready",
                reason: e.to_string(),
            })?;
        out.frames += 1;
    }
    Ok(true)
}

/// Sleeps until `due` in slices short enough to notice Ctrl-C; false when a signal came.
fn sleep_until(due: Instant) -> bool {
    loop {
        if swarm_ipc::termination_requested() {
            return false;
        }
        let now = Instant::now();
        if now >= due {
            return true;
        }
        std::thread::sleep((due - now).min(swarm_ipc::IDLE_CHECK_INTERVAL));
    }
}

#[cfg(test)]
mod tests;
