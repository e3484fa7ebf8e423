//! Checks of everything in a scenario that parses but cannot be right: non-positive masses,
//! radii out of order, rates that do not divide, non-finite numbers, overlapping starts.

use super::{
    AttitudeLoop, Avoidance, ControllerSpec, FormationMotion, FormationSpec, ObstacleSpec,
    PathSpec, Problem, Scenario, Signal, StartLayout, Truth, TwoSided, Variation, VehicleModel,
};

/// Largest fleet the runtime is sized for.
pub const MAX_VEHICLES: usize = 256;
/// Largest physics step the integrator is trusted with.
pub const MAX_PHYSICS_STEP_S: f64 = 1e-3;
use crate::GRAVITY_M_S2 as GRAVITY;

/// Every problem of `s`, unlocated.
pub(super) fn check(s: &Scenario) -> Vec<Problem> {
    let mut c = Checker::default();
    if s.name.trim().is_empty() {
        c.fail("name", "must not be empty");
    }
    check_timing(&mut c, s);
    check_fleet(&mut c, s);
    check_reference(&mut c, s);
    check_groups(&mut c, s);
    check_obstacles(&mut c, s);
    check_controller(&mut c, s);
    check_avoidance(&mut c, s);
    if let Some(truth) = &s.truth {
        check_truth(&mut c, truth);
    }
    c.positive(
        "expect.final_position_error_m",
        s.expect.final_position_error_m,
    );
    c.positive(
        "expect.final_heading_error_rad",
        s.expect.final_heading_error_rad,
    );
    let out_of_range = s.expect.leader_out_of_range_s;
    if c.finite("expect.leader_out_of_range_s", out_of_range) && out_of_range < 0.0 {
        c.fail(
            "expect.leader_out_of_range_s",
            format!("must be >= 0, got {out_of_range}"),
        );
    }
    c.problems
}

#[derive(Default)]
struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    fn fail(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.problems.push(Problem {
            key: key.into(),
            location: None,
            message: message.into(),
        });
    }

    /// Finite; returns whether it was, so callers skip comparisons with NaN.
    fn finite(&mut self, key: &str, value: f64) -> bool {
        if !value.is_finite() {
            self.fail(key, format!("must be a finite number, got {value}"));
        }
        value.is_finite()
    }

    fn positive(&mut self, key: &str, value: f64) -> bool {
        let ok = self.finite(key, value) && value > 0.0;
        if value.is_finite() && !ok {
            self.fail(key, format!("must be > 0, got {value}"));
        }
        ok
    }

    fn vector(&mut self, key: &str, v: &[f64; 3]) -> bool {
        v.iter().all(|x| x.is_finite()) || {
            self.fail(key, format!("must have finite components, got {v:?}"));
            false
        }
    }

    fn signal(&mut self, key: &str, s: &Signal) {
        self.finite(&format!("{key}.offset"), s.offset);
        self.finite(&format!("{key}.rate"), s.rate);
        for (i, sine) in s.sines.iter().enumerate() {
            self.finite(&format!("{key}.sines.{i}.amplitude"), sine.amplitude);
            self.finite(
                &format!("{key}.sines.{i}.frequency_rad_s"),
                sine.frequency_rad_s,
            );
            self.finite(&format!("{key}.sines.{i}.phase_rad"), sine.phase_rad);
        }
    }
}

fn check_timing(c: &mut Checker, s: &Scenario) {
    let t = &s.timing;
    c.positive("timing.duration_s", t.duration_s);
    if c.positive("timing.physics_step_s", t.physics_step_s)
        && t.physics_step_s > MAX_PHYSICS_STEP_S
    {
        c.fail(
            "timing.physics_step_s",
            format!(
                "must be at most {MAX_PHYSICS_STEP_S} s, got {}",
                t.physics_step_s
            ),
        );
    }
    if c.positive("timing.control_period_s", t.control_period_s) && t.physics_step_s > 0.0 {
        let ratio = t.control_period_s / t.physics_step_s;
        if ratio < 0.5 || (ratio - ratio.round()).abs() > 1e-6 {
            c.fail(
                "timing.control_period_s",
                format!(
                    "must be a whole multiple of physics_step_s ({} s), got {} s",
                    t.physics_step_s, t.control_period_s
                ),
            );
        }
    }
}

