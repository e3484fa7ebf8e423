//! One vehicle of the world: its model, its true state, the command it holds, and how it
//! advances by one physics step.

use nalgebra::Vector3;
use swarm_schemas::scenario::{CrashRule, VehicleModel};
use swarm_schemas::wire::{Command, CommandKind, CrashCause, VehicleState};

use crate::crash;
use crate::dynamics::point_mass::{self, PointMassState};
use crate::dynamics::quadrotor::{self, QuadrotorState, RigidBody, ThrustTorque};
use crate::dynamics::rotor_model::{RotorModel, Rotors};
use crate::ground::rest_on_ground;
use crate::integrator::rk4_step;
use crate::onboard::{OnboardLoop, Setpoint};
use crate::perturbation::Perturbations;

/// A vehicle of either model.
#[derive(Debug, Clone)]
#[expect(
    clippy::large_enum_variant,
    reason = "a fleet has one model and at most a few hundred vehicles; boxing would cost a \
              pointer chase per physics step to save a few kilobytes"
)]
pub enum Vehicle {
    Quadrotor(Quadrotor),
    PointMass(PointMass),
}

/// A quadrotor with the rotor model of (2.11) when the scenario has one. Thesis (2.9).
#[derive(Debug, Clone)]
pub struct Quadrotor {
    pub nominal: RigidBody,
    /// With rotors, `command` is what the mixer is asked for and the rotors' speeds
    /// decide what the body gets; without, `command` is applied exactly.
    pub rotors: Option<Rotors>,
    /// What the body is asked for: the command's thrust and torque, or under a
    /// setpoint what the onboard loop computed at the start of the current physics
    /// step.
    pub command: ThrustTorque,
    /// The setpoint the onboard loop holds; `None` under a thrust-torque command.
    pub setpoint: Option<Setpoint>,
    pub onboard: OnboardLoop,
    pub state: QuadrotorState,
}

/// A point-mass vehicle. Thesis (4.164).
#[derive(Debug, Clone)]
pub struct PointMass {
    pub nominal_mass: f64,
    /// Earth-frame force, N.
    pub force: Vector3<f64>,
    pub state: PointMassState,
}

impl Vehicle {
    /// A vehicle of `model` at rest and level at `position`, holding a zero command.
    pub fn new(model: &VehicleModel, position: Vector3<f64>) -> Vehicle {
        match model {
            VehicleModel::Quadrotor(params) => {
                let command = ThrustTorque::default();
                let nominal = RigidBody {
                    mass: params.mass_kg,
                    inertia: Vector3::from(params.inertia_kg_m2),
                };
                Vehicle::Quadrotor(Quadrotor {
                    nominal,
                    rotors: params
                        .rotor
                        .map(|rotor| Rotors::settled(RotorModel::new(params, &rotor), &command)),
                    command,
                    setpoint: None,
                    onboard: OnboardLoop {
                        gains: params.onboard(),
                        body: nominal,
                    },
                    state: QuadrotorState::at_rest(position),
                })
            }
            VehicleModel::PointMass(params) => Vehicle::PointMass(PointMass {
                nominal_mass: params.mass_kg,
                force: Vector3::zeros(),
                state: PointMassState::at_rest(position),
            }),
        }
    }

    /// The nominal mass and principal inertia (zero for a point mass), which the
    /// world's truth perturbs.
    pub fn nominal_body(&self) -> RigidBody {
        match self {
            Vehicle::Quadrotor(q) => q.nominal,
            Vehicle::PointMass(p) => RigidBody {
                mass: p.nominal_mass,
                inertia: Vector3::zeros(),
            },
        }
    }

    /// The command kind the model's actuators take: thrust and torque for a quadrotor
    /// (which also takes every setpoint kind, through its onboard loop), force for a
    /// point mass.
    pub fn command_kind(&self) -> CommandKind {
        match self {
            Vehicle::Quadrotor(_) => CommandKind::THRUST_TORQUE,
            Vehicle::PointMass(_) => CommandKind::FORCE,
        }
    }

    /// Whether the model takes commands of `kind`.
    pub fn takes(&self, kind: CommandKind) -> bool {
        kind == self.command_kind() || (matches!(self, Vehicle::Quadrotor(_)) && kind.is_setpoint())
    }

