//! What of a recording a re-run in this build can reproduce bit for bit, judged from the
//! recording alone: its clock, the deadline misses on its `/events` and the state channels
//! of its scenario. `swarm verify` and `swarm replay` both ask; where a recording is
//! (`RUN.mcap` or the run's directory) is settled here too.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use swarm_recorder::Recording;

/// The recording a command line names: `DIR/run.mcap` for a directory, else the file.
pub fn locate(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join("run.mcap")
    } else {
        path.to_owned()
    }
}

/// An agent that missed the lockstep deadline: the world went on without its command
/// for `tick` and cut its vehicle's motors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DeadlineMiss {
    pub agent: u32,
    pub tick: u64,
}

/// What keeps a re-run from repeating a recorded run bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct Reproducibility {
    /// The run was on the realtime clock: every command took effect when it arrived on
    /// the wall clock, which no re-run repeats.
    pub realtime: bool,
    /// Every deadline miss on `/events`, in the order recorded: the run was no longer
    /// lockstep from the first one on.
    pub deadline_misses: Vec<DeadlineMiss>,
    /// With `[comm.own_state]` or `[comm.neighbour_state]` the agents perceived the
    /// states their links delivered, which the recording does not hold (the world
    /// re-creates them, a replay of one agent cannot).
    pub state_channels: bool,
}

impl Reproducibility {
    pub fn of(recording: &Recording) -> Reproducibility {
        /// The `kind` of an `/events` entry, as far as this module reads it.
        #[derive(Deserialize)]
        #[serde(tag = "type", rename_all = "snake_case")]
        enum Kind {
            DeadlineMiss {
                agent: u32,
                tick: u64,
            },
            #[serde(other)]
            Other,
        }
        let deadline_misses = recording
            .events
            .iter()
            .filter_map(|e| e.message.kind.as_ref())
            .filter_map(|kind| match Kind::deserialize(kind) {
                Ok(Kind::DeadlineMiss { agent, tick }) => Some(DeadlineMiss { agent, tick }),
                _ => None,
            })
            .collect();
        let scenario = &recording.run.scenario;
        Reproducibility {
            realtime: recording.run.clock == "realtime",
            deadline_misses,
            state_channels: scenario.comm.as_ref().is_some_and(|c| c.models_states()),
        }
    }

    /// The last tick up to which the whole run is reproducible, when not all of it is:
    /// on the realtime clock only the start (frame 0); after a deadline miss at tick k,
    /// frames up to k (frame k was published before the miss, its step ran without the
    /// missing command).
    pub fn exact_through(&self) -> Option<u64> {
        let realtime = self.realtime.then_some(0);
        let missed = self.deadline_misses.iter().map(|m| m.tick).min();
        realtime.into_iter().chain(missed).min()
    }
}

#[cfg(test)]
mod tests;
