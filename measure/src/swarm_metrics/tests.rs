use super::*;

fn scenario(count: usize, sensing_m: f64) -> Scenario {
    let text = include_str!("../../../scenarios/c1-goal.toml")
        .replace("count = 12", &format!("count = {count}"))
        .replace("\nradius_m = 5.0", &format!("\nradius_m = {sensing_m}"))
        .replace("outer_radius_m = 2.236", "outer_radius_m = 0.8");
    Scenario::parse(&text, "c1-goal.toml").unwrap()
}

fn at(id: u32, position: [f64; 3], velocity: [f64; 3]) -> VehicleState {
    VehicleState {
        id,
        position,
        velocity,
        attitude: [1.0, 0.0, 0.0, 0.0],
        ..VehicleState::default()
    }
}

/// A path of three vehicles 1 m apart with a sensing radius of 1.5 m: connected, and
/// its Laplacian's λ₂ is that of the path graph P₃, 1; the nearest neighbour is 1 m for
/// each; moving all one way, the order is 1.
#[test]
fn a_path_of_three_is_connected_with_the_path_graphs_lambda_two() {
    let mut m = MetricsMonitor::for_scenario(&scenario(3, 1.5));
    let v = [1.0, 0.0, 0.0];
    let frame = [
        at(0, [0.0, 0.0, -5.0], v),
        at(1, [1.0, 0.0, -5.0], v),
        at(2, [2.0, 0.0, -5.0], v),
    ];
    let s = m.observe(0, &frame, Some(1.0)).expect("tick 0 is sampled");
    assert_eq!((s.components, s.edges), (1, 2));
    assert!((s.algebraic_connectivity.unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(s.nearest_neighbour_mean_m, Some(1.0));
    assert!((s.order.unwrap() - 1.0).abs() < 1e-15);
}

/// Two pairs farther apart than the sensing radius: two components, λ₂ = 0; opposite
/// velocities cancel, order 0; a hovering fleet has no order.
#[test]
fn split_fleets_have_two_components_and_opposite_velocities_no_order() {
    let mut m = MetricsMonitor::for_scenario(&scenario(4, 1.5));
    let frame = [
        at(0, [0.0, 0.0, -5.0], [1.0, 0.0, 0.0]),
        at(1, [1.0, 0.0, -5.0], [-1.0, 0.0, 0.0]),
        at(2, [10.0, 0.0, -5.0], [0.0, 1.0, 0.0]),
        at(3, [11.0, 0.0, -5.0], [0.0, -1.0, 0.0]),
    ];
    let s = m.observe(0, &frame, Some(1.0)).unwrap();
    assert_eq!(s.components, 2);
    assert_eq!(s.algebraic_connectivity, Some(0.0));
    assert!(s.order.unwrap() < 1e-15);
    let hover: Vec<VehicleState> = frame
        .iter()
        .map(|s| at(s.id, s.position, [1e-3, 0.0, 0.0]))
        .collect();
    let every = m.every;
    let s = m.observe(every, &hover, Some(1.0)).unwrap();
    assert_eq!(s.order, None);
    let summary = m.summary().unwrap();
    assert_eq!(summary.samples, 2);
    assert_eq!(summary.order.moving_fraction, 0.5);
    assert_eq!(summary.sensing_graph.connected_fraction, 0.0);
    assert_eq!(summary.sensing_graph.components_max, 2);
}

/// λ₂ of the complete graph K_n is n; of a ring C_n, 2 − 2 cos(2π/n).
#[test]
fn lambda_two_of_complete_and_ring_graphs() {
    let n = 8;
    let ring: Vec<VehicleState> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            at(i as u32, [a.cos(), a.sin(), -5.0], [0.0; 3])
        })
        .collect();
    // Neighbours on the unit circle are 2 sin(π/8) = 0.765 m apart, the next 1.414 m.
    let mut m = MetricsMonitor::for_scenario(&scenario(n, 1.0));
    let s = m.observe(0, &ring, None).unwrap();
    let expected = 2.0 - 2.0 * (std::f64::consts::TAU / n as f64).cos();
    assert!((s.algebraic_connectivity.unwrap() - expected).abs() < 1e-12);
    let mut m = MetricsMonitor::for_scenario(&scenario(n, 3.0));
    let s = m.observe(0, &ring, None).unwrap();
    assert!((s.algebraic_connectivity.unwrap() - n as f64).abs() < 1e-12);
    assert_eq!(s.edges as usize, n * (n - 1) / 2);
}

/// Samples every `every` ticks, and the margin over every frame.
#[test]
fn samples_at_its_rate_and_takes_the_margin_from_every_frame() {
    let mut m = MetricsMonitor::for_scenario(&scenario(2, 30.0));
    // 500 Hz control: every 10th frame.
    assert_eq!(m.every, 10);
    assert_eq!(m.rate_hz, 50.0);
    let frame = [at(0, [0.0; 3], [0.0; 3]), at(1, [2.0, 0.0, 0.0], [0.0; 3])];
    let taken: Vec<u64> = (0..100u64)
        .filter(|&t| m.observe(t, &frame, Some(0.3 + t as f64 * 0.01)).is_some())
        .collect();
    assert_eq!(taken, (0..100).step_by(10).collect::<Vec<_>>());
    let margin = m.summary().unwrap().safety_margin_m.unwrap();
    assert!(margin.min.abs() < 1e-12, "{margin:?}");
    assert!((margin.p5 - 0.05).abs() < 1e-9 && (margin.p50 - 0.5).abs() < 0.0051);
}
