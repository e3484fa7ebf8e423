use std::time::Duration;

use super::*;
use crate::{FrameReader, create_node, remove_run_resources, shared_memory_files};

#[test]
fn services_open_from_two_nodes_and_leave_nothing_behind() {
    let run = RunId::generate();
    {
        let world = create_node(&run, "world").unwrap();
        let agent = create_node(&run, "agent-0").unwrap();
        let from_world = Services::open(&world, &run, 3).unwrap();
        let from_agent = Services::open(&agent, &run, 3).unwrap();
        let frames = from_agent.frame_subscriber(FrameReader::Agent(0)).unwrap();
        let _log = from_world
            .frame_subscriber(FrameReader::Supervisor)
            .unwrap();
        let publisher = from_world.frame_publisher(qos::STALL_TIMEOUT).unwrap();
        let listener = from_agent
            .frame_ready_listener(FrameReader::Agent(0))
            .unwrap();
        let notifier = from_world.frame_ready_notifier().unwrap();
        let header = FrameHeader {
            tick: 7,
            sim_time_ns: 14,
            flags: FrameHeader::FINAL,
        };
        let mut sample = publisher.loan_slice_uninit(3).unwrap();
        *sample.user_header_mut() = header;
        let states: Vec<VehicleState> = (0..3)
            .map(|id| VehicleState {
                id,
                ..VehicleState::default()
            })
            .collect();
        assert_eq!(sample.write_from_slice(&states).send().unwrap(), 2);
        notifier.notify().unwrap();
        assert_eq!(
            listener.timed_wait(|_| {}, Duration::from_secs(1)).unwrap(),
            1
        );
        let received = frames.receive().unwrap().unwrap();
        assert_eq!(
            (*received.user_header(), received.payload()),
            (header, &states[..])
        );
        let mut present = [false; 3];
        assert!(from_world.connected_frame_readers(&mut present));
        assert_eq!(present, [true, false, false]);
        assert!(run.root_dir().exists());
        assert!(!shared_memory_files(&run).is_empty());
    }
    // Dropped cleanly, iceoryx2 leaves empty directories and the instance's global
    // management segment.
    let cleanup = remove_run_resources(&run).unwrap();
    assert_eq!(cleanup.dead_nodes, 0);
    assert!(cleanup.files >= 1);
    assert!(!run.root_dir().exists());
    assert!(shared_memory_files(&run).is_empty());
}
