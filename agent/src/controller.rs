//! The interface every control law implements: a perception in, and out everything the
//! step produced (command, telemetry, a leader's beacon). [`crate::agent::Agent`] builds
//! the scenario's law and steps it.

use swarm_schemas::wire::{Beacon, Command, Telemetry};

use crate::sensing::Perception;

/// Everything one control step produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// What the actuators get.
    pub command: Command,
    /// What the law computed, for the log.
    pub telemetry: Telemetry,
    /// A group leader's beacon for its followers; `None` for every other vehicle.
    pub beacon: Option<Beacon>,
}

/// A vehicle's control law, stepped once per control period.
pub trait Controller {
    /// The step for the tick `perception` describes.
    fn step(&mut self, perception: &Perception) -> Step;
}
