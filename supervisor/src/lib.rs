//! Running a scenario: launching the world and the agents as processes ([`launch`],
//! [`supervise`]) or all in one ([`in_process`]), taking in what they publish, recording
//! it (crate `swarm-recorder`), measuring it (crate `swarm-measure`) and writing its
//! `summary.json` ([`run_summary`]); and the readers of a finished run that re-run it:
//! [`verify`] and [`replay`]. The `swarm` binary (crate `swarm`) is a thin command line
//! over this crate and the products beside it.

pub mod agent_link;
pub mod clean;
pub mod error_chain;
pub mod exit_codes;
pub mod in_process;
pub mod launch;
pub mod logging;
pub mod output_lock;
pub mod overrides;
pub mod progress;
pub mod replay;
pub mod reproducibility;
pub mod rt_priority;
pub mod run_summary;
pub mod service_listing;
pub mod supervise;
pub mod verify;
