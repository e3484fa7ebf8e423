//! The quadrotor cascade every quadrotor law runs below its translational step: the
//! demanded specific force F through the thrust limits (module `thrust_limits`) and, with
//! `[safety_filter]`, the safety filter (module `safety_filter`), T and Q_d
//! extracted and command-filtered (module `attitude_reference`), the law's own rotational
//! step for the torque, and the step's telemetry and command: T and τ, or with
//! `[controller.attitude] sends = "thrust_attitude"` T and Q_d for the vehicle's onboard
//! attitude loop (the world's `onboard` module).
//!
//! A law feeds it what only the law knows: its demanded F with the part the limits keep
//! whole, the reference and errors it used, and the mass (known or estimated) that turns F
//! into T. Its rotational step plugs in as an [`AttitudeLaw`]: the known-inertia loop of
//! Controller 1 (module `attitude`), Controller 2's loop cancelling d̂_ω, the adaptive loop
//! of Controllers 3 and 4 (module `adaptive_attitude`), or the Euler-angle loop of the §3.1
//! tracker (module `tracker_euler`). Its first stage, the limits and the filter
//! ([`ForceBound`]), is also the SE(3) controller's (module `se3`), which takes its
//! attitude from the bounded F its own way.

use nalgebra::Vector3;
use swarm_schemas::GRAVITY_M_S2;
use swarm_schemas::scenario::{AttitudeLoop, Sends, ThrustLimits};
use swarm_schemas::wire::{Command, Telemetry};

use super::attitude_law::heading_error;
pub use super::attitude_law::{AttitudeLaw, RotationalStep};
use super::attitude_reference::AttitudeShaper;
use super::command_filter::CommandFilter;
use super::safety_filter::{Bound, SafetyFilter};
use super::thrust_limits::limit;
use super::translational_error::TranslationalError;
use crate::reference::ReferencePoint;
use crate::sensing::{Neighbour, OwnState, Perception};

/// What a translational law hands the cascade at one step.
#[derive(Debug, Clone, Copy)]
pub struct Demand<'a> {
    pub perception: &'a Perception,
    /// The reference of this step; its heading is ψ_d of the extraction.
    pub reference: &'a ReferencePoint,
    /// The errors the demand came from, for the telemetry.
    pub error: &'a TranslationalError,
    /// F as the law asks for it, m/s².
    pub force: Vector3<f64>,
    /// The part of `force` the limits keep whole: g e3 with any disturbance compensation
    /// and the avoidance terms (module `thrust_limits`).
    pub base: Vector3<f64>,
    /// The mass in T = m‖F‖, kg: the known one, or the law's estimate.
    pub mass: f64,
    /// The acceleration without thrust as the law models it, m/s²: g e3, plus d̂_v where
    /// the law estimates it; the safety filter's a = unforced − F.
    pub unforced: Vector3<f64>,
    /// The neighbours the law used, with the relative velocities it used (measured, or
    /// estimated by Controller 2): what the safety filter keeps apart from.
    pub neighbours: &'a [Neighbour],
}

impl<'a> Demand<'a> {
    /// The demand of a law that adds a compensation `d` of its estimated disturbance to
    /// (4.21)'s F (d̂_v: Controller 2's (4.63), Controller 3's (4.96)): F + d, with
    /// g e3 + d and the avoidance terms kept whole by the limits, g e3 + d the unforced
    /// acceleration and the perceived neighbours those the law used.
    pub fn compensated(
        perception: &'a Perception,
        reference: &'a ReferencePoint,
        error: &'a TranslationalError,
        k1: f64,
        k2: f64,
        d: Vector3<f64>,
        mass: f64,
    ) -> Self {
        let gravity = Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        Demand {
            perception,
            reference,
            error,
            force: error.specific_force(k2) + d,
            base: gravity + d + error.avoidance_force(k1, k2),
            mass,
            unforced: gravity + d,
            neighbours: &perception.neighbours,
        }
    }
}

/// What one pass through the cascade produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cascaded<O> {
    pub command: Command,
    /// The fields every quadrotor law reports; a law adds its estimates.
    pub telemetry: Telemetry,
    /// F after the limits, m/s².
    pub force: Vector3<f64>,
    /// T, N.
    pub thrust: f64,
    /// τ, N m.
    pub torque: Vector3<f64>,
    /// The rotational step's own output.
    pub attitude: O,
}

/// The first stage of the cascade, shared with the SE(3) controller (module `se3`): the
/// demanded F through the thrust limits, then with `[safety_filter]` through the filter.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceBound {
    pub limits: ThrustLimits,
    pub safety: Option<SafetyFilter>,
}