    /// Holds `command` from now on; the caller has checked its kind and that it is
    /// finite. A setpoint whose attitude names no rotation ([`Setpoint::of`]) is refused:
    /// `false`, and the vehicle holds what it held.
    pub fn hold(&mut self, command: &Command) -> bool {
        match self {
            Vehicle::Quadrotor(q) if command.kind.is_setpoint() => {
                let Some(setpoint) = Setpoint::of(command) else {
                    return false;
                };
                q.setpoint = Some(setpoint);
            }
            Vehicle::Quadrotor(q) => {
                q.setpoint = None;
                q.command = ThrustTorque {
                    thrust: command.thrust,
                    torque: Vector3::from(command.vector),
                };
                if let Some(rotors) = &mut q.rotors {
                    rotors.command(&q.command);
                }
            }
            Vehicle::PointMass(p) => p.force = Vector3::from(command.vector),
        }
        true
    }

    /// Advances one physics step of `h` seconds from time `t`; `index` is the vehicle's
    /// place in the fleet, for its perturbations. Returns the downward speed with which
    /// it met the ground in the step, 0 if it did not.
    pub fn step(&mut self, index: usize, t: f64, h: f64, perturbations: &dyn Perturbations) -> f64 {
        match self {
            Vehicle::Quadrotor(q) => q.step(index, t, h, perturbations),
            Vehicle::PointMass(p) => p.step(index, t, h, perturbations),
        }
    }

    /// Whether the step just taken, which met the ground at `impact_m_s`, crashed the
    /// vehicle by `rule` ([`crash::judge`]).
    pub fn crash(&self, rule: &CrashRule, impact_m_s: f64) -> Option<(CrashCause, f64)> {
        match self {
            Vehicle::Quadrotor(q) => {
                let s = &q.state;
                crash::judge(
                    rule,
                    impact_m_s,
                    &s.position,
                    &s.velocity,
                    Some(&s.attitude),
                )
            }
            Vehicle::PointMass(p) => {
                let s = &p.state;
                crash::judge(rule, impact_m_s, &s.position, &s.velocity, None)
            }
        }
    }

    /// Earth-frame (NED) position, m.
    pub fn position(&self) -> Vector3<f64> {
        match self {
            Vehicle::Quadrotor(q) => q.state.position,
            Vehicle::PointMass(p) => p.state.position,
        }
    }

    /// The vehicle's state on the wire, as vehicle `id`.
    pub fn to_wire(&self, id: u32) -> VehicleState {
        match self {
            Vehicle::Quadrotor(q) => q.state.to_wire(id),
            Vehicle::PointMass(p) => p.state.to_wire(id),
        }
    }
}

impl Quadrotor {
    fn step(&mut self, index: usize, t: f64, h: f64, perturbations: &dyn Perturbations) -> f64 {
        // Under a setpoint the onboard loop runs at the physics rate: its thrust and
        // torque from the state at the step's start, held over the step.
        if let Some(setpoint) = &self.setpoint {
            self.command = self.onboard.thrust_torque(setpoint, &self.state);
            if let Some(rotors) = &mut self.rotors {
                rotors.command(&self.command);
            }
        }
        let (nominal, rotors, command) = (self.nominal, self.rotors, self.command);
        // The motors follow their lag within the step, so the input is sampled at each
        // stage time like the perturbations.
        let input_at = |s: f64| rotors.map_or(command, |r| r.output_after(s - t));
        self.state = rk4_step(&self.state, t, h, |s, x| {
            let p = perturbations.at(index, s);
            quadrotor::rates(x, &input_at(s), &p.body(&nominal), &p.d_v, &p.d_omega)
        });
        if let Some(rotors) = &mut self.rotors {
            rotors.advance(h);
        }
        rest_on_ground(&mut self.state.position, &mut self.state.velocity)
    }
}

impl PointMass {
    fn step(&mut self, index: usize, t: f64, h: f64, perturbations: &dyn Perturbations) -> f64 {
        let (mass, force) = (self.nominal_mass, self.force);
        self.state = rk4_step(&self.state, t, h, |s, x| {
            let p = perturbations.at(index, s);
            point_mass::rates(x, &force, mass * p.mass_scale, &p.d_v)
        });
        rest_on_ground(&mut self.state.position, &mut self.state.velocity)
    }
}
