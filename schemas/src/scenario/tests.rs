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
    let [x, y, _] = s.reference.formation.offset(3, 12, s.seed);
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

/// The shipped scenario texts, by file name.
fn shipped() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    files.sort();
    files
}

/// Dotted key path (array indices as numbers) of every float in `value`.
fn float_paths(value: &toml::Value, path: &str, out: &mut Vec<String>) {
    let join = |segment: &str| {
        if path.is_empty() {
            segment.to_owned()
        } else {
            format!("{path}.{segment}")
        }
    };
    match value {
        toml::Value::Float(_) => out.push(path.to_owned()),
        toml::Value::Table(t) => t.iter().for_each(|(k, v)| float_paths(v, &join(k), out)),
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                float_paths(v, &join(&i.to_string()), out);
            }
        }
        _ => {}
    }
}

/// `text` with the value at `path` replaced by `new`.
fn with_value(text: &str, path: &str, new: toml::Value) -> String {
    let mut doc: toml::Value = toml::from_str(text).unwrap();
    let mut at = &mut doc;
    for segment in path.split('.') {
        at = match at {
            toml::Value::Table(t) => t.get_mut(segment).unwrap(),
            toml::Value::Array(a) => &mut a[segment.parse::<usize>().unwrap()],
            other => panic!("{path}: {segment} under {other:?}"),
        };
    }
    *at = new;
    toml::to_string(&doc).unwrap()
}

/// Problems of `text` at exactly `key`.
fn problems_at(text: &str, key: &str) -> Vec<Problem> {
    problems(text)
        .into_iter()
        .filter(|p| p.key == key)
        .collect()
}

#[test]
fn every_number_of_every_shipped_scenario_far_out_of_range_is_refused_with_its_range() {
    let mut checked = 0;
    for (file, text) in shipped() {
        let mut paths = Vec::new();
        float_paths(&toml::from_str(&text).unwrap(), "", &mut paths);
        for path in paths {
            for absurd in [1e12, -1e12, f64::NAN] {
                let mutated = with_value(&text, &path, toml::Value::Float(absurd));
                let at = problems_at(&mutated, &path);
                assert!(
                    at.iter()
                        .any(|p| p.message.contains(" in [") && p.location.is_some()),
                    "{file}: {path} = {absurd} is not refused with its range: {at:?}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn absurd_values_are_refused_with_key_range_and_value() {
    let cases = [
        // The measured cases of a well-formed but absurd scenario.
        (
            C1_GOAL,
            "fleet.start.spacing_m",
            toml::Value::Float(1e308),
            "must be in [0.01, 100] m, got 1e308",
        ),
        (
            C2_SINE,
            "truth.velocity_disturbance.1.offset",
            toml::Value::Float(1e308),
            "must be in [-100, 100] m/s², got 1e308",
        ),
        (
            C1_GOAL,
            "fleet.model.mass_kg",
            toml::Value::Float(1e12),
            "must be in [0.01, 100] kg, got 1e12",
        ),
        (
            C1_GOAL,
            "fleet.start.rows",
            toml::Value::Integer(1 << 40),
            "must be between 1 and 1000",
        ),
        (
            C1_GOAL,
            "timing.duration_s",
            toml::Value::Float(1e-3),
            "at least one control period",
        ),
    ];
    for (text, key, value, message) in cases {
        let at = problems_at(&with_value(text, key, value.clone()), key);
        assert!(
            at.iter().any(|p| p.message.contains(message)),
            "{key} = {value}: {at:?}"
        );
    }
    let text = format!(
        "{C1_GOAL}\n[comm.command]\nlatency_s = 1e9\nrate_hz = 0.0\n\n[comm.failsafe]\nafter_s = 1e6\n"
    );
    for (key, message) in [
        ("comm.command.latency_s", "must be in [0, 10] s, got 1e9"),
        (
            "comm.command.rate_hz",
            "must be in [0.01, 1000000] Hz, got 0",
        ),
        (
            "comm.failsafe.after_s",
            "must be in [0.0001, 60] s, got 1000000",
        ),
    ] {
        let at = problems_at(&text, key);
        assert!(
            at.iter().any(|p| p.message.contains(message)),
            "{key}: {at:?}"
        );
    }
}

#[test]
fn a_start_outside_the_default_crash_bounds_is_refused() {
    let text = C1_GOAL.replace(
        "spacing_m = 1.5",
        "spacing_m = 1.5\norigin_m = [5e3, 0.0, 0.0]",
    );
    let at = problems_at(&text, "fleet.start");
    assert!(
        at.iter()
            .any(|p| p.message.contains("outside the crash bounds of 1000 m")),
        "{at:?}"
    );
}
