//! The agent's side of the UDP loopback baseline (`swarm bench --transport udp`): one
//! vehicle's [`Agent`] over a `std::net` socket of its own, the same [`Agent::new`] and
//! the same calls per frame as the iceoryx2 agent process (module `node`) and the
//! in-process runner, so the controller's work per tick is the same.
//!
//! The agent says hello to the world's socket, then runs the one agent loop
//! ([`crate::agent_loop`]) over its [`AgentPort`]: each round it waits for a frame
//! datagram ([`UdpWait`]: a blocking `recv` with a timeout, or a non-blocking `recv` in a
//! loop, spinning or yielding), hands the beacons and delivered states it carries to the agent, steps it, and
//! answers with one datagram: a leader's beacon, then the command. Nothing else is sent
//! (no telemetry: nothing is recorded). It ends at the final frame.

use std::io::ErrorKind;
use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use swarm_schemas::Scenario;
use swarm_schemas::datagram::{self, DatagramError, MAX_DATAGRAM, UdpWait};
use swarm_schemas::wire::{Beacon, StateDelivery, VehicleState};

use crate::agent::Agent;
use crate::agent_loop::{AgentPort, LoopTimeouts, Next, PortFrame, fly};
use crate::controller::Step;
use crate::sensing::{Perception, SensingError};

/// Settings of a UDP agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UdpAgentOptions {
    /// The world's socket.
    pub world: SocketAddr,
    pub wait: UdpWait,
    /// Wall time without a frame (frame 0 included) after which the world is taken for
    /// dead.
    pub idle_timeout: Duration,
}

/// Why a UDP agent failed.
#[derive(Debug, thiserror::Error)]
pub enum UdpAgentError {
    #[error("UDP agent {id}: {action} failed")]
    Io {
        id: u32,
        action: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("UDP agent {id}: no frame for {waited:?} (the world died or is stuck)")]
    WorldSilent { id: u32, waited: Duration },
    #[error("UDP agent {id}")]
    Datagram {
        id: u32,
        #[source]
        source: DatagramError,
    },
    #[error("UDP agent {id}: frame of tick {tick} is unusable")]
    Sensing {
        id: u32,
        tick: u64,
        #[source]
        source: SensingError,
    },
}

/// Runs vehicle `id` of `scenario` (validated) against the UDP world at
/// `options.world` until the final frame, through the one agent loop ([`fly`]); returns
/// the commands sent.
pub fn run_udp_agent(
    scenario: &Scenario,
    id: u32,
    options: &UdpAgentOptions,
) -> Result<u64, UdpAgentError> {
    let io = |action| move |source| UdpAgentError::Io { id, action, source };
    let socket = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).map_err(io("binding"))?;
    socket.connect(options.world).map_err(io("connecting"))?;
    match options.wait {
        UdpWait::Blocking => socket.set_read_timeout(Some(options.idle_timeout)),
        UdpWait::BusyPoll | UdpWait::Yield => socket.set_nonblocking(true),
    }
    .map_err(io("setting the wait strategy up"))?;
    let count = scenario.fleet.count;
    let mut port = UdpPort {
        id,
        socket,
        options: *options,
        out: Vec::with_capacity(MAX_DATAGRAM),
        received: vec![0; MAX_DATAGRAM],
        states: Vec::with_capacity(count),
        beacons: Vec::with_capacity(count),
        heard: Vec::with_capacity(count),
    };
    datagram::encode_hello(id, &mut port.out);
    port.socket.send(&port.out).map_err(io("saying hello"))?;
    let mut agents = [Agent::new(scenario, id)];
    let mut perception = Perception::with_capacity(count);
    // The socket's timeout is set once: frame 0 gets as long as any other.
    let timeouts = LoopTimeouts {
        startup: options.idle_timeout,
        idle: options.idle_timeout,
    };
    let exit = fly(&mut port, &mut agents, &mut perception, timeouts)?;
    Ok(exit.commands())
}

/// One vehicle's socket and the buffers a frame is decoded into, reused every round.
struct UdpPort {
    id: u32,
    socket: UdpSocket,
    options: UdpAgentOptions,
    out: Vec<u8>,
    received: Vec<u8>,
    states: Vec<VehicleState>,
    beacons: Vec<Beacon>,
    heard: Vec<StateDelivery>,
}

impl AgentPort for UdpPort {
    type Error = UdpAgentError;

    fn next_frame(
        &mut self,
        _index: usize,
        _at_least: Option<u64>,
        _timeout: Duration,
        agent: &mut Agent,
    ) -> Result<Next<'_>, UdpAgentError> {
        let id = self.id;
        let n = receive(&self.socket, &mut self.received, &self.options, id)?;
        let header = datagram::decode_frame(
            &self.received[..n],
            &mut self.states,
            &mut self.beacons,
            &mut self.heard,
        )
        .map_err(|source| UdpAgentError::Datagram { id, source })?;
        for &beacon in &self.beacons {
            agent.receive_beacon(beacon);
        }
        for &delivery in &self.heard {
            agent.receive_state(delivery);
        }
        Ok(Next::Frame(PortFrame {
            header,
            states: &self.states,
        }))
    }

    fn send(&mut self, _index: usize, _tick: u64, step: &Step) -> Result<(), UdpAgentError> {
        datagram::encode_uplink(step.beacon.as_ref(), &step.command, &mut self.out);
        loop {
            match self.socket.send(&self.out) {
                Ok(_) => return Ok(()),
                Err(e) if e.kind() == ErrorKind::WouldBlock => std::hint::spin_loop(),
                Err(source) => {
                    return Err(UdpAgentError::Io {
                        id: self.id,
                        action: "sending a command",
                        source,
                    });
                }
            }
        }
    }

    fn unusable_frame(&self, _index: usize, tick: u64, source: SensingError) -> UdpAgentError {
        UdpAgentError::Sensing {
            id: self.id,
            tick,
            source,
        }
    }
}

/// The next datagram into `buffer`; its length.
fn receive(
    socket: &UdpSocket,
    buffer: &mut [u8],
    options: &UdpAgentOptions,
    id: u32,
) -> Result<usize, UdpAgentError> {
    let silent = UdpAgentError::WorldSilent {
        id,
        waited: options.idle_timeout,
    };
    let failed = |source| UdpAgentError::Io {
        id,
        action: "receiving a frame",
        source,
    };
    match options.wait {
        UdpWait::Blocking => match socket.recv(buffer) {
            Ok(n) => Ok(n),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                Err(silent)
            }
            Err(e) => Err(failed(e)),
        },
        UdpWait::BusyPoll | UdpWait::Yield => {
            let mut since: Option<Instant> = None;
            for polls in 0u64.. {
                match socket.recv(buffer) {
                    Ok(n) => return Ok(n),
                    Err(e) if e.kind() == ErrorKind::WouldBlock => {}
                    Err(e) => return Err(failed(e)),
                }
                // The clock is read once in a while only: the poll is the hot path.
                if polls % 4096 == 0 {
                    let start = *since.get_or_insert_with(Instant::now);
                    if start.elapsed() > options.idle_timeout {
                        return Err(silent);
                    }
                }
                options.wait.idle();
            }
            unreachable!("the poll loop returns")
        }
    }
}
