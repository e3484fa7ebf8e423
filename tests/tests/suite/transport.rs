//! The world and agent processes over shared memory, run as threads of this test: a world
//! thread, one thread per agent and a minimal supervisor thread that records every frame,
//! command, telemetry sample, event and the stats, then notifies `shutdown`.

use std::thread;
use std::time::{Duration, Instant};

use swarm_ipc::agent_process::{AgentExit, AgentOptions, run_agent};
use swarm_ipc::world_process::{WorldError, WorldOptions, run_world};
use swarm_ipc::{self, FrameReader, RunId, Services};
use swarm_schemas::Scenario;
use swarm_schemas::wire::{
    Command, FrameHeader, VehicleState, WorldEvent, WorldEventKind, WorldStats,
};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_world::Clock;

const C1_GOAL: &str = include_str!("../../../scenarios/c1-goal.toml");

/// The shipped c1-goal, cut to `vehicles` and `duration_s`.
fn c1_goal(vehicles: usize, duration_s: f64) -> Scenario {
    let mut scenario = Scenario::parse(C1_GOAL, "c1-goal.toml").expect("c1-goal is valid");
    scenario.fleet.count = vehicles;
    scenario.timing.duration_s = duration_s;
    scenario
}

/// Every frame of the in-process run (the final one included).
fn in_process_frames(scenario: &Scenario) -> Vec<Vec<VehicleState>> {
    #[derive(Default)]
    struct Frames(Vec<Vec<VehicleState>>);
    impl Progress for Frames {
        fn advance(&mut self, _: u64, _: u64) {}
        fn frame(&mut self, _header: &FrameHeader, frame: &[VehicleState]) {
            self.0.push(frame.to_vec());
        }
    }
    let mut frames = Frames::default();
    in_process::run(scenario, &mut frames);
    frames.0
}

/// What the test supervisor saw.
#[derive(Debug, Default)]
struct Record {
    headers: Vec<FrameHeader>,
    frames: Vec<Vec<VehicleState>>,
    commands: Vec<Command>,
    telemetry: usize,
    events: Vec<WorldEvent>,
    stats: Vec<WorldStats>,
}

impl Record {
    fn events_of(&self, kind: WorldEventKind) -> Vec<&WorldEvent> {
        self.events.iter().filter(|e| e.kind == kind).collect()
    }
}

/// A minimal supervisor, as the `services` module doc describes it: every subscriber
/// first, the frame subscriber last and once the world's publisher is up, drain everything
/// on every wake, and notify `shutdown` after the final frame — or after the frame of
/// `stop_at`.
fn supervise(run: &RunId, vehicles: usize, stop_at: Option<u64>) -> Record {
    let node = swarm_ipc::create_node(run, "supervisor").unwrap();
    let services = Services::open(&node, run, vehicles).unwrap();
    let events = services.world_event_subscriber().unwrap();
    let stats = services.world_stats_subscriber().unwrap();
    let applied = services.applied_commands_subscriber().unwrap();
    let telemetry = services.telemetry_subscriber().unwrap();
    let frame_ready = services
        .frame_ready_listener(FrameReader::Supervisor)
        .unwrap();
    let shutdown = services.shutdown_notifier().unwrap();
    let give_up = Instant::now() + Duration::from_secs(60);
    while services.frame_publishers() == 0 {
        assert!(Instant::now() < give_up, "the world did not come up");
        thread::sleep(Duration::from_millis(1));
    }
    let frames = services.frame_subscriber(FrameReader::Supervisor).unwrap();
    let mut record = Record::default();
    let mut done = false;
    while !done {
        assert!(Instant::now() < give_up, "the run did not end");
        frame_ready
            .timed_wait(|_| {}, Duration::from_millis(50))
            .unwrap();
        while let Some(sample) = events.receive().unwrap() {
            record.events.push(*sample.payload());
        }
        while let Some(sample) = applied.receive().unwrap() {
            record
                .commands
                .extend(sample.payload().iter().map(|a| a.command));
        }
        while telemetry.receive().unwrap().is_some() {
            record.telemetry += 1;
        }
        while let Some(sample) = frames.receive().unwrap() {
            let header = *sample.user_header();
            record.headers.push(header);
            record.frames.push(sample.payload().to_vec());
            done |= header.is_final() || stop_at.is_some_and(|t| header.tick >= t);
        }
        while let Some(sample) = stats.receive().unwrap() {
            record.stats.push(*sample.payload());
        }
    }
    // An agent publishes its telemetry right after its command, so the last tick's can
    // still be on its way when the final frame is out: drain until it has been quiet.
    let mut quiet_since = Instant::now();
    while quiet_since.elapsed() < Duration::from_millis(200) {
        while telemetry.receive().unwrap().is_some() {
            record.telemetry += 1;
            quiet_since = Instant::now();
        }
        thread::sleep(Duration::from_millis(5));
    }
    shutdown.notify().unwrap();
    record
}

