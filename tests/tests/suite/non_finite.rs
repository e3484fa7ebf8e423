//! A number that turns NaN or infinite fails the run: the world's scheduler, driven by a
//! scripted transport, reports each vehicle's first non-finite command or state with its
//! tick and field, the summary names them in the agents' outcomes, and the exit code is
//! 1 even where the refused commands left the state finite.

use std::convert::Infallible;
use std::time::Duration;

use swarm_measure::safety::SafetyMonitor;
use swarm_network::Network;
use swarm_schemas::Scenario;
use swarm_schemas::summary::Outcome;
use swarm_schemas::wire::{Command, Crash, FrameHeader, VehicleState, WorldEvent, WorldEventKind};
use swarm_supervisor::exit_codes;
use swarm_supervisor::run_summary::{self, RunRecord};
use swarm_tests::scenario;
use swarm_world::{Clock, Frame, Log, Scheduler, Transport, Uplink, World};

/// Answers every frame with a hover command per vehicle, except that vehicle 1 sends a
/// NaN thrust from tick 5 on and vehicle 2 a thrust of 1e308 N from tick 3 on.
struct Scripted {
    hover_n: f64,
    queue: Vec<Uplink>,
    events: Vec<WorldEvent>,
    crashes: Vec<Crash>,
    last_frame: Vec<VehicleState>,
    last_header: FrameHeader,
}

impl Transport for Scripted {
    type Error = Infallible;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), Infallible> {
        let tick = frame.header.tick;
        self.last_frame = frame.states.to_vec();
        self.last_header = frame.header;
        for id in 0..frame.states.len() as u32 {
            let thrust = match id {
                1 if tick >= 5 => f64::NAN,
                2 if tick >= 3 => 1e308,
                _ => self.hover_n,
            };
            let command = Command::thrust_torque(id, tick, thrust, [0.0; 3]);
            self.queue.push(Uplink::Command(command));
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, Infallible> {
        Ok(self.queue.pop())
    }

    fn log(&mut self, entry: Log<'_>) -> Result<(), Infallible> {
        match entry {
            Log::Event(event) => self.events.push(*event),
            Log::Crash(crash) => self.crashes.push(*crash),
            _ => {}
        }
        Ok(())
    }
}

/// c1-goal with three vehicles 10 m up, for 20 ticks of the script.
fn three_hovering() -> Scenario {
    let mut s = scenario("c1-goal");
    s.fleet.count = 3;
    s.fleet.start = swarm_schemas::scenario::StartLayout::Positions {
        positions_m: vec![[0.0, 0.0, -10.0], [3.0, 0.0, -10.0], [6.0, 0.0, -10.0]],
    };
    s.timing.duration_s = 20.0 * s.timing.control_period_s;
    s
}

#[test]
fn non_finite_commands_and_states_are_named_and_fail_the_run() {
    let s = three_hovering();
    let swarm_schemas::scenario::VehicleModel::Quadrotor(q) = s.fleet.model else {
        panic!("c1-goal flies quadrotors");
    };
    let mut transport = Scripted {
        hover_n: q.mass_kg * swarm_world::GRAVITY_M_S2,
        queue: Vec::new(),
        events: Vec::new(),
        crashes: Vec::new(),
        last_frame: Vec::new(),
        last_header: FrameHeader::default(),
    };
    let ticks = s.timing.ticks();
    let mut scheduler = Scheduler::new(World::new(&s), Network::new(&s), ticks, Clock::Lockstep);
    let Ok(()) = scheduler.run(&mut transport, Duration::from_secs(60));
    let Ok(_) = scheduler.publish_final(&mut transport, |_, _| Ok(()));

    let non_finite: Vec<WorldEvent> = transport
        .events
        .iter()
        .filter(|e| e.kind == WorldEventKind::NOT_FINITE)
        .copied()
        .collect();
    let named: Vec<(u32, u64, &str)> = non_finite
        .iter()
        .map(|e| (e.agent, e.tick, e.not_finite_field()))
        .collect();
    // Vehicle 2's thrust overflows its state (position first, as RK4 carries the
    // infinite acceleration into it) in the period after tick 3: frame 4 shows it. Vehicle 1's NaN is refused at tick 5 (once reported, however often sent).
    assert_eq!(named, [(2, 4, "position"), (1, 5, "command thrust")]);
    let refused_state = transport.last_frame[1];
    assert!(
        refused_state.position.iter().all(|x| x.is_finite()),
        "vehicle 1 holds its last finite command"
    );

    let summary = run_summary::summarise(RunRecord {
        scenario: &s,
        clock: "in-process",
        last_header: transport.last_header,
        last_frame: &transport.last_frame,
        safety: &SafetyMonitor::for_scenario(&s),
        metrics: None,
        frames_recorded: ticks + 1,
        frames_lost: 0,
        commands_rejected: scheduler.world().rejected_commands(),
        comm: None,
        world_stats: None,
        links: &[],
        crashes: &[],
        non_finite: &non_finite,
        outcomes: vec![Outcome::Completed; 3],
        wall_time_s: 0.0,
    });
    let outcomes: Vec<&str> = summary.agents.iter().map(|a| a.outcome.as_str()).collect();
    assert_eq!(
        outcomes,
        [
            "completed",
            "diverged: command thrust not finite at tick 5 (t = 0.010 s), refused by the world",
            "diverged: position not finite at tick 4 (t = 0.008 s)",
        ]
    );
    assert_eq!(exit_codes::for_summary(&summary), exit_codes::ERROR);
}