impl ForceBound {
    /// F for the demand `demanded` whose part `base` the limits keep whole, with
    /// `unforced` the acceleration without thrust as the law models it, `own` the state
    /// it was computed from and `neighbours` what the safety filter keeps apart from.
    pub fn apply(
        &mut self,
        demanded: &Vector3<f64>,
        base: &Vector3<f64>,
        unforced: &Vector3<f64>,
        own: &OwnState,
        neighbours: &[Neighbour],
    ) -> Vector3<f64> {
        let force = limit(&self.limits, base, &(demanded - base));
        // The filter works on the acceleration a = unforced − F the limited force asks
        // for, inside the same limits, before the extraction turns F into T and Q_d.
        match &mut self.safety {
            None => force,
            Some(safety) => {
                let bound = Bound::Thrust {
                    limits: self.limits,
                    unforced: *unforced,
                };
                safety
                    .filter(&(unforced - force), &bound, own, neighbours)
                    .map_or(force, |a| unforced - a)
            }
        }
    }
}

/// The cascade of one vehicle: its thrust limits, its safety filter if the scenario has
/// one, and its attitude command filters.
#[derive(Debug, Clone, PartialEq)]
pub struct Cascade {
    id: u32,
    bound: ForceBound,
    shaper: AttitudeShaper,
    sends: Sends,
    /// Whether a step has run: the first one, if it is not of frame 0, starts the
    /// attitude filters from the vehicle's attitude ([`AttitudeShaper::join`]).
    stepped: bool,
}

impl Cascade {
    /// Vehicle `id`'s cascade with the thrust limits and the roll and pitch filters of
    /// `spec`, stepped every `period` seconds.
    pub fn new(id: u32, spec: &AttitudeLoop, period: f64) -> Self {
        let filter = &spec.attitude_filter;
        let filter = CommandFilter::new(filter.natural_frequency_rad_s, filter.damping);
        Cascade {
            id,
            bound: ForceBound {
                limits: spec.limits,
                safety: None,
            },
            shaper: AttitudeShaper::new(filter, period),
            sends: spec.sends,
            stepped: false,
        }
    }

    /// This cascade with `safety` between the thrust limits and the extraction.
    pub fn with_safety_filter(self, safety: Option<SafetyFilter>) -> Self {
        Cascade {
            bound: ForceBound {
                safety,
                ..self.bound
            },
            ..self
        }
    }

    /// One step from `demand` to the command, with `law` as the rotational step. Thesis
    /// (4.22)–(4.24), (4.64)–(4.66), (4.98)–(4.100), (3.16)–(3.19), (3.39)–(3.41): F to T,
    /// Q_d and ω_d, then the law's torque.
    pub fn step<L: AttitudeLaw>(&mut self, law: &L, demand: &Demand) -> Cascaded<L::Output> {
        let Demand {
            perception,
            reference,
            error,
            force: demanded,
            base,
            mass,
            unforced,
            neighbours,
        } = *demand;
        let own = &perception.own;
        let force = self
            .bound
            .apply(&demanded, &base, &unforced, own, neighbours);
        if !std::mem::replace(&mut self.stepped, true) && perception.tick > 0 {
            self.shaper.join(&own.attitude, &own.angular_velocity);
        }
        let shaped = self.shaper.shape(&force, reference, mass);
        let rotation = law.step(own, &shaped);
        // With `sends = "thrust_attitude"` the vehicle's onboard loop, not the law's
        // torque, holds Q_d; the law's rotational step still runs, for its telemetry
        // (validation keeps the laws that estimate from their torque off this path).
        let command = match self.sends {
            Sends::ThrustTorque => Command::thrust_torque(
                self.id,
                perception.tick,
                shaped.thrust,
                rotation.torque.into(),
            ),
            Sends::ThrustAttitude => {
                let q = shaped.attitude.attitude.quaternion();
                Command::thrust_attitude(
                    self.id,
                    perception.tick,
                    shaped.thrust,
                    [q.w, q.i, q.j, q.k],
                )
            }
        };
        Cascaded {
            command,
            telemetry: Telemetry {
                tick: perception.tick,
                position_error: error.position.into(),
                velocity_error: error.velocity.into(),
                heading_error: heading_error(&own.attitude, reference.heading),
                attitude_error: rotation.error.angle(),
                demanded_force: demanded.into(),
                force: force.into(),
                avoidance: error.avoidance.into(),
                neighbours: perception.neighbours.len() as u32,
                id: self.id,
                ..Telemetry::default()
            },
            force,
            thrust: shaped.thrust,
            torque: rotation.torque,
            attitude: rotation.output,
        }
    }
}
