use super::*;

#[test]
fn the_first_non_finite_field_is_named() {
    let mut c = Command::thrust_torque(0, 0, 1.0, [0.0, f64::NAN, f64::INFINITY]);
    assert_eq!(in_command(&c), Some(2));
    c.thrust = f64::NAN;
    assert_eq!(in_command(&c), Some(0));
    assert_eq!(in_command(&Command::force(0, 0, [1.0; 3])), None);
    let mut s = VehicleState::default();
    assert_eq!(in_state(&s), None);
    s.angular_velocity[1] = f64::NEG_INFINITY;
    assert_eq!(in_state(&s), Some(7));
    s.velocity[0] = f64::NAN;
    assert_eq!(in_state(&s), Some(5));
}

#[test]
fn each_vehicle_is_reported_once() {
    let mut w = Watch::new(2);
    let n = |id, tick| NonFinite {
        id,
        tick,
        sim_time_ns: 0,
        field: 4,
    };
    w.note(n(1, 3));
    w.note(n(1, 4));
    assert_eq!(w.take().collect::<Vec<_>>(), [n(1, 3)]);
    w.note(n(1, 5));
    w.note(n(0, 5));
    assert_eq!(w.take().collect::<Vec<_>>(), [n(0, 5)]);
    assert!(w.found(0) && w.found(1));
}
