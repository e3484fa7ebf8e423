//! `swarm verify` and `swarm replay`: their arguments, and the live replay's handler.

use std::path::PathBuf;

use anyhow::Context;

use swarm_ipc::RunId;

use swarm_recorder::live::{LiveAddr, LiveServer};
use swarm_supervisor::clean::{self};
use swarm_supervisor::exit_codes;
use swarm_supervisor::overrides::{non_negative, positive};
use swarm_supervisor::replay;

#[derive(Debug, clap::Args)]
pub struct VerifyArgs {
    /// The recording, or the run's output directory holding run.mcap.
    #[arg(value_name = "RUN.mcap|DIR")]
    pub recording: PathBuf,
}

pub(crate) const REPLAY_HELP: &str = r#"Checking a gain change against a recorded flight:
  swarm run scenarios/c1-goal.toml
  sed 's/^k1 = 1.0/k1 = 1.2/' scenarios/c1-goal.toml > c1-goal-k1.toml
  swarm replay out/c1-goal --agent 3 --scenario c1-goal-k1.toml

  --scenario FILE takes vehicle ID's controller from FILE: gains, limits, filters,
  reference, formation, sensing and avoidance radii may all differ from the recording's.
  The frames and beacons fed are the recording's, so FILE must have the recording's
  fleet.count, timing.control_period_s, fleet.model kind (quadrotor or point_mass) and
  fleet.groups (the same leaders and followers); otherwise replay refuses it."#;

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The recording, or the run's output directory holding run.mcap.
    #[arg(value_name = "RUN.mcap|DIR")]
    pub recording: PathBuf,
    /// Agent-in-the-loop mode: replay vehicle ID's agent on its recorded perception and
    /// compare its commands with the recorded ones.
    #[arg(long, value_name = "ID")]
    pub agent: Option<u32>,
    /// Take the agent's controller from this scenario file instead of the recording
    /// (see below for what must match).
    #[arg(long, value_name = "FILE", requires = "agent")]
    pub scenario: Option<PathBuf>,
    /// Live mode: simulated seconds per wall-clock second.
    #[arg(long, value_name = "X", value_parser = positive, default_value_t = 1.0,
          conflicts_with = "agent")]
    pub speed: f64,
    /// Live mode: start at this simulated time, s.
    #[arg(long, value_name = "S", value_parser = non_negative, conflicts_with = "agent")]
    pub from: Option<f64>,
    /// Live mode: end at this simulated time, s.
    #[arg(long, value_name = "S", value_parser = non_negative, conflicts_with = "agent")]
    pub to: Option<f64>,
    /// Live mode: start again after the last frame, until Ctrl-C.
    #[arg(long = "loop", conflicts_with = "agent")]
    pub repeat: bool,
    /// Live mode: hold frame one back until a first reader subscribes to the frames (or
    /// Ctrl-C), so a consumer started after the replay sees the whole run.
    #[arg(long, conflicts_with = "agent")]
    pub wait: bool,
    /// Live mode: also serve the recording to the Foxglove app as it is replayed, over the
    /// Foxglove WebSocket protocol on ADDR (HOST:PORT, default 127.0.0.1:8765; port 0 picks
    /// a free port, printed): every recorded topic at the replay's pace, as `swarm run
    /// --live` serves a run (needs the `live` cargo feature, as that does).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = swarm_recorder::live::DEFAULT_ADDR,
          value_parser = LiveAddr::parse, conflicts_with = "agent")]
    pub live: Option<LiveAddr>,
}

/// `swarm replay RUN.mcap` without `--agent`: the recording published again on the
/// services of a new run, for live readers.
pub(crate) fn replay_live(args: &ReplayArgs) -> anyhow::Result<i32> {
    let path = swarm_supervisor::reproducibility::locate(&args.recording);
    let recording = swarm_recorder::Recording::open(&path)?;
    let mut view = match &args.live {
        Some(addr) => {
            let feed = swarm_supervisor::replay::live_feed::Feed::load(&path)
                .with_context(|| format!("cannot read the messages of {}", path.display()))?;
            let server = LiveServer::start(addr, feed.channels())?;
            eprintln!("{}", swarm_recorder::live::announcement(server.url()));
            Some((server, feed))
        }
        None => None,
    };
    clean::before_run();
    let run = RunId::generate();
    swarm_ipc::claim_run(&run, &path)?;
    let options = replay::publish::ReplayOptions {
        speed: args.speed,
        from_s: args.from,
        to_s: args.to,
        repeat: args.repeat,
        // Until Ctrl-C: the wait checks for it.
        wait_for_reader: args.wait.then_some(std::time::Duration::from_secs(86_400)),
    };
    let result = replay::publish::replay(
        &recording,
        &run,
        &options,
        &mut |a| {
            eprintln!(
                "replaying {} as run {}: {} frames of {} vehicles at {}× the recorded rate{}",
                path.display(),
                a.run,
                a.frames,
                a.vehicles,
                args.speed,
                if args.wait {
                    ", once a reader subscribes"
                } else {
                    ""
                }
            );
            eprintln!("  its services: swarm services {}", a.run);
            eprintln!(
                "  an agent in the loop: swarm agent --run {} --id N --scenario {}",
                a.run,
                a.scenario_file.display()
            );
        },
        &mut |cue| {
            if let Some((server, feed)) = view.as_mut() {
                feed.advance(server, cue);
            }
        },
    );
    if let Err(e) = swarm_ipc::remove_run_resources(&run) {
        tracing::warn!("run {run} left shared-memory resources behind: {e}");
    }
    let replayed = result?;
    println!(
        "replayed {} frames in {} pass(es){}",
        replayed.frames,
        replayed.passes,
        if replayed.interrupted {
            ", stopped by a signal"
        } else {
            ""
        }
    );
    // With --loop, Ctrl-C is the way a replay ends.
    Ok(if replayed.interrupted && !args.repeat {
        exit_codes::ERROR
    } else {
        exit_codes::OK
    })
}
