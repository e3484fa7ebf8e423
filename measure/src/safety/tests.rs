use super::*;

fn frame(xs: &[f64]) -> Vec<VehicleState> {
    xs.iter()
        .enumerate()
        .map(|(i, &x)| VehicleState {
            position: [x, 0.0, 0.0],
            id: i as u32,
            ..VehicleState::default()
        })
        .collect()
}

#[test]
fn a_pair_that_stays_close_is_one_collision() {
    let mut monitor = SafetyMonitor::new(0.3, 3);
    monitor.observe(0.0, &frame(&[0.0, 1.0, 5.0]));
    monitor.observe(0.1, &frame(&[0.0, 0.2, 5.0]));
    monitor.observe(0.2, &frame(&[0.0, 0.1, 5.0]));
    monitor.observe(0.3, &frame(&[0.0, 1.0, 5.0]));
    monitor.observe(0.4, &frame(&[0.0, 0.25, 5.0]));
    assert_eq!(monitor.collisions(), 2);
    let c = monitor.closest().unwrap();
    assert_eq!((c.pair, c.time_s), ([0, 1], 0.2));
    assert!((c.distance - 0.1).abs() < 1e-15);
}

#[test]
fn entering_an_obstacle_is_one_collision_and_sets_the_minimum() {
    let post = Cylinder {
        centre_m: [10.0, 0.0],
        radius_m: 1.0,
        height_m: 5.0,
    };
    let mut monitor = SafetyMonitor::new(0.3, 2).with_obstacles(vec![post]);
    let at = |x: f64| {
        let mut f = frame(&[0.0, x]);
        f[1].position[2] = -2.0;
        f
    };
    monitor.observe(0.0, &at(7.0));
    assert_eq!(monitor.min_obstacle_distance(), Some(2.0));
    monitor.observe(0.1, &at(9.5));
    monitor.observe(0.2, &at(9.8));
    monitor.observe(0.3, &at(7.0));
    monitor.observe(0.4, &at(9.5));
    assert_eq!(monitor.collisions(), 2, "two entries, each counted once");
    assert!((monitor.min_obstacle_distance().unwrap() + 0.8).abs() < 1e-12);
    let clear = SafetyMonitor::new(0.3, 2);
    assert_eq!(clear.min_obstacle_distance(), None);
}
