//! Loading the shipped scenarios, and the messages a user gets for a file that does not
//! parse or holds more than one problem.

use std::path::Path;

use super::fixtures::*;
use super::*;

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
fn unknown_controller_names_the_line() {
    let text = C1_GOAL.replace("kind = \"c1\"", "kind = \"c9\"");
    let message = parse_message(&text);
    let line = text.lines().position(|l| l.contains("\"c9\"")).unwrap() + 1;
    assert!(message.contains(&format!("line {line}")), "{message}");
    assert!(message.contains("c9"), "{message}");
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
fn every_problem_is_reported_at_once() {
    let text = C1_GOAL
        .replace("k1 = 1.0", "k1 = 0.0")
        .replace("mass_kg = 0.35", "mass_kg = 0.0");
    assert_eq!(problems(&text).len(), 2);
}
