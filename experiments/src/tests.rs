//! Tests of the sweep's directories as `swarm sweep merge` meets them from others:
//! mutated `sweep.json` and `results.csv` files end with an error naming the file, never a
//! panic and never an allocation the files cannot back.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// Two shards of c1-goal over 2 latencies × 2 seeds, 0.2 s each, in `dir`.
fn two_shards(dir: &Path) -> [PathBuf; 2] {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/c1-goal.toml");
    [0, 1].map(|index| {
        let out = dir.join(format!("shard-{index}"));
        let request = Request {
            scenario: scenario.clone(),
            links: Vec::new(),
            latency_s: Some(vec![0.0, 0.005]),
            jitter_s: None,
            loss: None,
            seeds: Some(vec![1, 2]),
            duration_s: Some(0.2),
            runner: Runner::InProcess,
            jobs: 1,
            out: Some(out.clone()),
            shard: Shard { index, count: 2 },
            resume: false,
            command_line: Vec::new(),
        };
        run(&request).unwrap();
        out
    })
}

/// The mutations' random numbers, seeded: the same mutations on every run.
struct Mutations(ChaCha8Rng);

impl Mutations {
    fn below(&mut self, n: usize) -> usize {
        self.0.random_range(0..n.max(1))
    }
}

/// `text` with one mutation: a flipped bit, a truncation, a number replaced by a
/// hostile one (0, −1, 2⁶⁴−1, 2⁴⁰, 1e308, NaN), or a line dropped or repeated.
fn mutate(text: &str, m: &mut Mutations) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    match m.below(4) {
        0 => {
            let at = m.below(bytes.len());
            bytes[at] ^= 1 << m.below(8);
        }
        1 => bytes.truncate(m.below(bytes.len())),
        2 => {
            let digits: Vec<usize> = (0..bytes.len())
                .filter(|&i| {
                    bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_digit())
                })
                .collect();
            if let Some(&start) = digits.get(m.below(digits.len())) {
                let end = (start..bytes.len())
                    .find(|&i| !bytes[i].is_ascii_digit())
                    .unwrap_or(bytes.len());
                let hostile = [
                    "0",
                    "-1",
                    "18446744073709551615",
                    "1099511627776",
                    "1e308",
                    "NaN",
                ];
                let with = hostile[m.below(hostile.len())].as_bytes();
                bytes.splice(start..end, with.iter().copied());
            }
        }
        _ => {
            let mut lines: Vec<&str> = text.lines().collect();
            let at = m.below(lines.len());
            if m.below(2) == 0 {
                lines.remove(at);
            } else {
                lines.insert(at, lines[at]);
            }
            bytes = (lines.join("\n") + "\n").into_bytes();
        }
    }
    bytes
}

#[test]
fn mutated_parts_meet_merge_with_an_error_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let parts = two_shards(dir.path());
    let out = dir.path().join("merged");
    // The negative control: the parts as written merge.
    merge(&parts, Some(&out), Vec::new()).unwrap();
    let originals =
        [SWEEP_JSON, RESULTS_CSV].map(|name| std::fs::read_to_string(parts[0].join(name)).unwrap());
    let mut m = Mutations(ChaCha8Rng::seed_from_u64(0x5eed));
    let (mut refused, mut panics) = (0, Vec::new());
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for i in 0..1000 {
        let which = i % 2;
        let name = [SWEEP_JSON, RESULTS_CSV][which];
        std::fs::write(parts[0].join(name), mutate(&originals[which], &mut m)).unwrap();
        match catch_unwind(AssertUnwindSafe(|| merge(&parts, Some(&out), Vec::new()))) {
            Ok(Err(e)) => {
                refused += 1;
                let message = e.to_string();
                assert!(
                    message.contains("shard-0") || matches!(e, MergeError::Output(_)),
                    "mutation {i} of {name}: the error does not name the part: {message}"
                );
            }
            Ok(Ok(_)) => {}
            Err(_) => panics.push(format!("mutation {i} of {name}")),
        }
        std::fs::write(parts[0].join(name), &originals[which]).unwrap();
    }
    std::panic::set_hook(hook);
    assert!(panics.is_empty(), "{} panics: {panics:?}", panics.len());
    assert!(
        refused > 500,
        "{refused} of 1000 refused: the mutations reach merge"
    );
}

#[test]
fn a_forged_plan_or_shard_is_refused_before_the_grid_is_allocated() {
    let dir = tempfile::tempdir().unwrap();
    let parts = two_shards(dir.path());
    let path = parts[0].join(SWEEP_JSON);
    let original: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    // Each would have panicked or aborted: a step of 0 over the grid's indices, a
    // vector of 2⁴⁰ slots, a remainder by 0 levels.
    type Forge = fn(&mut serde_json::Value);
    let forgeries: [(&str, Forge, &str); 4] = [
        (
            "shard count 0",
            |v| v["shard"]["count"] = 0.into(),
            "is not a part of a grid",
        ),
        (
            "2^40 points",
            |v| v["plan"]["points"] = (1u64 << 40).into(),
            "not 1099511627776",
        ),
        (
            "no seeds",
            |v| v["plan"]["grid"]["seeds"] = serde_json::json!([]),
            "no level",
        ),
        (
            "no latency",
            |v| v["plan"]["grid"]["latency_s"] = serde_json::json!({ "swept": [] }),
            "no level",
        ),
    ];
    for (what, forge, expected) in forgeries {
        let mut forged = original.clone();
        forge(&mut forged);
        std::fs::write(&path, forged.to_string()).unwrap();
        let e = merge(&parts, None, Vec::new()).unwrap_err().to_string();
        assert!(
            e.contains(&path.display().to_string()) && e.contains(expected),
            "{what}: {e}"
        );
    }
    // A forgery consistent in itself: four axes of 1024 levels (2⁴⁰ points), a shard
    // of 2⁴⁰ parts and one row. Every part's own check passes; the grid is not
    // allocated for it, only the rows the parts hold.
    let mut forged = original.clone();
    let levels: Vec<f64> = (0..1024).map(f64::from).collect();
    for axis in ["latency_s", "jitter_s", "loss"] {
        forged["plan"]["grid"][axis] = serde_json::json!({ "swept": levels });
    }
    forged["plan"]["grid"]["seeds"] = (1..=1024u64).collect::<Vec<_>>().into();
    forged["plan"]["points"] = (1u64 << 40).into();
    forged["shard"] = serde_json::json!({ "index": 0, "count": 1u64 << 40 });
    std::fs::write(&path, forged.to_string()).unwrap();
    let csv = parts[0].join(RESULTS_CSV);
    let text = std::fs::read_to_string(&csv).unwrap();
    let one_row: Vec<&str> = text.lines().take(2).collect();
    std::fs::write(&csv, one_row.join("\n") + "\n").unwrap();
    let e = merge(&[parts[0].clone()], None, Vec::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("hold 1 of the 1099511627776 grid points"), "{e}");
}
