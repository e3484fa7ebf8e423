//! Controller 5 (thesis §4.6) on point-mass vehicles, in-process: the leader–follower
//! scenarios c5-* against what the thesis claims for them, and the pull of (4.169) that
//! keeps a follower in its leader's sensing range.

use swarm_measure::tracking::reference_at;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{
    ControllerSpec, Cylinder, FormationSpec, ObstacleSpec, PathSpec, Signal, StartLayout,
};
use swarm_schemas::summary::Summary;
use swarm_schemas::wire::{FrameHeader, LeaderLink, Telemetry, VehicleState};
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::golden::comparable;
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
    s.avoidance
        .two_sided
        .as_mut()
        .expect("c5-goal runs c5 with the two-sided β")
        .pull = pull;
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
    blind
        .avoidance
        .two_sided
        .as_mut()
        .expect("c5 runs the two-sided β")
        .avoidance_gain = 1e-9;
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

/// A leader whose goal stands 14 m away straight behind a 1 m cylinder that reaches
/// through its flight level, its follower 4 m to the side and clear of the cylinder:
/// `circulation` sets `obstacle_circulation`. The thesis's push holds the leader off in
/// front of the cylinder, where the pull of its goal and the push are in line.
fn behind_a_cylinder(circulation: f64) -> Scenario {
    let mut s = stretched(true);
    s.name = "c5-behind".to_owned();
    s.fleet.start = StartLayout::Positions {
        positions_m: vec![[0.0, 0.0, -4.0], [0.0, 4.0, -4.0]],
    };
    s.reference.path = PathSpec::Goal {
        point_m: [14.0, 0.0, -4.0],
    };
    let followers = s.reference.followers.as_mut().unwrap();
    followers.formation = FormationSpec::Offsets {
        offsets_m: vec![[0.0, 4.0, 0.0]],
    };
    followers.motion = Default::default();
    s.obstacles = vec![ObstacleSpec::Cylinder(Cylinder {
        centre_m: [7.0, 0.0],
        radius_m: 1.0,
        height_m: 8.0,
    })];
    s.avoidance
        .two_sided
        .as_mut()
        .expect("c5 runs the two-sided β")
        .obstacle_circulation = circulation;
    s.timing.duration_s = 30.0;
    s
}

#[test]
fn without_circulation_a_goal_behind_a_cylinder_is_not_reached() {
    let s = behind_a_cylinder(0.0);
    let summary = in_process::run(&s, &mut ());
    let leader = &summary.agents[0];
    eprintln!(
        "without circulation: the leader ends {:.3} m off at {:?}",
        leader.final_position_error_m, leader.final_state.position
    );
    // Held in front of the cylinder: its surface at x = 6 m, the push zone 1.04 m deep.
    assert!(
        leader.final_position_error_m > 5.0 && leader.final_state.position[0] < 6.0,
        "the leader ends {:.3} m off",
        leader.final_position_error_m
    );
}

#[test]
fn with_circulation_a_goal_behind_a_cylinder_is_reached_without_touching_it() {
    let s = behind_a_cylinder(1.0);
    let mut range = LeaderRange::new(&s);
    let summary = assert_meets_claims(&s, &mut range);
    let clearance = summary.min_obstacle_distance_m.expect("one cylinder");
    eprintln!(
        "with circulation: errors {:.4} m, {:.4} m, clearance {clearance:.3} m, widest {:.3} m",
        summary.agents[0].final_position_error_m,
        summary.agents[1].final_position_error_m,
        range.widest_m
    );
    assert!(
        summary.final_position_error_m.max <= 0.05,
        "ends {:.4} m off",
        summary.final_position_error_m.max
    );
    assert!(
        clearance > s.avoidance.safety_radius_m,
        "came {clearance:.3} m from the cylinder"
    );
    assert!(range.widest_m < s.sensing.radius_m);
}