/// Outcome of one run over shared memory.
struct Run {
    world: Result<WorldStats, WorldError>,
    agents: Vec<Result<AgentExit, swarm_ipc::agent_process::AgentError>>,
    record: Record,
    wall: Duration,
}

/// Runs `scenario` with the world, the agents in `agents` and the test supervisor, each
/// on its own thread; `fake` agents are run by the given closures instead.
fn run_threads(
    scenario: &Scenario,
    run: &RunId,
    world_options: WorldOptions,
    agents: &[u32],
    stop_at: Option<u64>,
) -> Run {
    let started = Instant::now();
    let vehicles = scenario.fleet.count;
    thread::scope(|scope| {
        let world = scope.spawn(|| run_world(scenario, run, &world_options));
        let agents: Vec<_> = agents
            .iter()
            .map(|&id| scope.spawn(move || run_agent(scenario, run, id, &AgentOptions::default())))
            .collect();
        let record = supervise(run, vehicles, stop_at);
        Run {
            world: world.join().unwrap(),
            agents: agents.into_iter().map(|a| a.join().unwrap()).collect(),
            record,
            wall: started.elapsed(),
        }
    })
}

fn assert_every_frame_once(record: &Record, ticks: u64) {
    let seen: Vec<u64> = record.headers.iter().map(|h| h.tick).collect();
    assert_eq!(
        seen,
        (0..=ticks).collect::<Vec<_>>(),
        "frames lost or repeated"
    );
    let finals: Vec<bool> = record.headers.iter().map(FrameHeader::is_final).collect();
    assert!(finals[..finals.len() - 1].iter().all(|f| !f));
    assert!(finals[finals.len() - 1], "the last frame is final");
}

fn assert_leaves_nothing(run: &RunId) {
    swarm_ipc::remove_run_resources(run).unwrap();
    assert!(
        !run.root_dir().exists(),
        "{} is left",
        run.root_dir().display()
    );
    assert_eq!(
        swarm_ipc::shared_memory_files(run),
        Vec::<std::path::PathBuf>::new()
    );
}

