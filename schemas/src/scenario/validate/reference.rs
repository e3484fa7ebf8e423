//! `[reference]`: paths and signals in range, one offset per vehicle (or per group), and
//! formation motions whose scale stays positive.

use super::fleet::check_random_fit;
use super::{Checker, OFFSET_M, PHASE_RAD, POSITION_M, Range, SignalRanges};
use crate::scenario::{FormationMotion, FormationSpec, PathSpec, Scenario};

/// Frequency of any sine of a reference, rad/s (1000 s period to 16 Hz).
const FREQUENCY_RAD_S: Range = Range::new(0.0, 100.0, "rad/s");
/// `reference.path.radius_m` of a helix.
const HELIX_RADIUS_M: Range = Range::new(0.0, 1e3, "m");
/// `reference.path.angular_rate_rad_s` of a helix.
const HELIX_RATE_RAD_S: Range = Range::symmetric(10.0, "rad/s");
/// `reference.path.climb_rate_m_s` of a helix.
const CLIMB_RATE_M_S: Range = Range::symmetric(20.0, "m/s");
/// `reference.path.x`, `y`, `z`: a coordinate, m.
const PATH_AXIS: SignalRanges = SignalRanges {
    offset: POSITION_M,
    rate: Range::symmetric(50.0, "m/s"),
    amplitude: Range::symmetric(1e3, "m"),
    frequency: FREQUENCY_RAD_S,
};
/// `reference.heading` and `*.motion.rotation_rad`: an angle, rad.
const ANGLE: SignalRanges = SignalRanges {
    offset: PHASE_RAD,
    rate: Range::symmetric(10.0, "rad/s"),
    amplitude: PHASE_RAD,
    frequency: FREQUENCY_RAD_S,
};
/// `*.formation.area_m` of a random formation: each side of its rectangle, centred on the
/// base point, so that every offset is within `OFFSET_M`.
const FORMATION_AREA_M: Range = Range::new(0.0, 2e3, "m");
/// `*.formation.min_spacing_m` of a random formation.
const FORMATION_SPACING_M: Range = Range::new(0.01, 100.0, "m");
/// `*.motion.scale`: a factor.
const SCALE: SignalRanges = SignalRanges {
    offset: Range::new(0.0, 100.0, ""),
    rate: Range::symmetric(10.0, "1/s"),
    amplitude: Range::symmetric(100.0, ""),
    frequency: FREQUENCY_RAD_S,
};

pub(super) fn check_reference(c: &mut Checker, s: &Scenario) {
    let r = &s.reference;
    match &r.path {
        PathSpec::Goal { point_m } => {
            c.components("reference.path.point_m", point_m, POSITION_M);
        }
        PathSpec::Helix {
            centre_m,
            radius_m,
            angular_rate_rad_s,
            phase_rad,
            climb_rate_m_s,
        } => {
            c.components("reference.path.centre_m", centre_m, POSITION_M);
            c.range("reference.path.radius_m", *radius_m, HELIX_RADIUS_M);
            c.range(
                "reference.path.angular_rate_rad_s",
                *angular_rate_rad_s,
                HELIX_RATE_RAD_S,
            );
            c.range("reference.path.phase_rad", *phase_rad, PHASE_RAD);
            c.range(
                "reference.path.climb_rate_m_s",
                *climb_rate_m_s,
                CLIMB_RATE_M_S,
            );
        }
        PathSpec::Axes { x, y, z } => {
            c.signal("reference.path.x", x, &PATH_AXIS);
            c.signal("reference.path.y", y, &PATH_AXIS);
            c.signal("reference.path.z", z, &PATH_AXIS);
        }
    }
    c.signal("reference.heading", &r.heading, &ANGLE);
    let (count, counted) = if s.fleet.groups.is_empty() {
        (s.fleet.count, "fleet.count is")
    } else {
        (s.fleet.groups.len(), "fleet.groups has")
    };
    let safety = s.avoidance.safety_radius_m;
    check_formation(
        c,
        "reference.formation",
        &r.formation,
        Some((count, counted)),
        safety,
    );
    check_random_placement(c, "reference.formation", &r.formation, count, s.seed);
    check_motion(c, "reference.motion", &r.motion, s.timing.duration_s);
}

