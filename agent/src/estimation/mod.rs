//! Observers that reconstruct what the sensing layer does not measure: linear velocity
//! and the disturbances of thesis (4.38), for Controller 2 (§4.3.2).

pub mod disturbance_observer;
pub mod extended_state_observer;
