//! PPO update cost per sample: one `Ppo::update` (n_epochs passes over n_steps x n_envs samples
//! in minibatches, 64-64 tanh policy and value nets, Adam, gradient clipping) on a full rollout
//! buffer. Criterion reports samples/s (throughput = n_steps x n_envs); the time per sample per
//! epoch is the mean time / (samples x epochs).
//!
//! Cases: SB3 defaults on CartPole-sized input (2048 samples, batch 64, 10 epochs); the thesis
//! (40 observations, MultiDiscrete [3, 3, 3, 3], n_steps 60 on one env, batch 60 and 15,
//! 10 epochs); and the rollout side: one policy forward for 8 and 1 observations (acting).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use ndarray::Array2;
use softrod::rl::buffer::RolloutBuffer;
use softrod::rl::rng::Rng;
use softrod::rl::{ActionSpace, Ppo, PpoConfig};
use std::hint::black_box;

/// A learner and a full buffer of random observations with on-policy actions.
fn setup(obs_dim: usize, space: ActionSpace, n_steps: usize, n_envs: usize, batch: usize) -> (Ppo, RolloutBuffer) {
    let cfg = PpoConfig { n_steps, batch_size: batch, n_epochs: 10, ..PpoConfig::default() };
    let mut ppo = Ppo::new(cfg, obs_dim, space.clone()).unwrap();
    let mut rng = Rng::new(1);
    let mut buf = RolloutBuffer::new(n_steps, n_envs, obs_dim, space.dim());
    for t in 0..n_steps {
        let obs = Array2::from_shape_simple_fn((n_envs, obs_dim), || rng.normal());
        let act = ppo.policy.act(obs.view(), Some(&mut ppo.rng));
        let rewards: Vec<f64> = (0..n_envs).map(|_| rng.normal()).collect();
        buf.add(obs.view(), act.actions.view(), &rewards, &vec![t == 0; n_envs], &act.values, &act.log_prob);
    }
    buf.compute_returns_and_advantage(&vec![0.0; n_envs], &vec![false; n_envs], 0.99, 0.95);
    (ppo, buf)
}

fn update(c: &mut Criterion) {
    let cases = [
        ("sb3_default_obs4_discrete2_2048x1_batch64", 4, ActionSpace::Discrete(2), 2048, 1, 64),
        ("thesis_obs40_md3333_60x1_batch60", 40, ActionSpace::MultiDiscrete(vec![3; 4]), 60, 1, 60),
        ("thesis_obs40_md3333_60x1_batch15", 40, ActionSpace::MultiDiscrete(vec![3; 4]), 60, 1, 15),
        ("thesis_obs40_md3333_60x8_batch60", 40, ActionSpace::MultiDiscrete(vec![3; 4]), 60, 8, 60),
    ];
    let mut g = c.benchmark_group("ppo_update_10_epochs");
    g.sample_size(20);
    for (name, obs_dim, space, n_steps, n_envs, batch) in cases {
        let (ppo, buf) = setup(obs_dim, space, n_steps, n_envs, batch);
        g.throughput(Throughput::Elements((n_steps * n_envs) as u64));
        g.bench_function(name, |b| {
            b.iter_batched_ref(|| ppo.clone(), |p| black_box(p.update(&buf)), BatchSize::LargeInput)
        });
    }
    g.finish();
}

fn act(c: &mut Criterion) {
    let mut g = c.benchmark_group("ppo_act");
    for n in [1usize, 8] {
        let ppo = Ppo::new(PpoConfig::default(), 40, ActionSpace::MultiDiscrete(vec![3; 4])).unwrap();
        let obs = Array2::from_shape_fn((n, 40), |(i, j)| (i * 40 + j) as f64 * 1e-3);
        let mut rng = Rng::new(0);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("obs40_md3333_batch{n}"), |b| {
            b.iter(|| black_box(ppo.policy.act(obs.view(), Some(&mut rng)).values.clone()))
        });
    }
    g.finish();
}

criterion_group!(benches, update, act);
criterion_main!(benches);
