//! `[reference]`: paths and signals in range, one offset per vehicle (or per group), and
//! formation motions whose scale stays positive.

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
    check_formation(
        c,
        "reference.formation",
        &r.formation,
        Some((count, counted)),
    );
    check_motion(c, "reference.motion", &r.motion, s.timing.duration_s);
}

/// `expected`: how many offsets are needed, and what counts them (for the message).
pub(super) fn check_formation(
    c: &mut Checker,
    key: &str,
    f: &FormationSpec,
    expected: Option<(usize, &str)>,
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