#[test]
fn lockstep_run_over_shared_memory_matches_in_process_bit_for_bit() {
    let scenario = c1_goal(12, 0.5);
    let ticks = scenario.timing.ticks();
    let run = RunId::generate();
    let ids: Vec<u32> = (0..12).collect();
    let outcome = run_threads(&scenario, &run, WorldOptions::default(), &ids, None);

    let stats = outcome.world.unwrap();
    for agent in &outcome.agents {
        assert_eq!(
            agent.as_ref().unwrap(),
            &AgentExit::Completed {
                commands: ticks,
                shutdown: true
            }
        );
    }
    let record = &outcome.record;
    assert_every_frame_once(record, ticks);
    assert_eq!(record.frames, in_process_frames(&scenario));
    assert_eq!(record.stats, [stats]);
    assert_eq!(stats.ticks, ticks);
    assert_eq!(stats.clock, WorldStats::LOCKSTEP);
    assert_eq!(stats.commands_applied, 12 * ticks);
    assert_eq!(
        (
            stats.commands_rejected,
            stats.commands_late,
            stats.commands_missing
        ),
        (0, 0, 0)
    );
    assert_eq!(stats.deadline_misses, 0);
    assert_eq!(stats.lockstep_latency.count, ticks);
    assert!(stats.lockstep_latency.p50_ns <= stats.lockstep_latency.max_ns);
    assert!(record.events.is_empty(), "{:?}", record.events);
    assert_eq!(record.commands.len() as u64, 12 * ticks);
    assert_eq!(record.telemetry as u64, 12 * ticks);
    assert_leaves_nothing(&run);
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    // Different fleets: a frame of one run read by the other would not even fit.
    let (a, b) = (c1_goal(4, 0.2), c1_goal(3, 0.3));
    let (run_a, run_b) = (RunId::generate(), RunId::generate());
    let (ids_a, ids_b): (Vec<u32>, Vec<u32>) = ((0..4).collect(), (0..3).collect());
    let (outcome_a, outcome_b) = thread::scope(|scope| {
        let first = scope.spawn(|| run_threads(&a, &run_a, WorldOptions::default(), &ids_a, None));
        let second = scope.spawn(|| run_threads(&b, &run_b, WorldOptions::default(), &ids_b, None));
        (first.join().unwrap(), second.join().unwrap())
    });
    for (outcome, scenario, run) in [(outcome_a, &a, &run_a), (outcome_b, &b, &run_b)] {
        let stats = outcome.world.unwrap();
        assert_eq!(stats.deadline_misses, 0);
        assert_every_frame_once(&outcome.record, scenario.timing.ticks());
        assert_eq!(outcome.record.frames, in_process_frames(scenario));
        assert_leaves_nothing(run);
    }
}

#[test]
fn missing_agent_gets_a_deadline_miss_and_the_run_still_ends() {
    let scenario = c1_goal(3, 0.05);
    let ticks = scenario.timing.ticks();
    let run = RunId::generate();
    let options = WorldOptions {
        deadline: Duration::from_millis(300),
        startup_timeout: Duration::from_millis(300),
        ..WorldOptions::default()
    };
    // Agent 2 never starts.
    let outcome = run_threads(&scenario, &run, options, &[0, 1], None);

    let stats = outcome.world.unwrap();
    let record = &outcome.record;
    assert_every_frame_once(record, ticks);
    let absent = record.events_of(WorldEventKind::AGENT_ABSENT_AT_START);
    assert_eq!(absent.len(), 1);
    assert_eq!(absent[0].agent, 2);
    let misses = record.events_of(WorldEventKind::DEADLINE_MISS);
    assert_eq!(misses.len(), 1, "{:?}", record.events);
    assert_eq!((misses[0].agent, misses[0].tick), (2, 0));
    assert_eq!(misses[0].value, 0.3);
    assert_eq!(stats.deadline_misses, 1);
    assert_eq!(stats.commands_missing, ticks);
    assert_eq!(stats.commands_applied, 2 * ticks);
    // Waited once for the deadline at tick 0, not at every tick.
    assert!(stats.lockstep_latency.max_ns >= 300_000_000);
    assert!(stats.lockstep_latency.p50_ns < 300_000_000);
    assert!(
        outcome.wall < Duration::from_secs(5),
        "took {:?}",
        outcome.wall
    );
    for agent in &outcome.agents {
        assert!(matches!(
            agent,
            Ok(AgentExit::Completed { shutdown: true, .. })
        ));
    }
    assert_leaves_nothing(&run);
}