/// How deep the reference of vehicle `index` lies inside the push zone of the scenario's
/// nearest obstacle at the end of a run (0 if clear of every zone), m: the thesis's push
/// of (4.168) would hold the vehicle at least that far out; the yield
/// (`obstacle_yield_m`) makes the reference an equilibrium. The zone ends
/// √(2(½ safety² + δ)) from the surface; the reference is the summary's (a follower's
/// built on its leader's final position).
fn reference_depth_in_push_zone(s: &Scenario, summary: &Summary, index: usize) -> f64 {
    let two_sided = s.avoidance.two_sided.expect("c5 runs the two-sided β");
    let edge = (2.0 * (0.5 * s.avoidance.safety_radius_m.powi(2) + two_sided.delta_m2)).sqrt();
    let frame: Vec<VehicleState> = summary
        .agents
        .iter()
        .map(|a| VehicleState {
            id: a.id,
            position: a.final_state.position,
            ..VehicleState::default()
        })
        .collect();
    let r = reference_at(s, summary.sim_time_s, &frame, index).position;
    s.cylinders()
        .iter()
        .map(|c| edge - c.surface_distance(r.into()))
        .fold(0.0, f64::max)
}

/// Runs a c5 scenario with obstacles against what the thesis claims for §4.6.3 cases 6
/// and 7: no pair closer than the safety radius, no vehicle as close to an obstacle as
/// the safety radius (the thesis: "greater than the safe radius"), every follower inside
/// its leader's sensing range, and every vehicle within the file's tolerance of its
/// reference, none exempt for being near an obstacle: with `inside` references ending
/// inside a cylinder's push zone, each reached.
fn assert_c5_obstacle_claims(s: &Scenario, inside: usize) {
    let name = &s.name;
    let mut range = LeaderRange::new(s);
    let summary = assert_meets_claims(s, &mut range);
    assert_eq!(summary.commands_rejected, 0);
    let distance = summary.min_inter_agent_distance_m.expect("16 vehicles");
    let clearance = summary
        .min_obstacle_distance_m
        .expect("the scenario has obstacles");
    assert!(
        clearance > s.avoidance.safety_radius_m,
        "{name}: a vehicle came {clearance:.3} m from an obstacle's surface"
    );
    let widest = range.widest_m;
    assert!(
        widest < s.sensing.radius_m,
        "{name}: a follower came {widest:.3} m from its leader, beyond the sensing radius"
    );
    let depths: Vec<f64> = (0..summary.agents.len())
        .map(|i| reference_depth_in_push_zone(s, &summary, i))
        .filter(|&d| d > 0.0)
        .collect();
    assert_eq!(
        depths.len(),
        inside,
        "{name}: references inside a push zone, by depth: {depths:.3?}"
    );
    eprintln!(
        "{name}: min distance {distance:.3} m, min obstacle clearance {clearance:.3} m, widest \
         follower–leader {widest:.3} m, references inside a push zone {depths:.3?} m deep, \
         final error max {:.4} m",
        summary.final_position_error_m.max
    );
}

/// §4.6.3 case 6: the turning formation of case 4 forms up at p_d1 inside the 6 × 6
/// grid, whose taller cylinders stand in the circles its references turn on: at the end
/// six references lie inside a push zone (the file has the figures), and the yield to
/// the reference lets every vehicle reach its own.
#[test]
fn c5_obstacles_goal_forms_up_among_the_cylinders_without_touching_them() {
    assert_c5_obstacle_claims(&scenario("c5-obstacles-goal"), 6);
}

/// §4.6.3 case 7: the turning formation leaves the same grid along the circle p_d2,
/// crosses it again a lap later and ends clear of it, every vehicle converged.
#[test]
fn c5_obstacles_circle_crosses_the_cylinders_and_converges() {
    assert_c5_obstacle_claims(&scenario("c5-obstacles-circle"), 0);
}

/// A leader whose goal stands `gap` m in front of a 1 m cylinder that reaches through its
/// flight level, inside its push zone (1.04 m), its follower 4 m to the side and clear of
/// it; `obstacle_yield_m` = `width` if given.
fn in_front_of_a_cylinder(gap: f64, width: Option<f64>) -> Scenario {
    let mut s = behind_a_cylinder(0.0);
    s.name = "c5-in-front".to_owned();
    s.reference.path = PathSpec::Goal {
        point_m: [6.0 - gap, 0.0, -4.0],
    };
    s.avoidance
        .two_sided
        .as_mut()
        .expect("c5 runs the two-sided β")
        .obstacle_yield_m = width;
    s.timing.duration_s = 15.0;
    s
}

