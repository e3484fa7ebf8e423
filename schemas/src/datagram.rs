//! The wire types of [`crate::wire`] as datagrams: for the UDP loopback baseline of
//! `swarm bench --transport udp` (world module `udp`, agent module `udp`) and for the
//! Zenoh payloads between a gateway and agents on other computers (crate `swarm-remote`).
//!
//! Each `repr(C)` message is written field by field, little-endian, in declaration order:
//! its `size_of` bytes, without padding (only [`Telemetry`] has some, 4 trailing bytes,
//! which are not sent), so the bytes are those of the shared-memory sample and every
//! `f64` comes back with the same bits. The datagrams:
//!
//! * hello, agent to world, once at start: `b'H'`, the vehicle id (`u32`);
//! * frame, world to one agent: `b'F'`, the [`FrameHeader`], three `u32` counts (states,
//!   beacons, delivered states), then every [`VehicleState`] in vehicle order, the
//!   [`Beacon`]s addressed to that agent and its [`StateDelivery`]s;
//! * uplink, agent to world, once per frame: `b'U'`, a `u8` 1 and a [`Beacon`] for a
//!   leader (0 and nothing otherwise), then the [`Command`]: the beacon first, as the
//!   iceoryx2 agent sends it;
//! * telemetry, agent to world (Zenoh only): `b'T'`, the [`Telemetry`];
//! * stop, world to agent (Zenoh only): `b'X'`, the run ended before its final frame.
//!
//! A datagram holds at most [`MAX_DATAGRAM`] bytes (IPv4 UDP), so a frame carries at most
//! [`max_vehicles`] vehicles (584 without beacons or delivered states); a bigger one is
//! refused with [`DatagramError::TooLarge`] rather than fragmented.

use crate::wire::{
    Beacon, Command, CommandKind, FrameHeader, LeaderLink, StateDelivery, Telemetry, VehicleState,
};

/// The largest UDP payload over IPv4: 65 535 − 8 (UDP header) − 20 (IP header).
pub const MAX_DATAGRAM: usize = 65_507;

const HELLO: u8 = b'H';
const FRAME: u8 = b'F';
const UPLINK: u8 = b'U';
const TELEMETRY: u8 = b'T';
const STOP: u8 = b'X';
/// Tag, header and the three counts.
const FRAME_PREFIX: usize = 1 + FrameHeader::SIZE + 3 * 4;

/// How a UDP endpoint waits for its next datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UdpWait {
    /// A blocking `recv` with a timeout: the kernel wakes the process when a datagram
    /// arrives.
    Blocking,
    /// A non-blocking `recv` in a loop: the process never sleeps.
    BusyPoll,
    /// A non-blocking `recv` in a loop that yields the core (`sched_yield`) after each
    /// empty one: busy, but it lets the other processes of a run go first.
    Yield,
}

impl UdpWait {
    pub const ALL: [UdpWait; 3] = [UdpWait::Blocking, UdpWait::BusyPoll, UdpWait::Yield];

    /// Its name on the command line and in `bench.json`.
    pub fn name(self) -> &'static str {
        match self {
            UdpWait::Blocking => "blocking",
            UdpWait::BusyPoll => "busy-poll",
            UdpWait::Yield => "yield",
        }
    }

    /// Whether the socket is read without blocking.
    pub fn polls(self) -> bool {
        self != UdpWait::Blocking
    }

    /// Whether it polls without ever giving its core up.
    pub fn spins(self) -> bool {
        self == UdpWait::BusyPoll
    }

    /// What a poll does after finding nothing.
    pub fn idle(self) {
        match self {
            UdpWait::Yield => std::thread::yield_now(),
            _ => std::hint::spin_loop(),
        }
    }

    pub fn parse(name: &str) -> Option<UdpWait> {
        UdpWait::ALL.into_iter().find(|w| w.name() == name)
    }
}

/// A datagram that cannot be written or read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DatagramError {
    #[error(
        "a frame of {vehicles} vehicles (with {extra} beacons and delivered states) is \
         {bytes} bytes, more than a UDP datagram's {MAX_DATAGRAM}; the UDP and Zenoh \
         transports carry at most {max} vehicles per frame"
    )]
    TooLarge {
        vehicles: usize,
        extra: usize,
        bytes: usize,
        max: usize,
    },
    #[error("malformed datagram: {0}")]
    Malformed(&'static str),
}

/// The most vehicles a frame carries without beacons or delivered states.
pub fn max_vehicles() -> usize {
    (MAX_DATAGRAM - FRAME_PREFIX) / VehicleState::SIZE
}