#[test]
fn realtime_run_applies_commands_as_they_come_and_measures_their_age() {
    let scenario = c1_goal(3, 0.2);
    let ticks = scenario.timing.ticks();
    let run = RunId::generate();
    let options = WorldOptions {
        clock: Clock::Realtime { speed: 1.0 },
        ..WorldOptions::default()
    };
    let outcome = run_threads(&scenario, &run, options, &[0, 1, 2], None);

    let stats = outcome.world.unwrap();
    assert_every_frame_once(&outcome.record, ticks);
    assert_eq!(stats.clock, WorldStats::REALTIME);
    assert_eq!((stats.ticks, stats.speed), (ticks, 1.0));
    assert!(stats.commands_applied > 0);
    assert_eq!(stats.command_age.count, stats.commands_applied);
    assert!(stats.command_age.p50_ns > 0);
    assert!(stats.command_age.p50_ns <= stats.command_age.p99_ns);
    assert!(stats.command_age.p99_ns <= stats.command_age.max_ns);
    assert_eq!(stats.lockstep_latency.count, 0);
    // 0.2 s of simulated time at speed 1 takes at least 0.2 s.
    assert!(stats.wall_time_ns >= 199_000_000, "{}", stats.wall_time_ns);
    assert_leaves_nothing(&run);
}

#[test]
fn supervisor_shutdown_stops_the_world_and_the_agents() {
    let scenario = c1_goal(2, 10.0);
    let run = RunId::generate();
    let outcome = run_threads(&scenario, &run, WorldOptions::default(), &[0, 1], Some(10));

    assert!(
        matches!(outcome.world, Err(WorldError::Stopped { tick, .. }) if tick >= 10),
        "{:?}",
        outcome.world
    );
    for agent in &outcome.agents {
        assert!(matches!(agent, Ok(AgentExit::Stopped { .. })), "{agent:?}");
    }
    assert_leaves_nothing(&run);
}

/// A hand-written agent: answers the newest frame with the command `answer` gives for
/// its tick, if any, until the final frame — or, like the real agent, until `shutdown`
/// while it is idle (a frame, the final one too, is dropped for an agent whose buffer is
/// full). Returns how many frames it answered.
fn fake_agent(
    scenario: &Scenario,
    run: &RunId,
    id: u32,
    answer: impl FnMut(u64) -> Option<Command>,
) -> u64 {
    fake_agent_waking(scenario, run, id, Wakes::Rendezvous, answer)
}

/// How a fake agent wakes the world after its command.
#[derive(Clone, Copy, PartialEq)]
enum Wakes {
    /// On what the world sleeps on (`Rendezvous::wake_world`), as a built-in agent does.
    Rendezvous,
    /// Only the `command-ready` event, as a program in another language may.
    EventOnly,
}

fn fake_agent_waking(
    scenario: &Scenario,
    run: &RunId,
    id: u32,
    wakes: Wakes,
    mut answer: impl FnMut(u64) -> Option<Command>,
) -> u64 {
    let node = swarm_ipc::create_node(run, &format!("agent-{id}")).unwrap();
    let services = Services::open(&node, run, scenario.fleet.count).unwrap();
    let shutdown = services.shutdown_listener(&format!("agent-{id}")).unwrap();
    let frame_ready = services
        .frame_ready_listener(FrameReader::Agent(id))
        .unwrap();
    let commands = services
        .command_publisher(id, swarm_ipc::qos::STALL_TIMEOUT)
        .unwrap();
    let command_ready = services.command_ready_notifier(id).unwrap();
    // It counts no answer: it wakes the world after every command, on what the world
    // sleeps on (the `answered` bell, as no agent is declared manual).
    let rendezvous = swarm_ipc::Rendezvous::join(run).unwrap();
    let frames = services.frame_subscriber(FrameReader::Agent(id)).unwrap();
    let give_up = Instant::now() + Duration::from_secs(60);
    let mut answered = 0;
    loop {
        assert!(Instant::now() < give_up, "agent {id}: the run did not end");
        let woken = swarm_ipc::timed_wait(&frame_ready, Duration::from_millis(50)).unwrap();
        let mut newest = None;
        while let Some(sample) = frames.receive().unwrap() {
            newest = Some(*sample.user_header());
        }
        let Some(header) = newest else {
            if woken == 0 && shutdown.try_wait(|_| {}).unwrap() > 0 {
                return answered;
            }
            continue;
        };
        if header.is_final() {
            break;
        }
        if let Some(command) = answer(header.tick) {
            commands.send_copy(command).unwrap();
            match wakes {
                Wakes::Rendezvous => rendezvous.wake_world(&command_ready).unwrap(),
                Wakes::EventOnly => drop(command_ready.notify().unwrap()),
            }
            answered += 1;
        }
    }
    swarm_ipc::timed_wait(&shutdown, Duration::from_secs(10)).unwrap();
    answered
}

