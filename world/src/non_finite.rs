//! The first number of each vehicle that turns NaN or infinite — in a command the world
//! refuses, or in its state after a control period — kept once per vehicle until the
//! scheduler reports it (a `NOT_FINITE` event naming one of
//! `WorldEvent::NOT_FINITE_FIELDS`). A few `is_finite` checks per vehicle and tick.

use swarm_schemas::wire::{Command, SimTimeNs, VehicleState};

/// Where and when a vehicle's first non-finite number was found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonFinite {
    pub id: u32,
    /// The frame the world was at; for a state, the first frame that shows it.
    pub tick: u64,
    pub sim_time_ns: SimTimeNs,
    /// Index into `WorldEvent::NOT_FINITE_FIELDS`.
    pub field: usize,
}

/// The first non-finite field of `command`: thrust, then the vector's components, then
/// the attitude and the yaw of a setpoint.
pub fn in_command(command: &Command) -> Option<usize> {
    std::iter::once(command.thrust)
        .chain(command.vector)
        .position(|x| !x.is_finite())
        .or_else(|| command.attitude.iter().any(|x| !x.is_finite()).then_some(8))
        .or_else(|| (!command.yaw.is_finite()).then_some(9))
}

/// The first non-finite part of `state`: position, velocity, attitude, angular velocity.
pub fn in_state(state: &VehicleState) -> Option<usize> {
    let parts: [&[f64]; 4] = [
        &state.position,
        &state.velocity,
        &state.attitude,
        &state.angular_velocity,
    ];
    parts
        .iter()
        .position(|part| !part.iter().all(|x| x.is_finite()))
        .map(|k| 4 + k)
}

/// Per vehicle whether its first non-finite number was found, and those found since the
/// last [`Watch::take`].
#[derive(Debug)]
pub struct Watch {
    found: Vec<bool>,
    fresh: Vec<NonFinite>,
}

impl Watch {
    pub fn new(vehicles: usize) -> Watch {
        Watch {
            found: vec![false; vehicles],
            fresh: Vec::with_capacity(vehicles),
        }
    }

    /// Whether vehicle `index`'s first one is found already.
    pub fn found(&self, index: usize) -> bool {
        self.found.get(index).copied().unwrap_or(true)
    }

    /// Keeps `n` if it is its vehicle's first.
    pub fn note(&mut self, n: NonFinite) {
        if !self.found(n.id as usize) {
            self.found[n.id as usize] = true;
            self.fresh.push(n);
        }
    }

    /// Those found since the last call, in the order found.
    pub fn take(&mut self) -> std::vec::Drain<'_, NonFinite> {
        self.fresh.drain(..)
    }
}

#[cfg(test)]
mod tests;
