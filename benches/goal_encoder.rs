//! What the goal encoding costs: one encoder query (nearest table tips, local fit, proposals)
//! against one control step of the thesis env (1000 simulation steps); and its nearest-tips
//! search by linfa-nn's k-d tree against a linear scan of the 34 381 tips. With a moving target the
//! env encodes once per control step, so the ratio of the two lines is the encoding's overhead.

use criterion::{criterion_group, criterion_main, Criterion};
use softrod::lattice::GoalEncoder;
use softrod::env::Env;
use softrod::Config;
use std::hint::black_box;
use std::time::Duration;

fn goal_encoder(c: &mut Criterion) {
    let enc = GoalEncoder::shared().unwrap();
    let targets: Vec<[f64; 3]> = softrod::lattice::heldout::load_default().unwrap().iter().map(|t| t.tip).collect();
    let mut g = c.benchmark_group("goal_encoder");
    g.sample_size(20).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(5));
    let mut i = 0;
    g.bench_function("encode_one_target", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(enc.ramps(black_box(targets[i])))
        })
    });
    // The nearest table tips alone: linfa-nn's k-d tree against the linear scan (same rows).
    g.bench_function("nearest_tips_kdtree", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(enc.nearest(black_box(targets[i])))
        })
    });
    g.bench_function("nearest_tips_scan", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(enc.nearest_by_scan(black_box(targets[i])))
        })
    });
    let mut env = Env::new(&Config::thesis()).unwrap();
    env.reset(Some(0));
    g.bench_function("one_control_step", |b| {
        b.iter(|| {
            let r = env.step(&[1, 0, 0, 0]).unwrap();
            if r.done() {
                env.reset(Some(0));
            }
            black_box(r.reward)
        })
    });
    g.finish();
}

criterion_group!(benches, goal_encoder);
criterion_main!(benches);
