use super::*;

const UNIT: Cylinder = Cylinder {
    centre_m: [0.0, 0.0],
    radius_m: 1.0,
    height_m: 2.0,
};

#[test]
fn surface_distance_is_signed_and_exact() {
    assert!((UNIT.surface_distance([3.0, 0.0, -1.0]) - 2.0).abs() < 1e-12);
    assert!((UNIT.surface_distance([0.0, 0.0, -5.0]) - 3.0).abs() < 1e-12);
    // Beyond the rim: the nearest point is the top edge.
    let d = UNIT.surface_distance([4.0, 0.0, -6.0]);
    assert!((d - 5.0).abs() < 1e-12, "{d}");
    // Inside: minus the depth to the nearest face.
    assert!((UNIT.surface_distance([0.5, 0.0, -1.0]) + 0.5).abs() < 1e-12);
    assert!((UNIT.surface_distance([0.0, 0.0, -1.9]) + 0.1).abs() < 1e-12);
}

#[test]
fn grid_expands_deterministically_within_its_ranges() {
    let grid = |rows, columns, seed| {
        ObstacleSpec::Grid(ObstacleGrid {
            rows,
            columns,
            spacing_m: 2.5,
            origin_m: [1.0, -2.0],
            max_radius_m: 1.0,
            max_height_m: 6.0,
            seed,
        })
    };
    let a = grid(6, 6, 7).cylinders();
    assert_eq!(a, grid(6, 6, 7).cylinders());
    assert_eq!(a.len(), 36);
    assert_eq!(a[7].centre_m, [1.0 + 2.5, -2.0 + 2.5]);
    assert!(
        a.iter()
            .all(|c| (0.0..1.0).contains(&c.radius_m) && (0.0..6.0).contains(&c.height_m))
    );
    assert_ne!(a, grid(6, 6, 8).cylinders(), "the seed changes the draw");
    // Row-major, radius first: the first cylinder does not depend on the grid's size.
    assert_eq!(a[0], grid(1, 1, 7).cylinders()[0]);
}
