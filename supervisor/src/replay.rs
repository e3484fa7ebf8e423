//! `swarm replay`: a recording fed back to live readers ([`publish`]).

pub mod publish;
