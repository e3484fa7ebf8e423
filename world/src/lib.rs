//! The world of a swarm run: the true dynamics of every vehicle (thesis (2.9), (2.11),
//! (4.164)), integrated with RK4, with a ground plane and hooks for world-truth
//! perturbations the agents never see.
//!
//! Frames and units follow the thesis: SI, earth frame NED (z down, gravity along +z),
//! body frame FRD, quaternions [η, q1, q2, q3] scalar first with the Hamilton product.
//! The math here knows nothing of processes or shared memory; the wire types of
//! `swarm_schemas` are converted to nalgebra at the edge ([`convert`]).

pub mod command;
pub mod convert;
pub mod crash;
pub mod dynamics;
pub mod ground;
mod in_flight;
pub mod integrator;
pub mod non_finite;
pub mod onboard;
pub mod perturbation;
pub mod schedule;
pub mod truth;
pub mod udp;
mod vehicle;
pub mod world;

pub use command::CommandRejected;
pub use dynamics::point_mass::PointMassState;
pub use dynamics::quadrotor::{GRAVITY_M_S2, QuadrotorState, RigidBody, ThrustTorque};
pub use dynamics::rotor_model::RotorModel;
pub use perturbation::{Perturbation, Perturbations, Unperturbed};
pub use schedule::{Clock, Frame, Log, Scheduler, Transport, Uplink};
pub use truth::TruthModel;
pub use world::World;
