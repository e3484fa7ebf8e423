//! The world's side of the UDP loopback baseline (`swarm bench --transport udp`): the
//! same [`Scheduler`](crate::Scheduler) over `std::net` sockets instead of shared memory.
//!
//! The world has one socket; each agent has its own (agent module `udp`) and says hello
//! from it before frame 0. Every frame goes to every agent as one datagram of its own
//! (header, every vehicle's state, the beacons and delivered states for that agent; see
//! [`swarm_schemas::datagram`]); each agent answers with one datagram (its beacon, if a
//! leader, then its command). Nothing is recorded: events, crashes, sent and applied commands
//! and link counts go nowhere; the final frame's states are kept, to compare with the
//! in-process run.
//!
//! Waiting ([`UdpWait`]): `Blocking` reads with a blocking `recv` (bounded by
//! [`WAIT_SLICE`]), which the kernel wakes when a datagram comes; `BusyPoll` and `Yield`
//! read with a non-blocking `recv` and return from [`Transport::wait`] at once (`Yield`
//! after a `sched_yield`), so the scheduler's loop spins on the socket.

use std::collections::VecDeque;
use std::io::ErrorKind;
use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use swarm_schemas::datagram::{self, DatagramError, MAX_DATAGRAM, UdpWait};
use swarm_schemas::wire::{Beacon, VehicleState};

use crate::schedule::{Frame, Transport, Uplink};

/// The longest a blocking wait sleeps before it returns to the scheduler.
pub const WAIT_SLICE: Duration = Duration::from_millis(50);

/// Why the UDP world stopped.
#[derive(Debug, thiserror::Error)]
pub enum UdpError {
    #[error("UDP world: {action} failed (tick {tick})")]
    Io {
        action: &'static str,
        tick: u64,
        #[source]
        source: std::io::Error,
    },
    #[error("UDP world: tick {tick}")]
    Datagram {
        tick: u64,
        #[source]
        source: DatagramError,
    },
    #[error("UDP world: agents {missing:?} did not say hello within {waited:?}")]
    AgentsMissing { missing: Vec<u32>, waited: Duration },
    #[error("UDP world: a hello from vehicle {id}, but the fleet has {count}")]
    UnknownAgent { id: u32, count: usize },
}

/// The world's socket and the agents' addresses.
pub struct UdpWorld {
    socket: UdpSocket,
    wait: UdpWait,
    /// Agent `i`'s address, once it said hello.
    agents: Vec<Option<SocketAddr>>,
    tick: u64,
    /// The datagram sent to every agent without beacons or delivered states of its own,
    /// and one for an agent with some.
    shared: Vec<u8>,
    own: Vec<u8>,
    /// Per agent: the beacons the current frame delivers to it.
    beacons: Vec<Vec<Beacon>>,
    received: Vec<u8>,
    /// A blocking wait's datagram, for `receive`; then what an uplink held.
    datagram: Option<usize>,
    queue: VecDeque<Uplink>,
    final_states: Vec<VehicleState>,
}

impl UdpWorld {
    /// A socket on the loopback interface, on a free port, for a fleet of `count`.
    pub fn bind(count: usize, wait: UdpWait) -> Result<UdpWorld, UdpError> {
        let io = |action| {
            move |source| UdpError::Io {
                action,
                tick: 0,
                source,
            }
        };
        let socket = UdpSocket::bind((Ipv4Addr::LOCALHOST, 0)).map_err(io("binding"))?;
        Ok(UdpWorld {
            socket,
            wait,
            agents: vec![None; count],
            tick: 0,
            shared: Vec::with_capacity(MAX_DATAGRAM),
            own: Vec::with_capacity(MAX_DATAGRAM),
            beacons: (0..count).map(|_| Vec::with_capacity(count)).collect(),
            received: vec![0; MAX_DATAGRAM],
            datagram: None,
            queue: VecDeque::with_capacity(2 * count),
            final_states: Vec::with_capacity(count),
        })
    }

    /// The address the agents send to.
    pub fn local_addr(&self) -> Result<SocketAddr, UdpError> {
        self.socket.local_addr().map_err(|source| UdpError::Io {
            action: "reading the socket's address",
            tick: 0,
            source,
        })
    }

