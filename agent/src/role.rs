//! What a vehicle's place in the formation gives its controller: the reference it tracks
//! and, for a group leader, the beacon it owes its followers.
//!
//! - Virtual structure (no groups): p_d + L_i(t) (module `reference`).
//! - Leader of group g: p_d + L_Lg(t), the group's place among the groups (4.117); after
//!   each step it publishes a [`Beacon`] with its state, the acceleration of its command and
//!   heading reference.
//! - Follower: p_L + L_F(t) from its leader's beacon (module `reference_follower`).

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::Role;
use swarm_schemas::wire::{Beacon, LeaderLink};

use crate::reference::{ReferencePoint, ReferenceTrajectory};
use crate::reference_follower::FollowerTrajectory;
use crate::sensing::Perception;

/// The reference a vehicle tracks, by its role. Thesis (4.117)–(4.118).
#[derive(Debug, Clone, PartialEq)]
pub enum FormationReference {
    /// A place in a virtual structure, or a single vehicle's trajectory.
    Structure(ReferenceTrajectory),
    /// A group leader's place among the leaders; it publishes beacons.
    Leader(ReferenceTrajectory),
    /// Boxed: it carries the leader's plan as well as its own offset.
    Follower(Box<FollowerTrajectory>),
}

impl FormationReference {
    /// The reference of vehicle `id` of a validated `scenario`.
    pub fn for_vehicle(scenario: &Scenario, id: u32) -> Self {
        let index = id as usize;
        let groups = &scenario.fleet.groups;
        match scenario.role(index) {
            None => FormationReference::Structure(ReferenceTrajectory::for_vehicle(
                &scenario.reference,
                index,
                scenario.fleet.count,
                scenario.seed,
            )),
            Some((g, Role::Leader)) => {
                FormationReference::Leader(ReferenceTrajectory::for_vehicle(
                    &scenario.reference,
                    g,
                    groups.len(),
                    scenario.seed,
                ))
            }
            Some((_, Role::Follower(_))) => FormationReference::Follower(Box::new(
                FollowerTrajectory::for_vehicle(scenario, index)
                    .expect("validation: followers have a formation"),
            )),
        }
    }

    /// The reference at the time of `perception`, a follower's from the leader it gives.
    pub fn at(&mut self, perception: &Perception) -> ReferencePoint {
        match self {
            FormationReference::Structure(r) | FormationReference::Leader(r) => {
                r.at(perception.time_s)
            }
            FormationReference::Follower(f) => {
                f.update(perception);
                f.at(perception.time_s)
            }
        }
    }

    /// A follower's link to its leader at the last [`at`](Self::at);
    /// [`LeaderLink::NONE`] for the others.
    pub fn link(&self) -> LeaderLink {
        match self {
            FormationReference::Follower(f) => f.link(),
            _ => LeaderLink::NONE,
        }
    }

    /// A leader's beacon for the step of `perception`, with `reference` the reference of
    /// that step and `acceleration` the acceleration its command asks for; `None` unless
    /// this is a leader.
    pub fn beacon(
        &self,
        id: u32,
        perception: &Perception,
        reference: &ReferencePoint,
        acceleration: &Vector3<f64>,
    ) -> Option<Beacon> {
        let FormationReference::Leader(_) = self else {
            return None;
        };
        let own = &perception.own;
        Some(Beacon {
            tick: perception.tick,
            sim_time_ns: (perception.time_s * 1e9).round() as u64,
            position: own.position.into(),
            velocity: own
                .velocity
                .expect("leaders run with velocity sensing")
                .into(),
            acceleration: (*acceleration).into(),
            heading: [
                reference.heading,
                reference.heading_rate,
                reference.heading_acceleration,
            ],
            leader: id,
            recipient: Beacon::EVERY,
        })
    }
}
