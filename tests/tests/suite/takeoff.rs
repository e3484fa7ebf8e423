//! The take-off phase of Controllers 3 and 4 (`[controller.takeoff]`, agent module
//! `control::takeoff`) on c3-takeoff-16, in-process over several seeds (each seed draws
//! other disturbance phases): with it no vehicle crashes and every one converges; the same
//! fleet on the thesis's law without it loses vehicles in the take-off, the evidence of
//! the problem the option solves. Likewise its attitude gains
//! (`[controller.takeoff.attitude]`) on c4-takeoff-16, over seeds that lose a vehicle
//! without them. The shipped files themselves are flown by the generated test.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::ControllerSpec;
use swarm_tests::{in_process_run, scenario};

/// The seeds flown; the scenario's file gives the figures of seeds 1–20.
const SEEDS: std::ops::RangeInclusive<u64> = 1..=6;

/// c3-takeoff-16 with `seed`, its take-off phase on or removed.
fn fleet(seed: u64, takeoff: bool) -> Scenario {
    let mut s = scenario("c3-takeoff-16");
    s.seed = seed;
    let ControllerSpec::C3(g) = &mut s.controller else {
        panic!("c3-takeoff-16 runs {}", s.controller.name());
    };
    assert!(g.takeoff.is_some(), "the shipped file has the option on");
    if !takeoff {
        g.takeoff = None;
    }
    s
}

/// `s` (seed `seed`) flown in-process: no vehicle crashes and every one ends within the
/// file's `[expect]`.
fn assert_no_crash_and_converged(seed: u64, s: &Scenario) {
    let summary = in_process_run(s);
    assert!(
        summary.crashes.is_empty(),
        "seed {seed}: {:?}",
        summary.crashes
    );
    for agent in &summary.agents {
        assert!(
            agent.final_position_error_m <= s.expect.final_position_error_m,
            "seed {seed}: vehicle {} ends {:.3} m off",
            agent.id,
            agent.final_position_error_m
        );
    }
}

#[test]
fn c3_takeoff_16_takes_off_over_seeds() {
    for seed in SEEDS {
        assert_no_crash_and_converged(seed, &fleet(seed, true));
    }
}

#[test]
fn c3_takeoff_16_falls_without_the_take_off() {
    for seed in SEEDS {
        let summary = in_process_run(&fleet(seed, false));
        // Measured: three to five of the sixteen hit the ground in every seed 1–20, all
        // within the first 3 s (one lying there may tip over later).
        let falls = summary
            .crashes
            .iter()
            .filter(|c| c.cause == "ground_impact" && c.time_s < 3.0)
            .count();
        assert!(falls >= 2, "seed {seed}: {:?}", summary.crashes);
    }
}

/// Seeds of c4-takeoff-16 that lose a vehicle with the take-off phase but the thesis's
/// attitude gains (measured over seeds 1–120: 28 such; these four fall, fall, tip, tip).
const C4_SEEDS: [u64; 4] = [11, 13, 25, 28];

/// c4-takeoff-16 with `seed`, its take-off's attitude gains on or removed.
fn c4_fleet(seed: u64, attitude: bool) -> Scenario {
    let mut s = scenario("c4-takeoff-16");
    s.seed = seed;
    let ControllerSpec::C4(g) = &mut s.controller else {
        panic!("c4-takeoff-16 runs {}", s.controller.name());
    };
    let takeoff = g.takeoff.as_mut().expect("the shipped file has a take-off");
    assert!(takeoff.attitude.is_some(), "and its attitude gains");
    if !attitude {
        takeoff.attitude = None;
    }
    s
}

#[test]
fn c4_takeoff_16_loses_no_vehicle_with_the_take_offs_attitude_gains() {
    for seed in C4_SEEDS {
        assert_no_crash_and_converged(seed, &c4_fleet(seed, true));
    }
}

#[test]
fn c4_takeoff_16_loses_vehicles_with_the_thesis_attitude_gains() {
    for seed in C4_SEEDS {
        let summary = in_process_run(&c4_fleet(seed, false));
        // Measured: one vehicle each, tipped past 90° or fallen between 4 and 8 s, in the
        // crossing after the climb.
        assert!(
            summary
                .crashes
                .iter()
                .any(|c| (4.0..8.0).contains(&c.time_s)),
            "seed {seed}: {:?}",
            summary.crashes
        );
    }
}