    /// Waits until every agent has said hello, at most `timeout`; then sets the socket
    /// up for the wait strategy.
    pub fn wait_for_agents(&mut self, timeout: Duration) -> Result<(), UdpError> {
        let io = |action| {
            move |source| UdpError::Io {
                action,
                tick: 0,
                source,
            }
        };
        let until = Instant::now() + timeout;
        let count = self.agents.len();
        while self.agents.iter().any(Option::is_none) {
            let now = Instant::now();
            if now >= until {
                let missing = (0..count as u32)
                    .filter(|&i| self.agents[i as usize].is_none())
                    .collect();
                return Err(UdpError::AgentsMissing {
                    missing,
                    waited: timeout,
                });
            }
            self.socket
                .set_read_timeout(Some((until - now).min(WAIT_SLICE)))
                .map_err(io("setting the read timeout"))?;
            let (n, from) = match self.socket.recv_from(&mut self.received) {
                Ok(got) => got,
                Err(e) if is_timeout(&e) => continue,
                Err(e) => return Err(io("receiving a hello")(e)),
            };
            let id = datagram::decode_hello(&self.received[..n])
                .map_err(|source| UdpError::Datagram { tick: 0, source })?;
            match self.agents.get_mut(id as usize) {
                Some(slot) => *slot = Some(from),
                None => return Err(UdpError::UnknownAgent { id, count }),
            }
        }
        match self.wait {
            UdpWait::Blocking => self.socket.set_read_timeout(Some(WAIT_SLICE)),
            UdpWait::BusyPoll | UdpWait::Yield => self.socket.set_nonblocking(true),
        }
        .map_err(io("setting the wait strategy up"))
    }

    /// The states of the final frame, once it is published.
    pub fn final_states(&self) -> &[VehicleState] {
        &self.final_states
    }

    fn io(&self, action: &'static str) -> impl FnOnce(std::io::Error) -> UdpError {
        let tick = self.tick;
        move |source| UdpError::Io {
            action,
            tick,
            source,
        }
    }

    fn datagram_error(&self, source: DatagramError) -> UdpError {
        UdpError::Datagram {
            tick: self.tick,
            source,
        }
    }

    /// Decodes the datagram of `n` bytes in `received` into the queue.
    fn take(&mut self, n: usize) -> Result<(), UdpError> {
        let (beacon, command) =
            datagram::decode_uplink(&self.received[..n]).map_err(|e| self.datagram_error(e))?;
        if let Some(beacon) = beacon {
            self.queue.push_back(Uplink::Beacon(beacon));
        }
        self.queue.push_back(Uplink::Command(command));
        Ok(())
    }
}

fn is_timeout(e: &std::io::Error) -> bool {
    matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut)
}

impl Transport for UdpWorld {
    type Error = UdpError;

    fn publish_frame(&mut self, frame: &Frame<'_>) -> Result<(), UdpError> {
        let header = &frame.header;
        self.tick = header.tick;
        for own in &mut self.beacons {
            own.clear();
        }
        for beacon in frame.beacons {
            if let Some(own) = self.beacons.get_mut(beacon.recipient as usize) {
                own.push(*beacon);
            }
        }
        datagram::encode_frame(header, frame.states, &[], &[], &mut self.shared)
            .map_err(|e| self.datagram_error(e))?;
        for (id, address) in self.agents.iter().enumerate() {
            let Some(address) = address else { continue };
            let heard = frame.heard.get(id).map_or(&[][..], Vec::as_slice);
            let bytes = if self.beacons[id].is_empty() && heard.is_empty() {
                &self.shared
            } else {
                datagram::encode_frame(
                    header,
                    frame.states,
                    &self.beacons[id],
                    heard,
                    &mut self.own,
                )
                .map_err(|source| UdpError::Datagram {
                    tick: self.tick,
                    source,
                })?;
                &self.own
            };
            loop {
                match self.socket.send_to(bytes, address) {
                    Ok(_) => break,
                    // A non-blocking socket whose send buffer is full (busy-poll).
                    Err(e) if e.kind() == ErrorKind::WouldBlock => std::hint::spin_loop(),
                    Err(source) => {
                        return Err(UdpError::Io {
                            action: "sending a frame",
                            tick: self.tick,
                            source,
                        });
                    }
                }
            }
        }
        if header.is_final() {
            self.final_states.clear();
            self.final_states.extend_from_slice(frame.states);
        }
        Ok(())
    }

    fn receive(&mut self) -> Result<Option<Uplink>, UdpError> {
        if let Some(uplink) = self.queue.pop_front() {
            return Ok(Some(uplink));
        }
        if let Some(n) = self.datagram.take() {
            self.take(n)?;
            return Ok(self.queue.pop_front());
        }
        if self.wait == UdpWait::Blocking {
            // The socket blocks: only `wait` reads it.
            return Ok(None);
        }
        match self.socket.recv(&mut self.received) {
            Ok(n) => {
                self.take(n)?;
                Ok(self.queue.pop_front())
            }
            Err(e) if is_timeout(&e) => Ok(None),
            Err(e) => Err(self.io("receiving")(e)),
        }
    }

    fn wait(&mut self, _timeout: Duration) -> Result<(), UdpError> {
        match self.wait {
            UdpWait::BusyPoll | UdpWait::Yield => {
                self.wait.idle();
                Ok(())
            }
            UdpWait::Blocking => match self.socket.recv(&mut self.received) {
                Ok(n) => {
                    self.datagram = Some(n);
                    Ok(())
                }
                Err(e) if is_timeout(&e) => Ok(()),
                Err(e) => Err(self.io("waiting")(e)),
            },
        }
    }

    fn check_stop(&mut self, tick: u64) -> Result<(), UdpError> {
        self.tick = tick;
        Ok(())
    }
}
