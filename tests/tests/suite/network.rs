//! The network layer on the shipped scenarios, in-process: perfect links change nothing,
//! a seed repeats a lossy run exactly, delayed beacons still hold the formation together,
//! the command failsafe acts, the state channels deliver what the agents perceive, and a
//! bad `[comm]` table is refused with its location.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::comm::{Blackout, Comm, Failsafe, FailsafeAction, Jitter, Link};
use swarm_supervisor::in_process;
use swarm_tests::{scenario, scenario_path};

fn lossy(latency_s: f64, loss: f64) -> Link {
    Link {
        latency_s,
        jitter: Some(Jitter::Uniform { width_s: 0.002 }),
        loss,
        ..Link::default()
    }
}

#[test]
fn perfect_links_give_the_run_without_a_comm_table() {
    let mut with = scenario("c5-rot-both");
    with.timing.duration_s = 5.0;
    let without = in_process::run(&with, &mut ());
    with.comm = Some(Comm::default());
    let perfect = in_process::run(&with, &mut ());
    assert_eq!(perfect.agents, without.agents);
    let n = perfect.network.expect("a [comm] table is reported");
    assert_eq!((n.command.counts.lost, n.beacon.counts.lost), (0, 0));
    assert_eq!(
        n.command.age_ns.max, 0,
        "a perfect command link adds no delay"
    );
    assert!(without.network.is_none());
}

#[test]
fn a_lossy_run_repeats_bit_for_bit_for_its_seed() {
    let mut s = scenario("c5-rot-both");
    s.timing.duration_s = 5.0;
    s.comm = Some(Comm {
        command: Some(lossy(0.004, 0.1)),
        beacon: Some(lossy(0.01, 0.3)),
        ..Comm::default()
    });
    let a = in_process::run(&s, &mut ());
    let b = in_process::run(&s, &mut ());
    assert_eq!(a.agents, b.agents);
    assert_eq!(a.network, b.network);
    s.seed += 1;
    let c = in_process::run(&s, &mut ());
    assert_ne!(a.network, c.network, "the links draw from the seed");
}

/// c5-goal's followers steer by beacons 20 ms late and a third of them lost: the
/// prediction over the beacon's age keeps every follower inside its leader's range and
/// the formation collision-free.
#[test]
fn delayed_and_lost_beacons_keep_the_followers_with_their_leaders() {
    let mut s = scenario("c5-goal");
    s.comm = Some(Comm {
        beacon: Some(lossy(0.02, 0.3)),
        ..Comm::default()
    });
    let summary = in_process::run(&s, &mut ());
    let beacons = summary.network.unwrap().beacon;
    let lost = beacons.counts.lost as f64 / beacons.counts.sent as f64;
    assert!((lost - 0.3).abs() < 0.02, "lost share {lost}");
    assert!(beacons.age_ns.p50 >= 20_000_000);
    assert_eq!(summary.collisions, 0);
    assert_eq!(summary.leader_range.unwrap().out_of_range_s, 0.0);
    assert!(
        summary.final_position_error_m.max <= 0.1,
        "final error {}",
        summary.final_position_error_m.max
    );
}

/// Vehicle 3's commands stop at t = 10 s; 0.2 s later the failsafe cuts its motors and
/// it falls to the ground, while the rest of c1-goal flies on.
#[test]
fn the_failsafe_cuts_the_motors_of_a_vehicle_whose_commands_stop() {
    let mut s = scenario("c1-goal");
    s.timing.duration_s = 15.0;
    s.comm = Some(Comm {
        blackouts: vec![Blackout {
            vehicles: vec![3],
            from_s: 10.0,
            ..Blackout::default()
        }],
        failsafe: Failsafe {
            after_s: Some(0.2),
            action: FailsafeAction::Cut,
        },
        ..Comm::default()
    });
    let summary = in_process::run(&s, &mut ());
    let network = summary.network.unwrap();
    assert_eq!(network.failsafes, 1);
    assert!(network.command.counts.blackout > 0);
    let fallen = &summary.agents[3].final_state;
    assert!(
        fallen.position[2] > -0.5,
        "vehicle 3 ends at z = {}",
        fallen.position[2]
    );
    for a in summary.agents.iter().filter(|a| a.id != 3) {
        assert!(
            a.final_state.position[2] < -5.0,
            "vehicle {} flies on",
            a.id
        );
    }
}

#[test]
fn an_impossible_comm_table_is_refused_with_its_location() {
    let text = std::fs::read_to_string(scenario_path("c1-goal")).unwrap()
        + "\n[comm.command]\nlatency_s = -0.01\nloss = 1.5\n\n[[comm.blackout]]\nvehicles = [40]\n";
    let message = Scenario::parse(&text, "c1-goal.toml")
        .unwrap_err()
        .to_string();
    for needle in [
        "`comm.command.latency_s` must be in [0, 10] s, got -0.01",
        "`comm.command.loss` must be a probability in [0, 1], got 1.5",
        "`comm.blackout[0].vehicles` names vehicle 40",
        "line ",
    ] {
        assert!(message.contains(needle), "{needle:?} not in:\n{message}");
    }
}

