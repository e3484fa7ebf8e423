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
mod tests {
    use crate::scenario::fixtures::*;

    #[test]
    fn radii_out_of_order_are_rejected() {
        let text = C1_GOAL.replace("outer_radius_m = 2.236", "outer_radius_m = 0.5");
        let keys: Vec<String> = problems(&text).into_iter().map(|p| p.key).collect();
        assert_eq!(keys, ["avoidance.inner_radius_m"]);
        let text = C1_GOAL.replace("radius_m = 5.0", "radius_m = 2.0");
        let p = problems(&text);
        assert_eq!(p[0].key, "avoidance.outer_radius_m");
        assert!(p[0].message.contains("sensing"));
    }

    #[test]
    fn two_sided_zones_must_not_overlap() {
        let text = C5_GOAL.replace("delta_m2 = 0.5", "delta_m2 = 30.0");
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "avoidance.two_sided.delta_m2");
        assert!(p[0].message.contains("overlap"), "{p:?}");
    }

    #[test]
    fn obstacle_circulation_out_of_range_is_located() {
        let text = C5_GOAL.replace(
            "avoidance_gain = 1.0",
            "avoidance_gain = 1.0\nobstacle_circulation = -0.5",
        );
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "avoidance.two_sided.obstacle_circulation");
        let line = text
            .lines()
            .position(|l| l == "obstacle_circulation = -0.5")
            .unwrap()
            + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
        let fine = C5_GOAL.replace(
            "avoidance_gain = 1.0",
            "avoidance_gain = 1.0\nobstacle_circulation = 10.0",
        );
        assert!(crate::Scenario::parse(&fine, "c5-goal.toml").is_ok());
    }

    #[test]
    fn obstacle_yield_beyond_half_the_push_zone_is_located() {
        // c5-goal's zone: safety 0.3 m, δ = 0.5 m², edge √1.09 = 1.044 m; at most 0.372 m.
        let with = |r: &str| {
            C5_GOAL.replace(
                "avoidance_gain = 1.0",
                &format!("avoidance_gain = 1.0\nobstacle_yield_m = {r}"),
            )
        };
        for (bad, says) in [
            ("0.38", "half the push zone"),
            ("0.0", " in ["),
            ("-0.1", " in ["),
        ] {
            let text = with(bad);
            let p = problems(&text);
            assert_eq!(p.len(), 1, "{bad}: {p:?}");
            assert_eq!(p[0].key, "avoidance.two_sided.obstacle_yield_m");
            assert!(p[0].message.contains(says), "{p:?}");
            let line = text
                .lines()
                .position(|l| l == format!("obstacle_yield_m = {bad}"))
                .unwrap()
                + 1;
            assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
        }
        let fine = crate::Scenario::parse(&with("0.37"), "c5-goal.toml").expect("in range");
        assert_eq!(
            fine.avoidance.two_sided.unwrap().obstacle_yield_m,
            Some(0.37)
        );
        let absent = crate::Scenario::parse(C5_GOAL, "c5-goal.toml").unwrap();
        assert_eq!(absent.avoidance.two_sided.unwrap().obstacle_yield_m, None);
    }

    #[test]
    fn two_sided_avoidance_is_required_by_c4_and_c5_and_refused_by_the_others() {
        let cut = C5_GOAL;
        let start = cut.find("[avoidance.two_sided]").unwrap();
        let end = start + cut[start..].find("\n\n").unwrap();
        let without = format!("{}{}", &cut[..start], &cut[end + 2..]);
        let p = problems(&without);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "avoidance.two_sided");
        assert!(p[0].message.contains("required for c5"), "{p:?}");
        let text =
            format!("{C1_GOAL}\n[avoidance.two_sided]\ndelta_m2 = 0.5\navoidance_gain = 1.0\n");
        let p = problems(&text);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "avoidance.two_sided");
        let line = text
            .lines()
            .position(|l| l == "[avoidance.two_sided]")
            .unwrap()
            + 1;
        assert_eq!(p[0].location.map(|(l, _)| l), Some(line));
    }
}
