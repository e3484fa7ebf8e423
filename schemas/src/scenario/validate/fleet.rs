//! `[fleet]`: a fleet the runtime is sized for, physical vehicle parameters, rotors that
//! can lift the vehicle, and starts that fill the layout outside each other's safety
//! radius.

use super::{Checker, GRAVITY};
use crate::scenario::{Scenario, StartLayout, VehicleModel};

/// Largest fleet the runtime is sized for.
pub const MAX_VEHICLES: usize = 256;

pub(super) fn check_fleet(c: &mut Checker, s: &Scenario) {
    let f = &s.fleet;
    if f.count == 0 || f.count > MAX_VEHICLES {
        c.fail(
            "fleet.count",
            format!("must be between 1 and {MAX_VEHICLES}, got {}", f.count),
        );
    }
    match &f.model {
        VehicleModel::Quadrotor(q) => {
            c.positive("fleet.model.mass_kg", q.mass_kg);
            for (i, inertia) in q.inertia_kg_m2.iter().enumerate() {
                c.positive(&format!("fleet.model.inertia_kg_m2.{i}"), *inertia);
            }
            c.positive("fleet.model.arm_length_m", q.arm_length_m);
            c.positive("fleet.model.thrust_coefficient", q.thrust_coefficient);
            c.positive("fleet.model.drag_coefficient", q.drag_coefficient);
            if let Some(r) = &q.rotor {
                let min_ok = c.finite("fleet.model.rotor.min_speed_rad_s", r.min_speed_rad_s);
                let max_ok = c.positive("fleet.model.rotor.max_speed_rad_s", r.max_speed_rad_s);
                if min_ok
                    && max_ok
                    && !(0.0 <= r.min_speed_rad_s && r.min_speed_rad_s < r.max_speed_rad_s)
                {
                    c.fail(
                        "fleet.model.rotor.min_speed_rad_s",
                        format!(
                            "must satisfy 0 <= min < max_speed_rad_s ({}), got {}",
                            r.max_speed_rad_s, r.min_speed_rad_s
                        ),
                    );
                }
                if c.finite("fleet.model.rotor.time_constant_s", r.time_constant_s)
                    && r.time_constant_s < 0.0
                {
                    c.fail("fleet.model.rotor.time_constant_s", "must be >= 0");
                }
                let max_thrust = 4.0 * q.thrust_coefficient * r.max_speed_rad_s.powi(2);
                if max_ok && max_thrust <= q.mass_kg * GRAVITY {
                    c.fail(
                        "fleet.model.rotor.max_speed_rad_s",
                        format!("gives at most {max_thrust:.3} N of thrust, less than the weight {:.3} N: the vehicle cannot hover", q.mass_kg * GRAVITY),
                    );
                }
            }
        }
        VehicleModel::PointMass(p) => {
            c.positive("fleet.model.mass_kg", p.mass_kg);
        }
    }
    match &f.start {
        StartLayout::Grid {
            rows,
            columns,
            spacing_m,
            origin_m,
        } => {
            if *rows == 0 || *columns == 0 {
                c.fail("fleet.start", "grid needs at least one row and one column");
            }
            c.positive("fleet.start.spacing_m", *spacing_m);
            c.vector("fleet.start.origin_m", origin_m);
        }
        StartLayout::Positions { positions_m } => {
            for (i, p) in positions_m.iter().enumerate() {
                c.vector(&format!("fleet.start.positions_m.{i}"), p);
            }
        }
    }
    if f.start.capacity() < f.count {
        c.fail(
            "fleet.start",
            format!(
                "places {} vehicles but fleet.count is {}",
                f.start.capacity(),
                f.count
            ),
        );
        return;
    }
    let starts: Vec<[f64; 3]> = (0..f.count).filter_map(|i| f.start.position(i)).collect();
    let safety = s.avoidance.safety_radius_m;
    'outer: for (i, a) in starts.iter().enumerate() {
        for (j, b) in starts.iter().enumerate().skip(i + 1) {
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            if d <= safety {
                c.fail(
                    "fleet.start",
                    format!("vehicles {i} and {j} start {d:.3} m apart, inside the safety radius {safety} m"),
                );
                break 'outer;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::fixtures::*;

    #[test]
    fn non_positive_mass_is_located() {
        let text = C1_GOAL.replace("mass_kg = 0.35", "mass_kg = -0.35");
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "fleet.model.mass_kg");
        let line = text.lines().position(|l| l.starts_with("mass_kg")).unwrap() + 1;
        assert_eq!(p[0].location, Some((line, 11)));
        assert!(p[0].message.contains("> 0"));
    }

    #[test]
    fn empty_fleet_is_rejected() {
        let text = C1_GOAL.replace("count = 12", "count = 0");
        assert_eq!(problems(&text)[0].key, "fleet.count");
    }

    #[test]
    fn overlapping_starts_are_rejected() {
        let text = C1_GOAL.replace("spacing_m = 1.5", "spacing_m = 0.2");
        let p = problems(&text);
        assert!(
            p.iter()
                .any(|p| p.key == "fleet.start" && p.message.contains("safety radius")),
            "{p:?}"
        );
    }
}
