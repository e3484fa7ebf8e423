//! The workspace's layers (docs/architecture.md): every crate's dependencies point to its
//! own layer or below, every crate has a layer, and the data and engine layers link no
//! runtime, recorder or command-line library.

use std::collections::BTreeMap;
use std::path::Path;

/// The layers, lowest first, as docs/architecture.md draws them.
const LAYERS: &[(&str, &[&str])] = &[
    ("data", &["swarm-schemas"]),
    (
        "engines",
        &[
            "swarm-network",
            "swarm-world",
            "swarm-agent",
            "swarm-measure",
        ],
    ),
    ("runtimes", &["swarm-ipc", "swarm-remote"]),
    (
        "products",
        &[
            "swarm-recorder",
            "swarm-supervisor",
            "swarm-figures",
            "swarm-experiments",
            "swarm-bench",
            "swarm-agent-sdk",
        ],
    ),
    ("binary", &["swarm"]),
    ("tests", &["swarm-tests"]),
];

/// What the data and engine layers may not link, not even optionally: the math and the
/// types know nothing of transport, recording or the command line.
const NOT_BELOW_RUNTIMES: &[&str] = &["iceoryx2", "nix", "zenoh", "mcap", "foxglove", "clap"];

/// A crate: its package name and its normal dependencies (not dev or build).
#[derive(Debug)]
struct Manifest {
    name: String,
    dependencies: Vec<String>,
}

fn layer_of(name: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, crates)| crates.contains(&name))
}

/// Every arrow that breaks the layering, in words; empty when there is none.
fn violations(manifests: &[Manifest]) -> Vec<String> {
    let mut found = Vec::new();
    for m in manifests {
        let Some(layer) = layer_of(&m.name) else {
            found.push(format!(
                "{} has no layer: add it to docs/architecture.md and to LAYERS",
                m.name
            ));
            continue;
        };
        for dep in &m.dependencies {
            if let Some(dep_layer) = layer_of(dep)
                && dep_layer > layer
            {
                found.push(format!(
                    "{} ({}) depends on {} ({}), a layer above it",
                    m.name, LAYERS[layer].0, dep, LAYERS[dep_layer].0
                ));
            }
            if layer <= 1 && NOT_BELOW_RUNTIMES.contains(&dep.as_str()) {
                found.push(format!(
                    "{} ({}) depends on {dep}, which belongs to a runtime or a product",
                    m.name, LAYERS[layer].0
                ));
            }
        }
    }
    found
}

fn read_manifest(path: &Path) -> Manifest {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let table: toml::Table = text
        .parse()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let name = table["package"]["name"].as_str().unwrap().to_owned();
    let dependencies = table
        .get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| d.keys().cloned().collect())
        .unwrap_or_default();
    Manifest { name, dependencies }
}

fn workspace_manifests() -> Vec<Manifest> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let table: toml::Table = text.parse().unwrap();
    table["workspace"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|member| read_manifest(&root.join(member.as_str().unwrap()).join("Cargo.toml")))
        .collect()
}

#[test]
fn every_dependency_points_down() {
    let manifests = workspace_manifests();
    assert_eq!(
        manifests.len(),
        LAYERS.iter().map(|(_, c)| c.len()).sum::<usize>(),
        "every crate of the workspace has a layer, and every layer's crate is in the workspace"
    );
    let found = violations(&manifests);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn an_arrow_up_or_a_crate_without_a_layer_is_refused() {
    let manifest = |name: &str, deps: &[&str]| Manifest {
        name: name.to_owned(),
        dependencies: deps.iter().map(|d| d.to_string()).collect(),
    };
    let found = violations(&[
        manifest("swarm-schemas", &["swarm-world"]),
        manifest("swarm-world", &["swarm-schemas", "iceoryx2"]),
        manifest("swarm-recorder", &["swarm-measure", "swarm-schemas"]),
        manifest("swarm-new", &[]),
    ]);
    let by_crate: BTreeMap<&str, usize> = ["swarm-schemas", "swarm-world", "swarm-new"]
        .into_iter()
        .map(|c| (c, found.iter().filter(|f| f.starts_with(c)).count()))
        .collect();
    assert_eq!(by_crate["swarm-schemas"], 1, "{found:?}");
    assert_eq!(by_crate["swarm-world"], 1, "{found:?}");
    assert_eq!(by_crate["swarm-new"], 1, "{found:?}");
    assert_eq!(found.len(), 3, "{found:?}");
}
