//! A hundred vehicles step without allocating: after a few ticks of warm-up, the world's
//! lockstep tick (frame, commands through their links, integration) makes no heap
//! allocation, with or without the state channels, whose neighbour search goes through a
//! grid of the frame; nor does the in-process runner's tick (a hundred agents' sensing
//! and control, the world's stepping and the safety monitor). (Its own test binary, since
//! it installs a counting global allocator; only the test's own thread is counted.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::collections::VecDeque;
use std::convert::Infallible;
use std::time::Duration;

use swarm_network::Network;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::comm::{Comm, Link};
use swarm_schemas::wire::{Command, FrameHeader, VehicleState};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_world::{Clock, Frame, Scheduler, Transport, Uplink, World};

struct Counting;

thread_local! {
    /// Counting on this thread, and what was counted.
    static WINDOW: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    if WINDOW.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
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

const C1_GOAL_100: &str = include_str!("../../scenarios/c1-goal-100.toml");

/// Ticks of warm-up before counting.
const WARM_UP: u64 = 20;

/// Agents that hover: each frame is answered by one command per vehicle, queued in
/// storage allocated up front. Counting starts at tick [`WARM_UP`].
struct Hover {
    queue: VecDeque<Uplink>,
    thrust: f64,
}

impl Transport for Hover {
    type Error = Infallible;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), Infallible> {
        if frame.header.is_final() {
            WINDOW.set(false);
            return Ok(());
        }
        for s in frame.states {
            let command = Command::thrust_torque(s.id, frame.header.tick, self.thrust, [0.0; 3]);
            self.queue.push_back(Uplink::Command(command));
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, Infallible> {
        Ok(self.queue.pop_front())
    }

    fn check_stop(&mut self, tick: u64) -> Result<(), Infallible> {
        if tick == WARM_UP {
            ALLOCATIONS.set(0);
            WINDOW.set(true);
        }
        Ok(())
    }
}

/// Allocations from tick [`WARM_UP`] to the final frame of a lockstep run of `scenario`.
fn allocations(scenario: &Scenario) -> u64 {
    let ticks = scenario.timing.ticks();
    assert!(ticks > 10 * WARM_UP);
    let count = scenario.fleet.count;
    let mut scheduler = Scheduler::new(
        World::new(scenario),
        Network::new(scenario),
        ticks,
        Clock::Lockstep,
    );
    let mut hover = Hover {
        queue: VecDeque::with_capacity(2 * count),
        // A little under the weight: the vehicles stay on the ground, which the world
        // holds them on, so nothing crashes and no event is raised.
        thrust: 0.3 * 9.81,
    };
    let Ok(()) = scheduler.run(&mut hover, Duration::from_secs(1));
    WINDOW.set(false);
    let Ok(_) = scheduler.publish_final(&mut hover, |_, _| Ok(()));
    ALLOCATIONS.get()
}

fn c1_goal_100(duration_s: f64) -> Scenario {
    let mut s = Scenario::parse(C1_GOAL_100, "c1-goal-100.toml").expect("c1-goal-100 is valid");
    s.timing.duration_s = duration_s;
    s
}

#[test]
fn a_hundred_vehicles_step_without_allocating() {
    let s = c1_goal_100(2.0);
    assert_eq!(s.fleet.count, 100);
    assert_eq!(allocations(&s), 0);
}

#[test]
fn the_state_channels_of_a_hundred_vehicles_step_without_allocating() {
    let mut s = c1_goal_100(2.0);
    // Each state takes 4 ms, so several frames' states are in flight at once.
    s.comm = Some(Comm {
        own_state: Some(Link {
            latency_s: 0.004,
            ..Link::default()
        }),
        neighbour_state: Some(Link {
            latency_s: 0.004,
            ..Link::default()
        }),
        ..Comm::default()
    });
    assert_eq!(allocations(&s), 0);
}

/// Opens the counting window at frame [`WARM_UP`], closes it at the final frame.
struct Window;

impl Progress for Window {
    fn advance(&mut self, _: u64, _: u64) {}

    fn frame(&mut self, header: &FrameHeader, _frame: &[VehicleState]) {
        if header.tick == WARM_UP {
            ALLOCATIONS.set(0);
            WINDOW.set(true);
        }
        if header.is_final() {
            WINDOW.set(false);
        }
    }
}

#[test]
fn a_hundred_agents_and_their_world_run_in_process_without_allocating() {
    let s = c1_goal_100(1.0);
    assert!(s.timing.ticks() > 10 * WARM_UP);
    let summary = in_process::run(&s, &mut Window);
    assert_eq!(summary.ticks, s.timing.ticks());
    assert_eq!(ALLOCATIONS.get(), 0);
}