fn hover(id: u32, tick: u64) -> Command {
    Command::thrust_torque(id, tick, 0.35 * 9.81, [0.0; 3])
}

/// An agent that only notifies `command-ready`, in a run that did not declare it manual:
/// the world, asleep on its bell, finds the notification when a wait slice (0.1 s) ends
/// and waits on the event from then on. Without that each of the 500 ticks costs a slice
/// (measured: 50.3 s, against 0.4 s with it); the bound below is a fifth of that.
#[test]
fn an_undeclared_agent_that_only_notifies_the_event_does_not_slow_the_run() {
    let scenario = c1_goal(1, 1.0);
    let ticks = scenario.timing.ticks();
    let run = RunId::generate();
    let started = Instant::now();
    let (world, record) = thread::scope(|scope| {
        let world = scope.spawn(|| run_world(&scenario, &run, &WorldOptions::default()));
        let agent = scope.spawn(|| {
            fake_agent_waking(&scenario, &run, 0, Wakes::EventOnly, |tick| {
                Some(hover(0, tick))
            })
        });
        let record = supervise(&run, 1, None);
        agent.join().unwrap();
        (world.join().unwrap(), record)
    });
    let took = started.elapsed();
    let stats = world.unwrap();
    assert_every_frame_once(&record, ticks);
    assert_eq!((stats.deadline_misses, stats.commands_missing), (0, 0));
    assert!(
        took < Duration::from_secs(10),
        "{ticks} ticks took {took:?}"
    );
    assert_leaves_nothing(&run);
}

#[test]
fn stuck_agent_is_skipped_does_not_block_the_world_and_is_welcomed_back() {
    // 1000 ticks at the pacer's 1 ms or more: the run outlasts agent 1's absence.
    let scenario = c1_goal(2, 2.0);
    let ticks = scenario.timing.ticks();
    let run = RunId::generate();
    let options = WorldOptions {
        deadline: Duration::from_millis(500),
        ..WorldOptions::default()
    };
    let (world, record, stuck) = thread::scope(|scope| {
        let world = scope.spawn(|| run_world(&scenario, &run, &options));
        // Agent 0 paces the run at about 1 ms a tick.
        let pacer = scope.spawn(|| {
            fake_agent(&scenario, &run, 0, |tick| {
                thread::sleep(Duration::from_millis(1));
                Some(hover(0, tick))
            })
        });
        // Agent 1 answers ticks 0 to 2, then reads nothing for 700 ms, past the deadline
        // (its frame buffer fills up), then answers again.
        let stuck = scope.spawn(|| {
            let mut slept = false;
            fake_agent(&scenario, &run, 1, move |tick| {
                if tick >= 3 && !slept {
                    slept = true;
                    thread::sleep(Duration::from_millis(700));
                    return None;
                }
                Some(hover(1, tick))
            })
        });
        let record = supervise(&run, 2, None);
        pacer.join().unwrap();
        (world.join().unwrap(), record, stuck.join().unwrap())
    });

    let stats = world.unwrap();
    assert_every_frame_once(&record, ticks);
    let misses = record.events_of(WorldEventKind::DEADLINE_MISS);
    assert_eq!(misses.len(), 1, "{:?}", record.events);
    assert_eq!((misses[0].agent, misses[0].tick), (1, 3));
    let returned = record.events_of(WorldEventKind::AGENT_RETURNED);
    assert_eq!(returned.len(), 1, "{:?}", record.events);
    assert_eq!(returned[0].agent, 1);
    assert!(returned[0].tick > 3);
    assert_eq!(stats.deadline_misses, 1);
    assert!(stats.commands_missing > 0);
    assert!(stuck > 3);
    assert_leaves_nothing(&run);
}

