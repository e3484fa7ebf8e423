use proptest::prelude::*;

use super::*;

fn grid(radius: f64, positions: &[[f64; 3]]) -> Grid {
    let mut g = Grid::new();
    g.build(radius, positions.iter().copied());
    g
}

fn agrees(positions: &[[f64; 3]], radius: f64) -> Result<(), String> {
    let g = grid(radius, positions);
    let (mut scratch, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..positions.len() {
        g.within(positions, i, radius, &mut scratch, &mut a);
        within_brute_force(positions, i, radius, &mut b);
        if a != b {
            return Err(format!("point {i}: grid {a:?}, all pairs {b:?}"));
        }
        let mut once = scratch.clone();
        once.sort_unstable();
        once.dedup();
        if once.len() != scratch.len() {
            return Err(format!("point {i}: a candidate twice: {scratch:?}"));
        }
    }
    Ok(())
}

#[test]
fn finds_the_neighbours_of_a_line_in_index_order() {
    let positions: Vec<[f64; 3]> = (0..10).map(|i| [f64::from(i), 0.0, 0.0]).collect();
    let g = grid(2.0, &positions);
    let (mut scratch, mut out) = (Vec::new(), Vec::new());
    g.within(&positions, 5, 2.0, &mut scratch, &mut out);
    assert_eq!(out, [3, 4, 6, 7]);
    g.within(&positions, 0, 2.0, &mut scratch, &mut out);
    assert_eq!(out, [1, 2]);
}

#[test]
fn points_exactly_at_the_radius_on_cube_boundaries_are_found() {
    // Multiples of the radius: each pair of neighbours lies on a cube boundary.
    for radius in [0.1, 0.3, 1.0, 2.236, 5.0, 7.0 / 3.0] {
        let positions: Vec<[f64; 3]> = (-20..20)
            .flat_map(|i| {
                (-3..3).map(move |j| [f64::from(i) * radius, f64::from(j) * radius, -radius])
            })
            .collect();
        agrees(&positions, radius).unwrap();
    }
}

#[test]
fn non_finite_and_far_points_are_never_neighbours() {
    let positions = [
        [0.0, 0.0, 0.0],
        [f64::NAN, 0.0, 0.0],
        [f64::INFINITY, 0.0, 0.0],
        [f64::NEG_INFINITY, 1.0, 0.0],
        [1e300, 0.0, 0.0],
        [0.5, 0.0, f64::NAN],
        [0.5, 0.0, 0.0],
    ];
    agrees(&positions, 1.0).unwrap();
    let g = grid(1.0, &positions);
    let (mut scratch, mut out) = (Vec::new(), Vec::new());
    g.within(&positions, 0, 1.0, &mut scratch, &mut out);
    assert_eq!(out, [6]);
}

#[test]
fn a_far_off_point_widens_the_cubes_and_changes_nothing() {
    let mut positions: Vec<[f64; 3]> = (0..200)
        .map(|i| [f64::from(i % 20) * 0.9, f64::from(i / 20) * 0.9, -1.0])
        .collect();
    positions.push([5000.0, -3000.0, -20.0]);
    positions.push([-1e308, 0.0, 0.0]);
    agrees(&positions[..201], 1.0).unwrap();
    agrees(&positions, 1.0).unwrap();
    positions.push([1e308, 0.0, 0.0]);
    agrees(&positions, 1.0).unwrap();
}

#[test]
fn an_unusable_radius_makes_everyone_a_candidate() {
    let positions = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
    for radius in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-320] {
        agrees(&positions, radius).unwrap();
    }
    let g = grid(f64::INFINITY, &positions);
    let mut out = Vec::new();
    g.candidates(&[5.0; 3], &mut out);
    out.sort_unstable();
    assert_eq!(out, [0, 1, 2]);
}

#[test]
fn rebuilding_for_the_same_fleet_allocates_nothing_new() {
    let positions: Vec<[f64; 3]> = (0..100).map(|i| [f64::from(i) * 0.7, 0.0, 0.0]).collect();
    let mut g = grid(1.0, &positions);
    let capacity = (
        g.starts.capacity(),
        g.entries.capacity(),
        g.cubes.capacity(),
    );
    let shifted: Vec<[f64; 3]> = positions.iter().map(|p| [p[0] + 0.3, 2.0, 1.0]).collect();
    g.build(1.0, shifted.iter().copied());
    assert_eq!(
        capacity,
        (
            g.starts.capacity(),
            g.entries.capacity(),
            g.cubes.capacity()
        )
    );
}

fn position(extent: f64) -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-extent..extent)
}

proptest! {
    /// The grid finds exactly the neighbours all pairs find, in the same order, for
    /// scattered points of any density and any radius.
    #[test]
    fn grid_equals_brute_force(
        positions in prop::collection::vec(position(30.0), 0..150),
        radius in 0.01f64..20.0,
    ) {
        if let Err(e) = agrees(&positions, radius) {
            return Err(TestCaseError::fail(e));
        }
    }

    /// Points snapped to a lattice of the radius's multiples, where pairs sit exactly
    /// on cube boundaries and exactly at the radius.
    #[test]
    fn grid_equals_brute_force_on_a_lattice(
        cells in prop::collection::vec(prop::array::uniform3(-6i32..6), 1..120),
        radius in 0.05f64..10.0,
    ) {
        let positions: Vec<[f64; 3]> = cells
            .iter()
            .map(|c| c.map(|k| f64::from(k) * radius))
            .collect();
        if let Err(e) = agrees(&positions, radius) {
            return Err(TestCaseError::fail(e));
        }
    }
}
