//! `[reference]`: paths and signals in range, one offset per vehicle (or per group), and
//! formation motions whose scale stays positive.

use super::fleet::check_random_fit;
use super::{Checker, JITTER_M, OFFSET_M, PHASE_RAD, POSITION_M, Range, SignalRanges};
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
    check_jittered_goals(
        c,
        "reference.formation",
        &r.formation,
        count,
        s.seed,
        safety,
    );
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
        FormationSpec::Ellipse {
            semi_x_m,
            semi_y_m,
            jitter_m,
        } => {
            c.range(&format!("{key}.semi_x_m"), *semi_x_m, OFFSET_M);
            c.range(&format!("{key}.semi_y_m"), *semi_y_m, OFFSET_M);
            c.range(&format!("{key}.jitter_m"), *jitter_m, JITTER_M);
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

/// An ellipse formation at `key` whose offsets the seed moves (`jitter_m`), its ranges
/// already checked, keeps every two offsets beyond the safety radius `safety_m` with
/// `seed`'s draws (the ellipse alone is the file's own choice).
fn check_jittered_goals(
    c: &mut Checker,
    key: &str,
    f: &FormationSpec,
    count: usize,
    seed: u64,
    safety_m: f64,
) {
    let FormationSpec::Ellipse { jitter_m, .. } = f else {
        return;
    };
    if *jitter_m == 0.0 || c.problems.iter().any(|p| p.key.starts_with(key)) {
        return;
    }
    let offsets: Vec<[f64; 3]> = (0..count).map(|i| f.offset(i, count, seed)).collect();
    for (i, a) in offsets.iter().enumerate() {
        for (j, b) in offsets.iter().enumerate().skip(i + 1) {
            let d = (a[0] - b[0]).hypot(a[1] - b[1]);
            if d <= safety_m {
                c.fail(
                    format!("{key}.jitter_m"),
                    format!(
                        "moves the offsets of vehicles {i} and {j} to {d:.3} m apart with seed {seed}, inside the safety radius {safety_m} m (hint: a smaller jitter_m or a larger ellipse)"
                    ),
                );
                return;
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
mod tests;
