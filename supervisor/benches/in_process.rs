//! Cost of a whole in-process run of c1-goal: 12 quadrotors, 30 s simulated, 15 000
//! control ticks of sensing, Controller 1 and two RK4 physics steps per vehicle, plus the
//! safety sweep of every frame. Real-time factor = 30 s / the time per iteration.

use criterion::{Criterion, criterion_group, criterion_main};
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

criterion_group!(benches, whole_run);
criterion_main!(benches);
