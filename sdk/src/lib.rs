//! Fly your own controller on the vehicles of a swarm run.
//!
//! A scenario's `[external]` table (or `swarm run --agent-cmd`) makes the supervisor start
//! a program of yours for each of its vehicles, in place of the built-in agent. Built on
//! this crate, that program is a few lines around your [`Controller`]: [`fly`] reads which
//! vehicle of which run it is from the environment the supervisor sets, joins the run's
//! shared memory, and runs the same agent loop as the built-in agent — the same sensing
//! rule (neighbours inside the sensing radius only), the state channels with their ages, a
//! follower's beacons, the lockstep answer — stepping your controller once per control
//! period until the run ends.
//!
//! ```no_run
//! use swarm_agent_sdk::{Controller, Perception, Step, Vehicle};
//!
//! struct Hover { id: u32, weight_n: f64 }
//!
//! impl Controller for Hover {
//!     fn step(&mut self, p: &Perception) -> Step {
//!         let command = swarm_agent_sdk::Command::thrust_torque(self.id, p.tick, self.weight_n, [0.0; 3]);
//!         Step { command, telemetry: swarm_agent_sdk::telemetry(self.id, p.tick), beacon: None }
//!     }
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     swarm_agent_sdk::fly(|v: &Vehicle| Hover { id: v.id, weight_n: 0.35 * 9.81 })
//! }
//! ```
//!
//! The contract with the supervisor, for programs in any language, is in
//! docs/external-agents.md; `examples/formation.rs` is a complete formation controller.

use std::path::PathBuf;
use std::process::ExitCode;

pub mod c_abi;

pub use nalgebra;
pub use swarm_agent::reference::ReferencePoint;
pub use swarm_agent::role::FormationReference;
pub use swarm_agent::sensing::{LeaderState, Neighbour, OwnState, Perception};
pub use swarm_agent::{AgentExit, Controller, Step};
pub use swarm_schemas::scenario::{QuadrotorParams, VehicleModel};
pub use swarm_schemas::wire::{Beacon, Command, Telemetry};
pub use swarm_schemas::{GRAVITY_M_S2, Scenario};

use swarm_agent::Agent;
use swarm_ipc::agent_process::{AgentError, AgentOptions, run_agents_with};
use swarm_ipc::{RunId, WaitStrategy};

/// Which vehicle of which run this process flies, as the supervisor said.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// The vehicle's id: its index in the fleet.
    pub id: u32,
    /// The run's id.
    pub run: String,
    /// The run's scenario, as the supervisor wrote it (overrides applied), validated.
    pub scenario: Scenario,
    /// Where it is: the run's `scenario.toml`.
    pub scenario_file: PathBuf,
    /// How to wait for frames (`swarm run --wait`).
    pub wait: WaitStrategy,
}

/// Why an external agent could not fly.
#[derive(Debug, thiserror::Error)]
pub enum SdkError {
    /// A variable the supervisor sets is missing or malformed: the program was not
    /// started by `swarm run`.
    #[error(
        "{name} is {}: this program flies a vehicle of a swarm run, and `swarm run` starts \
         it with SWARM_VEHICLE, SWARM_RUN and SWARM_SCENARIO set (a scenario's [external] \
         table or --agent-cmd)",
        match value { Some(v) => format!("`{v}`, not {what}"), None => "not set".to_owned() }
    )]
    Environment {
        name: &'static str,
        value: Option<String>,
        what: &'static str,
    },
    /// The scenario file could not be read or is invalid.
    #[error(transparent)]
    Scenario(#[from] swarm_schemas::scenario::ScenarioError),
    /// The vehicle is not one of the scenario's.
    #[error("vehicle {id}: the scenario has vehicles 0 to {}", count.saturating_sub(1))]
    NoSuchVehicle { id: u32, count: usize },
    /// [`Vehicle::from_env`] in a process started for several vehicles.
    #[error(
        "this process was started for vehicles {ids:?} (--agents-per-process), and \
         Vehicle::from_env gives one (hint: Vehicle::all_from_env and try_fly_all, or fly)"
    )]
    Group { ids: Vec<u32> },
    /// The agent loop failed (the world died, a signal, the run's memory).
    #[error(transparent)]
    Agent(#[from] AgentError),
}

impl Vehicle {
    /// The vehicle the supervisor started this process for: `SWARM_VEHICLE`, `SWARM_RUN`,
    /// `SWARM_SCENARIO` and (optional) `SWARM_WAIT`. A process started for a group
    /// (`--agents-per-process`) is refused ([`SdkError::Group`]): flying only one of its
    /// vehicles would leave the others silent; [`Vehicle::all_from_env`] and [`fly`]
    /// take groups.
    pub fn from_env() -> Result<Vehicle, SdkError> {
        let mut all = Vehicle::all_from_env()?;
        if all.len() > 1 {
            return Err(SdkError::Group {
                ids: all.iter().map(|v| v.id).collect(),
            });
        }
        Ok(all.swap_remove(0))
    }

