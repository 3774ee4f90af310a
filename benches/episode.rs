//! One thesis episode: 60 control steps x 1000 simulation steps, n = 30, raising F3 on the first
//! control step and holding after (the PyElastica timing script in validation/reference runs the
//! same scenario). Also 100 steps from a fixed bent state for n in 10..200 (the cost must grow linearly with n).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use softrod::{Config, Simulation};
use std::hint::black_box;

fn episode(c: &mut Criterion) {
    let cfg = Config::thesis();
    let fresh = Simulation::new(&cfg).unwrap();
    let mut g = c.benchmark_group("episode");
    g.sample_size(20);
    g.bench_function("thesis_60000_steps_n30", |b| {
        b.iter_batched_ref(
            || fresh.clone(),
            |sim| {
                sim.control_step(&[0, 0, 1, 0]).unwrap();
                for _ in 1..60 {
                    sim.control_step(&[0, 0, 0, 0]).unwrap();
                }
                black_box(sim.tip())
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn step_vs_n(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    for n in [10usize, 20, 30, 50, 100, 200] {
        let mut cfg = Config::thesis();
        cfg.rod.n_elements = n;
        let mut start = Simulation::new(&cfg).unwrap();
        start.actuation.set_forces(&[0.0, 0.0, 0.01, 0.0]).unwrap();
        start.run(1000).unwrap();
        // 100 steps from the same bent state each time (the thesis' force scale), reported per step.
        g.throughput(Throughput::Elements(100));
        g.bench_function(format!("n{n}"), |b| {
            b.iter_batched_ref(|| start.clone(), |sim| black_box(sim.run(100).unwrap()), BatchSize::SmallInput)
        });
    }
    g.finish();
}

criterion_group!(benches, episode, step_vs_n);
criterion_main!(benches);
