//! `[reference]`: finite paths and signals, one offset per vehicle (or per group), and
//! formation motions whose scale stays positive.

use super::Checker;
use crate::scenario::{FormationMotion, FormationSpec, PathSpec, Scenario};

pub(super) fn check_reference(c: &mut Checker, s: &Scenario) {
    let r = &s.reference;
    match &r.path {
        PathSpec::Goal { point_m } => {
            c.vector("reference.path.point_m", point_m);
        }
        PathSpec::Helix {
            centre_m,
            radius_m,
            angular_rate_rad_s,
            phase_rad,
            climb_rate_m_s,
        } => {
            c.vector("reference.path.centre_m", centre_m);
            if c.finite("reference.path.radius_m", *radius_m) && *radius_m < 0.0 {
                c.fail("reference.path.radius_m", "must be >= 0");
            }
            c.finite("reference.path.angular_rate_rad_s", *angular_rate_rad_s);
            c.finite("reference.path.phase_rad", *phase_rad);
            c.finite("reference.path.climb_rate_m_s", *climb_rate_m_s);
        }
        PathSpec::Axes { x, y, z } => {
            c.signal("reference.path.x", x);
            c.signal("reference.path.y", y);
            c.signal("reference.path.z", z);
        }
    }
    c.signal("reference.heading", &r.heading);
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
            c.finite(&format!("{key}.semi_x_m"), *semi_x_m);
            c.finite(&format!("{key}.semi_y_m"), *semi_y_m);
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
                c.vector(&format!("{key}.offsets_m.{i}"), o);
            }
        }
    }
}

/// The signals are finite and the scale stays positive over the run. A signal's extremes
/// lie within offset + rate·t ± Σ|amplitude|, checked at both ends of the run.
pub(super) fn check_motion(c: &mut Checker, key: &str, m: &FormationMotion, duration_s: f64) {
    c.signal(&format!("{key}.rotation_rad"), &m.rotation_rad);
    c.signal(&format!("{key}.scale"), &m.scale);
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
