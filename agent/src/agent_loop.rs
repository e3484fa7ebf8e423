//! The one agent loop every runtime runs: iceoryx2 (`swarm_ipc::agent_process`), UDP
//! ([`crate::udp`]) and Zenoh (`swarm_remote::agent`) each implement [`AgentPort`] — take
//! a vehicle's next frame, send what its step produced, end a round, wait for the end of
//! the run — and [`fly`] does the rest, the same way for all of them.
//!
//! A round: the first vehicle's newest frame (the port hands the agent the beacons and
//! delivered states that came with it, and with any frame it skipped); at the final frame
//! the loop asks the port to wait for the run's end and returns; else each vehicle is
//! stepped on its frame of that tick (a port serving several vehicles waits for each),
//! its beacon, command and telemetry sent, and the round ended (the iceoryx2 port then
//! wakes the world if this process answered the tick last). A port serves one vehicle or,
//! with `--agents-per-process`, several; the loop steps them in vehicle order.

use std::time::Duration;

use swarm_schemas::wire::{FrameHeader, VehicleState};

use crate::agent::Agent;
use crate::controller::Step;
use crate::sensing::{Perception, SensingError};

/// A frame a port took for one of its vehicles.
#[derive(Debug, Clone, Copy)]
pub struct PortFrame<'a> {
    pub header: FrameHeader,
    /// Every vehicle's state, in vehicle order, as the frame carries them.
    pub states: &'a [VehicleState],
}

/// What waiting for a frame gave.
#[derive(Debug)]
pub enum Next<'a> {
    Frame(PortFrame<'a>),
    /// The run was stopped before its final frame (the supervisor's `shutdown`, the
    /// gateway's stop).
    Stopped,
}

/// How long the loop lets a port wait for a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoopTimeouts {
    /// For frame 0: the world may wait for the other processes first.
    pub startup: Duration,
    /// For every later frame.
    pub idle: Duration,
}

/// A runtime's side of the agent loop: the ends of the vehicles it serves, by index (0
/// for the first of them).
pub trait AgentPort {
    /// Why the port failed; also what the loop returns for a frame the sensing refuses.
    type Error;

    /// Vehicle `index`'s newest frame, of tick `at_least` or later if given, waiting at
    /// most `timeout`. The beacons and delivered states that came with it (and with any
    /// older frame skipped) go to `agent` before it returns.
    fn next_frame(
        &mut self,
        index: usize,
        at_least: Option<u64>,
        timeout: Duration,
        agent: &mut Agent,
    ) -> Result<Next<'_>, Self::Error>;

    /// Sends what vehicle `index` computed for tick `tick`: a leader's beacon first, then
    /// the command and (where the runtime records it) the telemetry.
    fn send(&mut self, index: usize, tick: u64, step: &Step) -> Result<(), Self::Error>;

    /// Every vehicle of the port has answered `tick`. Default: nothing to do.
    fn end_round(&mut self, tick: u64) -> Result<(), Self::Error> {
        let _ = tick;
        Ok(())
    }

    /// The final frame came: wait for the run's end where the runtime has one (the
    /// supervisor's `shutdown`); whether it came. Default: nothing to wait for.
    fn finish(&mut self) -> Result<bool, Self::Error> {
        Ok(true)
    }

    /// The error for vehicle `index`'s frame of `tick`, which its sensing refused (the
    /// processes disagree on the scenario).
    fn unusable_frame(&self, index: usize, tick: u64, source: SensingError) -> Self::Error;
}

/// How an agent loop ended without error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgentExit {
    /// It saw the final frame. `shutdown` tells whether the run's end (the supervisor's
    /// `shutdown`) came within the runtime's timeout; true where there is none to wait for.
    Completed { commands: u64, shutdown: bool },
    /// The run stopped before the final frame, after `tick` (the newest answered).
    Stopped { commands: u64, tick: Option<u64> },
}

impl AgentExit {
    /// The commands the loop sent, over every vehicle it served.
    pub fn commands(&self) -> u64 {
        match *self {
            AgentExit::Completed { commands, .. } | AgentExit::Stopped { commands, .. } => commands,
        }
    }
}

/// Runs `agents` (in vehicle order, never empty; `agents[i]` is served by the port as
/// index `i`) over `port` until the final frame or a stop. `perception` is reused by
/// every vehicle's sensing, so a round allocates nothing.
pub fn fly<P: AgentPort>(
    port: &mut P,
    agents: &mut [Agent],
    perception: &mut Perception,
    timeouts: LoopTimeouts,
) -> Result<AgentExit, P::Error> {
    let mut commands = 0;
    let mut last_tick: Option<u64> = None;
    loop {
        let timeout = match last_tick {
            None => timeouts.startup,
            Some(_) => timeouts.idle,
        };
        let Some(tick) = step_one(port, 0, None, timeout, agents, perception, &mut commands)?
        else {
            return Ok(AgentExit::Stopped {
                commands,
                tick: last_tick,
            });
        };
        let Tick::Answered(tick) = tick else {
            let shutdown = port.finish()?;
            return Ok(AgentExit::Completed { commands, shutdown });
        };
        last_tick = Some(tick);
        for index in 1..agents.len() {
            // The others get their frame of this tick at once or soon after the first.
            let stepped = step_one(
                port,
                index,
                Some(tick),
                timeouts.idle,
                agents,
                perception,
                &mut commands,
            )?;
            if stepped.is_none() {
                return Ok(AgentExit::Stopped {
                    commands,
                    tick: last_tick,
                });
            }
        }
        port.end_round(tick)?;
    }
}

/// What one vehicle's turn gave.
enum Tick {
    /// It answered this tick.
    Answered(u64),
    /// The frame was the final one.
    Final,
}

/// Takes vehicle `index`'s frame and, unless it is the final one, steps and sends;
/// `None` when the run stopped.
fn step_one<P: AgentPort>(
    port: &mut P,
    index: usize,
    at_least: Option<u64>,
    timeout: Duration,
    agents: &mut [Agent],
    perception: &mut Perception,
    commands: &mut u64,
) -> Result<Option<Tick>, P::Error> {
    let agent = &mut agents[index];
    let frame = match port.next_frame(index, at_least, timeout, agent)? {
        Next::Frame(frame) => frame,
        Next::Stopped => return Ok(None),
    };
    let header = frame.header;
    if header.is_final() {
        return Ok(Some(Tick::Final));
    }
    let stepped = agent.step(&header, frame.states, perception);
    let step = match stepped {
        Ok(step) => step,
        Err(source) => return Err(port.unusable_frame(index, header.tick, source)),
    };
    port.send(index, header.tick, &step)?;
    *commands += 1;
    Ok(Some(Tick::Answered(header.tick)))
}
