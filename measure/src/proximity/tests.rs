use super::*;

/// The all-pairs answer, to check the sweep against.
fn brute_force(positions: &[[f64; 3]], radius: f64) -> (ClosestPair, Vec<[u32; 2]>) {
    let mut best = ClosestPair {
        distance: f64::INFINITY,
        pair: [0, 0],
    };
    let mut close = Vec::new();
    for i in 0..positions.len() {
        for j in i + 1..positions.len() {
            let d = distance(&positions[i], &positions[j]);
            if d < best.distance {
                best = ClosestPair {
                    distance: d,
                    pair: [i as u32, j as u32],
                };
            }
            if d < radius {
                close.push([i as u32, j as u32]);
            }
        }
    }
    (best, close)
}

#[test]
fn sweep_agrees_with_all_pairs() {
    // A deterministic scatter of 300 points in a 20 m cube, several frames.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut sweep = Sweep::default();
    for _ in 0..5 {
        let positions: Vec<[f64; 3]> = (0..300)
            .map(|_| [20.0 * next(), 20.0 * next(), 20.0 * next()])
            .collect();
        let found = sweep.scan(&positions, 1.0).unwrap();
        let (expected, close) = brute_force(&positions, 1.0);
        assert_eq!(found, expected);
        assert_eq!(sweep.close, close);
    }
}

/// Frames of a fleet on a lattice (many pairs exactly as close as the closest), then
/// scattered and moving: the grid gives the sweep's pair, ties included.
#[test]
fn grid_agrees_with_the_sweep_ties_included() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut sweep, mut grid) = (Sweep::with_grid_from(usize::MAX), Sweep::with_grid_from(2));
    let mut positions: Vec<[f64; 3]> = (0..400)
        .map(|i| [f64::from(i % 20) * 1.5, f64::from(i / 20) * 1.5, 0.0])
        .collect();
    for frame in 0..60 {
        if frame >= 3 {
            for p in &mut positions {
                for x in p.iter_mut() {
                    *x += 0.05 * (next() - 0.5);
                }
            }
        }
        if frame == 30 {
            positions[7] = positions[8];
            positions[7][0] += 0.2;
        }
        let (a, b) = (sweep.scan(&positions, 0.3), grid.scan(&positions, 0.3));
        assert_eq!(a, b, "frame {frame}");
        assert_eq!(sweep.close, grid.close, "frame {frame}");
    }
    let (mut brute, _) = (brute_force(&positions, 0.3), ());
    brute.1.sort_unstable();
    assert_eq!(grid.close, brute.1);
}

/// A column along y (every x the same): the sweep examines every pair, so the
/// monitor turns to the grid, with the same answers.
#[test]
fn a_column_is_measured_by_the_grid_with_the_sweeps_answers() {
    let column = |shift: f64| -> Vec<[f64; 3]> {
        (0..200)
            .map(|i| [1.0, f64::from(i) * 0.9 + shift * f64::from(i % 3), -2.0])
            .collect()
    };
    let (mut auto, mut sweep) = (Sweep::default(), Sweep::with_grid_from(usize::MAX));
    for frame in 0..5 {
        let positions = column(0.01 * f64::from(frame));
        assert_eq!(auto.scan(&positions, 0.3), sweep.scan(&positions, 0.3));
        assert_eq!(auto.close, sweep.close);
    }
    assert!(
        sweep.examined > 90 * 200,
        "the sweep examines nearly all pairs"
    );
    assert!(
        auto.examined > GRID_WHEN_PAIRS_PER_VEHICLE * 200,
        "so the grid measured the frames after the first"
    );
}

#[test]
fn fewer_than_two_vehicles_have_no_pair() {
    assert_eq!(Sweep::default().scan(&[[0.0; 3]], 0.3), None);
}
