//! One vehicle's software: the sensing layer that decides what it perceives, and the
//! formation controllers that turn a perception into a command. Nothing here knows about
//! transport; every runtime runs the one [`agent_loop`] over its own port, and the
//! in-process runner calls [`Agent`] directly.

pub mod agent;
pub mod agent_loop;
pub mod beacon;
pub mod control;
pub mod controller;
pub mod estimation;
pub mod heard;
pub mod reference;
pub mod reference_follower;
pub mod role;
pub mod sensing;
pub mod udp;

pub use agent::Agent;
pub use agent_loop::{AgentExit, AgentPort, LoopTimeouts, Next, PortFrame, fly};
pub use controller::{Controller, Step};
