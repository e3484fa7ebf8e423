//! `swarm check`: validating scenario files without running them.

use std::path::PathBuf;

use swarm_schemas::Scenario;

use swarm_supervisor::exit_codes;

pub(crate) fn check(paths: &[PathBuf]) -> anyhow::Result<i32> {
    let mut failed = 0;
    for path in paths {
        match Scenario::load(path) {
            Ok(s) => println!(
                "{}: ok ({}, {} vehicles)",
                path.display(),
                s.name,
                s.fleet.count
            ),
            Err(e) => {
                eprintln!("error: {e}");
                failed += 1;
            }
        }
    }
    Ok(if failed == 0 {
        exit_codes::OK
    } else {
        exit_codes::ERROR
    })
}
