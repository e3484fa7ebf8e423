//! The equations of motion of thesis §2.1 and §4.6: quadrotor rigid body, rotor model and
//! point mass. Plain functions of state and input; no clock, no I/O.

pub mod point_mass;
pub mod quadrotor;
pub mod rotor_model;
