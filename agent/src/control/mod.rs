//! The control laws and the pieces they share (thesis chapters 2 and 4), and the SE(3)
//! geometric controller they are compared with (module `se3`).

pub mod adaptive_attitude;
pub mod adaptive_backstepping;
pub mod attitude;
pub mod attitude_law;
pub mod attitude_reference;
pub mod avoidance;
pub mod cascade;
pub mod circulation;
pub mod command_filter;
pub mod extraction;
pub mod formation_c1;
pub mod formation_c2;
pub mod formation_c3;
pub mod formation_c5;
pub mod neighbourhood;
pub mod obstacle_yield;
pub mod projection;
pub mod safety_filter;
pub mod se3;
pub mod smooth_step;
pub mod takeoff;
pub mod thrust_limits;
pub mod tracker_euler;
pub mod tracker_quaternion;
pub mod translational_error;
