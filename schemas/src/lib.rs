//! Types every swarm process agrees on: the scenario file, the messages on the wire and the
//! run summary. Nothing here knows about physics or control; those crates depend on this one.

pub mod channel;
pub mod datagram;
pub mod grid;
pub mod scenario;
pub mod summary;
pub mod wire;
pub mod wire_layout;

pub use scenario::{Scenario, ScenarioError};

/// Standard gravity used by the world and every controller (thesis 4.2.3), m/s².
pub const GRAVITY_M_S2: f64 = 9.81;
