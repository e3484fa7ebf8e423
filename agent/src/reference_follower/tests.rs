use super::*;
use crate::sensing::Sensing;
use swarm_schemas::wire::{Beacon, FrameHeader, VehicleState};

/// Leader 0 and its followers 1, 2 on a triangle of radius 3 m turning at 0.1 rad/s;
/// a second group 3 → 4 so that group indices matter.
const SCENARIO: &str = r#"
name = "lf"
[timing]
duration_s = 10.0
physics_step_s = 0.001
control_period_s = 0.01
[fleet]
count = 5
groups = [{ leader = 0, followers = [1, 2] }, { leader = 3, followers = [4] }]
[fleet.model]
kind = "point_mass"
mass_kg = 0.35
[fleet.start]
kind = "grid"
rows = 1
columns = 5
spacing_m = 1.5
[reference]
path = { kind = "goal", point_m = [15.0, 2.0, -4.0] }
heading = { offset = 0.2 }
formation = { kind = "ellipse", semi_x_m = 5.0, semi_y_m = 5.0 }
[reference.followers]
formation = { kind = "ellipse", semi_x_m = 3.0, semi_y_m = 3.0 }
motion = { rotation_rad = { rate = 0.1 } }
[controller]
kind = "c1"
k1 = 1.0
k2 = 2.0
[controller.attitude]
k3 = 5.0
k4 = 2.0
limits = { min_vertical_m_s2 = 2.9, max_tilt_rad = 0.6, max_m_s2 = 30.0 }
attitude_filter = { natural_frequency_rad_s = 30.0, damping = 1.0 }
[avoidance]
safety_radius_m = 0.3
inner_radius_m = 0.775
outer_radius_m = 2.236
[sensing]
radius_m = 10.0
[expect]
final_position_error_m = 0.2
final_heading_error_rad = 0.05
"#;

fn scenario() -> Scenario {
    // Parsed without validation: c1 runs no groups.
    toml::from_str(SCENARIO).unwrap()
}

fn state(id: u32, position: [f64; 3]) -> VehicleState {
    VehicleState {
        position,
        attitude: [1.0, 0.0, 0.0, 0.0],
        id,
        ..VehicleState::default()
    }
}

/// Vehicle 1 at `own` at time `t`, with the beacon `leader` of vehicle 0 if any.
fn perceive(t: f64, own: [f64; 3], leader: Option<&Beacon>) -> Perception {
    let mut p = Perception::with_capacity(1);
    let header = FrameHeader {
        tick: 0,
        sim_time_ns: (t * 1e9).round() as u64,
        flags: 0,
    };
    let sensing = Sensing {
        id: 1,
        radius_m: 10.0,
        velocity: true,
    };
    let frame = [state(0, [0.0; 3]), state(1, own)];
    sensing.perceive(&header, &frame, &mut p).unwrap();
    sensing.perceive_leader(leader, &mut p);
    p
}

fn beacon(t: f64, position: [f64; 3]) -> Beacon {
    Beacon {
        tick: 0,
        sim_time_ns: (t * 1e9).round() as u64,
        position,
        velocity: [0.5, -0.2, 0.1],
        acceleration: [0.2, 0.0, -0.4],
        heading: [0.2, 0.1, 0.01],
        leader: 0,
        recipient: Beacon::EVERY,
    }
}

#[test]
fn only_followers_get_a_follower_reference() {
    let s = scenario();
    assert!(FollowerTrajectory::for_vehicle(&s, 0).is_none());
    assert!(FollowerTrajectory::for_vehicle(&s, 3).is_none());
    // Vehicle 4 follows the leader of group 1 (of 2): it falls back on that plan.
    assert_eq!(
        FollowerTrajectory::for_vehicle(&s, 4).unwrap().planned,
        ReferenceTrajectory::for_vehicle(&s.reference, 1, 2, s.seed)
    );
    assert_eq!(FollowerTrajectory::for_vehicle(&s, 2).unwrap().offset, {
        let angle = std::f64::consts::PI;
        [3.0 * angle.sin(), 3.0 * angle.cos(), 0.0]
    });
}

