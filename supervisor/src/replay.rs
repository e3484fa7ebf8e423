//! `swarm replay`: a recording played back. [`publish`] feeds it to live readers on a
//! run's services; `--agent ID` (module [`agent`]) puts one vehicle's agent of this build
//! in the loop of the recorded run and compares its commands with the recorded ones, and
//! [`compare`] holds that comparison.

pub mod agent;
pub mod compare;
pub mod live_feed;
pub mod publish;
