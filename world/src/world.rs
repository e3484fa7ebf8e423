//! The simulated world: every vehicle, the commands they hold, the tick counter, the
//! simulated clock and each vehicle's first crash (module `crash`). The world process and
//! the in-process runner drive it through [`World::apply`], [`World::step`] and
//! [`World::write_frame`]. It also notes each vehicle's first non-finite number, in a
//! refused command or in its state (module `non_finite`).
//!
//! Time is kept in integer nanoseconds: the physics step is the scenario's
//! `physics_step_s` rounded to a whole nanosecond, the control period is `substeps` of
//! those, and the time of every step is computed from integers, so it never drifts.

use std::fmt;

use nalgebra::Vector3;
use swarm_schemas::Scenario;
use swarm_schemas::scenario::CrashRule;
use swarm_schemas::wire::{
    Command, CommandKind, Crash, FrameHeader, SimTimeNs, VehicleState, VehicleTruth,
};

use crate::command::CommandRejected;
use crate::non_finite::{self, NonFinite, Watch};
use crate::perturbation::{Perturbations, Unperturbed};
use crate::truth::TruthModel;
use crate::vehicle::Vehicle;

const NS_PER_S: f64 = 1e9;

/// Every vehicle of a run and the simulated clock.
pub struct World {
    vehicles: Vec<Vehicle>,
    perturbations: Box<dyn Perturbations + Send>,
    /// Whether the scenario has a `[truth]` table, which the log shows.
    has_truth: bool,
    physics_step_ns: u64,
    substeps: u32,
    tick: u64,
    rejected_commands: u64,
    crash_rule: CrashRule,
    /// Per vehicle, its first crash.
    crashes: Vec<Option<Crash>>,
    non_finite: Watch,
}

impl World {
    /// The world of a (validated) scenario: vehicles at rest and level at the start
    /// positions, holding zero commands, tick 0; perturbed by the scenario's `[truth]`
    /// ([`TruthModel`]) when it has one, nominal otherwise.
    pub fn new(scenario: &Scenario) -> World {
        match scenario.truth {
            Some(_) => World {
                has_truth: true,
                ..World::with_perturbations(scenario, Box::new(TruthModel::new(scenario)))
            },
            None => World::with_perturbations(scenario, Box::new(Unperturbed)),
        }
    }

    /// Like [`World::new`], with world truth departing from the nominal models as
    /// `perturbations` says.
    pub fn with_perturbations(
        scenario: &Scenario,
        perturbations: Box<dyn Perturbations + Send>,
    ) -> World {
        let timing = &scenario.timing;
        let vehicles: Vec<Vehicle> = scenario
            .start_positions()
            .into_iter()
            .map(|p| Vehicle::new(&scenario.fleet.model, Vector3::from(p)))
            .collect();
        World {
            crashes: vec![None; vehicles.len()],
            non_finite: Watch::new(vehicles.len()),
            crash_rule: scenario.crash_rule(),
            vehicles,
            perturbations,
            has_truth: false,
            physics_step_ns: ((timing.physics_step_s * NS_PER_S).round() as u64).max(1),
            substeps: timing.substeps().max(1),
            tick: 0,
            rejected_commands: 0,
        }
    }

    /// Makes `command` its vehicle's held command (zero-order hold), or rejects and
    /// counts it; a rejected command leaves the world as it was.
    pub fn apply(&mut self, command: &Command) -> Result<(), CommandRejected> {
        let accepted = self.accept(command);
        if let Err(rejected) = &accepted {
            self.rejected_commands += 1;
            if let (CommandRejected::NotFinite { id, .. }, Some(field)) =
                (rejected, non_finite::in_command(command))
            {
                self.non_finite.note(NonFinite {
                    id: *id,
                    tick: self.tick,
                    sim_time_ns: self.sim_time_ns(),
                    field,
                });
            }
        }
        accepted
    }

    /// Cuts vehicle `id`'s motors: from now on it holds a zero command (no thrust, no
    /// torque; no force for a point mass), as a flight controller's failsafe does when its
    /// computer falls silent. The world process does this to an agent lost at the lockstep
    /// deadline, so a dead agent's vehicle falls and rests on the ground instead of flying
    /// on with its last command (which, held for long, can spin it up without bound).
    pub fn cut_motors(&mut self, id: u32) {
        if let Some(vehicle) = self.vehicles.get_mut(id as usize) {
            let off = match vehicle.command_kind() {
                CommandKind::FORCE => Command::force(id, self.tick, [0.0; 3]),
                _ => Command::thrust_torque(id, self.tick, 0.0, [0.0; 3]),
            };
            vehicle.hold(&off);
        }
    }

    fn accept(&mut self, command: &Command) -> Result<(), CommandRejected> {
        let id = command.id;
        let vehicle_count = self.vehicles.len();
        let vehicle = self
            .vehicles
            .get_mut(id as usize)
            .ok_or(CommandRejected::UnknownVehicle { id, vehicle_count })?;
        if !vehicle.takes(command.kind) {
            return Err(CommandRejected::WrongKind {
                id,
                kind: command.kind,
                expected: vehicle.command_kind(),
            });
        }
        if !command.is_finite() {
            return Err(CommandRejected::NotFinite {
                id,
                thrust: command.thrust,
                vector: command.vector,
                attitude: command.attitude,
                yaw: command.yaw,
            });
        }
        if !vehicle.hold(command) {
            return Err(CommandRejected::NoRotation {
                id,
                attitude: command.attitude,
            });
        }
        Ok(())
    }

