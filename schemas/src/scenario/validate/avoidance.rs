//! `[avoidance]`, `[sensing]`: radii in range and in order inside the sensing radius, and the
//! two-sided β exactly where a leader–follower law runs, with its zones apart.

use super::{Checker, Range};
use crate::scenario::{AvoidanceSpec, Scenario, TwoSided};

/// `avoidance.safety_radius_m`, `inner_radius_m`, `outer_radius_m`.
const AVOIDANCE_RADIUS_M: Range = Range::new(0.01, 100.0, "m");
/// `sensing.radius_m`.
const SENSING_RADIUS_M: Range = Range::new(0.01, 1e3, "m");
/// `avoidance.two_sided.delta_m2`; the radii bound it further.
const DELTA_M2: Range = Range::new(1e-4, 1e5, "m²");
/// `avoidance.two_sided.avoidance_gain`.
const AVOIDANCE_GAIN: Range = Range::new(1e-3, 1e3, "");
/// `avoidance.two_sided.obstacle_circulation`.
const OBSTACLE_CIRCULATION: Range = Range::new(0.0, 10.0, "");
/// `avoidance.two_sided.obstacle_yield_m`; the push zone bounds it further.
const OBSTACLE_YIELD_M: Range = Range::new(1e-3, 100.0, "m");

pub(super) fn check_avoidance(c: &mut Checker, s: &Scenario) {
    let a = &s.avoidance;
    let sensing = s.sensing.radius_m;
    let all = [
        c.range(
            "avoidance.safety_radius_m",
            a.safety_radius_m,
            AVOIDANCE_RADIUS_M,
        ),
        c.range(
            "avoidance.inner_radius_m",
            a.inner_radius_m,
            AVOIDANCE_RADIUS_M,
        ),
        c.range(
            "avoidance.outer_radius_m",
            a.outer_radius_m,
            AVOIDANCE_RADIUS_M,
        ),
        c.range("sensing.radius_m", sensing, SENSING_RADIUS_M),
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
fn check_radii(c: &mut Checker, a: &AvoidanceSpec, sensing: f64) {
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
    c.range(
        "avoidance.two_sided.avoidance_gain",
        g.avoidance_gain,
        AVOIDANCE_GAIN,
    );
    c.range(
        "avoidance.two_sided.obstacle_circulation",
        g.obstacle_circulation,
        OBSTACLE_CIRCULATION,
    );
    if c.range("avoidance.two_sided.delta_m2", g.delta_m2, DELTA_M2) {
        let safety = 0.5 * s.avoidance.safety_radius_m.powi(2);
        let sensing = 0.5 * s.sensing.radius_m.powi(2);
        if safety + g.delta_m2 > sensing - g.delta_m2 {
            c.fail(
                "avoidance.two_sided.delta_m2",
                format!("makes the push zone ({safety}, {}) and the pull zone ({}, {sensing}) overlap (α = ½ d², m²)", safety + g.delta_m2, sensing - g.delta_m2),
            );
        }
        if let Some(width) = g.obstacle_yield_m {
            let key = "avoidance.two_sided.obstacle_yield_m";
            let (safety_m, edge_m) = (
                s.avoidance.safety_radius_m,
                (2.0 * (safety + g.delta_m2)).sqrt(),
            );
            let most = 0.5 * (edge_m - safety_m);
            if c.range(key, width, OBSTACLE_YIELD_M) && width > most {
                c.fail(
                    key,
                    format!("({width} m) must be at most half the push zone's depth, ({edge_m} − {safety_m}) / 2 = {most} m: the push yields wholly only to references at least safety + 2R from a surface, which must lie inside the zone"),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests;
