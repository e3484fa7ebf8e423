//! The supervisor side of swarm: running a scenario, measuring its safety and writing its
//! results. The `swarm` binary is a thin layer over [`cli`].

pub mod cli;
pub mod exit_codes;
pub mod in_process;
pub mod proximity;
pub mod safety;
