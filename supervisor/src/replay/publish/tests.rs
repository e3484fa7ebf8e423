use std::sync::mpsc;

use swarm_ipc::FrameReader;
use swarm_schemas::Scenario;
use swarm_schemas::wire::VehicleState;

use super::*;
use swarm_recorder::{RecordOptions, Recorder, RunMetadata};

const PERIOD_NS: u64 = 2_000_000;

/// A recording of `frames` ticks of a two-vehicle scenario, vehicle 1 moving north.
fn recording(dir: &Path, frames: u64) -> Recording {
    let text =
        include_str!("../../../../scenarios/c1-goal.toml").replace("count = 12", "count = 2");
    let scenario = Scenario::parse(&text, "two.toml").unwrap();
    let path = dir.join("run.mcap");
    let metadata = RunMetadata::new("recorded", "lockstep", &scenario);
    let mut recorder =
        Recorder::create(&path, &scenario, &metadata, &RecordOptions::default()).unwrap();
    for k in 0..frames {
        let header = FrameHeader {
            tick: k,
            sim_time_ns: k * PERIOD_NS,
            flags: 0,
        };
        let states: Vec<VehicleState> = (0..2)
            .map(|id| VehicleState {
                position: [f64::from(id) * k as f64 * 0.01, 0.0, -1.0],
                attitude: [1.0, 0.0, 0.0, 0.0],
                id,
                ..VehicleState::default()
            })
            .collect();
        recorder.frame(&header, &states).unwrap();
    }
    recorder.finish().unwrap();
    Recording::open(&path).unwrap()
}

#[test]
fn the_range_keeps_the_frames_inside_it() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(dir.path(), 11);
    assert_eq!(frame_range(&rec, None, None).unwrap(), 0..11);
    assert_eq!(frame_range(&rec, Some(0.004), Some(0.0101)).unwrap(), 2..6);
    assert_eq!(frame_range(&rec, Some(0.019), None).unwrap(), 10..11);
    let err = frame_range(&rec, Some(1.0), None).unwrap_err().to_string();
    assert!(err.contains("spans 0 to 0.02 s"), "{err}");
    assert!(frame_range(&rec, Some(0.01), Some(0.005)).is_err());
}

/// A reader attached as a live run's supervisor gets every frame, unchanged, at the
/// recorded rate × speed, and the replay ends with `shutdown`.
#[test]
fn a_live_reader_gets_every_frame_at_the_recorded_rate() {
    let dir = tempfile::tempdir().unwrap();
    let rec = recording(dir.path(), 50);
    let run = RunId::generate();
    swarm_ipc::claim_run(&run, &dir.path().join("replay")).unwrap();
    // 50 frames of 2 ms at speed 0.5: 196 ms from the first to the last.
    let options = ReplayOptions {
        speed: 0.5,
        from_s: None,
        to_s: None,
        repeat: false,
        wait_for_reader: Some(Duration::from_secs(10)),
    };
    let (ready, announced) = mpsc::channel();
    let received = std::thread::scope(|scope| {
        let replay = scope.spawn(|| {
            let started = Instant::now();
            let mut cues = Vec::new();
            let out = replay(
                &rec,
                &run,
                &options,
                &mut |a| {
                    ready
                        .send((a.vehicles, a.frames, a.scenario_file.exists()))
                        .unwrap();
                },
                &mut |cue| cues.push(cue),
            );
            assert_eq!(cues.len(), 50);
            assert!(cues[0].first_of_pass && !cues[1].first_of_pass);
            assert_eq!(cues[49].sim_time_ns, 49 * PERIOD_NS);
            (out, started.elapsed())
        });
        assert_eq!(announced.recv().unwrap(), (2, 50, true));
        let node = swarm_ipc::create_node(&run, "reader").unwrap();
        let services = Services::open(&node, &run, 2).unwrap();
        let frames = services.frame_subscriber(FrameReader::Supervisor).unwrap();
        let shutdown = services.shutdown_listener("reader").unwrap();
        let mut received = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            while let Some(sample) = frames.receive().unwrap() {
                received.push((sample.user_header().tick, sample.payload().to_vec()));
            }
            if shutdown.try_wait(|_| {}).unwrap() > 0 {
                while let Some(sample) = frames.receive().unwrap() {
                    received.push((sample.user_header().tick, sample.payload().to_vec()));
                }
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let (out, took) = replay.join().unwrap();
        let out = out.unwrap();
        assert_eq!(out.frames, 50);
        assert!(!out.interrupted);
        // Paced, never early: the last frame is due 196 ms after the first.
        assert!(took >= Duration::from_millis(196), "{took:?}");
        received
    });
    let _ = swarm_ipc::remove_run_resources(&run);
    assert_eq!(received.len(), 50);
    for ((tick, states), frame) in received.iter().zip(&rec.frames) {
        assert_eq!(*tick, frame.tick);
        assert_eq!(*states, frame.states);
    }
}
