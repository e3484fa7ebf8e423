//! The test suite that runs shipped scenarios end to end: closed-loop runs in-process and
//! the `swarm` binary itself.

mod cli;
mod closed_loop;
mod processes;
