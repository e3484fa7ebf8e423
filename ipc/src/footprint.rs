//! What a run's services need of the machine, checked before anything starts: the
//! shared memory of their data segments in `/dev/shm`, and the processes of one per
//! vehicle. The world's per-tick publishers dominate: every agent may hold a few frames,
//! so the frame segment holds about ten samples per agent of one state per vehicle, and
//! grows with the square of the fleet (as does `delivered-beacons`, two beacons per
//! vehicle a sample). Measured (test `footprint_tracks_what_iceoryx2_creates`): the
//! estimate is at least what iceoryx2 creates and at most twice it. For 256 vehicles
//! iceoryx2 makes about 300 MiB, for 1000 about 3.5 GiB (the world's segments alone).

use std::mem::size_of;
use std::path::Path;

use super::qos;
use swarm_schemas::wire::{
    AgentLinkStats, AppliedCommand, Beacon, Command, FrameHeader, SentCommand, Telemetry,
    VehicleState, VehicleTruth,
};

/// Bytes iceoryx2 adds per sample (its header and alignment), measured generously.
const PER_SAMPLE: usize = 64;
/// Bytes of management segments and connections per port, measured generously.
const PER_PORT: usize = 16 * 1024;

/// Samples of the world's frame (and delivered-beacons) segment for `vehicles` agents,
/// as [`Services::frame_publisher`](super::Services::frame_publisher) sizes it.
fn agents_drop_slots(vehicles: usize) -> usize {
    vehicles * (qos::AGENT_FRAME_BUFFER + qos::MAX_BORROWED)
        + (1 + qos::SPARE) * (qos::FRAME_BUFFER + qos::MAX_BORROWED)
        + qos::MAX_LOANED
}

/// Samples of a lossless publisher's segment: every subscriber's buffer and borrowed
/// samples, its loans.
fn lossless_slots(subscribers: usize, buffer: usize) -> usize {
    subscribers * (buffer + qos::MAX_BORROWED) + qos::MAX_LOANED
}

fn segment<T>(slots: usize, slice_len: usize, header: usize) -> u64 {
    (slots * (slice_len.max(1) * size_of::<T>() + header + PER_SAMPLE)) as u64
}

/// Estimated bytes of `/dev/shm` a run of `vehicles` vehicles with one process each
/// needs; `states`: the scenario models the state channels (a `delivered-states` service
/// per agent).
pub fn shared_memory_needed(vehicles: usize, states: bool) -> u64 {
    let n = vehicles.max(1);
    let header = size_of::<FrameHeader>();
    let lossless_tick = lossless_slots(1 + qos::SPARE, qos::FRAME_BUFFER);
    let world = segment::<VehicleState>(agents_drop_slots(n), n, header)
        + segment::<Beacon>(agents_drop_slots(n), 2 * n, header)
        + segment::<AppliedCommand>(lossless_tick, 2 * n, header)
        + segment::<SentCommand>(lossless_tick, 2 * n, header)
        + segment::<VehicleTruth>(lossless_tick, n, header)
        + segment::<AgentLinkStats>(
            lossless_tick,
            swarm_schemas::channel::Channel::ALL.len() * n,
            header,
        );
    // Each agent's command, beacon and telemetry publishers, to the world and the log.
    let agent = segment::<Command>(lossless_slots(1 + qos::SPARE, qos::COMMAND_BUFFER), 1, 0)
        + segment::<Beacon>(lossless_slots(1 + qos::SPARE, qos::COMMAND_BUFFER), 1, 0)
        + segment::<Telemetry>(lossless_slots(1 + qos::SPARE, qos::TELEMETRY_BUFFER), 1, 0)
        + if states {
            let slots =
                (1 + qos::SPARE) * (qos::AGENT_FRAME_BUFFER + qos::MAX_BORROWED) + qos::MAX_LOANED;
            segment::<swarm_schemas::wire::StateDelivery>(slots, n, header)
        } else {
            0
        };
    // Ports: each agent's dozen, the world's and the supervisor's few dozen.
    let ports = (12 * n + 64) * PER_PORT;
    world + n as u64 * agent + ports as u64
}

/// Why the machine cannot hold a run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CapacityError {
    #[error(
        "a run of {vehicles} vehicles in separate processes needs about {needed_mib} MiB of shared memory, but {dir} has {free_mib} MiB free (hint: run it with --in-process, fly fewer vehicles, or enlarge {dir}: `mount -o remount,size=<N>G {dir}`)"
    )]
    SharedMemory {
        vehicles: usize,
        needed_mib: u64,
        free_mib: u64,
        dir: String,
    },
    #[error(
        "a run of {vehicles} vehicles in separate processes starts {needed} processes, but this user may have at most {limit} (RLIMIT_NPROC) and already runs some (hint: group them with --agents-per-process, run it with --in-process, or raise `ulimit -u`)"
    )]
    Processes {
        vehicles: usize,
        needed: u64,
        limit: u64,
    },
}

/// Free bytes of the file system holding `dir`; `None` if it cannot be asked.
pub fn free_bytes(dir: &Path) -> Option<u64> {
    let stat = nix::sys::statvfs::statvfs(dir).ok()?;
    Some(stat.blocks_available() as u64 * stat.fragment_size() as u64)
}

/// Checks that this machine can hold a run of `vehicles` vehicles in `agent_processes`
/// agent processes (`states` as for [`shared_memory_needed`]): enough free shared memory
/// for the segments, and a process limit above the processes it starts.
pub fn check_capacity(
    vehicles: usize,
    agent_processes: usize,
    states: bool,
) -> Result<(), CapacityError> {
    let dir = Path::new(super::cleanup::SHM_DIR);
    let needed = shared_memory_needed(vehicles, states);
    if let Some(free) = free_bytes(dir) {
        check_shared_memory(vehicles, needed, free, dir)?;
    }
    let processes = agent_processes as u64 + 2;
    if let Ok((soft, _)) = nix::sys::resource::getrlimit(nix::sys::resource::Resource::RLIMIT_NPROC)
        && soft != nix::sys::resource::RLIM_INFINITY
        && soft < processes
    {
        return Err(CapacityError::Processes {
            vehicles,
            needed: processes,
            limit: soft,
        });
    }
    Ok(())
}

fn check_shared_memory(
    vehicles: usize,
    needed: u64,
    free: u64,
    dir: &Path,
) -> Result<(), CapacityError> {
    if needed > free {
        return Err(CapacityError::SharedMemory {
            vehicles,
            needed_mib: needed.div_ceil(1 << 20),
            free_mib: free >> 20,
            dir: dir.display().to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests;
