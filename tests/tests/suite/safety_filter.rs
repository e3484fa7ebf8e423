//! The actuator-aware safety filter (`[safety_filter]`) in closed loop, in-process: the
//! crossing scenarios c1-crossing* are flown by the generated `shipped` tests (the
//! thesis's law comes inside the safety radius, the filtered one does not); here, that
//! each filtered file is its comparison plus the filter only, that the filter keeps every
//! other formation law apart on the same crossing, and that its margin for the inner loop
//! is needed.

use swarm_schemas::Scenario;
use swarm_schemas::scenario::SafetyFilterSpec;
use swarm_schemas::summary::Summary;
use swarm_schemas::wire::Telemetry;
use swarm_supervisor::in_process;
use swarm_supervisor::progress::Progress;
use swarm_tests::{in_process_run, scenario};

/// The closest approach of `summary`, m.
fn closest(summary: &Summary) -> f64 {
    summary
        .min_inter_agent_distance_m
        .expect("a fleet has pairs")
}

/// The settling time of a run: the last time any vehicle's position error exceeded the
/// tolerance.
struct Settling {
    tolerance_m: f64,
    last_outside_s: f64,
}

impl Progress for Settling {
    fn advance(&mut self, _: u64, _: u64) {}

    fn telemetry(&mut self, time_s: f64, t: &Telemetry) {
        let [x, y, z] = t.position_error;
        if (x * x + y * y + z * z).sqrt() > self.tolerance_m {
            self.last_outside_s = self.last_outside_s.max(time_s);
        }
    }
}

/// The side by side of docs/scenarios.md: closest approach, final error and settling time (to
/// `expect.final_position_error_m`) of each crossing with and without the filter. The
/// filter trades a slower crossing for the safety radius; both settle.
#[test]
fn crossings_side_by_side() {
    for (thesis, filtered) in [
        ("c1-crossing", "c1-crossing-safe"),
        ("c1-crossing-16", "c1-crossing-16-safe"),
    ] {
        let mut rows = Vec::new();
        for name in [thesis, filtered] {
            let s = scenario(name);
            let mut settling = Settling {
                tolerance_m: s.expect.final_position_error_m,
                last_outside_s: 0.0,
            };
            let summary = in_process::run(&s, &mut settling);
            eprintln!(
                "{name}: closest {:.3} m (pair {:?} at {:?} s), {} collisions, final error max {:.2e} m, settled to {} m at {:.2} s",
                closest(&summary),
                summary.min_distance_pair,
                summary.min_distance_time_s,
                summary.collisions,
                summary.final_position_error_m.max,
                s.expect.final_position_error_m,
                settling.last_outside_s
            );
            assert!(
                settling.last_outside_s < s.timing.duration_s - 1.0,
                "{name} never settles"
            );
            rows.push((closest(&summary), s.avoidance.safety_radius_m));
        }
        let [(unsafe_closest, radius), (safe_closest, _)] = rows[..] else {
            unreachable!()
        };
        assert!(unsafe_closest < radius && radius <= safe_closest);
    }
}

#[test]
fn each_filtered_crossing_is_its_comparison_with_the_filter_added() {
    for (safe, comparison) in [
        ("c1-crossing-safe", "c1-crossing"),
        ("c1-crossing-16-safe", "c1-crossing-16"),
    ] {
        let mut s = scenario(safe);
        let c = scenario(comparison);
        assert!(s.safety_filter.is_some() && c.safety_filter.is_none());
        assert!(c.expect.safety_violation && !s.expect.safety_violation);
        s.safety_filter = None;
        s.expect.safety_violation = true;
        s.name = c.name.clone();
        s.description = c.description.clone();
        assert_eq!(s, c, "{safe} differs from {comparison} beyond the filter");
    }
}

/// c1-crossing flown by another law: its gains (and observers or adaptation) from the
/// shipped scenario `gains_from`, with and without the filter.
fn crossing_with_law_of(gains_from: &str) -> (Scenario, Scenario) {
    let mut filtered = scenario("c1-crossing-safe");
    filtered.controller = scenario(gains_from).controller;
    let mut thesis = filtered.clone();
    thesis.safety_filter = None;
    (filtered, thesis)
}

/// Controllers 2 (estimated velocities) and 3 (adaptive, estimated mass) on the crossing:
/// the filter keeps the safety radius, which Controller 2's law alone breaks (0.225 m);
/// Controller 3's passes at 0.63 m on its own.
#[test]
fn the_filter_keeps_controllers_2_and_3_apart_on_the_crossing() {
    for (law, thesis_breaks_it) in [("c2-sine", true), ("c3-sine", false)] {
        let (filtered, thesis) = crossing_with_law_of(law);
        let radius = filtered.avoidance.safety_radius_m;
        let with = in_process_run(&filtered);
        let without = in_process_run(&thesis);
        eprintln!(
            "{law}'s law on c1-crossing: closest {:.3} m with the filter, {:.3} m without",
            closest(&with),
            closest(&without)
        );
        assert!(closest(&with) >= radius && with.collisions == 0, "{law}");
        assert!(with.crashes.is_empty(), "{law}: {:?}", with.crashes);
        assert_eq!(closest(&without) < radius, thesis_breaks_it, "{law}");
    }
}