/// `expected`: how many offsets are needed, and what counts them (for the message);
/// `safety_m` the safety radius, which a random formation's spacing must exceed.
pub(super) fn check_formation(
    c: &mut Checker,
    key: &str,
    f: &FormationSpec,
    expected: Option<(usize, &str)>,
    safety_m: f64,
) {
    match f {
        FormationSpec::Ellipse { semi_x_m, semi_y_m } => {
            c.range(&format!("{key}.semi_x_m"), *semi_x_m, OFFSET_M);
            c.range(&format!("{key}.semi_y_m"), *semi_y_m, OFFSET_M);
        }
        FormationSpec::Offsets { offsets_m } => {
            match expected {
                Some((count, counted)) if offsets_m.len() != count => c.fail(
                    format!("{key}.offsets_m"),
                    format!("has {} offsets but {counted} {count}", offsets_m.len()),
                ),
                _ => {}
            }
            for (i, o) in offsets_m.iter().enumerate() {
                c.components(&format!("{key}.offsets_m.{i}"), o, OFFSET_M);
            }
        }
        FormationSpec::Random {
            area_m,
            min_spacing_m,
            ..
        } => {
            c.components(&format!("{key}.area_m"), area_m, FORMATION_AREA_M);
            let key = format!("{key}.min_spacing_m");
            if c.range(&key, *min_spacing_m, FORMATION_SPACING_M) && *min_spacing_m <= safety_m {
                c.fail(
                    key,
                    format!(
                        "{min_spacing_m} m is not above the safety radius {safety_m} m: vehicles would be asked to end inside it"
                    ),
                );
            }
        }
    }
}

/// A random formation at `key`, its ranges already checked, places `count` offsets drawn
/// from `seed`; the other kinds place theirs by construction.
pub(super) fn check_random_placement(
    c: &mut Checker,
    key: &str,
    f: &FormationSpec,
    count: usize,
    seed: u64,
) {
    let FormationSpec::Random {
        area_m,
        min_spacing_m,
        clear_of_base,
    } = f
    else {
        return;
    };
    if c.problems.iter().any(|p| p.key.starts_with(key)) {
        return;
    }
    let spacing_key = format!("{key}.min_spacing_m");
    // The base point, kept clear, takes a place of its own.
    let points = count + usize::from(*clear_of_base);
    check_random_fit(c, &spacing_key, points, area_m, *min_spacing_m);
    if c.problems.iter().any(|p| p.key == spacing_key) {
        return;
    }
    let placed = f.random_offsets(count, seed).len();
    if placed < count {
        c.fail(
            key,
            format!(
                "random placement found room for {placed} of {count} offsets {min_spacing_m} m apart in {} m × {} m (hint: enlarge area_m or lower min_spacing_m; random placement rarely fills half the densest packing)",
                area_m[0], area_m[1]
            ),
        );
    }
}

