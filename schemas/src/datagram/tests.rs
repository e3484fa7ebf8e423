//! Tests of module `datagram`.

use super::*;

fn state(id: u32) -> VehicleState {
    let x = id as f64;
    VehicleState {
        position: [x, -0.1, f64::MIN_POSITIVE],
        velocity: [1e300, -0.0, 3.0 + x],
        attitude: [0.5, -0.5, 0.5, f64::EPSILON],
        angular_velocity: [f64::NAN, f64::INFINITY, -1.0 / 3.0],
        id,
        _reserved: 0xdead_beef,
    }
}

fn beacon(leader: u32, recipient: u32) -> Beacon {
    Beacon {
        tick: 7,
        sim_time_ns: 14_000_000,
        position: [1.0, 2.0, -3.0],
        velocity: [0.1, 0.2, 0.3],
        acceleration: [9.81, -1e-9, 0.0],
        heading: [std::f64::consts::PI, 0.25, -0.125],
        leader,
        recipient,
    }
}

/// Bit-for-bit equality, NaN included.
fn same_state(a: &VehicleState, b: &VehicleState) -> bool {
    let bits = |s: &VehicleState| {
        let mut v = Vec::new();
        s.put(&mut v);
        v
    };
    bits(a) == bits(b) && a.id == b.id
}

#[test]
fn sizes_are_those_of_the_repr_c_types() {
    use std::mem::size_of;
    assert_eq!(FrameHeader::SIZE, size_of::<FrameHeader>());
    assert_eq!(VehicleState::SIZE, size_of::<VehicleState>());
    assert_eq!(StateDelivery::SIZE, size_of::<StateDelivery>());
    assert_eq!(Beacon::SIZE, size_of::<Beacon>());
    assert_eq!(Command::SIZE, size_of::<Command>());
    // Its trailing padding is not sent.
    assert_eq!(Telemetry::SIZE + 4, size_of::<Telemetry>());
}

#[test]
fn telemetry_round_trips_bit_for_bit() {
    let t = Telemetry {
        tick: 12,
        position_error: [0.1, -0.2, 1e-300],
        velocity_error: [3.0, f64::NAN, -0.0],
        heading_error: 0.5,
        attitude_error: -0.25,
        demanded_force: [1.0, 2.0, 9.81],
        force: [1.5, 2.5, 9.5],
        avoidance: [-1.0, 0.0, 1.0],
        velocity_estimate: [0.01, 0.02, 0.03],
        velocity_disturbance_estimate: [4.0, 5.0, 6.0],
        angular_disturbance_estimate: [7.0, 8.0, 9.0],
        inverse_mass_estimate: 1.0 / 0.35,
        inverse_inertia_estimate: [10.0, 11.0, 12.0],
        neighbours: 5,
        id: 3,
        leader_link: LeaderLink::HELD,
    };
    let mut bytes = Vec::new();
    encode_telemetry(&t, &mut bytes);
    let Ok(Upstream::Telemetry(back)) = decode_upstream(&bytes) else {
        panic!("not telemetry");
    };
    let mut again = Vec::new();
    encode_telemetry(&back, &mut again);
    assert_eq!(bytes, again);
    assert_eq!(back.leader_link, LeaderLink::HELD);
    assert!(decode_upstream(&bytes[..bytes.len() - 1]).is_err());
    let command = Command::force(3, 12, [0.0, 0.0, 9.81]);
    encode_uplink(None, &command, &mut bytes);
    assert_eq!(decode_upstream(&bytes), Ok(Upstream::Uplink(None, command)));
    assert!(is_stop(&STOP_DATAGRAM) && !is_stop(&bytes));
}

#[test]
fn a_frame_round_trips_bit_for_bit() {
    let header = FrameHeader {
        tick: 41,
        sim_time_ns: 82_000_000,
        flags: FrameHeader::FINAL,
    };
    let states: Vec<_> = (0..5).map(state).collect();
    let beacons = [beacon(0, 3), beacon(0, 4)];
    let heard = [StateDelivery {
        sent_ns: 80_000_000,
        state: state(2),
    }];
    let mut bytes = Vec::new();
    encode_frame(&header, &states, &beacons, &heard, &mut bytes).unwrap();
    let (mut s, mut b, mut h) = (Vec::new(), vec![beacon(9, 9)], Vec::new());
    let back = decode_frame(&bytes, &mut s, &mut b, &mut h).unwrap();
    assert_eq!(back, header);
    assert_eq!(s.len(), states.len());
    assert!(s.iter().zip(&states).all(|(a, b)| same_state(a, b)));
    assert_eq!(b, beacons);
    assert_eq!(h.len(), 1);
    assert_eq!(h[0].sent_ns, heard[0].sent_ns);
    assert!(same_state(&h[0].state, &heard[0].state));
}

#[test]
fn an_uplink_round_trips_with_and_without_a_beacon() {
    let command = Command::thrust_torque(3, 99, 3.4335, [1e-3, -2e-3, f64::MAX]);
    let mut bytes = Vec::new();
    encode_uplink(None, &command, &mut bytes);
    assert_eq!(decode_uplink(&bytes), Ok((None, command)));
    let b = beacon(3, Beacon::EVERY);
    encode_uplink(Some(&b), &command, &mut bytes);
    assert_eq!(decode_uplink(&bytes), Ok((Some(b), command)));
    let force = Command::force(1, 2, [0.5, 0.25, -9.81]);
    encode_uplink(None, &force, &mut bytes);
    assert_eq!(decode_uplink(&bytes), Ok((None, force)));
}

#[test]
fn a_hello_round_trips() {
    let mut bytes = Vec::new();
    encode_hello(583, &mut bytes);
    assert_eq!(decode_hello(&bytes), Ok(583));
}

#[test]
fn damaged_datagrams_are_refused() {
    let mut bytes = Vec::new();
    encode_uplink(None, &Command::force(1, 2, [0.0; 3]), &mut bytes);
    assert!(decode_uplink(&bytes[..bytes.len() - 1]).is_err());
    assert!(decode_hello(&bytes).is_err());
    let (mut s, mut b, mut h) = (Vec::new(), Vec::new(), Vec::new());
    assert!(decode_frame(&bytes, &mut s, &mut b, &mut h).is_err());
    let states: Vec<_> = (0..3).map(state).collect();
    encode_frame(&FrameHeader::default(), &states, &[], &[], &mut bytes).unwrap();
    bytes.pop();
    assert!(decode_frame(&bytes, &mut s, &mut b, &mut h).is_err());
}

#[test]
fn a_frame_too_big_for_a_datagram_is_refused_with_the_limit() {
    let max = max_vehicles();
    assert_eq!(max, 584);
    let states = vec![VehicleState::default(); max];
    let mut bytes = Vec::new();
    let header = FrameHeader::default();
    encode_frame(&header, &states, &[], &[], &mut bytes).unwrap();
    assert!(bytes.len() <= MAX_DATAGRAM);
    let states = vec![VehicleState::default(); max + 1];
    let err = encode_frame(&header, &states, &[], &[], &mut bytes).unwrap_err();
    assert!(matches!(err, DatagramError::TooLarge { vehicles, .. } if vehicles == max + 1));
    assert!(err.to_string().contains("at most 584 vehicles"), "{err}");
}
