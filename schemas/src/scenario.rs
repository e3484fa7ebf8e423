//! The scenario file: what a user writes to describe one experiment, and the checks that
//! turn a typo or an impossible value into a message naming the file, line and column.
//! One module per table of the file (`timing`, `fleet`, `reference`, `controller`, …),
//! validation likewise (module `validate`); every type is re-exported here.
//!
//! Units are SI and every length is in metres; the earth frame is NED (z down), so an
//! altitude h is written z = -h.

mod adaptation;
mod attitude_loop;
mod avoidance;
pub mod comm;
mod controller;
mod crash;
mod error;
mod expect;
pub mod external;
mod fleet;
mod leader_follower;
mod locate;
mod obstacle;
mod onboard;
mod reference;
mod safety_filter;
mod signal;
mod timing;
mod truth;
mod validate;

#[cfg(test)]
mod fixtures;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use adaptation::{C3Adaptation, Ch3Adaptation};
pub use attitude_loop::{AttitudeLoop, CommandFilterSpec, Sends, ThrustLimits};
pub use avoidance::{AvoidanceSpec, SensingSpec, TwoSided};
pub use controller::{
    C1Gains, C2Gains, C2Observers, C3Gains, C5Gains, Ch3QuaternionGains, ControllerSpec, Se3Gains,
    Takeoff, TakeoffAttitude,
};
pub use crash::CrashRule;
pub use error::{Problem, ScenarioError};
pub use expect::Expect;
pub use external::External;
pub use fleet::{Fleet, PointMassParams, QuadrotorParams, RotorParams, StartLayout, VehicleModel};
pub use leader_follower::{FollowerReference, FormationMotion, Group, Role};
pub use obstacle::{Cylinder, ObstacleGrid, ObstacleSpec};
pub use onboard::Onboard;
pub use reference::{FormationSpec, PathSpec, Reference};
pub use safety_filter::{DelayAwareSpec, DelayBounds, SafetyFilterSpec};
pub use signal::{Signal, Sine};
pub use timing::Timing;
pub use truth::{Noise, Truth, Variation};

/// A complete experiment: vehicles, reference, controller, safety radii and timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short identifier, e.g. `c1-goal`.
    pub name: String,
    /// One or two sentences for humans.
    #[serde(default)]
    pub description: String,
    /// Root of every random generator of the run (world truth, link model); with the same
    /// seed a lockstep run repeats bit for bit. Any u64.
    #[serde(default)]
    pub seed: u64,
    pub timing: Timing,
    pub fleet: Fleet,
    pub reference: Reference,
    pub controller: ControllerSpec,
    pub avoidance: AvoidanceSpec,
    pub sensing: SensingSpec,
    /// What the run is expected to achieve; the test suite checks these.
    pub expect: Expect,
    /// How the world departs from the nominal model: disturbances, noise, varying mass
    /// and inertia. World truth only: no agent reads it. Absent means the nominal world.
    #[serde(default)]
    pub truth: Option<Truth>,
    /// Vertical cylinders standing on the ground (thesis §4.6.3 cases 6–7); none if
    /// absent. `Scenario::cylinders` expands them.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// The links between world and agents and between agents (module [`comm`]); absent:
    /// perfect links.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub comm: Option<comm::Comm>,
    /// When the world counts a vehicle as crashed (module `crash`); absent: the
    /// [`CrashRule`] defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crash: Option<CrashRule>,
    /// The actuator-aware safety filter on every vehicle's commanded acceleration
    /// (module `safety_filter`); absent: the thesis's law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_filter: Option<SafetyFilterSpec>,
    /// Vehicles flown by a program of the user's, a process each (module [`external`]);
    /// absent: every vehicle flies `controller` in the built-in agent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub external: Option<External>,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Scenario::load_with(path, &[], |_| {})
    }

    /// Reads a scenario file, changes it with `adjust` (command-line overrides), then
    /// validates it once. `overridden` names the keys `adjust` sets; a problem with one of
    /// them is reported as set on the command line rather than located in the file.
    pub fn load_with(
        path: &Path,
        overridden: &[&str],
        adjust: impl FnOnce(&mut Scenario),
    ) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
        Scenario::parse_with(&text, &file, overridden, adjust)
    }

    /// Parses and validates scenario text; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        Scenario::parse_with(text, file, &[], |_| {})
    }

    /// [`Scenario::parse`] with overrides, as [`Scenario::load_with`].
    pub fn parse_with(
        text: &str,
        file: &str,
        overridden: &[&str],
        adjust: impl FnOnce(&mut Scenario),
    ) -> Result<Scenario, ScenarioError> {
        let mut scenario: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: file.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        adjust(&mut scenario);
        let mut problems = validate::check(&scenario);
        if problems.is_empty() {
            return Ok(scenario);
        }
        for problem in &mut problems {
            if overridden.iter().any(|key| problem.key.starts_with(key)) {
                problem.message.push_str(" (set on the command line)");
            } else {
                problem.location = locate::line_column(text, &problem.key);
            }
        }
        Err(ScenarioError::Invalid {
            file: file.to_owned(),
            problems,
        })
    }

    /// Every obstacle, expanded (grids drawn from their seeds), in file order.
    pub fn cylinders(&self) -> Vec<Cylinder> {
        self.obstacles
            .iter()
            .flat_map(ObstacleSpec::cylinders)
            .collect()
    }

    /// The group vehicle `index` leads or follows in, with its role; `None` without
    /// groups.
    pub fn role(&self, index: usize) -> Option<(usize, Role)> {
        self.fleet.groups.iter().enumerate().find_map(|(g, group)| {
            if group.leader == index {
                Some((g, Role::Leader))
            } else {
                group
                    .followers
                    .iter()
                    .position(|&f| f == index)
                    .map(|k| (g, Role::Follower(k)))
            }
        })
    }

    /// The scenario's crash rule, its defaults where it sets none.
    pub fn crash_rule(&self) -> CrashRule {
        self.crash.unwrap_or_default()
    }

    /// Start position of every vehicle, in vehicle order.
    pub fn start_positions(&self) -> Vec<[f64; 3]> {
        self.fleet
            .start
            .positions(self.fleet.count, self.seed)
            .expect("validated layout")
    }
}

#[cfg(test)]
mod tests;
