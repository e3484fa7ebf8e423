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
mod tests {
    use crate::scenario::Scenario;
    use crate::scenario::fixtures::*;

    #[test]
    fn a_consistent_grouped_scenario_is_refused_only_for_its_controller() {
        let p = problems(&grouped());
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "fleet.groups");
        assert!(p[0].message.contains("`c1`"), "{p:?}");
    }

    #[test]
    fn a_vehicle_in_two_groups_is_located() {
        let text = grouped().replace("followers = [5, 6, 7]", "followers = [5, 6, 3]");
        let p = group_problems(&text);
        let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(
            keys,
            ["fleet.groups.1.followers.2", "fleet.groups"],
            "{p:?}"
        );
        assert!(p[0].message.contains("already in group 0"), "{p:?}");
        assert!(p[1].message.contains("vehicle 7"), "{p:?}");
        let line = text.lines().position(|l| l.contains("[5, 6, 3]")).unwrap() + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
    }

    #[test]
    fn a_missing_vehicle_or_follower_table_is_reported() {
        let text = grouped().replace("followers = [9, 10, 11]", "followers = [9, 10, 12]");
        let p = group_problems(&text);
        assert_eq!(p[0].key, "fleet.groups.2.followers.2");
        assert!(p[0].message.contains("does not exist"), "{p:?}");
        let cut = grouped();
        let start = cut.find("[reference.followers.formation]").unwrap();
        let end = cut.find("[[obstacles]]").unwrap();
        let text = format!("{}{}", &cut[..start], &cut[end..]);
        let p = group_problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference");
        assert!(p[0].message.contains("reference.followers"));
    }

    #[test]
    fn group_offsets_count_groups_and_followers() {
        let text = grouped().replace(
            "[reference.followers.formation]\nkind = \"ellipse\"\nsemi_x_m = 3.0\nsemi_y_m = 3.0",
            "[reference.followers.formation]\nkind = \"offsets\"\noffsets_m = [[0.0, 3.0, 0.0], [2.6, -1.5, 0.0]]",
        );
        let p = group_problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference.followers.formation.offsets_m");
        assert!(p[0].message.contains("group 0 has 3 followers"), "{p:?}");
        // A group's own formation replaces the shared one, and must fit that group.
        let text = grouped().replace(
            "followers = [9, 10, 11]",
            "followers = [9, 10, 11], formation = { kind = \"offsets\", offsets_m = [[0.0, 3.0, 0.0]] }",
        );
        let p = group_problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "fleet.groups.2.formation.offsets_m");
        assert!(p[0].message.contains("group 2 has 3 followers"), "{p:?}");
    }

    #[test]
    fn a_scale_reaching_zero_is_rejected() {
        // c1-goal lasts 30 s: 1 − 0.05·30 < 0.
        let text = grouped().replace("rate = 0.01", "rate = -0.05");
        let p = group_problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference.followers.motion.scale");
        assert!(p[0].message.contains("> 0"), "{p:?}");
    }

    #[test]
    fn followers_without_groups_are_rejected() {
        let text = format!(
            "{C1_GOAL}\n[reference.followers.formation]\nkind = \"ellipse\"\nsemi_x_m = 1.0\nsemi_y_m = 1.0\n"
        );
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference.followers");
    }

    #[test]
    fn c4_needs_groups_a_beacon_paced_period_and_bounds_that_hold_the_truth() {
        Scenario::parse(C4_ONE_LEADER, "c4-one-leader.toml").expect("shipped file is valid");
        let keys =
            |text: &str| -> Vec<String> { problems(text).into_iter().map(|p| p.key).collect() };
        // A follower uses the previous tick's beacon, which must still be fresh.
        let slow = C4_ONE_LEADER.replace("control_period_s = 0.002", "control_period_s = 0.06");
        assert!(keys(&slow).contains(&"timing.control_period_s".to_owned()));
        // The truth's d_v reaches 1.5 + 0.2 on the z axis.
        let tight = C4_ONE_LEADER.replace(
            "max_velocity_disturbance_m_s2 = 3.0",
            "max_velocity_disturbance_m_s2 = 1.6",
        );
        let p = problems(&tight);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(
            p[0].key,
            "controller.adaptation.max_velocity_disturbance_m_s2"
        );
        assert!(p[0].message.contains("1.7"), "{p:?}");
        // The smallest true mass is 0.7·0.35 = 0.245 kg.
        let heavy = C4_ONE_LEADER.replace("min_mass_kg = 0.2", "min_mass_kg = 0.3");
        assert_eq!(keys(&heavy), ["controller.adaptation.min_mass_kg"]);
        let half = C4_ONE_LEADER.replace("min_mass_kg = 0.2\n", "");
        assert_eq!(keys(&half), ["controller.adaptation"]);
        let alone = C4_ONE_LEADER.replace(
            "groups = [{ leader = 0, followers = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12] }]",
            "",
        );
        assert!(keys(&alone).contains(&"fleet.groups".to_owned()));
    }
}
