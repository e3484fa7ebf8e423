//! A follower's reference in the leader–follower formation of thesis §4.6:
//! p_FLdij(t) = p_Li(t) + L_FLdij(t) (Control Objective 4.5), with the follower's heading
//! reference.
//!
//! Where the leader's state comes from. The thesis assumes each follower knows p_Li; this
//! build gives it only what the sensing layer perceives: the leader is found among the
//! [`Perception::neighbours`], so it is known only while it is inside the sensing radius
//! (p_L = p_F − p_FL, v_L = v_F − v_FL with the perceived relative position and velocity).
//! A leader beacon over the runtime, which would remove the range limit, is a later step.
//!
//! - In range: p_Fd = p_L + L_F, ṗ_Fd = v_L + L̇_F, p̈_Fd = L̈_F. The leader's
//!   acceleration is not perceived (neighbours carry no acceleration, and a finite
//!   difference of perceived velocities is what DESIGN.md rules out), so p̈_L is left out
//!   of p̈_Fd: it enters the follower's loop as a bounded disturbance that vanishes once
//!   the leader has settled on its goal or moves at constant velocity.
//! - Out of range: the follower holds the last perceived leader position, as if the
//!   leader had stopped there (p_Fd = p_L,held + L_F, ṗ_Fd = L̇_F), and
//!   [`LeaderContact::Held`] says so, with the time of the last sighting, so the
//!   controller can put it in its telemetry.
//! - Never seen: the held position is chosen so that p_Fd is where the follower stood
//!   when it first looked, i.e. it waits in place.
//!
//! Heading: the sensing layer perceives neighbours' positions and velocities, not their
//! attitudes, so ψ_L is not measured; the follower takes the leader's reference heading
//! ψ_d(t) from the scenario, which ψ_L tracks (4.170). On point-mass vehicles (the
//! vehicles of §4.6) the heading is not controlled at all.

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{FormationMotion, Role, Signal};

use crate::reference::ReferencePoint;
use crate::sensing::Perception;

/// Whether the leader was perceived at the last update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeaderContact {
    /// Inside the sensing radius at this tick.
    InRange,
    /// Out of range; the last sighting, at `since_s`, is held.
    Held { since_s: f64 },
    /// Not perceived yet; the follower waits where it stood.
    NeverSeen,
}

/// One follower's reference: its leader, its offset L⁰_F and how that offset moves.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerTrajectory {
    leader: u32,
    offset: [f64; 3],
    motion: FormationMotion,
    heading: Signal,
    /// Leader position and velocity as last perceived (velocity zeroed while held).
    leader_position: Vector3<f64>,
    leader_velocity: Vector3<f64>,
    contact: LeaderContact,
    last_seen_s: Option<f64>,
}

impl FollowerTrajectory {
    /// The reference of vehicle `index` of a validated `scenario`; `None` unless it is a
    /// follower.
    pub fn for_vehicle(scenario: &Scenario, index: usize) -> Option<Self> {
        let (g, Role::Follower(k)) = scenario.role(index)? else {
            return None;
        };
        let group = &scenario.fleet.groups[g];
        let followers = scenario.reference.followers.as_ref()?;
        Some(FollowerTrajectory {
            leader: group.leader as u32,
            offset: followers.formation.offset(k, group.followers.len()),
            motion: followers.motion.clone(),
            heading: scenario.reference.heading.clone(),
            leader_position: Vector3::zeros(),
            leader_velocity: Vector3::zeros(),
            contact: LeaderContact::NeverSeen,
            last_seen_s: None,
        })
    }

    /// The leader's vehicle id.
    pub fn leader(&self) -> u32 {
        self.leader
    }

    /// Takes in what `perception` shows of the leader; returns the contact it gives.
    pub fn update(&mut self, perception: &Perception) -> LeaderContact {
        let own = &perception.own;
        let sighting = perception.neighbours.iter().find(|n| n.id == self.leader);
        self.contact = match (sighting, self.last_seen_s) {
            (Some(n), _) => {
                // p_FL = p_F − p_L, v_FL = v_F − v_L (sensing.rs).
                self.leader_position = own.position - n.relative_position;
                self.leader_velocity = match (own.velocity, n.relative_velocity) {
                    (Some(v), Some(v_rel)) => v - v_rel,
                    _ => Vector3::zeros(),
                };
                self.last_seen_s = Some(perception.time_s);
                LeaderContact::InRange
            }
            (None, Some(since_s)) => {
                self.leader_velocity = Vector3::zeros();
                LeaderContact::Held { since_s }
            }
            (None, None) => {
                let [l, ..] = self.motion.offset_at(self.offset, perception.time_s);
                self.leader_position = own.position - Vector3::from(l);
                self.leader_velocity = Vector3::zeros();
                LeaderContact::NeverSeen
            }
        };
        self.contact
    }

    /// The contact of the last [`update`](Self::update).
    pub fn contact(&self) -> LeaderContact {
        self.contact
    }

