use super::*;

fn at(id: u32, x: f64) -> VehicleState {
    VehicleState {
        position: [x, 0.0, -1.0],
        velocity: [x, 1.0, 0.0],
        attitude: [1.0, 0.0, 0.0, 0.0],
        id,
        ..VehicleState::default()
    }
}

#[test]
fn perceives_only_neighbours_inside_the_radius() {
    let frame = [at(0, 0.0), at(1, 2.0), at(2, 5.1), at(3, -4.9)];
    let header = FrameHeader {
        tick: 7,
        sim_time_ns: 14_000_000,
        flags: 0,
    };
    let mut p = Perception::with_capacity(4);
    Sensing {
        id: 0,
        radius_m: 5.0,
        velocity: true,
    }
    .perceive(&header, &frame, &mut p)
    .unwrap();
    let ids: Vec<u32> = p.neighbours.iter().map(|n| n.id).collect();
    assert_eq!(ids, [1, 3]);
    assert_eq!(
        p.neighbours[0].relative_position,
        Vector3::new(-2.0, 0.0, 0.0)
    );
    assert_eq!(
        p.neighbours[0].relative_velocity,
        Some(Vector3::new(-2.0, 0.0, 0.0))
    );
    assert_eq!(p.own.velocity, Some(Vector3::new(0.0, 1.0, 0.0)));
    assert_eq!((p.tick, p.time_s), (7, 0.014));
}

#[test]
fn perceiving_among_the_grid_candidates_is_perceiving_the_frame() {
    use swarm_schemas::grid::Grid;
    // A 12 × 12 lattice 1.3 m apart, jittered, with a radius that cuts through it.
    let frame: Vec<VehicleState> = (0..144u32)
        .map(|i| {
            let jitter = f64::from((i * 7919) % 13) * 0.01;
            VehicleState {
                position: [
                    f64::from(i % 12) * 1.3 + jitter,
                    f64::from(i / 12) * 1.3 - jitter,
                    -1.0 - jitter,
                ],
                velocity: [jitter, 1.0, 0.0],
                attitude: [1.0, 0.0, 0.0, 0.0],
                id: i,
                ..VehicleState::default()
            }
        })
        .collect();
    let header = FrameHeader::default();
    let mut grid = Grid::new();
    grid.build(2.6, frame.iter().map(|s| s.position));
    let (mut all, mut among, mut candidates) = (
        Perception::with_capacity(144),
        Perception::with_capacity(144),
        Vec::new(),
    );
    for id in 0..144 {
        let sensing = Sensing {
            id,
            radius_m: 2.6,
            velocity: true,
        };
        sensing.perceive(&header, &frame, &mut all).unwrap();
        grid.candidates(&frame[id as usize].position, &mut candidates);
        sensing
            .perceive_among(&header, &frame, &candidates, &mut among)
            .unwrap();
        assert_eq!(all, among, "vehicle {id}");
        assert!(!all.neighbours.is_empty());
    }
}

#[test]
fn velocity_is_withheld_unless_measured() {
    let frame = [at(0, 0.0), at(1, 2.0)];
    let header = FrameHeader::default();
    let mut p = Perception::with_capacity(2);
    let sensing = Sensing {
        id: 0,
        radius_m: 5.0,
        velocity: true,
    };
    sensing.perceive(&header, &frame, &mut p).unwrap();
    Sensing {
        velocity: false,
        ..sensing
    }
    .perceive(&header, &frame, &mut p)
    .unwrap();
    assert_eq!(p.own.velocity, None);
    assert_eq!(p.neighbours[0].relative_velocity, None);
    assert_eq!(
        p.neighbours[0].relative_position,
        Vector3::new(-2.0, 0.0, 0.0)
    );
}

#[test]
fn a_beacon_is_used_only_from_inside_the_radius_and_while_fresh() {
    let frame = [at(0, 0.0)];
    let header = FrameHeader {
        tick: 100,
        sim_time_ns: 200_000_000,
        flags: 0,
    };
    let sensing = Sensing {
        id: 0,
        radius_m: 5.0,
        velocity: true,
    };
    let mut p = Perception::with_capacity(1);
    sensing.perceive(&header, &frame, &mut p).unwrap();
    let beacon = |x: f64, sim_time_ns: u64| Beacon {
        tick: 9,
        sim_time_ns,
        position: [x, 0.0, -1.0],
        leader: 4,
        ..Beacon::default()
    };
    sensing.perceive_leader(Some(&beacon(4.9, 198_000_000)), &mut p);
    let leader = p.leader.expect("in range and fresh");
    assert_eq!(leader.time_s, 0.198);
    sensing.perceive_leader(Some(&beacon(5.1, 198_000_000)), &mut p);
    assert_eq!(p.leader, None, "out of range");
    let stale = 200_000_000 - (Beacon::MAX_AGE_S * 1e9) as u64 - 1;
    sensing.perceive_leader(Some(&beacon(1.0, stale)), &mut p);
    assert_eq!(p.leader, None, "too old");
    sensing.perceive_leader(None, &mut p);
    assert_eq!(p.leader, None);
}

#[test]
fn a_frame_without_the_vehicle_is_an_error() {
    let header = FrameHeader {
        tick: 0,
        sim_time_ns: 0,
        flags: 0,
    };
    let mut p = Perception::with_capacity(1);
    let err = Sensing {
        id: 3,
        radius_m: 1.0,
        velocity: true,
    }
    .perceive(&header, &[at(0, 0.0)], &mut p);
    assert_eq!(err, Err(SensingError::MissingSelf { id: 3, vehicles: 1 }));
}
