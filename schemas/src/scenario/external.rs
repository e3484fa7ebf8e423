//! `[external]`: vehicles whose software is a program of the user's, one process per
//! vehicle, under the run's lockstep clock and links (docs/external-agents.md).
//!
//! ```toml
//! [external]
//! command = ["target/release/examples/formation", "--vehicle", "{id}"]
//! vehicles = [3, 4, 5]   # absent: every vehicle
//! ```
//!
//! The supervisor starts `command` for each such vehicle in place of the built-in agent,
//! with `{id}`, `{run}`, `{scenario}` and `{out}` replaced (the vehicle, the run id, the
//! run's scenario file and its output directory) and the same in the environment
//! (`SWARM_VEHICLE`, `SWARM_RUN`, `SWARM_SCENARIO`, `SWARM_OUT`); it supervises it like a
//! built-in agent. With `--agents-per-process K` it starts the program once per group of
//! K vehicles instead, `{ids}` (and `SWARM_VEHICLES`) the group's ids separated by commas,
//! `{id}` its first. The other vehicles fly the scenario's `[controller]`.

use serde::{Deserialize, Serialize};

/// `[external]`: which vehicles run the user's program, and how to start it.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct External {
    /// The program and its arguments; `{id}`, `{ids}`, `{run}`, `{scenario}` and `{out}`
    /// are replaced in each. A program without a `/` is looked up on `PATH`; a relative path
    /// is taken from the directory `swarm run` is started in.
    pub command: Vec<String>,
    /// The vehicles it flies, each once; empty (absent): every vehicle.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vehicles: Vec<usize>,
}

/// The words `command` may hold in braces, each replaced per vehicle.
pub const PLACEHOLDERS: [&str; 5] = ["{id}", "{ids}", "{run}", "{scenario}", "{out}"];

impl External {
    /// Whether vehicle `id` of a fleet runs the program.
    pub fn flies(&self, id: usize) -> bool {
        self.vehicles.is_empty() || self.vehicles.contains(&id)
    }

    /// `command` for the vehicles `ids` (one, or a group of `--agents-per-process`) of
    /// run `run`, its placeholders replaced.
    pub fn command_for(
        &self,
        ids: std::ops::Range<u32>,
        run: &str,
        scenario: &str,
        out: &str,
    ) -> Vec<String> {
        let id = ids.start.to_string();
        let list = id_list(ids);
        self.command
            .iter()
            .map(|word| {
                word.replace("{id}", &id)
                    .replace("{ids}", &list)
                    .replace("{run}", run)
                    .replace("{scenario}", scenario)
                    .replace("{out}", out)
            })
            .collect()
    }
}

/// `ids` as `SWARM_VEHICLES` and `{ids}` give them: `3,4,5`.
pub fn id_list(ids: std::ops::Range<u32>) -> String {
    ids.map(|id| id.to_string()).collect::<Vec<_>>().join(",")
}
