//! Leader–follower groups (`fleet.groups`, `reference.followers`): run only by c4 and c5,
//! every vehicle in exactly one group, the followers' offsets fitting their groups, and a
//! control period the leaders' beacons can keep up with.

use super::Checker;
use super::reference::{check_formation, check_motion, check_random_placement};
use crate::scenario::leader_follower::followers_seed;
use crate::scenario::{FormationSpec, Scenario};

pub(super) fn check_groups(c: &mut Checker, s: &Scenario) {
    let groups = &s.fleet.groups;
    let followers = &s.reference.followers;
    if groups.is_empty() {
        if followers.is_some() {
            c.fail(
                "reference.followers",
                "needs leader–follower groups in fleet.groups",
            );
        }
        return;
    }
    // Only Controllers 4 and 5 (thesis §4.5, §4.6) run groups; refuse rather than
    // silently fly a virtual structure.
    if !s.controller.leader_follower() {
        c.fail(
            "fleet.groups",
            format!(
                "are not run by controller `{}`: only c4 and c5 have a leader–follower mode",
                s.controller.name()
            ),
        );
    }
    let mut seen: Vec<Option<usize>> = vec![None; s.fleet.count];
    for (g, group) in groups.iter().enumerate() {
        if group.followers.is_empty() {
            c.fail(
                format!("fleet.groups.{g}.followers"),
                "must name at least one follower",
            );
        }
        let members = std::iter::once(("leader".to_owned(), group.leader)).chain(
            group
                .followers
                .iter()
                .enumerate()
                .map(|(k, &v)| (format!("followers.{k}"), v)),
        );
        for (at, v) in members {
            let key = format!("fleet.groups.{g}.{at}");
            match seen.get_mut(v) {
                None => c.fail(
                    key,
                    format!(
                        "vehicle {v} does not exist (fleet.count is {})",
                        s.fleet.count
                    ),
                ),
                Some(Some(other)) => c.fail(
                    key,
                    format!(
                        "vehicle {v} is already in group {other}; each vehicle belongs to one group"
                    ),
                ),
                Some(slot) => *slot = Some(g),
            }
        }
    }
    if let Some(missing) = seen.iter().position(Option::is_none) {
        c.fail(
            "fleet.groups",
            format!("leaves vehicle {missing} in no group; every vehicle must lead or follow"),
        );
    }
    let Some(f) = followers else {
        c.fail(
            "reference",
            "needs `reference.followers` (the followers' offsets) with fleet.groups",
        );
        return;
    };
    let safety = s.avoidance.safety_radius_m;
    check_formation(
        c,
        "reference.followers.formation",
        &f.formation,
        None,
        safety,
    );
    // A shared formation that fits no group is reported once, at the first misfit.
    let mut shared_misfit = false;
    for (g, group) in groups.iter().enumerate() {
        let (key, formation) = match &group.formation {
            Some(own) => {
                let key = format!("fleet.groups.{g}.formation");
                check_formation(c, &key, own, None, safety);
                (key, own)
            }
            None if shared_misfit => continue,
            None => ("reference.followers.formation".to_owned(), &f.formation),
        };
        if let FormationSpec::Offsets { offsets_m } = formation
            && offsets_m.len() != group.followers.len()
        {
            shared_misfit |= group.formation.is_none();
            c.fail(
                format!("{key}.offsets_m"),
                format!(
                    "has {} offsets but group {g} has {} followers",
                    offsets_m.len(),
                    group.followers.len()
                ),
            );
        }
        // Each group draws its own; a shared formation that fails is reported once.
        let (count, seed) = (group.followers.len(), followers_seed(s.seed, g));
        check_random_placement(c, &key, formation, count, seed);
    }
    check_motion(
        c,
        "reference.followers.motion",
        &f.motion,
        s.timing.duration_s,
    );
}

/// Controllers 4 and 5: groups named, beacons fresh.
pub(super) fn check_leader_follower(c: &mut Checker, s: &Scenario) {
    if s.fleet.groups.is_empty() {
        c.fail(
            "fleet.groups",
            format!(
                "must name the leader–follower groups for {}",
                s.controller.name()
            ),
        );
    }
    let period = s.timing.control_period_s;
    if period > 0.5 * crate::wire::Beacon::MAX_AGE_S {
        c.fail(
            "timing.control_period_s",
            format!(
                "must be at most {} s with leader–follower groups: a follower uses its leader's beacon of the previous tick, and one older than {} s counts as lost",
                0.5 * crate::wire::Beacon::MAX_AGE_S,
                crate::wire::Beacon::MAX_AGE_S
            ),
        );
    }
}

#[cfg(test)]
mod tests;