    /// Integrates one control period (`substeps` RK4 steps) with the held commands, then
    /// counts the tick. A vehicle's first crash is recorded at the physics step that
    /// finds it, its first non-finite state at the end of the period.
    pub fn step(&mut self) {
        let h = self.physics_step_ns as f64 / NS_PER_S;
        let first_step = self.tick * u64::from(self.substeps);
        let perturbations = &*self.perturbations;
        for (index, vehicle) in self.vehicles.iter_mut().enumerate() {
            for k in 0..u64::from(self.substeps) {
                let t = ((first_step + k) * self.physics_step_ns) as f64 / NS_PER_S;
                let impact = vehicle.step(index, t, h, perturbations);
                let first = &mut self.crashes[index];
                if first.is_none()
                    && let Some((cause, speed_m_s)) = vehicle.crash(&self.crash_rule, impact)
                {
                    *first = Some(Crash {
                        tick: self.tick + 1,
                        sim_time_ns: (first_step + k + 1) * self.physics_step_ns,
                        position: vehicle.position().into(),
                        speed_m_s,
                        id: index as u32,
                        cause,
                    });
                }
            }
            if !self.non_finite.found(index)
                && let Some(field) = non_finite::in_state(&vehicle.to_wire(index as u32))
            {
                self.non_finite.note(NonFinite {
                    id: index as u32,
                    tick: self.tick + 1,
                    sim_time_ns: (first_step + u64::from(self.substeps)) * self.physics_step_ns,
                    field,
                });
            }
        }
        self.tick += 1;
    }

    /// The first non-finite numbers found since the last call (each vehicle's first
    /// only), in the order found.
    pub fn take_non_finite(&mut self) -> impl Iterator<Item = NonFinite> + '_ {
        self.non_finite.take()
    }

    /// The crashes the last [`World::step`] found, in vehicle order.
    pub fn new_crashes(&self) -> impl Iterator<Item = &Crash> {
        self.crashes
            .iter()
            .flatten()
            .filter(|crash| crash.tick == self.tick)
    }

    /// Replaces `out` with the frame of the current tick, in vehicle order; no allocation
    /// once `out` has room for every vehicle.
    pub fn write_frame(&self, out: &mut Vec<VehicleState>) {
        out.clear();
        out.extend(self.frame());
    }

    /// The state of every vehicle, in vehicle order.
    pub fn frame(&self) -> impl ExactSizeIterator<Item = VehicleState> + '_ {
        self.vehicles
            .iter()
            .enumerate()
            .map(|(id, vehicle)| vehicle.to_wire(id as u32))
    }

    /// Whether the world was built from a scenario's `[truth]` table.
    pub fn has_truth(&self) -> bool {
        self.has_truth
    }

    /// Replaces `out` with every vehicle's world truth now (disturbances, true mass and
    /// inertia), in vehicle order; empty unless [`World::has_truth`].
    pub fn write_truth(&self, out: &mut Vec<VehicleTruth>) {
        out.clear();
        if !self.has_truth {
            return;
        }
        let t = self.time_s();
        out.extend(self.vehicles.iter().enumerate().map(|(index, vehicle)| {
            let p = self.perturbations.at(index, t);
            let body = p.body(&vehicle.nominal_body());
            VehicleTruth {
                velocity_disturbance: p.d_v.into(),
                angular_disturbance: p.d_omega.into(),
                mass_kg: body.mass,
                inertia_kg_m2: body.inertia.into(),
                id: index as u32,
                _reserved: 0,
            }
        }));
    }

    /// Header of the current frame.
    pub fn header(&self) -> FrameHeader {
        FrameHeader {
            tick: self.tick,
            sim_time_ns: self.sim_time_ns(),
            flags: 0,
        }
    }

    /// Control periods integrated so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time, nanoseconds: tick × control period.
    pub fn sim_time_ns(&self) -> SimTimeNs {
        self.tick * self.control_period_ns()
    }

    /// Simulated time, seconds.
    pub fn time_s(&self) -> f64 {
        self.sim_time_ns() as f64 / NS_PER_S
    }

    /// The control period actually integrated per tick, nanoseconds.
    pub fn control_period_ns(&self) -> u64 {
        self.physics_step_ns * u64::from(self.substeps)
    }

    /// Commands rejected so far.
    pub fn rejected_commands(&self) -> u64 {
        self.rejected_commands
    }

    /// Vehicles in the fleet; their ids are 0 to count − 1.
    pub fn vehicle_count(&self) -> usize {
        self.vehicles.len()
    }
}

impl fmt::Debug for World {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("World")
            .field("vehicles", &self.vehicles)
            .field("physics_step_ns", &self.physics_step_ns)
            .field("substeps", &self.substeps)
            .field("tick", &self.tick)
            .field("rejected_commands", &self.rejected_commands)
            .field("crashes", &self.crashes)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests;
