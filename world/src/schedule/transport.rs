//! What the scheduler needs of a transport, and what crosses it: the frame out, the
//! agents' messages in, events and the log.

use std::time::Duration;

use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, Crash, FrameHeader, SentCommand,
    StateDelivery, VehicleState, VehicleTruth, WorldEvent,
};

/// How the world keeps time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clock {
    /// Every tick waits for every agent's command (bounded by the deadline).
    Lockstep,
    /// Ticks follow the wall clock, `speed` simulated seconds per wall second.
    Realtime { speed: f64 },
}

/// What the agents send the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Uplink {
    Command(Command),
    /// A group leader's beacon, for its followers.
    Beacon(Beacon),
}

/// How the world reaches the agents and the observers of a run. Implementations move
/// bytes and wait; they decide nothing about time, order or admission. Only the frame out
/// and the messages in are required: what goes to the log ([`Log`]) is dropped by default, a transport with nothing to wait on
/// returns from [`wait`](Transport::wait) at once, and one that cannot be stopped never
/// fails [`check_stop`](Transport::check_stop).
pub trait Transport {
    type Error;

    /// Sends a frame to every agent and observer, its beacons first (an agent woken by
    /// the frame finds them).
    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), Self::Error>;

    /// The next message an agent sent, if one is queued; never blocks.
    fn receive(&mut self) -> Result<Option<Uplink>, Self::Error>;

    /// Lockstep: the frame of `tick`, about to go out, waits for the commands of
    /// `agents` agents. A transport whose agents can tell which of them completes the
    /// tick lets only that one wake the world.
    fn await_answers(&mut self, tick: u64, agents: usize) {
        let _ = (tick, agents);
    }

    /// Sleeps until a message may have arrived, at most `timeout`.
    fn wait(&mut self, timeout: Duration) -> Result<(), Self::Error> {
        let _ = timeout;
        Ok(())
    }

    /// Hands the log one of the world's records ([`Log`]); dropped by default.
    fn log(&mut self, entry: Log<'_>) -> Result<(), Self::Error> {
        let _ = entry;
        Ok(())
    }

    /// Fails when the run is to end early (a signal, a stop from the supervisor);
    /// checked once per tick and whenever a wait comes back empty.
    fn check_stop(&mut self, tick: u64) -> Result<(), Self::Error> {
        let _ = tick;
        Ok(())
    }
}

/// What the world reports for the log, beside the frames.
#[derive(Debug, Clone, Copy)]
pub enum Log<'a> {
    /// What happened to an agent or a command.
    Event(&'a WorldEvent),
    /// A vehicle's first crash, after the step that found it and before the frame that
    /// shows it.
    Crash(&'a Crash),
    /// The commands applied during tick `header`, before it is integrated.
    Applied(&'a FrameHeader, &'a [AppliedCommand]),
    /// The commands taken in during tick `header`, each with what became of it (its
    /// link's fate, or why it reached none), before the tick's applied commands (runs with
    /// `[comm]` only).
    Sent(&'a FrameHeader, &'a [SentCommand]),
    /// What the links did for each vehicle so far (runs with `[comm]`, every
    /// [`AgentLinkStats::PERIOD_S`] and at the end).
    LinkStats(&'a FrameHeader, &'a [AgentLinkStats]),
}

/// What the world sends at the start of a tick.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    pub header: FrameHeader,
    /// Every vehicle's state, in vehicle order.
    pub states: &'a [VehicleState],
    /// The leaders' beacons delivered with this frame.
    pub beacons: &'a [Beacon],
    /// With state channels, per agent (in vehicle order): the newest state of each sender
    /// its links delivered since the last frame. Empty without state channels: agents
    /// perceive `states`.
    pub heard: &'a [Vec<StateDelivery>],
    /// Each vehicle's world truth at this instant, for the log; empty without a
    /// `[truth]` table.
    pub truth: &'a [VehicleTruth],
}
