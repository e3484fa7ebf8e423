//! The supervisor side of swarm: running a scenario, measuring its safety and writing its
//! results. The `swarm` binary is a thin layer over [`cli`].

pub mod agent_link;
pub mod bench;
pub mod clean;
pub mod cli;
pub mod exit_codes;
pub mod figures;
pub mod in_process;
pub mod launch;
pub mod live;
pub mod live_services;
pub mod logging;
pub mod overrides;
pub mod plotting;
pub mod progress;
pub mod proximity;
pub mod recorder;
pub mod replay;
pub mod report;
pub mod reproducibility;
pub mod rt_priority;
pub mod safety;
pub mod supervise;
pub mod swarm_metrics;
pub mod sweep;
pub mod verify;
