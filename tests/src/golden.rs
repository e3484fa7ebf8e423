//! Recorded summaries of the shipped scenarios: every in-process run of a shipped file must
//! give the summary in `tests/golden/<name>.json` bit for bit (wall time aside), so a
//! refactoring that changes any figure fails, and a deliberate change is re-recorded with
//! `SWARM_BLESS=1 cargo test --workspace --release shipped` and reviewed in the diff.

use std::path::PathBuf;

use swarm_schemas::summary::Summary;

use crate::{assert_meets_claims, scenario};

/// The recorded summary of shipped scenario `name`.
pub fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("golden/{name}.json"))
}

/// `summary` with what differs between identical runs (the wall time) zeroed.
pub fn comparable(mut summary: Summary) -> Summary {
    summary.wall_time_s = 0.0;
    summary
}

/// Flies shipped scenario `name` in-process, checks it against its `[expect]`, and
/// compares its summary with the recorded one (or records it, with `SWARM_BLESS=1`).
pub fn fly_shipped(name: &str) {
    let s = scenario(name);
    let summary = match s.external {
        None => comparable(assert_meets_claims(&s, &mut ())),
        Some(_) => fly_external(&s),
    };
    let text = serde_json::to_string_pretty(&summary).expect("a summary serialises") + "\n";
    let path = path(name);
    if std::env::var_os("SWARM_BLESS").is_some() {
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        return;
    }
    let recorded = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (hint: record it with SWARM_BLESS=1 and review the file)",
            path.display()
        )
    });
    // Text against text: the shortest round-trip form of every f64 is compared, so a
    // difference in the last bit fails.
    if recorded != text {
        let want: serde_json::Value = serde_json::from_str(&recorded).expect("it parses");
        let got = serde_json::to_value(&summary).unwrap();
        panic!(
            "{name}: the summary differs from {} at {}",
            path.display(),
            first_difference(&want, &got, String::new())
        );
    }
}

/// Flies an `[external]` shipped scenario as `swarm run` does, its program the example
/// this build made (see [`crate::external_program`]), and checks its claims; the summary
/// with what differs between identical lockstep runs zeroed: the wall time, and the
/// wall-clock timing of the links between the processes (`comm`).
fn fly_external(s: &swarm_schemas::Scenario) -> Summary {
    let out = crate::temp_dir();
    let program = crate::external_program(s);
    let ran = crate::swarm()
        .arg("run")
        .arg(crate::scenario_path(&s.name))
        .arg("--out")
        .arg(out.path())
        .arg("--agent-cmd")
        .arg(&program)
        .arg("--quiet")
        .status()
        .expect("swarm runs");
    let summary = crate::read_summary(out.path());
    assert!(
        ran.success(),
        "{}: swarm run exited {ran}: {summary:?}",
        s.name
    );
    crate::check_claims(s, &summary);
    let mut summary = comparable(summary);
    summary.comm = None;
    summary
}

/// The JSON path of the first difference between `want` and `got`, with both values.
fn first_difference(want: &serde_json::Value, got: &serde_json::Value, at: String) -> String {
    use serde_json::Value;
    match (want, got) {
        (Value::Object(a), Value::Object(b)) => {
            for (key, value) in a {
                let other = b.get(key).unwrap_or(&Value::Null);
                if value != other {
                    return first_difference(value, other, format!("{at}.{key}"));
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                if x != y {
                    return first_difference(x, y, format!("{at}[{i}]"));
                }
            }
        }
        _ => {}
    }
    format!("{at}: recorded {want}, now {got}")
}
