//! Fixtures for the test suite: the shipped scenarios, the `swarm` binary built in the
//! suite's own profile, and throw-away output directories.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use swarm_schemas::Scenario;

/// The workspace's `scenarios/` directory.
pub fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
}

/// Path of the shipped scenario `name` (without `.toml`).
pub fn scenario_path(name: &str) -> PathBuf {
    scenarios_dir().join(format!("{name}.toml"))
}

/// The shipped scenario `name`, loaded and validated.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// A command running the `swarm` binary, built once per test process in the profile the
/// tests were built with.
pub fn swarm() -> Command {
    static BINARY: OnceLock<PathBuf> = OnceLock::new();
    let path = BINARY.get_or_init(|| {
        let build = escargot::CargoBuild::new()
            .package("swarm-supervisor")
            .bin("swarm")
            .manifest_path(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml"));
        let build = if cfg!(debug_assertions) {
            build
        } else {
            build.release()
        };
        build
            .run()
            .unwrap_or_else(|e| panic!("cannot build swarm: {e}"))
            .path()
            .to_owned()
    });
    Command::new(path)
}

/// A fresh directory, removed when dropped.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("swarm-test-")
        .tempdir()
        .expect("cannot create a temporary directory")
}
