//! The Elastica RL benchmark's arm (gym-softrobot 0.3.0's numbers, `softrod::arm`): one action
//! (50 simulation steps of the 40-element arm) of each case, from a state bent by 100 actions of
//! a random walk of the control points; the action repeats the walk's last, so the muscle fields
//! stay (the common case within an action) or are rebuilt on its first step (a new action).
//! Compare with gym-softrobot through `python python/benchmarks/elastica_speed.py`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use softrod::arm::{ArmEnv, ArmTask};
use softrod::rng::SplitMix64;
use std::hint::black_box;

/// The env after 100 actions of a random walk, and the walk's next action.
fn bent(task: ArmTask) -> (ArmEnv, Vec<f64>) {
    let mut env = ArmEnv::new(task).unwrap();
    env.reset(Some(0));
    let mut rng = SplitMix64::new(1);
    let mut a = vec![0.0; env.action_dim()];
    for _ in 0..100 {
        for x in &mut a {
            *x = (*x + 0.1 * (rng.next_f64() - 0.5)).clamp(-0.7, 0.7);
        }
        env.step(&a).unwrap();
    }
    (env, a)
}

fn arm(c: &mut Criterion) {
    let mut g = c.benchmark_group("elastica_arm_action");
    g.throughput(Throughput::Elements(50));
    for (name, task) in [("tracking", ArmTask::Tracking), ("reach", ArmTask::reach()), ("obstacle", ArmTask::StructuredObstacles), ("obstacle_random", ArmTask::RandomObstacles)] {
        let (env, a) = bent(task);
        g.bench_function(format!("{name}/held"), |b| b.iter_batched_ref(|| env.clone(), |e| black_box(e.step(&a).unwrap()), BatchSize::SmallInput));
        let changed: Vec<f64> = a.iter().map(|x| -x).collect();
        g.bench_function(format!("{name}/changed"), |b| b.iter_batched_ref(|| env.clone(), |e| black_box(e.step(&changed).unwrap()), BatchSize::SmallInput));
    }
    g.finish();
}

criterion_group!(benches, arm);
criterion_main!(benches);