/// Controller 5 on point masses, whose thesis law has no bound at all: with a bound of
/// about 4 g and the filter, c5-goal's start from its columns still keeps every pair
/// apart and meets its tolerances. (At 1 g a follower falls out of its leader's sensing
/// range; at 2 g the filter drives one into the ground at 1.07 m/s: it knows neighbours,
/// not the ground.)
#[test]
fn the_filter_keeps_bounded_point_masses_apart_on_c5_goal() {
    let mut s = scenario("c5-goal");
    s.safety_filter = Some(SafetyFilterSpec {
        braking_m_s2: 40.0,
        rate_1_s: 5.0,
        margin_m: 0.05,
        max_acceleration_m_s2: Some(40.0),
        delay_aware: None,
    });
    let summary = swarm_tests::assert_meets_claims(&s, &mut ());
    eprintln!("c5-goal filtered: closest {:.3} m", closest(&summary));
}

/// The shipped a_b is half of what the thrust limits allow, with a margin of 0.2 m,
/// because the attitude has to turn before the filtered force acts. At the full bound,
/// a stiff γ and no margin, the sixteen-vehicle crossing comes inside the safety radius
/// after all.
#[test]
fn the_barrier_needs_its_margin_for_the_inner_loop_lag() {
    let mut s = scenario("c1-crossing-16-safe");
    let filter = s.safety_filter.as_mut().unwrap();
    filter.braking_m_s2 = 12.6;
    filter.rate_1_s = 20.0;
    filter.margin_m = 0.0;
    let s = Scenario::parse(&toml::to_string(&s).unwrap(), "margin.toml").expect("still valid");
    let summary = in_process_run(&s);
    assert!(
        closest(&summary) < s.avoidance.safety_radius_m,
        "closest {:.3} m",
        closest(&summary)
    );
}

/// Random starts (`[fleet.start] kind = "random"`): c1-crossing-16-safe's sixteen vehicles
/// drawn anywhere in a 16 m square at least 2.3 m apart, seeds 1–4, each flown to its
/// goal on the circle: the filter keeps every pair apart and every vehicle converges.
#[test]
fn random_starts_stay_apart_with_the_filter() {
    use swarm_schemas::scenario::StartLayout;
    let mut s = scenario("c1-crossing-16-safe");
    s.fleet.start = StartLayout::Random {
        area_m: [16.0, 16.0],
        origin_m: [-8.0, -8.0, -5.0],
        min_spacing_m: 2.3,
    };
    for seed in 1..=4 {
        s.seed = seed;
        let s = Scenario::parse(&toml::to_string(&s).unwrap(), "random.toml").expect("valid");
        let summary = swarm_tests::assert_meets_claims(&s, &mut ());
        eprintln!("seed {seed}: closest {:.3} m", closest(&summary));
    }
}

/// c1-crossing-16-safe with every neighbour state 90 ms late: today's barrier lets pairs
/// inside the safety radius; with `[safety_filter.delay_aware]` (the bound over each
/// pair's reachable set) every pair stays outside it and every vehicle still converges.
#[test]
fn late_neighbour_states_break_the_plain_filter_and_not_the_delay_aware_one() {
    let text = std::fs::read_to_string(swarm_tests::scenario_path("c1-crossing-16-safe")).unwrap();
    let late = format!(
        "{text}\n[comm]\nneighbour_timeout_s = 0.2\n[comm.neighbour_state]\nlatency_s = 0.09\n"
    );
    let plain = Scenario::parse(&late, "late.toml").expect("valid");
    let aware = Scenario::parse(
        &format!("{late}\n[safety_filter.delay_aware]\nmax_age_s = 0.2\n"),
        "aware.toml",
    )
    .expect("valid");
    let radius = plain.avoidance.safety_radius_m;
    let without = in_process_run(&plain);
    eprintln!(
        "90 ms late, plain barrier: closest {:.3} m",
        closest(&without)
    );
    assert!(closest(&without) < radius && without.collisions > 0);
    let with = swarm_tests::assert_meets_claims(&aware, &mut ());
    eprintln!("90 ms late, delay-aware: closest {:.3} m", closest(&with));
    assert!(closest(&with) >= radius && with.collisions == 0);
}
