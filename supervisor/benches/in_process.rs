//! Cost of a whole in-process run of c1-goal: 12 quadrotors, 30 s simulated, 15 000
//! control ticks of sensing, Controller 1 and two RK4 physics steps per vehicle, plus the
//! safety sweep of every frame. Real-time factor = 30 s / the time per iteration. And the
//! safety measurement of one frame, by the sweep along x against the grid, for fleets
//! from 12 to 1000 (`proximity::GRID_FROM_VEHICLES` is where the grid starts to pay).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use swarm_measure::proximity::Sweep;
use swarm_schemas::Scenario;
use swarm_supervisor::in_process;

const C1_GOAL: &str = include_str!("../../scenarios/c1-goal.toml");

fn whole_run(c: &mut Criterion) {
    let scenario = Scenario::parse(C1_GOAL, "c1-goal.toml").expect("shipped scenario is valid");
    let mut group = c.benchmark_group("in_process");
    group.sample_size(10);
    group.bench_function("c1_goal_30s", |b| {
        b.iter(|| in_process::run(&scenario, &mut ()))
    });
    group.finish();
}

/// A fleet of `n` on a 2.8 m grid, nudged off it by a deterministic scatter.
fn positions(n: usize) -> Vec<[f64; 3]> {
    let columns = (n as f64).sqrt().ceil() as usize;
    (0..n)
        .map(|i| {
            let jitter = ((i * 7919) % 101) as f64 * 0.002;
            [
                (i % columns) as f64 * 2.8 + jitter,
                (i / columns) as f64 * 2.8 - jitter,
                -2.0 + jitter,
            ]
        })
        .collect()
}

fn proximity(c: &mut Criterion) {
    let mut group = c.benchmark_group("proximity");
    for n in [12, 32, 64, 128, 1000] {
        let frame = positions(n);
        for (name, from) in [("sweep", usize::MAX), ("grid", 0)] {
            let mut sweep = Sweep::with_grid_from(from);
            sweep.scan(&frame, 0.3);
            group.bench_with_input(BenchmarkId::new(name, n), &frame, |b, frame| {
                b.iter(|| sweep.scan(black_box(frame), 0.3))
            });
        }
    }
    // A column along y: every x the same, the sweep's worst case.
    let column: Vec<[f64; 3]> = (0..1000).map(|i| [0.0, i as f64 * 2.8, -2.0]).collect();
    for (name, from) in [("sweep_column", usize::MAX), ("grid_column", 0)] {
        let mut sweep = Sweep::with_grid_from(from);
        sweep.scan(&column, 0.3);
        group.bench_with_input(BenchmarkId::new(name, 1000), &column, |b, frame| {
            b.iter(|| sweep.scan(black_box(frame), 0.3))
        });
    }
    group.finish();
}

criterion_group!(benches, whole_run, proximity);
criterion_main!(benches);