#[test]
fn non_finite_command_is_rejected_and_reported() {
    let scenario = c1_goal(1, 0.02);
    let ticks = scenario.timing.ticks();
    let run = RunId::generate();
    let (world, record) = thread::scope(|scope| {
        let world = scope.spawn(|| run_world(&scenario, &run, &WorldOptions::default()));
        let agent = scope.spawn(|| {
            fake_agent(&scenario, &run, 0, |tick| {
                let thrust = if tick == 2 { f64::NAN } else { 0.0 };
                Some(Command::thrust_torque(0, tick, thrust, [0.0; 3]))
            })
        });
        let record = supervise(&run, 1, None);
        agent.join().unwrap();
        (world.join().unwrap(), record)
    });

    let stats = world.unwrap();
    assert_eq!(stats.commands_rejected, 1);
    assert_eq!(stats.commands_applied, ticks - 1);
    assert_eq!(
        stats.deadline_misses, 0,
        "a rejected command still answers the tick"
    );
    let rejected = record.events_of(WorldEventKind::COMMAND_REJECTED);
    assert_eq!(rejected.len(), 1);
    assert_eq!(
        (rejected[0].agent, rejected[0].tick, rejected[0].value),
        (0, 2, WorldEvent::REJECTED_NOT_FINITE)
    );
    assert_leaves_nothing(&run);
}

const SIGNAL_ENV: &str = "SWARM_TEST_SIGNAL_RUN";

/// Run by `world_and_agent_exit_cleanly_on_sigint` in a child process: a world that
/// waits for readers and an agent that waits for frame 0, until a signal comes. Exits 0
/// when both report the interruption.
#[test]
#[ignore = "a helper process of world_and_agent_exit_cleanly_on_sigint"]
fn interrupted_process() {
    let Ok(run) = std::env::var(SIGNAL_ENV) else {
        return;
    };
    let run = RunId::new(&run).unwrap();
    let scenario = c1_goal(2, 1.0);
    let options = WorldOptions {
        startup_timeout: Duration::from_secs(60),
        ..WorldOptions::default()
    };
    let (world, agent) = thread::scope(|scope| {
        let world = scope.spawn(|| run_world(&scenario, &run, &options));
        let agent = scope.spawn(|| run_agent(&scenario, &run, 0, &AgentOptions::default()));
        (world.join().unwrap(), agent.join().unwrap())
    });
    let world_interrupted = matches!(world, Err(WorldError::Interrupted { tick: 0, .. }));
    let agent_interrupted = matches!(
        agent,
        Err(swarm_ipc::agent_process::AgentError::Interrupted { id: 0, .. })
    );
    std::process::exit(if world_interrupted && agent_interrupted {
        0
    } else {
        eprintln!("world: {world:?}, agent: {agent:?}");
        1
    });
}

#[test]
fn world_and_agent_exit_cleanly_on_sigint() {
    let run = RunId::generate();
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "transport::interrupted_process", "--ignored"])
        .env(SIGNAL_ENV, run.as_str())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    {
        // Wait until the world publishes and agent 0 listens, i.e. both are waiting.
        let node = swarm_ipc::create_node(&run, "probe").unwrap();
        let services = Services::open(&node, &run, 2).unwrap();
        let give_up = Instant::now() + Duration::from_secs(20);
        let mut present = [false; 2];
        while services.frame_publishers() == 0 || !present[0] {
            services.connected_frame_readers(&mut present);
            assert!(Instant::now() < give_up, "the child did not come up");
            thread::sleep(Duration::from_millis(5));
        }
    }
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let give_up = Instant::now() + Duration::from_secs(10);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < give_up, "SIGINT did not end the processes");
        thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(
        status.code(),
        Some(0),
        "world and agent report the interruption"
    );
    assert_leaves_nothing(&run);
}
