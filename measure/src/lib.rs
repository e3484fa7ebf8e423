//! What a run is measured by, the same in every runtime: the closest pair and the
//! collisions of a frame ([`proximity`]), the safety record of a run ([`safety`]), the
//! swarm metrics ([`swarm_metrics`]) and each vehicle's tracking error against its
//! reference ([`tracking`]). Plain functions and structs over frames: no clock, no I/O.

pub mod proximity;
pub mod safety;
pub mod swarm_metrics;
pub mod tracking;
