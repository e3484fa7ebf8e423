//! World truth the agents never see: disturbances d_v, d_ω of thesis (4.38)/(4.81) and a
//! mass and inertia that depart from the nominal ones of the scenario.
//!
//! The world asks for the perturbation of each vehicle at every RK4 stage time, so a
//! time-varying disturbance is sampled like any other input of the dynamics.

use nalgebra::Vector3;

use crate::dynamics::quadrotor::RigidBody;

/// How one vehicle's truth differs from its nominal model at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    /// True mass over nominal mass.
    pub mass_scale: f64,
    /// True principal moments over nominal ones, per axis.
    pub inertia_scale: Vector3<f64>,
    /// Translational disturbance d_v (earth frame, m/s²).
    pub d_v: Vector3<f64>,
    /// Rotational disturbance d_ω (body frame, rad/s², as in (4.81)).
    pub d_omega: Vector3<f64>,
}

impl Default for Perturbation {
    /// No change: nominal mass and inertia, no disturbance.
    fn default() -> Perturbation {
        Perturbation {
            mass_scale: 1.0,
            inertia_scale: Vector3::repeat(1.0),
            d_v: Vector3::zeros(),
            d_omega: Vector3::zeros(),
        }
    }
}

impl Perturbation {
    /// The true mass and inertia of a body whose nominal ones are `nominal`.
    pub fn body(&self, nominal: &RigidBody) -> RigidBody {
        RigidBody {
            mass: nominal.mass * self.mass_scale,
            inertia: nominal.inertia.component_mul(&self.inertia_scale),
        }
    }
}

/// Source of every vehicle's perturbation over time.
pub trait Perturbations {
    /// The perturbation of vehicle `vehicle` (its index in the fleet) at simulated time
    /// `t` seconds.
    fn at(&self, vehicle: usize, t: f64) -> Perturbation;
}

/// The nominal world: no vehicle is ever perturbed.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unperturbed;

impl Perturbations for Unperturbed {
    fn at(&self, _vehicle: usize, _t: f64) -> Perturbation {
        Perturbation::default()
    }
}

/// Any `Fn(vehicle, t) -> Perturbation` is a source of perturbations.
impl<F: Fn(usize, f64) -> Perturbation> Perturbations for F {
    fn at(&self, vehicle: usize, t: f64) -> Perturbation {
        self(vehicle, t)
    }
}

#[cfg(test)]
mod tests;
