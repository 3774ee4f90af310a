//! VecEnv throughput on 1 and 2 threads, and why the stepping loop belongs inside the pool:
//! entering the pool once per step (`pool.install(|| venv.step(..))` from the main thread) wakes
//! sleeping workers every step and leaves the calling thread idle; running the whole loop inside
//! `pool.install` does not. Thesis env, random actions, `--steps` control steps per timing
//! (default 300), best of `--rounds` (default 4).
//!
//!     cargo run --release --example vec_env_scaling

use softrod::env::{SplitMix64, VecEnv};
use softrod::Config;
use std::time::Instant;

fn arg(name: &str, default: usize) -> usize {
    std::env::args().skip_while(|a| a != name).nth(1).and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// ms per VecEnv step of `n` envs: (1 thread, 2 threads entering per step, 2 threads loop inside).
fn time(cfg: &Config, n: usize, steps: usize) -> [f64; 3] {
    let mut rng = SplitMix64::new(3);
    let actions: Vec<u8> = (0..steps * n * 4).map(|_| rng.below(3) as u8).collect();
    let chunk = |i: usize| &actions[i * n * 4..(i + 1) * n * 4];
    let fresh = || {
        let mut v = VecEnv::new(cfg, n).expect("thesis config");
        v.reset(Some(0));
        v
    };
    let pool = |t| rayon::ThreadPoolBuilder::new().num_threads(t).build().expect("rayon pool");
    let (p1, p2) = (pool(1), pool(2));
    let ms = |t: Instant| t.elapsed().as_secs_f64() / steps as f64 * 1e3;
    let mut v = fresh();
    let t = Instant::now();
    p1.install(|| (0..steps).for_each(|i| {
        v.step(chunk(i)).expect("step");
    }));
    let one = ms(t);
    let mut v = fresh();
    let t = Instant::now();
    (0..steps).for_each(|i| p2.install(|| {
        v.step(chunk(i)).expect("step");
    }));
    let per_step = ms(t);
    let mut v = fresh();
    let t = Instant::now();
    p2.install(|| (0..steps).for_each(|i| {
        v.step(chunk(i)).expect("step");
    }));
    [one, per_step, ms(t)]
}

fn main() {
    let (steps, rounds) = (arg("--steps", 300), arg("--rounds", 4));
    let cfg = Config::thesis();
    println!("envs | 1 thread (ms/step) | 2 threads, install per step | 2 threads, loop inside the pool");
    for n in [2usize, 4] {
        let mut best = [f64::INFINITY; 3];
        for _ in 0..rounds {
            let t = time(&cfg, n, steps);
            for i in 0..3 {
                best[i] = best[i].min(t[i]);
            }
        }
        let [one, outside, inside] = best;
        println!("{n} | {one:.3} | {outside:.3} ({:.2}x) | {inside:.3} ({:.2}x)", one / outside, one / inside);
    }
}
