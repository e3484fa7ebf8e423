//! Loading the shipped scenarios, and the messages a user gets for broken ones.

use super::*;

const C1_GOAL: &str = include_str!("../../../scenarios/c1-goal.toml");

fn problems(text: &str) -> Vec<Problem> {
    match Scenario::parse(text, "test.toml") {
        Err(ScenarioError::Invalid { problems, .. }) => problems,
        other => panic!("expected an invalid scenario, got {other:?}"),
    }
}

fn parse_message(text: &str) -> String {
    match Scenario::parse(text, "test.toml") {
        Err(e @ ScenarioError::Parse { .. }) => e.to_string(),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn shipped_scenarios_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                path.file_stem().unwrap().to_str(),
                Some(s.name.as_str()),
                "file named after its scenario"
            );
            loaded += 1;
        }
    }
    assert!(loaded >= 2);
}

#[test]
fn c1_goal_reads_the_thesis_values() {
    let s = Scenario::parse(C1_GOAL, "c1-goal.toml").unwrap();
    assert_eq!(s.fleet.count, 12);
    assert_eq!(s.timing.substeps(), 2);
    assert_eq!(s.timing.ticks(), 15_000);
    assert_eq!(s.start_positions()[5], [1.5, 1.5, 0.0]);
    let [x, y, _] = s.reference.formation.offset(3, 12);
    assert!((x - 5.0).abs() < 1e-12 && y.abs() < 1e-12);
}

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
fn unknown_controller_names_the_line() {
    let text = C1_GOAL.replace("kind = \"c1\"", "kind = \"c9\"");
    let message = parse_message(&text);
    let line = text.lines().position(|l| l.contains("\"c9\"")).unwrap() + 1;
    assert!(message.contains(&format!("line {line}")), "{message}");
    assert!(message.contains("c9"), "{message}");
}

#[test]
fn empty_fleet_is_rejected() {
    let text = C1_GOAL.replace("count = 12", "count = 0");
    assert_eq!(problems(&text)[0].key, "fleet.count");
}

#[test]
fn nan_is_rejected() {
    let text = C1_GOAL.replace("k2 = 2.0", "k2 = nan");
    let p = problems(&text);
    assert_eq!(p[0].key, "controller.k2");
    assert!(p[0].message.contains("finite"));
}

#[test]
fn misspelt_key_is_a_located_parse_error() {
    let text = C1_GOAL.replace("arm_length_m", "arm_lenght_m");
    let message = parse_message(&text);
    assert!(
        message.contains("arm_lenght_m") && message.contains("line"),
        "{message}"
    );
}

#[test]
fn physics_step_must_divide_control_period() {
    let text = C1_GOAL.replace("control_period_s = 0.002", "control_period_s = 0.0025");
    assert_eq!(problems(&text)[0].key, "timing.control_period_s");
    let text = C1_GOAL.replace("physics_step_s = 0.001", "physics_step_s = 0.002");
    assert_eq!(problems(&text)[0].key, "timing.physics_step_s");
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

#[test]
fn every_problem_is_reported_at_once() {
    let text = C1_GOAL
        .replace("k1 = 1.0", "k1 = 0.0")
        .replace("mass_kg = 0.35", "mass_kg = 0.0");
    assert_eq!(problems(&text).len(), 2);
}
