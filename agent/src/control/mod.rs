//! The control laws and the pieces they share (thesis chapters 2 and 4).

pub mod attitude;
pub mod avoidance;
pub mod command_filter;
pub mod extraction;
pub mod formation_c1;
pub mod projection;
pub mod smooth_step;
pub mod thrust_limits;
