//! How far a vehicle is from where it should be: its reference at a time (the formation's
//! trajectory, or in a leader–follower scenario its leader's position plus its offset) and
//! the position and heading error against it. The summary, the figures and the tests
//! measure tracking the same way through these.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use swarm_agent::control::attitude::heading_error;
use swarm_agent::reference::{ReferencePoint, ReferenceTrajectory};
use swarm_schemas::Scenario;
use swarm_schemas::scenario::Role;
use swarm_schemas::wire::VehicleState;

/// The reference of vehicle `index` at `time_s`. In a leader–follower scenario (thesis
/// §4.6) a leader's reference is p_d + L_L of its group and a follower's is its leader's
/// true position in `frame` plus L_F, with the heading ψ_d (module `reference_follower` of
/// the agent crate).
pub fn reference_at(
    scenario: &Scenario,
    time_s: f64,
    frame: &[VehicleState],
    index: usize,
) -> ReferencePoint {
    match scenario.role(index) {
        None => ReferenceTrajectory::for_vehicle(
            &scenario.reference,
            index,
            scenario.fleet.count,
            scenario.seed,
        )
        .at(time_s),
        Some((g, Role::Leader)) => ReferenceTrajectory::for_vehicle(
            &scenario.reference,
            g,
            scenario.fleet.groups.len(),
            scenario.seed,
        )
        .at(time_s),
        Some((g, Role::Follower(k))) => {
            let group = &scenario.fleet.groups[g];
            let followers = scenario.reference.followers.as_ref().expect("validated");
            let base = followers.offset(g, group, k, scenario.seed);
            let [l, ..] = followers.motion.offset_at(base, time_s);
            let leader = Vector3::from(frame[group.leader].position);
            let mut r = ReferenceTrajectory::for_vehicle(&scenario.reference, 0, 1, scenario.seed)
                .at(time_s);
            r.position = leader + Vector3::from(l);
            r
        }
    }
}

/// Position and heading error of `state` against its reference at `time_s`
/// ([`reference_at`]).
pub fn tracking_error(
    scenario: &Scenario,
    time_s: f64,
    frame: &[VehicleState],
    state: &VehicleState,
) -> (f64, f64) {
    let reference = reference_at(scenario, time_s, frame, state.id as usize);
    let [w, x, y, z] = state.attitude;
    let attitude = UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z));
    (
        (Vector3::from(state.position) - reference.position).norm(),
        heading_error(&attitude, reference.heading).abs(),
    )
}
