//! Closed-loop properties of Controller 1 on the full quadrotor dynamics, in-process (each
//! shipped scenario itself is flown by the generated `shipped` tests).

use swarm_supervisor::in_process;
use swarm_tests::scenario;

#[test]
fn same_seed_gives_the_same_run_bit_for_bit() {
    let mut s = scenario("c1-helix");
    s.timing.duration_s = 5.0;
    let a = in_process::run(&s, &mut ());
    let b = in_process::run(&s, &mut ());
    assert_eq!(a.agents, b.agents, "final states and errors differ");
    assert_eq!(
        a.min_inter_agent_distance_m.map(f64::to_bits),
        b.min_inter_agent_distance_m.map(f64::to_bits)
    );
}

/// Without the avoidance term (its radii shrunk inside the safety radius) the same
/// take-off collides: the avoidance, not luck, keeps c1-goal safe.
#[test]
fn c1_goal_collides_without_avoidance() {
    let mut s = scenario("c1-goal");
    s.avoidance.inner_radius_m = 0.31;
    s.avoidance.outer_radius_m = 0.32;
    s.timing.duration_s = 5.0;
    let summary = in_process::run(&s, &mut ());
    assert!(
        summary.collisions > 0,
        "min distance {:?}",
        summary.min_inter_agent_distance_m
    );
}
