//! The test suite that runs shipped scenarios end to end: closed-loop runs in-process and
//! the `swarm` binary itself.

mod chapter3;
mod cli;
mod closed_loop;
mod controller2;
mod controller3;
mod controller4;
mod controller5;
mod processes;
