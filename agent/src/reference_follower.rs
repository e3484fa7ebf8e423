//! A follower's reference in the leader–follower formations of thesis §4.5 and §4.6:
//! p_Fd(t) = p_L(t) + L_F(t) (Control Objectives 4.4, 4.5), with the leader's heading.
//!
//! Where the leader's state comes from: its beacon (module `beacon`), which the sensing
//! layer passes on only from inside the sensing radius and while fresh
//! ([`Perception::leader`]). A beacon carries the leader's position, velocity, the
//! acceleration its last command produces (estimated from the thrust it applied) and its
//! heading reference as of the leader's last step, τ = t − t_b earlier
//! (one control period in lockstep); the follower predicts over τ with the acceleration
//! held, p_L = p_b + v_b τ + ½a_b τ², v_L = v_b + a_b τ, and likewise for the heading.
//!
//! - In range: p_Fd = p_L + L_F, ṗ_Fd = v_L + L̇_F, p̈_Fd = a_L + L̈_F, ψ_Fd = ψ_L with its
//!   rates: every derivative α̇_v needs, none differentiated numerically.
//! - Out of range (or the beacon lost): the follower holds the last leader position as
//!   if the leader had stopped there (ṗ_Fd = L̇_F, p̈_Fd = L̈_F) and the last heading, and
//!   [`LeaderLink::HELD`] says so. For [`HOLD_S`] it flies its reference about where the
//!   leader was last heard, which is where a leader that only strayed briefly comes back
//!   (the pull of the two-sided β acts only between vehicles that still perceive each
//!   other). After that it steers by where its leader should be, the leader's planned
//!   reference p_d + L_L(t) with its derivatives, which every agent knows from the
//!   mission as it knows L_F and ψ_d. Either alone does worse (docs/design-notes.md,
//!   "A follower that lost its leader").
//! - Never seen: the held position is fixed at the first look so that p_Fd is where the
//!   follower stood then, with its own heading: it waits there (circling it if the
//!   offset turns) until the leader's first beacon.

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::{FormationMotion, Role};
use swarm_schemas::wire::LeaderLink;

use crate::reference::{ReferencePoint, ReferenceTrajectory};
use crate::sensing::Perception;

/// How long a follower holds its lost leader's last position before it steers by the
/// leader's plan instead (module doc).
pub const HOLD_S: f64 = 2.0;

/// One follower's reference: its offset L⁰_F, how that offset moves, and its leader's
/// plan. (Which vehicle the leader is, the agent's beacon inbox knows.)
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerTrajectory {
    offset: [f64; 3],
    motion: FormationMotion,
    /// The leader's planned reference p_d + L_L(t).
    planned: ReferenceTrajectory,
    /// Leader position, velocity and acceleration now, as predicted from its last beacon
    /// (rates zeroed while held).
    leader_position: Vector3<f64>,
    leader_velocity: Vector3<f64>,
    leader_acceleration: Vector3<f64>,
    /// ψ_L, ψ̇_L, ψ̈_L likewise.
    heading: [f64; 3],
    link: LeaderLink,
    last_seen_s: Option<f64>,
    /// Whether an update has run (the never-seen hold point is fixed at the first).
    looked: bool,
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
            offset: followers.offset(g, group, k, scenario.seed),
            motion: followers.motion.clone(),
            planned: ReferenceTrajectory::for_vehicle(
                &scenario.reference,
                g,
                scenario.fleet.groups.len(),
                scenario.seed,
            ),
            leader_position: Vector3::zeros(),
            leader_velocity: Vector3::zeros(),
            leader_acceleration: Vector3::zeros(),
            heading: [0.0; 3],
            link: LeaderLink::NEVER_SEEN,
            last_seen_s: None,
            looked: false,
        })
    }

    /// Takes in what `perception` gives of the leader; returns the link it makes.
    pub fn update(&mut self, perception: &Perception) -> LeaderLink {
        self.link = match (perception.leader, self.last_seen_s) {
            (Some(b), _) => {
                let tau = perception.time_s - b.time_s;
                self.leader_position =
                    b.position + tau * b.velocity + 0.5 * tau * tau * b.acceleration;
                self.leader_velocity = b.velocity + tau * b.acceleration;
                self.leader_acceleration = b.acceleration;
                let [psi, rate, acceleration] = b.heading;
                self.heading = [
                    psi + tau * rate + 0.5 * tau * tau * acceleration,
                    rate + tau * acceleration,
                    acceleration,
                ];
                self.last_seen_s = Some(b.time_s);
                LeaderLink::IN_RANGE
            }
            (None, Some(since)) if perception.time_s - since < HOLD_S => {
                self.hold();
                LeaderLink::HELD
            }
            (None, Some(_)) => {
                let r = self.planned.at(perception.time_s);
                self.leader_position = r.position;
                self.leader_velocity = r.velocity;
                self.leader_acceleration = r.acceleration;
                self.heading = [r.heading, r.heading_rate, r.heading_acceleration];
                LeaderLink::HELD
            }
            (None, None) => {
                if !self.looked {
                    let [l, ..] = self.motion.offset_at(self.offset, perception.time_s);
                    self.leader_position = perception.own.position - Vector3::from(l);
                    self.heading[0] = perception.own.attitude.euler_angles().2;
                }
                self.hold();
                LeaderLink::NEVER_SEEN
            }
        };
        self.looked = true;
        self.link
    }

    /// The leader taken as stopped where it was last known.
    fn hold(&mut self) {
        self.leader_velocity = Vector3::zeros();
        self.leader_acceleration = Vector3::zeros();
        self.heading[1] = 0.0;
        self.heading[2] = 0.0;
    }

    /// The link of the last [`update`](Self::update).
    pub fn link(&self) -> LeaderLink {
        self.link
    }

    /// p_Fd, ṗ_Fd, p̈_Fd and the heading reference at `t`, from the leader state of the
    /// last update.
    pub fn at(&self, t: f64) -> ReferencePoint {
        let [l, dl, ddl] = self.motion.offset_at(self.offset, t).map(Vector3::from);
        let [heading, heading_rate, heading_acceleration] = self.heading;
        ReferencePoint {
            position: self.leader_position + l,
            velocity: self.leader_velocity + dl,
            acceleration: self.leader_acceleration + ddl,
            heading,
            heading_rate,
            heading_acceleration,
        }
    }
}

#[cfg(test)]
mod tests;