/// Regression: Controller 4 with its commands 5 ms late drives vehicles to non-finite
/// states (the world integrates finite but unbounded torques); the summary used to call
/// them completed and report a worst final error of 0. Now they are `diverged` (after the
/// crash that most suffer first), the worst error is NaN (null in JSON), and `swarm run`
/// exits 1 (2 with the crashes).
#[test]
fn a_diverged_vehicle_is_a_failure_not_a_completion() {
    let mut s = scenario("c4-one-leader");
    s.comm = Some(Comm {
        command: Some(Link {
            latency_s: 0.005,
            ..Link::default()
        }),
        ..Comm::default()
    });
    let summary = in_process::run(&s, &mut ());
    let diverged = summary
        .agents
        .iter()
        .filter(|a| a.outcome.as_str().contains("diverged"))
        .count();
    assert!(diverged > 0, "{:?}", summary.agents);
    assert!(
        summary
            .agents
            .iter()
            .filter(|a| a.outcome.as_str().contains("diverged"))
            .all(|a| a.outcome.as_str().contains("not finite at tick")),
        "the first non-finite tick is named: {:?}",
        summary.agents
    );
    assert!(summary.final_position_error_m.max.is_nan());
}

/// Perfect state links with a timeout shorter than a control period give the agents
/// exactly what the frame shows, so the run is the run without state channels: the
/// agents' perception really comes from the links.
#[test]
fn perfect_state_links_perceive_what_the_frame_shows() {
    let mut s = scenario("c5-rot-both");
    s.timing.duration_s = 5.0;
    let frame = in_process::run(&s, &mut ());
    s.comm = Some(Comm {
        neighbour_state: Some(Link::default()),
        neighbour_timeout_s: Some(0.5 * s.timing.control_period_s),
        ..Comm::default()
    });
    let links = in_process::run(&s, &mut ());
    assert_eq!(links.agents, frame.agents);
    let n = links.network.unwrap();
    let (own, neighbours) = (n.own_state.unwrap(), n.neighbour_state.unwrap());
    let frames = (5.0 / s.timing.control_period_s).round() as u64;
    assert_eq!(
        own.counts.sent,
        frames * s.fleet.count as u64,
        "one per vehicle and frame"
    );
    assert_eq!((own.counts.delivered, own.age_ns.max), (own.counts.sent, 0));
    assert!(neighbours.counts.sent > 0 && neighbours.counts.delivered == neighbours.counts.sent);
}

/// Neighbour states 20 ms late and 20 % lost: the ages and the losses are what the link
/// says, and the run differs from the one with perfect links; a seed repeats it.
#[test]
fn delayed_and_lost_neighbour_states_are_counted_and_change_the_run() {
    let mut s = scenario("c1-goal");
    s.timing.duration_s = 10.0;
    let perfect = in_process::run(&s, &mut ());
    s.comm = Some(Comm {
        neighbour_state: Some(Link {
            latency_s: 0.02,
            loss: 0.2,
            ..Link::default()
        }),
        ..Comm::default()
    });
    let a = in_process::run(&s, &mut ());
    let b = in_process::run(&s, &mut ());
    assert_eq!(a.agents, b.agents);
    let network = a.network.clone().unwrap();
    // The per-vehicle counts add up to the channel's.
    let of = |channel: &'static str| {
        network
            .vehicles
            .iter()
            .filter(move |v| v.channel == channel)
    };
    let (sent, lost) =
        of("neighbour_state").fold((0, 0), |(s, l), v| (s + v.counts.sent, l + v.counts.lost));
    let states = network.neighbour_state.as_ref().unwrap();
    assert_eq!((sent, lost), (states.counts.sent, states.counts.lost));
    assert_eq!(of("command").count(), s.fleet.count);
    assert!(of("neighbour_state").all(|v| v.age_mean_ns >= 20_000_000));
    let n = a.network.unwrap().neighbour_state.unwrap();
    let (sent, lost) = (n.counts.sent as f64, n.counts.lost as f64);
    // Four standard deviations of a binomial count.
    let bound = 4.0 * (sent * 0.2 * 0.8).sqrt();
    assert!((lost - 0.2 * sent).abs() < bound, "{lost} of {sent} lost");
    assert_eq!(n.age_ns.p50, 20_000_000);
    assert_ne!(a.agents, perfect.agents);
    assert_eq!(a.collisions, 0);
}

/// Only neighbours whose state is fresher than `neighbour_timeout_s` are perceived: with
/// states at 5 Hz and a timeout shorter than their interval, vehicles lose sight of each
/// other between updates and c1-goal's closest approach shrinks.
#[test]
fn a_neighbour_state_older_than_the_timeout_is_not_perceived() {
    let mut s = scenario("c1-goal");
    s.timing.duration_s = 5.0;
    let comm = |timeout_s| Comm {
        neighbour_state: Some(Link {
            rate_hz: Some(5.0),
            ..Link::default()
        }),
        neighbour_timeout_s: Some(timeout_s),
        ..Comm::default()
    };
    s.comm = Some(comm(0.25));
    let held = in_process::run(&s, &mut ());
    s.comm = Some(comm(0.01));
    let forgotten = in_process::run(&s, &mut ());
    let rate_limited = forgotten
        .network
        .unwrap()
        .neighbour_state
        .unwrap()
        .counts
        .rate_limited;
    assert!(rate_limited > 0);
    let (h, f) = (
        held.min_inter_agent_distance_m.unwrap(),
        forgotten.min_inter_agent_distance_m.unwrap(),
    );
    assert!(f < h, "closest approach {f} m forgetting, {h} m holding");
}
