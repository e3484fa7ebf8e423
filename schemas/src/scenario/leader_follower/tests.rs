use super::*;
use crate::scenario::fixtures::*;
use crate::scenario::{Scenario, Sine};

#[test]
fn moving_offsets_have_exact_derivatives() {
    let motion = FormationMotion {
        rotation_rad: Signal {
            offset: 0.3,
            rate: 0.1,
            sines: vec![Sine {
                amplitude: 0.2,
                frequency_rad_s: 0.7,
                phase_rad: 0.1,
            }],
        },
        scale: Signal {
            offset: 1.0,
            rate: 0.05,
            sines: vec![Sine {
                amplitude: 0.1,
                frequency_rad_s: 1.3,
                phase_rad: 0.0,
            }],
        },
    };
    let base = [3.0, -1.0, 0.5];
    let h = 1e-4;
    for t in [0.0, 1.7, 12.0] {
        let [l, dl, ddl] = motion.offset_at(base, t);
        let [lp, dlp, _] = motion.offset_at(base, t + h);
        let [lm, dlm, _] = motion.offset_at(base, t - h);
        for k in 0..3 {
            assert!(
                ((lp[k] - lm[k]) / (2.0 * h) - dl[k]).abs() < 1e-6,
                "L̇ at {t}"
            );
            assert!(
                ((dlp[k] - dlm[k]) / (2.0 * h) - ddl[k]).abs() < 1e-6,
                "L̈ at {t}"
            );
        }
        // A rotation keeps the horizontal length, the scale multiplies it.
        let horizontal = l[0].hypot(l[1]) / motion.scale.value(t);
        assert!((horizontal - base[0].hypot(base[1])).abs() < 1e-12);
        assert!((l[2] - motion.scale.value(t) * base[2]).abs() < 1e-12);
    }
}

#[test]
fn default_motion_is_the_fixed_offset() {
    let [l, dl, ddl] = FormationMotion::default().offset_at([1.0, 2.0, 3.0], 5.0);
    assert_eq!(l, [1.0, 2.0, 3.0]);
    assert_eq!(dl, [0.0; 3]);
    assert_eq!(ddl, [0.0; 3]);
}

#[test]
fn groups_and_obstacles_parse_into_roles_and_cylinders() {
    let s = unvalidated(&grouped());
    assert_eq!(s.fleet.groups.len(), 3);
    assert_eq!(s.fleet.groups[1].followers, [5, 6, 7]);
    assert_eq!(s.role(4), Some((1, Role::Leader)));
    assert_eq!(s.role(10), Some((2, Role::Follower(1))));
    assert_eq!(s.reference.motion.rotation_rad.rate, 0.1);
    assert_eq!(s.reference.motion.scale.offset, 1.0, "scale defaults to 1");
    let followers = s.reference.followers.as_ref().unwrap();
    assert_eq!(followers.motion.scale.rate, 0.01);
    let cylinders = s.cylinders();
    assert_eq!(cylinders.len(), 37);
    assert_eq!(cylinders[0].centre_m, [20.0, 20.0]);
    assert_eq!(cylinders[1].centre_m, [30.0, 0.0]);
    assert_eq!(
        cylinders,
        unvalidated(&grouped()).cylinders(),
        "same file, same draw"
    );
}

#[test]
fn scenarios_without_groups_or_obstacles_keep_their_meaning() {
    let s = Scenario::parse(C1_GOAL, "c1-goal.toml").unwrap();
    assert!(s.fleet.groups.is_empty() && s.obstacles.is_empty());
    assert_eq!(s.role(0), None);
    assert_eq!(s.reference.motion, FormationMotion::default());
}

#[test]
fn c5_goal_reads_the_thesis_groups() {
    let s = Scenario::parse(C5_GOAL, "c5-goal.toml").unwrap();
    assert_eq!(s.fleet.count, 16);
    assert_eq!(s.fleet.groups.len(), 4);
    // Group i stands in column x = 1.5 i, its leader at y = 0 (4.191).
    for (i, group) in s.fleet.groups.iter().enumerate() {
        assert_eq!(
            s.start_positions()[group.leader],
            [1.5 * i as f64, 0.0, 0.0]
        );
        for (j, &f) in group.followers.iter().enumerate() {
            assert_eq!(s.role(f), Some((i, Role::Follower(j))));
            assert_eq!(s.start_positions()[f][0], 1.5 * i as f64);
        }
    }
}