/// A message of fixed size, written field by field.
pub trait Fixed: Sized {
    /// Bytes on the wire: the type's `size_of`.
    const SIZE: usize;
    fn put(&self, out: &mut Vec<u8>);
    fn take(input: &mut Reader<'_>) -> Self;
}

/// Reads the fields of a datagram in order; its length is checked before any field is
/// taken.
pub struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes }
    }

    fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let (head, rest) = self.bytes.split_at(N);
        self.bytes = rest;
        head.try_into().expect("split at N")
    }

    pub fn u8(&mut self) -> u8 {
        self.bytes::<1>()[0]
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }

    pub fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.bytes())
    }

    pub fn f64(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }

    pub fn f64s<const N: usize>(&mut self) -> [f64; N] {
        std::array::from_fn(|_| self.f64())
    }

    fn remaining(&self) -> usize {
        self.bytes.len()
    }
}

/// `Fixed` for a number field: little-endian (an `f64` by its bits).
macro_rules! fixed_number {
    ($($ty:ty => $take:ident),* $(,)?) => {$(
        impl Fixed for $ty {
            const SIZE: usize = size_of::<$ty>();
            fn put(&self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn take(r: &mut Reader<'_>) -> Self {
                r.$take()
            }
        }
    )*};
}

fixed_number!(u32 => u32, u64 => u64, f64 => f64);

impl<const N: usize> Fixed for [f64; N] {
    const SIZE: usize = 8 * N;
    fn put(&self, out: &mut Vec<u8>) {
        self.iter().for_each(|v| v.put(out));
    }
    fn take(r: &mut Reader<'_>) -> Self {
        r.f64s()
    }
}

/// `Fixed` for the plain-integer enumerations of [`crate::wire`]: their `u32`.
macro_rules! fixed_code {
    ($($ty:ident),* $(,)?) => {$(
        impl Fixed for $ty {
            const SIZE: usize = 4;
            fn put(&self, out: &mut Vec<u8>) {
                self.0.put(out);
            }
            fn take(r: &mut Reader<'_>) -> Self {
                $ty(r.u32())
            }
        }
    )*};
}

fixed_code!(CommandKind, LeaderLink);

/// `Fixed` for a `repr(C)` message of `SIZE` bytes from its fields, each `Fixed`, in
/// declaration order: the order is written once, so writing and reading cannot disagree.
macro_rules! fixed_message {
    ($($ty:ident ($size:expr) { $($field:ident),* $(,)? })*) => {$(
        impl Fixed for $ty {
            const SIZE: usize = $size;
            fn put(&self, out: &mut Vec<u8>) {
                $(self.$field.put(out);)*
            }
            fn take(r: &mut Reader<'_>) -> Self {
                $ty {
                    $($field: Fixed::take(r),)*
                }
            }
        }
    )*};
}

fixed_message! {
    FrameHeader(24) { tick, sim_time_ns, flags }
    VehicleState(112) { position, velocity, attitude, angular_velocity, id, _reserved }
    StateDelivery(8 + VehicleState::SIZE) { sent_ns, state }
    Beacon(120) {
        tick,
        sim_time_ns,
        position,
        velocity,
        acceleration,
        heading,
        leader,
        recipient,
    }
    Command(88) { tick, thrust, vector, attitude, yaw, id, kind }
    Telemetry(260) {
        tick,
        position_error,
        velocity_error,
        heading_error,
        attitude_error,
        demanded_force,
        force,
        avoidance,
        velocity_estimate,
        velocity_disturbance_estimate,
        angular_disturbance_estimate,
        inverse_mass_estimate,
        inverse_inertia_estimate,
        neighbours,
        id,
        leader_link,
    }
}

/// Writes agent `id`'s hello into `out` (cleared first).
pub fn encode_hello(id: u32, out: &mut Vec<u8>) {
    out.clear();
    out.push(HELLO);
    id.put(out);
}

/// The vehicle id of a hello.
pub fn decode_hello(bytes: &[u8]) -> Result<u32, DatagramError> {
    match bytes {
        [HELLO, id @ ..] if id.len() == 4 => Ok(Reader::new(id).u32()),
        _ => Err(DatagramError::Malformed("not a hello")),
    }
}

/// Writes a frame for one agent into `out` (cleared first): every state, and the beacons
/// and delivered states that agent gets with it.
pub fn encode_frame(
    header: &FrameHeader,
    states: &[VehicleState],
    beacons: &[Beacon],
    heard: &[StateDelivery],
    out: &mut Vec<u8>,
) -> Result<(), DatagramError> {
    let bytes = FRAME_PREFIX
        + states.len() * VehicleState::SIZE
        + beacons.len() * Beacon::SIZE
        + heard.len() * StateDelivery::SIZE;
    if bytes > MAX_DATAGRAM {
        return Err(DatagramError::TooLarge {
            vehicles: states.len(),
            extra: beacons.len() + heard.len(),
            bytes,
            max: max_vehicles(),
        });
    }
    out.clear();
    out.push(FRAME);
    header.put(out);
    for n in [states.len(), beacons.len(), heard.len()] {
        (n as u32).put(out);
    }
    states.iter().for_each(|s| s.put(out));
    beacons.iter().for_each(|b| b.put(out));
    heard.iter().for_each(|d| d.put(out));
    debug_assert_eq!(out.len(), bytes);
    Ok(())
}

/// Reads a frame into `states`, `beacons` and `heard` (cleared first); returns its header.
pub fn decode_frame(
    bytes: &[u8],
    states: &mut Vec<VehicleState>,
    beacons: &mut Vec<Beacon>,
    heard: &mut Vec<StateDelivery>,
) -> Result<FrameHeader, DatagramError> {
    if bytes.first() != Some(&FRAME) || bytes.len() < FRAME_PREFIX {
        return Err(DatagramError::Malformed("not a frame"));
    }
    let mut r = Reader::new(&bytes[1..]);
    let header = FrameHeader::take(&mut r);
    let counts = [r.u32(), r.u32(), r.u32()].map(|n| n as usize);
    let expected =
        counts[0] * VehicleState::SIZE + counts[1] * Beacon::SIZE + counts[2] * StateDelivery::SIZE;
    if r.remaining() != expected {
        return Err(DatagramError::Malformed(
            "frame length does not match its counts",
        ));
    }
    take_all(&mut r, counts[0], states);
    take_all(&mut r, counts[1], beacons);
    take_all(&mut r, counts[2], heard);
    Ok(header)
}

fn take_all<T: Fixed>(r: &mut Reader<'_>, count: usize, into: &mut Vec<T>) {
    into.clear();
    into.extend((0..count).map(|_| T::take(r)));
}

/// Writes an agent's answer to a frame into `out` (cleared first).
pub fn encode_uplink(beacon: Option<&Beacon>, command: &Command, out: &mut Vec<u8>) {
    out.clear();
    out.push(UPLINK);
    match beacon {
        Some(b) => {
            out.push(1);
            b.put(out);
        }
        None => out.push(0),
    }
    command.put(out);
}

/// An agent's answer: its beacon (a leader) and its command.
pub fn decode_uplink(bytes: &[u8]) -> Result<(Option<Beacon>, Command), DatagramError> {
    let malformed = Err(DatagramError::Malformed("not an uplink"));
    let (tag, rest) = match bytes {
        [UPLINK, tag, rest @ ..] => (*tag, rest),
        _ => return malformed,
    };
    let mut r = Reader::new(rest);
    match (tag, rest.len()) {
        (0, n) if n == Command::SIZE => Ok((None, Command::take(&mut r))),
        (1, n) if n == Beacon::SIZE + Command::SIZE => {
            let beacon = Beacon::take(&mut r);
            Ok((Some(beacon), Command::take(&mut r)))
        }
        _ => malformed,
    }
}

/// Writes an agent's telemetry into `out` (cleared first).
pub fn encode_telemetry(telemetry: &Telemetry, out: &mut Vec<u8>) {
    out.clear();
    out.push(TELEMETRY);
    telemetry.put(out);
}

/// The world's word that the run ended before its final frame.
pub const STOP_DATAGRAM: [u8; 1] = [STOP];

/// What an agent sends the world, told apart by its first byte.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Upstream {
    Uplink(Option<Beacon>, Command),
    Telemetry(Telemetry),
}

/// An uplink or a telemetry datagram.
pub fn decode_upstream(bytes: &[u8]) -> Result<Upstream, DatagramError> {
    match bytes {
        [TELEMETRY, rest @ ..] if rest.len() == Telemetry::SIZE => {
            Ok(Upstream::Telemetry(Telemetry::take(&mut Reader::new(rest))))
        }
        [TELEMETRY, ..] => Err(DatagramError::Malformed("telemetry of the wrong length")),
        _ => decode_uplink(bytes).map(|(beacon, command)| Upstream::Uplink(beacon, command)),
    }
}

/// What the world sends an agent: a frame, or the word that the run stopped.
pub fn is_stop(bytes: &[u8]) -> bool {
    bytes == STOP_DATAGRAM
}

#[cfg(test)]
mod tests;