fn check_fleet(c: &mut Checker, s: &Scenario) {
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

fn check_reference(c: &mut Checker, s: &Scenario) {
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
fn check_formation(c: &mut Checker, key: &str, f: &FormationSpec, expected: Option<(usize, &str)>) {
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
fn check_motion(c: &mut Checker, key: &str, m: &FormationMotion, duration_s: f64) {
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

fn check_groups(c: &mut Checker, s: &Scenario) {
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
    check_formation(c, "reference.followers.formation", &f.formation, None);
    // A shared formation that fits no group is reported once, at the first misfit.
    let mut shared_misfit = false;
    for (g, group) in groups.iter().enumerate() {
        let (key, formation) = match &group.formation {
            Some(own) => {
                let key = format!("fleet.groups.{g}.formation");
                check_formation(c, &key, own, None);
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
    }
    check_motion(
        c,
        "reference.followers.motion",
        &f.motion,
        s.timing.duration_s,
    );
}

fn check_obstacles(c: &mut Checker, s: &Scenario) {
    let before = c.problems.len();
    for (i, o) in s.obstacles.iter().enumerate() {
        let key = format!("obstacles.{i}");
        match o {
            ObstacleSpec::Cylinder(cyl) => {
                c.finite(&format!("{key}.centre_m.0"), cyl.centre_m[0]);
                c.finite(&format!("{key}.centre_m.1"), cyl.centre_m[1]);
                c.positive(&format!("{key}.radius_m"), cyl.radius_m);
                c.positive(&format!("{key}.height_m"), cyl.height_m);
            }
            ObstacleSpec::Grid {
                rows,
                columns,
                spacing_m,
                origin_m,
                max_radius_m,
                max_height_m,
                ..
            } => {
                if *rows == 0 || *columns == 0 {
                    c.fail(&key, "grid needs at least one row and one column");
                }
                c.positive(&format!("{key}.spacing_m"), *spacing_m);
                c.finite(&format!("{key}.origin_m.0"), origin_m[0]);
                c.finite(&format!("{key}.origin_m.1"), origin_m[1]);
                c.positive(&format!("{key}.max_radius_m"), *max_radius_m);
                c.positive(&format!("{key}.max_height_m"), *max_height_m);
                if spacing_m.is_finite()
                    && max_radius_m.is_finite()
                    && 2.0 * max_radius_m >= *spacing_m
                {
                    c.fail(
                        format!("{key}.max_radius_m"),
                        format!("lets neighbouring cylinders touch: 2 × {max_radius_m} m >= spacing_m {spacing_m} m"),
                    );
                }
            }
        }
    }
    if c.problems.len() > before || s.fleet.start.capacity() < s.fleet.count {
        return;
    }
    // A vehicle must start outside every obstacle's safety distance, as it must from
    // every other vehicle: inside, the push of (4.169) grows without bound as the
    // surface nears (a start 0.11 m from a cylinder threw the vehicle off by 10⁶ m).
    let cylinders = s.cylinders();
    let safety = s.avoidance.safety_radius_m;
    for i in 0..s.fleet.count {
        let p = s.fleet.start.position(i).expect("capacity checked");
        if let Some((k, d)) = cylinders
            .iter()
            .map(|cyl| cyl.surface_distance(p))
            .enumerate()
            .find(|(_, d)| *d <= safety)
        {
            let place = if d <= 0.0 {
                format!("inside cylinder {k} ({:.3} m deep)", -d)
            } else {
                format!("{d:.3} m from cylinder {k}, inside the safety radius {safety} m")
            };
            c.fail("obstacles", format!("vehicle {i} starts {place}"));
            return;
        }
    }
}

fn check_controller(c: &mut Checker, s: &Scenario) {
    match &s.controller {
        ControllerSpec::C1(g) => check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude),
        ControllerSpec::C2(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            let o = &g.observer;
            for (key, rate) in [
                ("velocity_bandwidth_rad_s", o.velocity_bandwidth_rad_s),
                ("neighbour_bandwidth_rad_s", o.neighbour_bandwidth_rad_s),
                (
                    "angular_disturbance_gain_1_s",
                    o.angular_disturbance_gain_1_s,
                ),
            ] {
                check_discrete_rate(c, &format!("controller.observer.{key}"), rate, s);
            }
        }
        ControllerSpec::C3(g) | ControllerSpec::C4(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            check_c3_adaptation(c, s, &g.adaptation);
        }
        ControllerSpec::C5(g) => check_c5(c, s, g),
        ControllerSpec::Ch3Euler(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            check_single_vehicle(c, s);
        }
        ControllerSpec::Ch3Quaternion(g) => {
            check_quadrotor_law(c, s, g.k1, g.k2, &g.attitude);
            check_single_vehicle(c, s);
            let a = &g.adaptation;
            check_adaptation_rates(
                c,
                [
                    ("mass_rate", a.mass_rate),
                    ("velocity_disturbance_rate", a.velocity_disturbance_rate),
                    ("inertia_rate", a.inertia_rate),
                    ("gyroscopic_rate", a.gyroscopic_rate),
                    ("angular_disturbance_rate", a.angular_disturbance_rate),
                ],
            );
            check_projection_bounds(c, s, Bound::Lower, a.min_mass_kg, &a.min_inertia_kg_m2);
        }
    }
    if s.controller.leader_follower() {
        check_leader_follower(c, s);
    }
}

/// Controller 3's adaptation (also Controller 4's).
fn check_c3_adaptation(c: &mut Checker, s: &Scenario, a: &super::C3Adaptation) {
    check_adaptation_rates(
        c,
        [
            ("inverse_mass_rate", a.inverse_mass_rate),
            ("velocity_disturbance_rate", a.velocity_disturbance_rate),
            ("inverse_inertia_rate", a.inverse_inertia_rate),
            ("gyroscopic_rate", a.gyroscopic_rate),
            ("angular_disturbance_rate", a.angular_disturbance_rate),
        ],
    );
    check_projection_bounds(c, s, Bound::Upper, a.max_mass_kg, &a.max_inertia_kg_m2);
    match (a.min_mass_kg, &a.min_inertia_kg_m2) {
        (Some(mass), Some(inertia)) => {
            check_projection_bounds(c, s, Bound::Lower, mass, inertia);
        }
        (None, None) => {}
        _ => c.fail(
            "controller.adaptation",
            "min_mass_kg and min_inertia_kg_m2 come together (the two-sided projection of 1/m̂ and 1/Ĵ)",
        ),
    }
    let truth = s.truth.clone().unwrap_or_default();
    for (name, bound, signals, noise) in [
        (
            "max_velocity_disturbance_m_s2",
            a.max_velocity_disturbance_m_s2,
            &truth.velocity_disturbance,
            truth.noise.as_ref().map(|n| n.velocity),
        ),
        (
            "max_angular_disturbance_rad_s2",
            a.max_angular_disturbance_rad_s2,
            &truth.angular_disturbance,
            truth.noise.as_ref().map(|n| n.angular),
        ),
    ] {
        let Some(bound) = bound else { continue };
        let key = format!("controller.adaptation.{name}");
        if !c.positive(&key, bound) {
            continue;
        }
        let peak = (0..3)
            .map(|k| {
                let sg = &signals[k];
                let drift = (sg.rate * s.timing.duration_s).abs();
                let ripple: f64 = sg.sines.iter().map(|w| w.amplitude.abs()).sum();
                sg.offset.abs() + drift + ripple + noise.map_or(0.0, |n| n[k].abs())
            })
            .fold(0.0, f64::max);
        if bound < peak {
            c.fail(
                key,
                format!("must be at least the largest true disturbance ({peak:.6}), got {bound}: the projection would cut off the truth"),
            );
        }
    }
}

/// Controller 5: point masses, or quadrotors with an attitude loop.
fn check_c5(c: &mut Checker, s: &Scenario, g: &super::C5Gains) {
    match (&s.fleet.model, &g.attitude) {
        (VehicleModel::PointMass(_), None) => {}
        (VehicleModel::PointMass(_), Some(_)) => c.fail(
            "controller.attitude",
            "is for quadrotors; point-mass vehicles (4.164) take the force law directly",
        ),
        (VehicleModel::Quadrotor(_), Some(a)) => check_attitude_loop(c, s, a),
        (VehicleModel::Quadrotor(_), None) => c.fail(
            "controller.attitude",
            "is required for c5 on quadrotors: k3, k4, limits and attitude_filter of the attitude loop under the force law",
        ),
    }
    c.positive("controller.k1", g.k1);
    c.positive("controller.k2", g.k2);
}

/// Controllers 4 and 5: groups named, beacons fresh.
fn check_leader_follower(c: &mut Checker, s: &Scenario) {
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

/// The chapter 3 trackers steer one vehicle and have no avoidance term.
fn check_single_vehicle(c: &mut Checker, s: &Scenario) {
    if s.fleet.count != 1 {
        c.fail(
            "fleet.count",
            format!(
                "must be 1 for {}: the chapter 3 trackers have no collision avoidance, got {}",
                s.controller.name(),
                s.fleet.count
            ),
        );
    }
}

/// Adaptation rates: finite and ≥ 0 (0 freezes the estimate).
fn check_adaptation_rates<const N: usize>(c: &mut Checker, rates: [(&str, f64); N]) {
    for (name, rate) in rates {
        let key = format!("controller.adaptation.{name}");
        if c.finite(&key, rate) && rate < 0.0 {
            c.fail(key, format!("must be >= 0, got {rate}"));
        }
    }
}

/// Which side of the true parameter a projection bound lies on.
#[derive(Clone, Copy, PartialEq)]
enum Bound {
    /// Largest mass and moments (the estimate is of 1/m and 1/J).
    Upper,
    /// Smallest mass and moments (the estimate is of m and J).
    Lower,
}

/// The projection bounds of an adaptive law: positive, on the right side of the nominal
/// values (the initial estimates) and of the true ones at every instant (`[truth]`), for
/// the projection (2.19) never to cut off the truth.
fn check_projection_bounds(
    c: &mut Checker,
    s: &Scenario,
    bound: Bound,
    mass: f64,
    inertia: &[f64; 3],
) {
    let VehicleModel::Quadrotor(q) = &s.fleet.model else {
        return;
    };
    let (prefix, side) = match bound {
        Bound::Upper => ("max", "at least the largest"),
        Bound::Lower => ("min", "at most the smallest"),
    };
    let (mass_range, inertia_range) = match &s.truth {
        Some(t) => (scale_range(&t.mass), scale_range(&t.inertia)),
        None => ((1.0, 1.0), (1.0, 1.0)),
    };
    let mass_entry = (format!("{prefix}_mass_kg"), mass, q.mass_kg, mass_range);
    let inertia_entries = (0..3).map(|k| {
        (
            format!("{prefix}_inertia_kg_m2.{k}"),
            inertia[k],
            q.inertia_kg_m2[k],
            inertia_range,
        )
    });
    for (name, value, nominal, (low, high)) in std::iter::once(mass_entry).chain(inertia_entries) {
        let key = format!("controller.adaptation.{name}");
        if !c.positive(&key, value) {
            continue;
        }
        let (extreme, ok) = match bound {
            Bound::Upper => (nominal * high.max(1.0), value >= nominal * high.max(1.0)),
            Bound::Lower => (nominal * low.min(1.0), value <= nominal * low.min(1.0)),
        };
        if !ok {
            c.fail(
                key,
                format!("must be {side} value of the parameter, nominal or true ({extreme:.6}), got {value}: the projection (2.19) would cut off the truth"),
            );
        }
    }
}

/// Smallest and largest value a [`Variation`]'s scale takes over all t.
fn scale_range(v: &Variation) -> (f64, f64) {
    let a = v.relative_amplitude.abs();
    let (wave_low, wave_high) = if v.frequency_rad_s == 0.0 {
        let at = 1.0 + v.relative_amplitude * v.phase_rad.sin();
        (at, at)
    } else {
        (1.0 - a, 1.0 + a)
    };
    match v.step_at_s {
        Some(_) => {
            let f = v.step_factor;
            (wave_low * f.min(1.0), wave_high * f.max(1.0))
        }
        None => (wave_low, wave_high),
    }
}

/// What every quadrotor law shares: a quadrotor fleet, positive gains k1, k2 and a valid
/// attitude loop.
fn check_quadrotor_law(c: &mut Checker, s: &Scenario, k1: f64, k2: f64, attitude: &AttitudeLoop) {
    if !matches!(s.fleet.model, VehicleModel::Quadrotor(_)) {
        c.fail(
            "controller.kind",
            format!(
                "{} drives quadrotors; fleet.model.kind is not quadrotor",
                s.controller.name()
            ),
        );
    }
    c.positive("controller.k1", k1);
    c.positive("controller.k2", k2);
    check_attitude_loop(c, s, attitude);
}

/// `[controller.attitude]`: positive gains k3, k4, thrust limits that allow hovering and
/// descending, a command filter the control period can integrate.
fn check_attitude_loop(c: &mut Checker, s: &Scenario, a: &AttitudeLoop) {
    c.positive("controller.attitude.k3", a.k3);
    c.positive("controller.attitude.k4", a.k4);
    let l = &a.limits;
    let min_key = "controller.attitude.limits.min_vertical_m_s2";
    let max_key = "controller.attitude.limits.max_m_s2";
    let min_ok = c.positive(min_key, l.min_vertical_m_s2);
    let max_ok = c.positive(max_key, l.max_m_s2);
    if min_ok && l.min_vertical_m_s2 >= GRAVITY {
        c.fail(
            min_key,
            format!("must be below g = {GRAVITY} m/s² or the vehicle cannot descend"),
        );
    }
    if max_ok && l.max_m_s2 <= GRAVITY {
        c.fail(
            max_key,
            format!("must exceed g = {GRAVITY} m/s² or the vehicle cannot hover"),
        );
    }
    let tilt_key = "controller.attitude.limits.max_tilt_rad";
    if c.positive(tilt_key, l.max_tilt_rad) && l.max_tilt_rad >= std::f64::consts::FRAC_PI_2 {
        c.fail(tilt_key, "must be below π/2");
    }
    let f = &a.attitude_filter;
    check_discrete_rate(
        c,
        "controller.attitude.attitude_filter.natural_frequency_rad_s",
        f.natural_frequency_rad_s,
        s,
    );
    c.positive("controller.attitude.attitude_filter.damping", f.damping);
}

/// A positive rate (rad/s or 1/s) of a filter or observer stepped at the control period:
/// rate × period at most 0.5, or the discrete one departs from the continuous design.
fn check_discrete_rate(c: &mut Checker, key: &str, rate: f64, s: &Scenario) {
    let product = rate * s.timing.control_period_s;
    if c.positive(key, rate) && product > 0.5 {
        c.fail(
            key,
            format!("times control_period_s must be at most 0.5 for the discrete filter to be accurate, got {product}"),
        );
    }
}

/// Finite signals and noise, and a mass and inertia that stay positive for every t.
fn check_truth(c: &mut Checker, t: &Truth) {
    for (axis, signal) in t.velocity_disturbance.iter().enumerate() {
        c.signal(&format!("truth.velocity_disturbance.{axis}"), signal);
    }
    for (axis, signal) in t.angular_disturbance.iter().enumerate() {
        c.signal(&format!("truth.angular_disturbance.{axis}"), signal);
    }
    if let Some(noise) = &t.noise {
        for (name, amplitudes) in [("velocity", &noise.velocity), ("angular", &noise.angular)] {
            let key = format!("truth.noise.{name}");
            if c.vector(&key, amplitudes) && amplitudes.iter().any(|a| *a < 0.0) {
                c.fail(key, format!("amplitudes must be >= 0, got {amplitudes:?}"));
            }
        }
        c.positive("truth.noise.period_s", noise.period_s);
    }
    check_variation(c, "truth.mass", &t.mass);
    check_variation(c, "truth.inertia", &t.inertia);
}

fn check_variation(c: &mut Checker, key: &str, v: &Variation) {
    let amplitude_key = format!("{key}.relative_amplitude");
    if c.finite(&amplitude_key, v.relative_amplitude) && v.relative_amplitude.abs() >= 1.0 {
        c.fail(
            amplitude_key,
            format!(
                "must lie in (-1, 1) so the parameter stays positive, got {}",
                v.relative_amplitude
            ),
        );
    }
    c.finite(&format!("{key}.frequency_rad_s"), v.frequency_rad_s);
    c.finite(&format!("{key}.phase_rad"), v.phase_rad);
    if let Some(at) = v.step_at_s {
        c.finite(&format!("{key}.step_at_s"), at);
    }
    c.positive(&format!("{key}.step_factor"), v.step_factor);
}

fn check_avoidance(c: &mut Checker, s: &Scenario) {
    let a = &s.avoidance;
    let sensing = s.sensing.radius_m;
    let all = [
        c.positive("avoidance.safety_radius_m", a.safety_radius_m),
        c.positive("avoidance.inner_radius_m", a.inner_radius_m),
        c.positive("avoidance.outer_radius_m", a.outer_radius_m),
        c.positive("sensing.radius_m", sensing),
    ];
    if all.iter().all(|ok| *ok) {
        check_radii(c, a, sensing);
    }
    match (s.controller.leader_follower(), &a.two_sided) {
        (true, Some(two_sided)) => check_two_sided(c, s, two_sided),
        (true, None) => c.fail(
            "avoidance.two_sided",
            format!(
                "is required for {}: delta_m2 and avoidance_gain of the two-sided β (4.169)",
                s.controller.name()
            ),
        ),
        (false, Some(_)) => c.fail(
            "avoidance.two_sided",
            format!(
                "is used by c4 and c5 only; {} avoids with the one-sided β between inner_radius_m and outer_radius_m",
                s.controller.name()
            ),
        ),
        (false, None) => {}
    }
}

/// The one-sided β's radii in order, and inside the sensing radius.
fn check_radii(c: &mut Checker, a: &Avoidance, sensing: f64) {
    let rules = [
        (
            "avoidance.inner_radius_m",
            a.inner_radius_m,
            "avoidance.outer_radius_m",
            a.outer_radius_m,
        ),
        (
            "avoidance.safety_radius_m",
            a.safety_radius_m,
            "avoidance.outer_radius_m",
            a.outer_radius_m,
        ),
    ];
    for (lo_key, lo, hi_key, hi) in rules {
        if lo >= hi {
            c.fail(lo_key, format!("({lo} m) must be below {hi_key} ({hi} m)"));
        }
    }
    if a.outer_radius_m > sensing {
        c.fail(
            "avoidance.outer_radius_m",
            format!("({} m) must not exceed sensing.radius_m ({sensing} m): a vehicle cannot avoid what it cannot see", a.outer_radius_m),
        );
    }
}

/// The zones of (4.169) in order: the push zone ends before the pull zone begins.
fn check_two_sided(c: &mut Checker, s: &Scenario, g: &TwoSided) {
    c.positive("avoidance.two_sided.avoidance_gain", g.avoidance_gain);
    if c.positive("avoidance.two_sided.delta_m2", g.delta_m2) {
        let safety = 0.5 * s.avoidance.safety_radius_m.powi(2);
        let sensing = 0.5 * s.sensing.radius_m.powi(2);
        if safety + g.delta_m2 > sensing - g.delta_m2 {
            c.fail(
                "avoidance.two_sided.delta_m2",
                format!("makes the push zone ({safety}, {}) and the pull zone ({}, {sensing}) overlap (α = ½ d², m²)", safety + g.delta_m2, sensing - g.delta_m2),
            );
        }
    }
}
