//! What recording the whole rod costs: one thesis episode (60 control steps of 1000 simulation
//! steps, fixed pseudo-random actions) without a recording, and with one frame per control step
//! (the default interval of `rollout --record` / `eval --record`) written to a buffered file.
//! The budget: recording at most 10 % of the episode time (compare the two lines of one run).

use criterion::{criterion_group, criterion_main, Criterion};
use softrod::env::{Env, SplitMix64};
use softrod::recording::EnvRecorder;
use softrod::Config;
use std::hint::black_box;
use std::time::Duration;

fn episode(env: &mut Env, rng: &mut SplitMix64, mut observe: impl FnMut(&Env)) -> f64 {
    env.reset(Some(0));
    observe(env);
    let mut action = [0u8; 4];
    let mut ret = 0.0;
    loop {
        for a in action.iter_mut() {
            *a = rng.below(3) as u8;
        }
        let r = env.step(&action).unwrap();
        observe(env);
        ret += r.reward;
        if r.done() {
            return ret;
        }
    }
}

fn recording(c: &mut Criterion) {
    let cfg = Config::thesis();
    let mut env = Env::new(&cfg).unwrap();
    let mut g = c.benchmark_group("recording");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(8));
    // Both lines play the same episode every iteration (the same action sequence): the step's
    // cost varies with the state, so different episodes would not compare.
    g.bench_function("episode_without_recording", |b| b.iter(|| black_box(episode(&mut env, &mut SplitMix64::new(3), |_| {}))));
    let path = std::env::temp_dir().join(format!("softrod-bench-recording-{}.jsonl", std::process::id()));
    g.bench_function("episode_recorded_every_control_step", |b| {
        b.iter(|| {
            let mut rng = SplitMix64::new(3);
            let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
            let mut rec = EnvRecorder::new(file, "bench", 1);
            let ret = episode(&mut env, &mut rng, |e| rec.observe(e).unwrap());
            rec.finish().unwrap();
            black_box(ret)
        })
    });
    g.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, recording);
criterion_main!(benches);