/// The signals are in range and the scale stays positive over the run. A signal's extremes
/// lie within offset + rate·t ± Σ|amplitude|, checked at both ends of the run.
pub(super) fn check_motion(c: &mut Checker, key: &str, m: &FormationMotion, duration_s: f64) {
    c.signal(&format!("{key}.rotation_rad"), &m.rotation_rad, &ANGLE);
    c.signal(&format!("{key}.scale"), &m.scale, &SCALE);
    let ripple: f64 = m.scale.sines.iter().map(|s| s.amplitude.abs()).sum();
    let lowest = [0.0, duration_s.max(0.0)]
        .map(|t| m.scale.offset + m.scale.rate * t)
        .into_iter()
        .fold(f64::INFINITY, f64::min)
        - ripple;
    if lowest.is_finite() && lowest <= 0.0 {
        c.fail(
            format!("{key}.scale"),
            format!("may reach {lowest:.3} during the run; the scale must stay > 0"),
        );
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;
    use crate::scenario::fixtures::*;

    const ELLIPSE: &str = "formation = { kind = \"ellipse\", semi_x_m = 5.0, semi_y_m = 5.0 }";

    fn random_formation(area: &str, spacing: &str) -> String {
        let random = format!(
            "formation = {{ kind = \"random\", area_m = {area}, min_spacing_m = {spacing} }}"
        );
        C1_GOAL.replace(ELLIPSE, &random)
    }

    #[test]
    fn a_random_formation_is_seeded_spaced_centred_and_not_the_starts_draw() {
        let text = random_formation("[12.0, 8.0]", "2.5");
        let s = Scenario::parse(&text, "random.toml").unwrap();
        let offsets = |s: &Scenario| -> Vec<[f64; 3]> {
            (0..12)
                .map(|i| s.reference.formation.offset(i, 12, s.seed))
                .collect()
        };
        let drawn = offsets(&s);
        assert_eq!(drawn, offsets(&s), "the same seed, the same formation");
        for (i, a) in drawn.iter().enumerate() {
            assert!(
                a[0].abs() <= 6.0 && a[1].abs() <= 4.0 && a[2] == 0.0,
                "centred on the base point: {a:?}"
            );
            for b in &drawn[i + 1..] {
                assert!((a[0] - b[0]).hypot(a[1] - b[1]) >= 2.5);
            }
        }
        let other = Scenario::parse(&text.replace("seed = 1", "seed = 2"), "random.toml").unwrap();
        assert_ne!(drawn, offsets(&other), "another seed, another formation");
        // Random starts over the same rectangle draw from another stream.
        let starts = crate::scenario::fleet::random_starts(
            &[12.0, 8.0],
            &[-6.0, -4.0, 0.0],
            2.5,
            12,
            s.seed,
        );
        assert_ne!(starts, drawn);
    }

    #[test]
    fn a_random_formation_out_of_range_or_too_tight_is_located() {
        let text = random_formation("[12.0, 2500.0]", "0.2");
        let p = problems(&text);
        let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(
            keys,
            [
                "reference.formation.area_m.1",
                "reference.formation.min_spacing_m"
            ],
            "{p:?}"
        );
        assert!(p[0].message.contains("[0, 2000] m"), "{}", p[0].message);
        assert!(
            p[1].message.contains("safety radius 0.3 m"),
            "{}",
            p[1].message
        );
        let line = text.lines().position(|l| l.contains("\"random\"")).unwrap() + 1;
        assert!(
            p.iter().all(|p| p.location.map(|(l, _)| l) == Some(line)),
            "{p:?}"
        );
    }

    #[test]
    fn a_random_formation_that_cannot_fit_is_refused_with_a_hint() {
        // Twelve 1.5 m apart in 2 m × 2 m: the densest packing holds 6.
        let p = problems(&random_formation("[2.0, 2.0]", "1.5"));
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference.formation.min_spacing_m");
        assert!(
            p[0].message.contains("densest packing holds 6"),
            "{}",
            p[0].message
        );
        // 4 m × 4 m passes the packing bound but random placement finds no room.
        let p = problems(&random_formation("[4.0, 4.0]", "1.5"));
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference.formation");
        assert!(p[0].message.contains("found room for"), "{}", p[0].message);
    }

    #[test]
    fn groups_draw_their_random_follower_formations_apart() {
        let text = grouped().replace(
            "[reference.followers.formation]\nkind = \"ellipse\"\nsemi_x_m = 3.0\nsemi_y_m = 3.0",
            "[reference.followers.formation]\nkind = \"random\"\narea_m = [6.0, 6.0]\nmin_spacing_m = 1.5\nclear_of_base = true",
        );
        // c1-goal refuses groups (only c4 and c5 fly them); nothing else is wrong.
        assert_eq!(group_problems(&text), []);
        let s = unvalidated(&text);
        let followers = s.reference.followers.as_ref().unwrap();
        let shape = |g: usize| -> Vec<[f64; 3]> {
            let group = &s.fleet.groups[g];
            (0..group.followers.len())
                .map(|k| followers.offset(g, group, k, s.seed))
                .collect()
        };
        assert_ne!(shape(0), shape(1), "each group its own draw");
        assert_ne!(shape(1), shape(2));
        // Kept clear of the leader at the base point: every follower 1.5 m from it.
        let near = (0..3)
            .flat_map(shape)
            .map(|o| o[0].hypot(o[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(near >= 1.5, "{near}");
        let leaders: Vec<[f64; 3]> = s.reference.formation.random_offsets(3, s.seed);
        assert!(leaders.is_empty(), "the leaders' ellipse is not random");
        // Too many followers for the area: refused once, at the shared formation.
        let p = group_problems(&text.replace("area_m = [6.0, 6.0]", "area_m = [0.5, 0.5]"));
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "reference.followers.formation.min_spacing_m");
    }
}
