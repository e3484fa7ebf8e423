//! Controller 5 (thesis §4.6) on point-mass vehicles, in-process: the leader–follower
//! scenarios c5-* against what the thesis claims for them, and the pull of (4.169) that
//! keeps a follower in its leader's sensing range.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::{
    C5Gains, ControllerSpec, Cylinder, FormationSpec, ObstacleSpec, PathSpec, Signal, StartLayout,
};
use swarm_schemas::wire::{FrameHeader, VehicleState};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::{assert_meets_claims, scenario};

/// Largest follower–leader distance over every frame of a run.
struct LeaderRange<'a> {
    scenario: &'a Scenario,
    widest_m: f64,
}

impl<'a> LeaderRange<'a> {
    fn new(scenario: &'a Scenario) -> Self {
        LeaderRange {
            scenario,
            widest_m: 0.0,
        }
    }
}

impl Progress for LeaderRange<'_> {
    fn advance(&mut self, _: u64, _: u64) {}

    fn frame(&mut self, _: &FrameHeader, frame: &[VehicleState]) {
        for group in &self.scenario.fleet.groups {
            let leader = frame[group.leader].position;
            for &f in &group.followers {
                let p = frame[f].position;
                let d = ((p[0] - leader[0]).powi(2)
                    + (p[1] - leader[1]).powi(2)
                    + (p[2] - leader[2]).powi(2))
                .sqrt();
                self.widest_m = self.widest_m.max(d);
            }
        }
    }
}

/// Runs a c5 scenario: the claims of its file, and every follower inside its leader's
/// sensing range at every frame.
fn assert_c5_claims(name: &str) {
    let s = scenario(name);
    let mut range = LeaderRange::new(&s);
    let summary = assert_meets_claims(&s, &mut range);
    assert!(
        range.widest_m < s.sensing.radius_m,
        "{name}: a follower came {:.3} m from its leader, beyond the sensing radius",
        range.widest_m
    );
    eprintln!(
        "{name}: min distance {:?} m at {:?} s, widest follower–leader {:.3} m, final error max {:.4} m",
        summary.min_inter_agent_distance_m,
        summary.min_distance_time_s,
        range.widest_m,
        summary.final_position_error_m.max
    );
}

#[test]
fn c5_goal_forms_square_and_triangles_without_collision() {
    assert_c5_claims("c5-goal");
}

/// One leader holding its start and one follower starting 9.97 m from it, inside the
/// pull zone (9.95 m, 10 m) of the 10 m sensing edge, whose offset L_F then grows by
/// 0.43 % per second to 10.4 m at 10 s: the formation itself asks for more than the
/// sensing range. `pull` switches the pull of the leader–follower link.
fn stretched(pull: bool) -> Scenario {
    let mut s = scenario("c5-goal");
    s.name = "c5-stretched".to_owned();
    s.fleet.count = 2;
    s.fleet.groups.truncate(1);
    s.fleet.groups[0].followers = vec![1];
    s.fleet.start = StartLayout::Positions {
        positions_m: vec![[0.0, 0.0, -4.0], [-9.97, 0.0, -4.0]],
    };
    s.reference.path = PathSpec::Goal {
        point_m: [0.0, 0.0, -4.0],
    };
    s.reference.formation = FormationSpec::Offsets {
        offsets_m: vec![[0.0; 3]],
    };
    let followers = s.reference.followers.as_mut().unwrap();
    followers.formation = FormationSpec::Offsets {
        offsets_m: vec![[-9.97, 0.0, 0.0]],
    };
    followers.motion.scale = Signal {
        offset: 1.0,
        rate: 0.0043,
        sines: vec![],
    };
    let ControllerSpec::C5(gains) = s.controller else {
        panic!("c5-goal runs c5")
    };
    s.controller = ControllerSpec::C5(C5Gains { pull, ..gains });
    s.timing.duration_s = 10.0;
    s
}

#[test]
fn pull_keeps_a_follower_at_the_sensing_edge_connected() {
    let s = stretched(true);
    let mut range = LeaderRange::new(&s);
    let summary = in_process::run(&s, &mut range);
    eprintln!("with pull: widest {:.3} m", range.widest_m);
    assert!(
        range.widest_m < s.sensing.radius_m,
        "widest {:.3} m",
        range.widest_m
    );
    // Held at the edge: the error is what the pull balances, not a divergence.
    let follower = &summary.agents[1];
    assert!(
        follower.final_position_error_m < 1.0,
        "the follower ends {:.3} m off p_L + L_F",
        follower.final_position_error_m
    );
}

#[test]
fn without_pull_the_same_follower_loses_its_leader() {
    let s = stretched(false);
    let mut range = LeaderRange::new(&s);
    in_process::run(&s, &mut range);
    eprintln!("without pull: widest {:.3} m", range.widest_m);
    assert!(
        range.widest_m > s.sensing.radius_m,
        "widest {:.3} m: the follower kept up without the pull",
        range.widest_m
    );
}

#[test]
fn c5_rot_followers_keeps_the_turning_triangles() {
    assert_c5_claims("c5-rot-followers");
}

#[test]
fn c5_rot_leaders_keeps_the_turning_square() {
    assert_c5_claims("c5-rot-leaders");
}

#[test]
fn c5_rot_both_keeps_square_and_triangles_turning() {
    assert_c5_claims("c5-rot-both");
}

#[test]
fn c5_helix_carries_the_turning_formation_along_the_helix() {
    assert_c5_claims("c5-helix");
}

/// A leader and its follower crossing a 1 m post that stands on their straight path to a
/// goal 20 m away, 0.3 m off their line: the obstacle term of Ω steers both around it.
#[test]
fn a_post_on_the_path_is_avoided_and_the_goal_still_reached() {
    let mut s = stretched(true);
    s.name = "c5-post".to_owned();
    s.fleet.start = StartLayout::Positions {
        positions_m: vec![[0.0, 0.0, -4.0], [-3.0, 0.0, -4.0]],
    };
    s.reference.path = PathSpec::Goal {
        point_m: [20.0, 0.0, -4.0],
    };
    let followers = s.reference.followers.as_mut().unwrap();
    followers.formation = FormationSpec::Offsets {
        offsets_m: vec![[-3.0, 0.0, 0.0]],
    };
    followers.motion = Default::default();
    s.obstacles = vec![ObstacleSpec::Cylinder(Cylinder {
        centre_m: [10.0, 0.3],
        radius_m: 1.0,
        height_m: 8.0,
    })];
    s.timing.duration_s = 30.0;
    // The post is in the way: with the avoidance weight k_β all but zero the pair flies
    // through it.
    let mut blind = s.clone();
    let ControllerSpec::C5(gains) = blind.controller else {
        unreachable!()
    };
    blind.controller = ControllerSpec::C5(C5Gains {
        avoidance_gain: 1e-9,
        ..gains
    });
    let through = in_process::run(&blind, &mut ());
    assert!(
        through.min_obstacle_distance_m.unwrap() < 0.0 && through.collisions > 0,
        "without avoidance: {:?} m, {} collisions",
        through.min_obstacle_distance_m,
        through.collisions
    );
    let summary = assert_meets_claims(&s, &mut ());
    let clearance = summary
        .min_obstacle_distance_m
        .expect("an obstacle is measured");
    eprintln!("post: min obstacle distance {clearance:.3} m");
    assert!(
        clearance > 0.0,
        "a vehicle touched the post ({clearance:.3} m)"
    );
    assert_eq!(summary.collisions, 0);
}