#[test]
fn with_the_yield_a_reference_inside_a_push_zone_is_reached() {
    // 0.6 m from the surface: inside the zone, and beyond safety + 2R = 0.5 m.
    let held = in_process::run(&in_front_of_a_cylinder(0.6, None), &mut ());
    let s = in_front_of_a_cylinder(0.6, Some(0.1));
    let summary = assert_meets_claims(&s, &mut ());
    let clearance = summary.min_obstacle_distance_m.expect("one cylinder");
    eprintln!(
        "0.6 m in front: the leader ends {:.4} m off without the yield, {:.4} m with it, \
         {clearance:.3} m from the cylinder",
        held.agents[0].final_position_error_m, summary.agents[0].final_position_error_m
    );
    // The thesis's push holds the leader out, by most of the reference's depth in the
    // zone (0.44 m).
    assert!(
        held.agents[0].final_position_error_m > 0.2,
        "without the yield the leader ends {:.4} m off",
        held.agents[0].final_position_error_m
    );
    assert!(summary.agents[0].final_position_error_m < 1e-3);
    assert!(clearance > s.avoidance.safety_radius_m);
}

#[test]
fn a_reference_too_near_a_surface_keeps_the_thesis_push() {
    // 0.35 m from the surface: within safety + R = 0.4 m, no yield; the flight is the
    // thesis's bit for bit.
    let thesis = in_process::run(&in_front_of_a_cylinder(0.35, None), &mut ());
    let with = in_process::run(&in_front_of_a_cylinder(0.35, Some(0.1)), &mut ());
    assert!(thesis.agents[0].final_position_error_m > 0.2);
    assert_eq!(comparable(with), comparable(thesis));
}

/// Counts, per tick, the followers whose telemetry says they steered by a fresh beacon.
struct Links {
    followers: usize,
    ticks_all_in_range: u64,
    ticks: u64,
    in_range: usize,
    tick: Option<u64>,
}

impl Progress for Links {
    fn advance(&mut self, _: u64, _: u64) {}

    fn telemetry(&mut self, _: f64, t: &Telemetry) {
        if self.tick != Some(t.tick) {
            self.close_tick();
            self.tick = Some(t.tick);
        }
        if t.leader_link == LeaderLink::IN_RANGE {
            self.in_range += 1;
        }
    }
}

impl Links {
    fn close_tick(&mut self) {
        if self.tick.is_some() {
            self.ticks += 1;
            if self.in_range == self.followers {
                self.ticks_all_in_range += 1;
            }
        }
        self.in_range = 0;
    }
}

/// The beacon of tick n is what a follower uses at tick n + 1, so from tick 1 on every
/// follower of c5-rot-both steers by its leader's beacon, and at tick 0 none can.
#[test]
fn followers_hear_their_leaders_beacon_from_the_second_tick_on() {
    let s = scenario("c5-rot-both");
    let followers = s.fleet.groups.iter().map(|g| g.followers.len()).sum();
    let mut links = Links {
        followers,
        ticks_all_in_range: 0,
        ticks: 0,
        in_range: 0,
        tick: None,
    };
    in_process::run(&s, &mut links);
    links.close_tick();
    assert_eq!(links.ticks, s.timing.ticks());
    assert_eq!(links.ticks_all_in_range, s.timing.ticks() - 1);
}

/// Controller 5 on quadrotors (`[controller.attitude]`): c5-rot-both with the fleet of
/// c1-goal and Controller 1's attitude gains, limits and filter under the force law.
#[test]
fn c5_on_quadrotors_keeps_square_and_triangles_turning() {
    let mut s = scenario("c5-rot-both");
    let c1 = scenario("c1-goal");
    let ControllerSpec::C1(c1_gains) = c1.controller else {
        unreachable!("c1-goal runs Controller 1")
    };
    s.fleet.model = c1.fleet.model;
    let ControllerSpec::C5(gains) = &mut s.controller else {
        unreachable!("c5-rot-both runs Controller 5")
    };
    gains.attitude = Some(c1_gains.attitude);
    let text = toml::to_string(&s).expect("a scenario serialises");
    let s = Scenario::parse(&text, "c5-quadrotors.toml").expect("valid with an attitude loop");
    let summary = assert_meets_claims(&s, &mut ());
    eprintln!(
        "c5 on quadrotors: min distance {:?} m, final error max {:.2e} m, widest follower–leader {:?}",
        summary.min_inter_agent_distance_m,
        summary.final_position_error_m.max,
        summary.leader_range.map(|r| r.widest_m)
    );
}