#[test]
fn in_range_the_reference_rides_on_the_predicted_leader() {
    let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
    let (t, tau) = (4.0, 0.01);
    let b = beacon(t - tau, [10.0, 2.0, -3.0]);
    let link = f.update(&perceive(t, [12.0, 1.0, -3.0], Some(&b)));
    assert_eq!(link, LeaderLink::IN_RANGE);
    let r = f.at(t);
    // L_F(t) = R_z(0.1 t)[0, 3, 0]: [−3 sin 0.4, 3 cos 0.4, 0].
    let (sin, cos) = (0.1 * t).sin_cos();
    let l = Vector3::new(-3.0 * sin, 3.0 * cos, 0.0);
    let dl = 0.1 * Vector3::new(-3.0 * cos, -3.0 * sin, 0.0);
    let [p, v, a] = [b.position, b.velocity, b.acceleration].map(Vector3::from);
    let p_now = p + tau * v + 0.5 * tau * tau * a;
    assert!((r.position - (p_now + l)).norm() < 1e-12);
    assert!((r.velocity - (v + tau * a + dl)).norm() < 1e-12);
    assert!((r.acceleration - (a - 0.01 * l)).norm() < 1e-12);
    let heading = 0.2 + tau * 0.1 + 0.5 * tau * tau * 0.01;
    assert!((r.heading - heading).abs() < 1e-15, "the leader's heading");
    assert!((r.heading_rate - (0.1 + tau * 0.01)).abs() < 1e-15);
}

#[test]
fn out_of_range_the_last_leader_position_is_held() {
    let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
    let b = beacon(1.0, [0.0, 0.0, -3.0]);
    f.update(&perceive(1.0, [1.0, 0.0, -3.0], Some(&b)));
    let far = beacon(2.0, [30.0, 0.0, -3.0]);
    let link = f.update(&perceive(2.0, [1.0, 0.0, -3.0], Some(&far)));
    assert_eq!(link, LeaderLink::HELD, "a beacon from 29 m is not received");
    assert_eq!((f.link(), f.last_seen_s), (link, Some(1.0)));
    let r = f.at(2.0);
    let [l, dl, ddl] = f.motion.offset_at(f.offset, 2.0).map(Vector3::from);
    assert!((r.position - (Vector3::new(0.0, 0.0, -3.0) + l)).norm() < 1e-12);
    assert!(
        (r.velocity - dl).norm() < 1e-12,
        "a held leader does not move"
    );
    assert!((r.acceleration - ddl).norm() < 1e-12);
    assert_eq!((r.heading, r.heading_rate), (0.2, 0.0));
}

#[test]
fn a_leader_lost_for_longer_than_the_hold_is_sought_on_its_plan() {
    let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
    let b = beacon(1.0, [0.0, 0.0, -3.0]);
    f.update(&perceive(1.0, [1.0, 0.0, -3.0], Some(&b)));
    let t = 1.0 + HOLD_S;
    assert_eq!(
        f.update(&perceive(t, [1.0, 0.0, -3.0], None)),
        LeaderLink::HELD
    );
    let leader = f.planned.at(t);
    // Group 0's leader: the goal [15, 2, −4] plus its slot on the 5 m square.
    assert!((leader.position - Vector3::new(15.0, 7.0, -4.0)).norm() < 1e-12);
    let [l, dl, ddl] = f.motion.offset_at(f.offset, t).map(Vector3::from);
    let r = f.at(t);
    assert!((r.position - (leader.position + l)).norm() < 1e-12);
    assert!((r.velocity - (leader.velocity + dl)).norm() < 1e-12);
    assert!((r.acceleration - (leader.acceleration + ddl)).norm() < 1e-12);
    assert_eq!(r.heading, leader.heading);
}

#[test]
fn a_leader_never_seen_leaves_the_follower_where_it_stands() {
    let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
    let link = f.update(&perceive(0.0, [1.5, 0.0, 0.0], None));
    assert_eq!(link, LeaderLink::NEVER_SEEN);
    assert!((f.at(0.0).position - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-12);
    assert_eq!(f.at(0.0).heading, 0.0, "its own heading");
    // Moved away, it still waits at its first place: the hold point stays.
    f.update(&perceive(1.0, [4.0, 2.0, 0.0], None));
    let [l0, ..] = f.motion.offset_at(f.offset, 0.0).map(Vector3::from);
    let [l1, ..] = f.motion.offset_at(f.offset, 1.0).map(Vector3::from);
    let anchor = Vector3::new(1.5, 0.0, 0.0) - l0;
    assert!((f.at(1.0).position - (anchor + l1)).norm() < 1e-12);
}
