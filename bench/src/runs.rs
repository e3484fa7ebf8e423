//! One measured run of each multi-process kind: `swarm run`'s runtime (iceoryx2, or
//! Zenoh through the gateway) with nothing recorded, and the UDP baseline with the world's
//! scheduler in this process; and the bit-for-bit comparison of two final frames.

use crate::error::{BenchError, written};
use crate::{DEADLINE, STARTUP_TIMEOUT};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;
use swarm_ipc::WaitStrategy;
use swarm_network::Network;
use swarm_recorder::RecordOptions;
use swarm_schemas::Scenario;
use swarm_schemas::datagram::UdpWait;
use swarm_schemas::wire::{LatencyStats, VehicleState, WorldStats};
use swarm_supervisor::agent_link::AgentLink;
use swarm_supervisor::launch::{Children, ProcessKind, describe};
use swarm_supervisor::supervise;
use swarm_world::udp::UdpWorld;
use swarm_world::{Clock, Scheduler, World};

/// `scenario` as `swarm run` runs it, `agents_per_process` agents to a process, waiting
/// with `wait`, recording as `record` says; the world's stats.
pub(crate) fn iceoryx2_run(
    scenario: &Scenario,
    dir: &Path,
    agents_per_process: u32,
    wait: WaitStrategy,
    agent_link: AgentLink,
    record: RecordOptions,
) -> Result<WorldStats, BenchError> {
    let recorded = !record.topics.is_empty();
    let run_dir = dir.join(match (&agent_link, recorded) {
        (AgentLink::Iceoryx2, false) => "iceoryx2",
        (AgentLink::Iceoryx2, true) => "iceoryx2-recorded",
        (AgentLink::Zenoh { .. }, _) => "zenoh",
    });
    let options = supervise::Options {
        clock: Clock::Lockstep,
        deadline: DEADLINE,
        manual_agents: Vec::new(),
        rt_priority: None,
        record,
        restart_agents: 0,
        agents_per_process,
        wait,
        agent_link,
    };
    written(std::fs::create_dir_all(&run_dir), &run_dir)?;
    let vehicles = scenario.fleet.count;
    let summary = supervise::run(scenario, &run_dir, &options, &mut ())
        .map_err(|source| BenchError::Run { vehicles, source })?;
    let comm = summary.comm.ok_or(BenchError::Unreported {
        what: "multi-process",
        vehicles,
        missing: "world stats",
    })?;
    let wall_ns = (comm.stepping_wall_time_s * 1e9) as u64;
    let l = comm.latency_ns;
    Ok(WorldStats {
        ticks: summary.ticks,
        wall_time_ns: wall_ns,
        deadline_misses: comm.deadline_misses,
        lockstep_latency: LatencyStats {
            count: l.count,
            p50_ns: l.p50,
            p99_ns: l.p99,
            max_ns: l.max,
        },
        ..WorldStats::default()
    })
}

/// `scenario` (as loaded from `text`) with the world's scheduler in this process over
/// UDP and one `swarm bench-udp-agent` process per vehicle, waiting by `wait`; the
/// world's stats and the final states. Agents' output goes to
/// `dir/udp-<wait>/logs/agent-<id>.log`.
pub fn udp_run(
    scenario: &Scenario,
    text: &str,
    dir: &Path,
    wait: UdpWait,
) -> Result<(WorldStats, Vec<VehicleState>), BenchError> {
    let count = scenario.fleet.count;
    let max = swarm_schemas::datagram::max_vehicles();
    if count > max {
        return Err(BenchError::TooManyForUdp { count, max });
    }
    let run_dir = dir.join(format!("udp-{}", wait.name()));
    let logs = run_dir.join("logs");
    written(std::fs::create_dir_all(&logs), &logs)?;
    let file = run_dir.join("scenario.toml");
    written(std::fs::write(&file, text), &file)?;
    let udp = |source| BenchError::UdpWorld {
        vehicles: count,
        source,
    };
    let mut world = UdpWorld::bind(count, wait).map_err(udp)?;
    let address = world.local_addr().map_err(udp)?;
    let exe = std::env::current_exe().map_err(BenchError::Executable)?;
    let mut children = Children::new();
    for id in 0..count as u32 {
        let log = |logs: &Path| -> Result<Stdio, BenchError> {
            let path = logs.join(format!("agent-{id}.log"));
            Ok(written(std::fs::File::create(&path), &path)?.into())
        };
        let mut agent = Command::new(&exe);
        agent
            .args(["bench-udp-agent", "--id", &id.to_string(), "--world"])
            .arg(address.to_string())
            .args(["--wait", wait.name(), "--scenario"])
            .arg(&file)
            .stdin(Stdio::null())
            .stdout(log(&logs)?)
            .stderr(log(&logs)?);
        children
            .spawn(ProcessKind::agent(id), agent, None)
            .map_err(|source| BenchError::Spawn { id, source })?;
    }
    world.wait_for_agents(STARTUP_TIMEOUT).map_err(udp)?;
    let ticks = scenario.timing.ticks();
    let network = Network::new(scenario);
    let mut scheduler = Scheduler::new(World::new(scenario), network, ticks, Clock::Lockstep);
    scheduler.run(&mut world, DEADLINE).map_err(udp)?;
    let stats = scheduler
        .publish_final(&mut world, |_, _| Ok(()))
        .map_err(udp)?;
    children.stop(Duration::from_secs(5));
    for id in 0..count as u32 {
        let kind = ProcessKind::agent(id);
        if let Some(status) = children.agent_status(id)
            && !status.success()
        {
            return Err(BenchError::UdpAgent {
                id,
                how: describe(&status),
                log: logs.join(format!("{kind}.log")),
            });
        }
    }
    Ok((stats, world.final_states().to_vec()))
}

/// The first difference between two final frames, bit for bit; `None` if identical.
pub fn first_difference(a: &[VehicleState], b: &[VehicleState]) -> Option<String> {
    if a.len() != b.len() {
        return Some(format!("{} states against {}", a.len(), b.len()));
    }
    let bits = |s: &VehicleState| -> Vec<u64> {
        let mut v: Vec<u64> = [
            &s.position[..],
            &s.velocity[..],
            &s.attitude[..],
            &s.angular_velocity[..],
        ]
        .concat()
        .iter()
        .map(|x| x.to_bits())
        .collect();
        v.push(u64::from(s.id));
        v
    };
    a.iter().zip(b).enumerate().find_map(|(i, (x, y))| {
        (bits(x) != bits(y)).then(|| {
            format!(
                "vehicle {i}: position {:?} velocity {:?} against {:?} {:?}",
                x.position, x.velocity, y.position, y.velocity
            )
        })
    })
}
