//! The world's per-tick path allocates nothing of its own once warmed up. What remains is
//! iceoryx2 0.10's: every loaned sample carries a reference-counted shared state, one heap
//! allocation per sample, and the world sends two per tick (the frame and the commands it
//! applied). A run 200 ticks longer makes 400 more allocations on the world's thread, give or take where the measuring window starts. (Its own test binary, since it
//! installs a counting global allocator.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread;
use std::time::Duration;

use swarm_ipc::world_process::{WorldOptions, run_world};
use swarm_ipc::{FrameReader, RunId, Services};
use swarm_schemas::Scenario;
use swarm_schemas::wire::Command;

struct Counting;

thread_local! {
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}
/// Set while the measuring window is open: from the supervisor's frame 10 to the final
/// frame, so the startup (which polls for the other processes) is not counted.
static WINDOW: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

fn count() {
    if COUNTED.try_with(Cell::get).unwrap_or(false) && WINDOW.load(Ordering::Relaxed) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const C1_GOAL: &str = include_str!("../../scenarios/c1-goal.toml");

/// Allocations on the world's thread while it runs ticks 10 to the end of a lockstep run
/// of `duration_s`. The window is opened by the one agent, a hand-written one, just
/// before it answers frame 10 (the world is then asleep waiting for that answer), and
/// closed when the final frame arrives. The agent answers a frame only once the supervisor
/// has it, so the world never waits for the supervisor: iceoryx2's blocking send
/// allocates as it waits, and how long it waits depends on the machine.
fn world_allocations(duration_s: f64) -> u64 {
    let mut scenario = Scenario::parse(C1_GOAL, "c1-goal.toml").expect("c1-goal is valid");
    scenario.fleet.count = 1;
    scenario.timing.duration_s = duration_s;
    let run = RunId::generate();
    let logged = AtomicU64::new(0);
    let allocations = thread::scope(|scope| {
        let world = scope.spawn(|| {
            COUNTED.set(true);
            let stats = run_world(&scenario, &run, &WorldOptions::default());
            COUNTED.set(false);
            stats.expect("the run completes");
        });
        let agent = scope.spawn(|| {
            let node = swarm_ipc::create_node(&run, "agent-0").unwrap();
            let services = Services::open(&node, &run, 1).unwrap();
            let shutdown = services.shutdown_listener("agent-0").unwrap();
            let ready = services
                .frame_ready_listener(FrameReader::Agent(0))
                .unwrap();
            let commands = services
                .command_publisher(0, swarm_ipc::qos::STALL_TIMEOUT)
                .unwrap();
            let command_ready = services.command_ready_notifier(0).unwrap();
            let frames = services.frame_subscriber(FrameReader::Agent(0)).unwrap();
            loop {
                let woken = swarm_ipc::timed_wait(&ready, Duration::from_millis(50)).unwrap();
                let Some(frame) = frames.receive().unwrap() else {
                    // The final frame can be dropped for an agent far behind; the
                    // supervisor's shutdown ends it then.
                    if woken == 0 && shutdown.try_wait(|_| {}).unwrap() > 0 {
                        WINDOW.store(false, Ordering::Relaxed);
                        return;
                    }
                    continue;
                };
                let header = *frame.user_header();
                drop(frame);
                if header.is_final() {
                    WINDOW.store(false, Ordering::Relaxed);
                    break;
                }
                while logged.load(Ordering::Acquire) <= header.tick {
                    thread::sleep(Duration::from_micros(20));
                }
                if header.tick == 10 {
                    ALLOCATIONS.store(0, Ordering::Relaxed);
                    WINDOW.store(true, Ordering::Relaxed);
                }
                let hover = Command::thrust_torque(0, header.tick, 0.35 * 9.81, [0.0; 3]);
                commands.send_copy(hover).unwrap();
                command_ready.notify().unwrap();
            }
            swarm_ipc::timed_wait(&shutdown, Duration::from_secs(10)).unwrap();
        });
        let node = swarm_ipc::create_node(&run, "supervisor").unwrap();
        let services = Services::open(&node, &run, 1).unwrap();
        let events = services.world_event_subscriber().unwrap();
        let stats = services.world_stats_subscriber().unwrap();
        let applied = services.applied_commands_subscriber().unwrap();
        let ready = services
            .frame_ready_listener(FrameReader::Supervisor)
            .unwrap();
        let shutdown = services.shutdown_notifier().unwrap();
        let frames = services.frame_subscriber(FrameReader::Supervisor).unwrap();
        let mut done = false;
        while !done {
            ready.timed_wait(|_| {}, Duration::from_millis(50)).unwrap();
            while events.receive().unwrap().is_some() {}
            while applied.receive().unwrap().is_some() {}
            while let Some(frame) = frames.receive().unwrap() {
                logged.store(frame.user_header().tick + 1, Ordering::Release);
                done |= frame.user_header().is_final();
            }
        }
        while stats.receive().unwrap().is_some() {}
        shutdown.notify().unwrap();
        agent.join().unwrap();
        world.join().unwrap();
        ALLOCATIONS.load(Ordering::Relaxed)
    });
    swarm_ipc::remove_run_resources(&run).unwrap();
    allocations
}

#[test]
fn world_tick_path_allocates_only_iceoryx2s_sample_state() {
    // The fewest of five runs each: now and then (on a loaded machine) iceoryx2 does
    // some one-off work of its own on the world's thread mid-run; the per-tick cost is
    // what every run has.
    let fewest = |duration_s| (0..5).map(|_| world_allocations(duration_s)).min().unwrap();
    let (short, long) = (fewest(0.1), fewest(0.5));
    // 200 more ticks: one frame and one sample of applied commands, so two iceoryx2
    // sample states, each.
    assert_eq!(
        long - short,
        400,
        "200 more ticks made {} more allocations ({short} → {long})",
        long as i64 - short as i64
    );
}