    /// Every vehicle the supervisor started this process for, in id order: those of
    /// `SWARM_VEHICLES` (`3,4,5`, a group of `--agents-per-process`), or the one of
    /// `SWARM_VEHICLE`.
    pub fn all_from_env() -> Result<Vec<Vehicle>, SdkError> {
        let var = |name: &'static str| std::env::var(name).ok();
        let required = |name: &'static str, what: &'static str| {
            var(name).ok_or(SdkError::Environment {
                name,
                value: None,
                what,
            })
        };
        let (name, what) = match var("SWARM_VEHICLES") {
            Some(_) => ("SWARM_VEHICLES", "vehicle ids separated by commas"),
            None => ("SWARM_VEHICLE", "a vehicle id"),
        };
        let ids_text = required(name, what)?;
        let ids: Vec<u32> = ids_text
            .split(',')
            .map(|id| id.trim().parse())
            .collect::<Result<_, _>>()
            .ok()
            .filter(|ids: &Vec<u32>| !ids.is_empty())
            .ok_or_else(|| SdkError::Environment {
                name,
                value: Some(ids_text.clone()),
                what,
            })?;
        let run = required("SWARM_RUN", "a run id")?;
        let scenario_file = PathBuf::from(required("SWARM_SCENARIO", "a scenario file")?);
        let wait = match var("SWARM_WAIT") {
            None => WaitStrategy::Event,
            Some(text) => WaitStrategy::parse(&text).map_err(|_| SdkError::Environment {
                name: "SWARM_WAIT",
                value: Some(text.clone()),
                what: "a wait strategy",
            })?,
        };
        let scenario = Scenario::load(&scenario_file)?;
        let count = scenario.fleet.count;
        if let Some(&id) = ids.iter().find(|&&id| id as usize >= count) {
            return Err(SdkError::NoSuchVehicle { id, count });
        }
        if ids.windows(2).any(|w| w[1] != w[0] + 1) {
            return Err(SdkError::Environment {
                name,
                value: Some(ids_text.clone()),
                what: "consecutive vehicle ids, as the supervisor groups them",
            });
        }
        Ok(ids
            .into_iter()
            .map(|id| Vehicle {
                id,
                run: run.clone(),
                scenario: scenario.clone(),
                scenario_file: scenario_file.clone(),
                wait,
            })
            .collect())
    }

    /// The reference this vehicle tracks in the formation: its place in the virtual
    /// structure, a leader's among the groups, or a follower's from its leader's beacons.
    pub fn reference(&self) -> FormationReference {
        FormationReference::for_vehicle(&self.scenario, self.id)
    }

    /// Its quadrotor's parameters; `None` for a point-mass fleet.
    pub fn quadrotor(&self) -> Option<&QuadrotorParams> {
        match &self.scenario.fleet.model {
            VehicleModel::Quadrotor(params) => Some(params),
            VehicleModel::PointMass(_) => None,
        }
    }
}

/// Flies `controller` as `vehicle` until the run ends: the built-in agent's loop, ports
/// and sensing, with this controller.
pub fn try_fly(
    vehicle: &Vehicle,
    controller: impl Controller + Send + 'static,
) -> Result<AgentExit, SdkError> {
    let mut controller = Some(controller);
    try_fly_all(std::slice::from_ref(vehicle), |_| {
        controller.take().expect("one vehicle, one controller")
    })
}

/// Flies every vehicle of `vehicles` (consecutive ids of one run, as
/// [`Vehicle::all_from_env`] gives them) in this process, each with the controller `make`
/// builds for it, until the run ends: the built-in agent's loop for a group, one wake-up
/// per frame for all of them.
pub fn try_fly_all<C: Controller + Send + 'static>(
    vehicles: &[Vehicle],
    mut make: impl FnMut(&Vehicle) -> C,
) -> Result<AgentExit, SdkError> {
    let Some(first) = vehicles.first() else {
        return Err(SdkError::Environment {
            name: "SWARM_VEHICLES",
            value: Some(String::new()),
            what: "at least one vehicle id",
        });
    };
    let run = RunId::new(&first.run).map_err(|_| SdkError::Environment {
        name: "SWARM_RUN",
        value: Some(first.run.clone()),
        what: "a run id",
    })?;
    let options = AgentOptions {
        wait: first.wait,
        ..AgentOptions::default()
    };
    let scenario = &first.scenario;
    let ids = first.id..first.id + vehicles.len() as u32;
    let exit = run_agents_with(scenario, &run, ids, &options, |id| {
        let vehicle = &vehicles[(id - first.id) as usize];
        let controller: Box<dyn Controller + Send> = Box::new(make(vehicle));
        Agent::with_controller(scenario, id, controller)
    })?;
    Ok(exit)
}

/// The program's `main`: every vehicle the supervisor started it for
/// ([`Vehicle::all_from_env`]: one, or a group with `--agents-per-process`), each with
/// the controller `make` builds for it, flown with [`try_fly_all`]. An error is printed
/// with its causes on stderr (the run's log of this process) and gives exit code 1.
pub fn fly<C: Controller + Send + 'static>(make: impl FnMut(&Vehicle) -> C) -> ExitCode {
    let flown = Vehicle::all_from_env().and_then(|vehicles| try_fly_all(&vehicles, make));
    match flown {
        Ok(_) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            let mut source = std::error::Error::source(&error);
            while let Some(cause) = source {
                eprintln!("  caused by: {cause}");
                source = cause.source();
            }
            ExitCode::FAILURE
        }
    }
}

/// A telemetry record of tick `tick` with nothing filled in but its vehicle: what a
/// controller that computes none of the logged quantities sends.
pub fn telemetry(id: u32, tick: u64) -> Telemetry {
    Telemetry {
        id,
        tick,
        ..Telemetry::default()
    }
}
