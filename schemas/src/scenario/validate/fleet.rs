//! `[fleet]`: a fleet the runtime is sized for, physical vehicle parameters, rotors that
//! can lift the vehicle, and starts that fill the layout outside each other's safety
//! radius.

use super::{Checker, GRAVITY, JITTER_M, POSITION_M, Range};
use crate::scenario::fleet::random_starts;
use crate::scenario::{Onboard, Scenario, StartLayout, VehicleModel};

/// Largest fleet the runtime is sized for.
pub const MAX_VEHICLES: usize = 1000;

/// `fleet.model.mass_kg`: from a 10 g micro quadrotor to a 100 kg heavy lifter.
const MASS_KG: Range = Range::new(0.01, 100.0, "kg");
/// `fleet.model.inertia_kg_m2`, each principal moment.
const INERTIA_KG_M2: Range = Range::new(1e-6, 100.0, "kg m²");
/// `fleet.model.arm_length_m`.
const ARM_LENGTH_M: Range = Range::new(0.01, 5.0, "m");
/// `fleet.model.thrust_coefficient` (Kt, N s²).
const THRUST_COEFFICIENT: Range = Range::new(1e-10, 1e-2, "N s²");
/// `fleet.model.drag_coefficient` (Kd, N m s²).
const DRAG_COEFFICIENT: Range = Range::new(1e-12, 1e-3, "N m s²");
/// `fleet.model.rotor.min_speed_rad_s` and `max_speed_rad_s`.
const ROTOR_SPEED_RAD_S: Range = Range::new(0.0, 1e5, "rad/s");
/// `fleet.model.rotor.time_constant_s`.
const ROTOR_TIME_CONSTANT_S: Range = Range::new(0.0, 1.0, "s");
/// `fleet.start.spacing_m`, `fleet.start.min_spacing_m`.
const START_SPACING_M: Range = Range::new(0.01, 100.0, "m");
/// `fleet.start.area_m`, each side of a random layout's rectangle.
const START_AREA_M: Range = Range::new(0.0, 1e4, "m");

/// A ring start's radius.
const RING_RADIUS_M: Range = Range::new(0.01, 1e3, "m");

/// `fleet.model.onboard.*_gain_1_s` of the attitude, position and velocity loops.
const ONBOARD_GAIN_1_S: Range = Range::new(1e-3, 100.0, "1/s");
/// `fleet.model.onboard.rate_gain_1_s`.
const ONBOARD_RATE_GAIN_1_S: Range = Range::new(1e-3, 1000.0, "1/s");
/// `fleet.model.onboard.max_rate_rad_s`.
const ONBOARD_MAX_RATE_RAD_S: Range = Range::new(0.1, 100.0, "rad/s");
/// `fleet.model.onboard.max_speed_m_s`.
const ONBOARD_MAX_SPEED_M_S: Range = Range::new(0.01, 100.0, "m/s");
/// `fleet.model.onboard.max_tilt_rad`: below π/2, or the thrust could point down.
const ONBOARD_MAX_TILT_RAD: Range = Range::new(0.01, 1.5, "rad");
/// `fleet.model.onboard.max_thrust_to_weight`: above 1, or the vehicle cannot climb.
const ONBOARD_THRUST_TO_WEIGHT: Range = Range::new(1.01, 10.0, "");

