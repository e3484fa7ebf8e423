use super::*;
use crate::{FrameReader, RunId, Services, create_node, remove_run_resources, shared_memory_files};

/// Bytes of the run's files in /dev/shm once the world's publishers and `agents`
/// agents' ports (all from this process) exist, for a fleet of `vehicles`.
fn measured(vehicles: usize, agents: usize) -> u64 {
    let run = RunId::generate();
    let bytes = {
        let node = create_node(&run, "world").unwrap();
        let services = Services::open(&node, &run, vehicles).unwrap();
        let stall = qos::STALL_TIMEOUT;
        let _world = (
            services.frame_publisher(stall).unwrap(),
            services.delivered_beacon_publisher(stall).unwrap(),
            services.applied_commands_publisher(stall).unwrap(),
            services.sent_commands_publisher(stall).unwrap(),
            services.truth_publisher(stall).unwrap(),
            services.link_stats_publisher(stall).unwrap(),
        );
        let log = services.frame_subscriber(FrameReader::Supervisor).unwrap();
        let agents: Vec<_> = (0..agents as u32)
            .map(|id| {
                (
                    services.command_publisher(id, stall).unwrap(),
                    services.telemetry_publisher(id, stall).unwrap(),
                    services.frame_subscriber(FrameReader::Agent(id)).unwrap(),
                )
            })
            .collect();
        let _ = log.receive();
        let bytes = shared_memory_files(&run)
            .iter()
            .filter_map(|f| std::fs::metadata(f).ok())
            .map(|m| m.len())
            .sum();
        drop(agents);
        bytes
    };
    remove_run_resources(&run).unwrap();
    bytes
}

#[test]
fn footprint_tracks_what_iceoryx2_creates() {
    for vehicles in [1, 12, 64] {
        let (estimate, real) = (
            shared_memory_needed(vehicles, false),
            measured(vehicles, vehicles),
        );
        assert!(
            estimate >= real && estimate <= 2 * real + (8 << 20),
            "{vehicles} vehicles: estimated {estimate} B, iceoryx2 made {real} B"
        );
    }
}

/// The figures of docs/performance.md (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn footprint_of_large_fleets() {
    for vehicles in [1, 12, 64, 100, 256, 1000] {
        let agents = if vehicles > 256 { 0 } else { vehicles };
        println!(
            "{vehicles} vehicles: estimated {} MiB, iceoryx2 made {} MiB with {agents} agents' ports",
            shared_memory_needed(vehicles, false) >> 20,
            measured(vehicles, agents) >> 20
        );
    }
}

#[test]
fn too_little_shared_memory_is_named_with_a_hint() {
    let err = check_shared_memory(1000, 5 << 30, 1 << 30, Path::new("/dev/shm")).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("1000 vehicles") && text.contains("5120 MiB"),
        "{text}"
    );
    assert!(
        text.contains("1024 MiB free") && text.contains("--in-process"),
        "{text}"
    );
    assert_eq!(
        check_shared_memory(12, 1 << 20, 1 << 30, Path::new("/dev/shm")),
        Ok(())
    );
}

#[test]
fn the_estimate_grows_with_the_square_of_the_fleet() {
    let (a, b) = (
        shared_memory_needed(100, false),
        shared_memory_needed(1000, false),
    );
    assert!(b > 20 * a, "{a} → {b}");
    assert!(shared_memory_needed(100, true) > a);
}
