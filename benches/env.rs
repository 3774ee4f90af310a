//! Environment steps per second (one env step = one control step = 1000 simulation steps for the
//! thesis rod): a single `Env`, and `VecEnv` with 2 and 4 envs on local rayon pools of 1 and 2
//! threads (the timing loop inside the pool). Actions are a fixed pseudo-random sequence;
//! episodes auto-reset (the single env resets by hand). Also the cost of a reset (a copy of the
//! initial snapshot).
//!
//! Throughput is reported in elements = env steps, so criterion prints env steps per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use softrod::env::{Env, SplitMix64, VecEnv};
use softrod::Config;
use std::hint::black_box;
use std::time::Duration;

fn random_actions(rng: &mut SplitMix64, out: &mut [u8]) {
    for a in out.iter_mut() {
        *a = rng.below(3) as u8;
    }
}

fn single(c: &mut Criterion) {
    let cfg = Config::thesis();
    let mut env = Env::new(&cfg).unwrap();
    env.reset(Some(0));
    let mut rng = SplitMix64::new(1);
    let mut action = [0u8; 4];
    let mut g = c.benchmark_group("env");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(1));
    g.bench_function("single_step", |b| {
        b.iter(|| {
            random_actions(&mut rng, &mut action);
            let r = env.step(&action).unwrap();
            if r.done() {
                env.reset(None);
            }
            black_box(r.reward)
        })
    });
    g.bench_function("reset", |b| b.iter(|| black_box(env.reset(None).0[32])));
    g.finish();
}

fn vectorised(c: &mut Criterion) {
    let cfg = Config::thesis();
    let mut g = c.benchmark_group("vec_env");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        for n in [2usize, 4] {
            let mut venv = VecEnv::new(&cfg, n).unwrap();
            venv.reset(Some(0));
            let mut rng = SplitMix64::new(2);
            let mut actions = vec![0u8; n * venv.action_len()];
            g.throughput(Throughput::Elements(n as u64));
            // The timing loop runs inside the pool, as training does (entering the pool every
            // step would wake its workers every step: examples/probes/vec_env_scaling.rs).
            g.bench_function(format!("{n}_envs_{threads}_threads"), |b| {
                b.iter_custom(|iters| {
                    pool.install(|| {
                        let start = std::time::Instant::now();
                        for _ in 0..iters {
                            random_actions(&mut rng, &mut actions);
                            black_box(venv.step(&actions).unwrap()[0].reward);
                        }
                        start.elapsed()
                    })
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, single, vectorised);
criterion_main!(benches);