    /// p_Fd, ṗ_Fd, p̈_Fd (without p̈_L, see the module doc) and the heading reference at
    /// `t`, from the leader state of the last update.
    pub fn at(&self, t: f64) -> ReferencePoint {
        let [l, dl, ddl] = self.motion.offset_at(self.offset, t).map(Vector3::from);
        let [heading, heading_rate, heading_acceleration] = self.heading.derivatives(t);
        ReferencePoint {
            position: self.leader_position + l,
            velocity: self.leader_velocity + dl,
            acceleration: ddl,
            heading,
            heading_rate,
            heading_acceleration,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensing::Sensing;
    use swarm_schemas::wire::{FrameHeader, VehicleState};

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
        // Parsed without validation: no controller of this build runs groups yet.
        toml::from_str(SCENARIO).unwrap()
    }

    fn state(id: u32, position: [f64; 3], velocity: [f64; 3]) -> VehicleState {
        VehicleState {
            position,
            velocity,
            attitude: [1.0, 0.0, 0.0, 0.0],
            id,
            ..VehicleState::default()
        }
    }

    fn perceive(id: u32, radius_m: f64, t: f64, frame: &[VehicleState]) -> Perception {
        let mut p = Perception::with_capacity(frame.len());
        let header = FrameHeader {
            tick: 0,
            sim_time_ns: (t * 1e9) as u64,
            flags: 0,
        };
        Sensing {
            id,
            radius_m,
            velocity: true,
        }
        .perceive(&header, frame, &mut p)
        .unwrap();
        p
    }

    #[test]
    fn only_followers_get_a_follower_reference() {
        let s = scenario();
        assert!(FollowerTrajectory::for_vehicle(&s, 0).is_none());
        assert!(FollowerTrajectory::for_vehicle(&s, 3).is_none());
        assert_eq!(FollowerTrajectory::for_vehicle(&s, 4).unwrap().leader(), 3);
        assert_eq!(FollowerTrajectory::for_vehicle(&s, 2).unwrap().offset, {
            let angle = std::f64::consts::PI;
            [3.0 * angle.sin(), 3.0 * angle.cos(), 0.0]
        });
    }

    #[test]
    fn in_range_the_reference_rides_on_the_perceived_leader() {
        let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
        let t = 4.0;
        let frame = [
            state(0, [10.0, 2.0, -3.0], [0.5, -0.2, 0.1]),
            state(1, [12.0, 1.0, -3.0], [0.0, 0.3, 0.0]),
        ];
        assert_eq!(
            f.update(&perceive(1, 10.0, t, &frame)),
            LeaderContact::InRange
        );
        let r = f.at(t);
        // L_F(t) = R_z(0.1 t)[0, 3, 0]: [−3 sin 0.4, 3 cos 0.4, 0].
        let (sin, cos) = (0.1 * t).sin_cos();
        let l = Vector3::new(-3.0 * sin, 3.0 * cos, 0.0);
        let dl = 0.1 * Vector3::new(-3.0 * cos, -3.0 * sin, 0.0);
        assert!((r.position - (Vector3::new(10.0, 2.0, -3.0) + l)).norm() < 1e-12);
        assert!((r.velocity - (Vector3::new(0.5, -0.2, 0.1) + dl)).norm() < 1e-12);
        assert!((r.acceleration + 0.01 * l).norm() < 1e-12);
        assert_eq!(r.heading, 0.2, "the leader's reference heading");
    }

    #[test]
    fn out_of_range_the_last_leader_position_is_held() {
        let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
        let near = [
            state(0, [0.0, 0.0, -3.0], [1.0, 0.0, 0.0]),
            state(1, [1.0, 0.0, -3.0], [0.0, 0.0, 0.0]),
        ];
        f.update(&perceive(1, 10.0, 1.0, &near));
        let far = [
            state(0, [30.0, 0.0, -3.0], [1.0, 0.0, 0.0]),
            state(1, [1.0, 0.0, -3.0], [0.0, 0.0, 0.0]),
        ];
        let contact = f.update(&perceive(1, 10.0, 2.0, &far));
        assert_eq!(contact, LeaderContact::Held { since_s: 1.0 });
        assert_eq!(f.contact(), contact);
        let r = f.at(2.0);
        let [l, dl, _] = f.motion.offset_at(f.offset, 2.0).map(Vector3::from);
        assert!((r.position - (Vector3::new(0.0, 0.0, -3.0) + l)).norm() < 1e-12);
        assert!(
            (r.velocity - dl).norm() < 1e-12,
            "a held leader does not move"
        );
    }

    #[test]
    fn a_leader_never_seen_leaves_the_follower_where_it_stands() {
        let mut f = FollowerTrajectory::for_vehicle(&scenario(), 1).unwrap();
        let frame = [
            state(0, [40.0, 0.0, 0.0], [0.0; 3]),
            state(1, [1.5, 0.0, 0.0], [0.0; 3]),
        ];
        assert_eq!(
            f.update(&perceive(1, 10.0, 0.0, &frame)),
            LeaderContact::NeverSeen
        );
        assert!((f.at(0.0).position - Vector3::new(1.5, 0.0, 0.0)).norm() < 1e-12);
    }
}
