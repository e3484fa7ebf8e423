//! Closed-loop runs of the shipped scenarios on the full quadrotor dynamics, in-process:
//! what the thesis claims for them, checked against the tolerances their files state.

use swarm_schemas::summary::Summary;
use swarm_supervisor::in_process;
use swarm_tests::scenario;

fn assert_meets_claims(name: &str) -> Summary {
    let s = scenario(name);
    let summary = in_process::run(&s, &mut ());
    assert_eq!(summary.ticks, s.timing.ticks());
    assert!(
        summary.min_inter_agent_distance_m >= s.avoidance.safety_radius_m
            && summary.collisions == 0,
        "{name}: vehicles {:?} came {:.3} m apart at t = {:.2} s",
        summary.min_distance_pair,
        summary.min_inter_agent_distance_m,
        summary.min_distance_time_s
    );
    for agent in &summary.agents {
        assert!(
            agent.final_position_error_m <= s.expect.final_position_error_m,
            "{name}: vehicle {} ends {:.4} m off its reference",
            agent.id,
            agent.final_position_error_m
        );
        assert!(
            agent.final_heading_error_rad <= s.expect.final_heading_error_rad,
            "{name}: vehicle {} ends {:.4} rad off its heading",
            agent.id,
            agent.final_heading_error_rad
        );
    }
    assert_eq!(summary.commands_rejected, 0);
    summary
}

#[test]
fn c1_goal_forms_the_circle_without_collision() {
    assert_meets_claims("c1-goal");
}

#[test]
fn c1_helix_tracks_the_helix_without_collision() {
    assert_meets_claims("c1-helix");
}

#[test]
fn same_seed_gives_the_same_run_bit_for_bit() {
    let mut s = scenario("c1-helix");
    s.timing.duration_s = 5.0;
    let a = in_process::run(&s, &mut ());
    let b = in_process::run(&s, &mut ());
    assert_eq!(a.agents, b.agents, "final states and errors differ");
    assert_eq!(
        a.min_inter_agent_distance_m.to_bits(),
        b.min_inter_agent_distance_m.to_bits()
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
        "min distance {}",
        summary.min_inter_agent_distance_m
    );
}
