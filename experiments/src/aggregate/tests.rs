use super::*;
use crate::grid::Axis;

fn row(distance: f64, error: f64, ok: bool) -> Row {
    Row {
        latency_s: None,
        jitter_s: None,
        loss: None,
        seed: 0,
        min_distance_m: Some(distance),
        collisions: 0,
        crashed: 0,
        final_error_max_m: error,
        final_error_mean_m: error,
        ok,
    }
}

use swarm_supervisor::overrides::DEFAULT_CHANNELS;

#[test]
fn cells_take_the_worst_distance_and_the_mean_error_over_seeds() {
    let grid = SweepGrid {
        links: DEFAULT_CHANNELS.to_vec(),
        latency_s: Axis::Swept(vec![0.0, 0.01]),
        jitter_s: Axis::Scenario(Some(0.0)),
        loss: Axis::Swept(vec![0.0, 0.5]),
        seeds: vec![1, 2],
    };
    let rows = [
        row(1.0, 0.01, true),
        row(0.8, 0.03, true),
        row(0.9, 0.02, true),
        row(0.2, 0.2, false),
    ];
    // Latency 0.01 s, loss 0.5 only: the last cell of the grid.
    let runs: Vec<(Point, Row)> = (0..4)
        .map(|i| (grid.point(4 + i), rows[i].clone()))
        .collect();
    let cells = cells(&grid, &runs, 0.05);
    assert_eq!(cells.len(), 2);
    assert_eq!((cells[0].latency_s, cells[0].loss), (Some(0.01), Some(0.0)));
    assert_eq!(cells[0].worst_min_distance_m, Some(0.8));
    assert!((cells[0].mean_final_error_max_m - 0.02).abs() < 1e-15);
    assert_eq!(
        (cells[1].ok_share, cells[1].worst_min_distance_m),
        (0.5, Some(0.2))
    );
    let map = by_latency_and_loss(&grid, &runs, 0.05);
    assert_eq!(map[0], vec![None, None]);
    assert_eq!(map[1][1].unwrap().runs, 2);
}

#[test]
fn totals_count_each_criterion_apart_with_wilson_intervals() {
    let grid = SweepGrid {
        links: DEFAULT_CHANNELS.to_vec(),
        latency_s: Axis::Scenario(Some(0.0)),
        jitter_s: Axis::Scenario(Some(0.0)),
        loss: Axis::Scenario(Some(0.0)),
        seeds: vec![1, 2, 3, 4],
    };
    let collided = Row {
        collisions: 2,
        ..row(0.1, 0.01, false)
    };
    let crashed = Row {
        crashed: 1,
        ..row(0.9, f64::NAN, false)
    };
    let rows = [
        row(1.0, 0.01, true),
        collided,
        crashed,
        row(0.8, 0.2, false),
    ];
    let runs: Vec<(Point, Row)> = (0..4).map(|i| (grid.point(i), rows[i].clone())).collect();
    let t = totals(&runs, 0.05).unwrap();
    let counts = [t.collision_free, t.crash_free, t.converged, t.ok].map(|s| s.count);
    assert_eq!(counts, [3, 3, 2, 1], "a NaN error has not converged");
    assert_eq!(t.worst_min_distance_m, Some(0.1));
    assert!(totals(&[], 0.05).is_none());
    // Known values of the 95 % Wilson score interval.
    let close = |a: f64, b: f64| (a - b).abs() < 5e-4;
    let s = Share::new(3, 4);
    assert!(
        close(s.lower_95, 0.3006) && close(s.upper_95, 0.9544),
        "{s:?}"
    );
    let all = Share::new(200, 200);
    assert!(
        close(all.lower_95, 0.9812) && all.upper_95 == 1.0,
        "{all:?}"
    );
    let none = Share::new(0, 200);
    assert!(
        none.lower_95 == 0.0 && close(none.upper_95, 0.0188),
        "{none:?}"
    );
}

#[test]
fn cells_whose_seeds_all_gave_one_run_are_counted() {
    let grid = SweepGrid {
        links: DEFAULT_CHANNELS.to_vec(),
        latency_s: Axis::Swept(vec![0.0, 0.01]),
        jitter_s: Axis::Scenario(Some(0.0)),
        loss: Axis::Scenario(Some(0.0)),
        seeds: vec![1, 2, 3],
    };
    // Latency 0: three bit-equal runs; 0.01 s: one differs in the last bit.
    let next = f64::from_bits(0.5f64.to_bits() + 1);
    let rows = [
        row(0.5, 0.01, true),
        row(0.5, 0.01, true),
        row(0.5, 0.01, true),
        row(0.5, 0.01, true),
        row(next, 0.01, true),
        row(0.5, 0.01, true),
    ];
    let runs: Vec<(Point, Row)> = (0..6).map(|i| (grid.point(i), rows[i].clone())).collect();
    let t = totals(&runs, 0.05).unwrap();
    assert_eq!((t.cells_with_seeds, t.cells_of_one_outcome), (2, 1));
    assert!(same_outcome(&rows[0], &rows[1]) && !same_outcome(&rows[0], &rows[4]));
}