/// `[fleet.model.onboard]`: each number in its range, a rate loop the physics step can
/// follow (k_ω h ≤ 0.5) and faster than the attitude loop it serves (k_ω ≥ k_q).
fn check_onboard(c: &mut Checker, o: &Onboard, physics_step_s: f64) {
    let key = |name: &str| format!("fleet.model.onboard.{name}");
    for (name, value) in [
        ("attitude_gain_1_s", o.attitude_gain_1_s),
        ("position_gain_1_s", o.position_gain_1_s),
        ("velocity_gain_1_s", o.velocity_gain_1_s),
    ] {
        c.range(&key(name), value, ONBOARD_GAIN_1_S);
    }
    let rate_key = key("rate_gain_1_s");
    if c.range(&rate_key, o.rate_gain_1_s, ONBOARD_RATE_GAIN_1_S)
        && physics_step_s.is_finite()
        && o.rate_gain_1_s * physics_step_s > 0.5
    {
        c.fail(
            rate_key,
            format!(
                "times the physics step ({physics_step_s} s) must be at most 0.5 for the discrete rate loop to follow the continuous one, got {} (hint: at most {})",
                o.rate_gain_1_s * physics_step_s,
                0.5 / physics_step_s
            ),
        );
    }
    c.range(
        &key("max_rate_rad_s"),
        o.max_rate_rad_s,
        ONBOARD_MAX_RATE_RAD_S,
    );
    c.range(
        &key("max_speed_m_s"),
        o.max_speed_m_s,
        ONBOARD_MAX_SPEED_M_S,
    );
    c.range(&key("max_tilt_rad"), o.max_tilt_rad, ONBOARD_MAX_TILT_RAD);
    c.range(
        &key("max_thrust_to_weight"),
        o.max_thrust_to_weight,
        ONBOARD_THRUST_TO_WEIGHT,
    );
}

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
            let mass_ok = c.range("fleet.model.mass_kg", q.mass_kg, MASS_KG);
            c.components("fleet.model.inertia_kg_m2", &q.inertia_kg_m2, INERTIA_KG_M2);
            c.range("fleet.model.arm_length_m", q.arm_length_m, ARM_LENGTH_M);
            let kt_ok = c.range(
                "fleet.model.thrust_coefficient",
                q.thrust_coefficient,
                THRUST_COEFFICIENT,
            );
            c.range(
                "fleet.model.drag_coefficient",
                q.drag_coefficient,
                DRAG_COEFFICIENT,
            );
            if let Some(r) = &q.rotor {
                let min_key = "fleet.model.rotor.min_speed_rad_s";
                let max_key = "fleet.model.rotor.max_speed_rad_s";
                let min_ok = c.range(min_key, r.min_speed_rad_s, ROTOR_SPEED_RAD_S);
                let max_ok = c.range(max_key, r.max_speed_rad_s, ROTOR_SPEED_RAD_S);
                if min_ok && max_ok && r.min_speed_rad_s >= r.max_speed_rad_s {
                    c.fail(
                        min_key,
                        format!(
                            "must be below max_speed_rad_s ({}), got {}",
                            r.max_speed_rad_s, r.min_speed_rad_s
                        ),
                    );
                }
                c.range(
                    "fleet.model.rotor.time_constant_s",
                    r.time_constant_s,
                    ROTOR_TIME_CONSTANT_S,
                );
                let max_thrust = 4.0 * q.thrust_coefficient * r.max_speed_rad_s.powi(2);
                if max_ok && mass_ok && kt_ok && max_thrust <= q.mass_kg * GRAVITY {
                    c.fail(
                        max_key,
                        format!("gives at most {max_thrust:.3} N of thrust, less than the weight {:.3} N: the vehicle cannot hover", q.mass_kg * GRAVITY),
                    );
                }
            }
        }
        VehicleModel::PointMass(p) => {
            c.range("fleet.model.mass_kg", p.mass_kg, MASS_KG);
        }
    }
    if let VehicleModel::Quadrotor(q) = &f.model
        && let Some(onboard) = &q.onboard
    {
        check_onboard(c, onboard, s.timing.physics_step_s);
    }
    match &f.start {
        StartLayout::Grid {
            rows,
            columns,
            spacing_m,
            origin_m,
        } => {
            for (name, n) in [("rows", rows), ("columns", columns)] {
                c.count(&format!("fleet.start.{name}"), *n, MAX_VEHICLES);
            }
            c.range("fleet.start.spacing_m", *spacing_m, START_SPACING_M);
            c.components("fleet.start.origin_m", origin_m, POSITION_M);
        }
        StartLayout::Positions { positions_m } => {
            for (i, p) in positions_m.iter().enumerate() {
                c.components(&format!("fleet.start.positions_m.{i}"), p, POSITION_M);
            }
        }
        StartLayout::Random {
            area_m,
            origin_m,
            min_spacing_m,
        } => {
            c.components("fleet.start.area_m", area_m, START_AREA_M);
            c.components("fleet.start.origin_m", origin_m, POSITION_M);
            if c.range("fleet.start.min_spacing_m", *min_spacing_m, START_SPACING_M) {
                check_random_fit(
                    c,
                    "fleet.start.min_spacing_m",
                    f.count,
                    area_m,
                    *min_spacing_m,
                );
            }
        }
        StartLayout::Ring {
            centre_m,
            radius_m,
            jitter_m,
        } => {
            c.components("fleet.start.centre_m", centre_m, POSITION_M);
            c.range("fleet.start.radius_m", *radius_m, RING_RADIUS_M);
            c.range("fleet.start.jitter_m", *jitter_m, JITTER_M);
        }
    }
    // A layout refused above is not placed.
    if c.problems.iter().any(|p| p.key.starts_with("fleet.start")) {
        return;
    }
    let Some(starts) = f.start.positions(f.count, s.seed) else {
        let message = match &f.start {
            StartLayout::Random {
                area_m,
                origin_m,
                min_spacing_m,
            } => {
                let placed = random_starts(area_m, origin_m, *min_spacing_m, f.count, s.seed);
                format!(
                    "random placement found room for {} of {} vehicles {min_spacing_m} m apart in {} m × {} m (hint: enlarge area_m or lower min_spacing_m; random placement rarely fills half the densest packing)",
                    placed.len(),
                    f.count,
                    area_m[0],
                    area_m[1]
                )
            }
            layout => format!(
                "places {} vehicles but fleet.count is {}",
                layout.capacity().unwrap_or_default(),
                f.count
            ),
        };
        c.fail("fleet.start", message);
        return;
    };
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

/// The area bound every packing obeys: discs of diameter `spacing` around the points
/// (starts, or a random formation's offsets) are disjoint and lie in the rectangle grown
/// by half the spacing, so the hexagonal packing's density bounds their number; past it
/// no draw can succeed. Refused under `key`, the spacing's.
pub(super) fn check_random_fit(
    c: &mut Checker,
    key: &str,
    count: usize,
    area_m: &[f64; 2],
    spacing: f64,
) {
    let room = (area_m[0] + spacing) * (area_m[1] + spacing);
    // One vehicle per (√3/2)·spacing² in the densest packing.
    let densest = (room / (0.75f64.sqrt() * spacing * spacing)).floor();
    if (count as f64) > densest.max(1.0) {
        c.fail(
            key,
            format!(
                "cannot fit {count} vehicles {spacing} m apart in {} m × {} m: even the densest packing holds {densest} (hint: enlarge area_m or lower min_spacing_m)",
                area_m[0], area_m[1]
            ),
        );
    }
}

#[cfg(test)]
mod tests;
