//! PPO against finite differences, hand-computed values, its own checkpoints, and CartPole-v1.

use ndarray::{array, Array1, Array2};
use softrod::rl::buffer::Minibatch;
use softrod::rl::cartpole::CartPole;
use softrod::rl::evaluation::{evaluate_policy, mean_return};
use softrod::rl::loss::LossCoefs;
use softrod::rl::ppo::loss_and_grad;
use softrod::rl::rng::Rng;
use softrod::rl::{ActionSpace, Ppo, PpoConfig, VecEnvironment, Vectorized};
use std::time::Instant;

/// Trains zoo CartPole (8 envs) with `seed`; returns the deterministic mean return over 20
/// evaluation episodes and the learner.
fn zoo_cartpole(seed: u64, parallel: bool) -> (f64, Ppo) {
    let mut env = Vectorized::new((0..8).map(|i| CartPole::new(seed + i)).collect(), parallel);
    let cfg = PpoConfig { seed, ..PpoConfig::zoo_cartpole() };
    let mut ppo = Ppo::new(cfg, env.obs_dim(), env.action_space()).unwrap();
    ppo.learn(&mut env, |_, _| true).unwrap();
    let eval = evaluate_policy(&ppo, &mut CartPole::new(0), 20, 10_000 + seed).unwrap();
    (mean_return(&eval), ppo)
}

#[test]
#[ignore = "five full CartPole runs: cargo test --release --test integration ppo:: -- --ignored --nocapture"]
fn cartpole_five_seeds_report() {
    let mut reached = 0;
    for seed in 0..5 {
        let t = Instant::now();
        let (ret, _) = zoo_cartpole(seed, false);
        println!("seed {seed}: mean deterministic return {ret:.1} ({:.1} s)", t.elapsed().as_secs_f64());
        reached += (ret >= 475.0) as usize;
    }
    println!("{reached} of 5 seeds reach 475");
}

#[test]
fn cartpole_zoo_settings_reach_475() {
    let t = Instant::now();
    let (ret, ppo) = zoo_cartpole(0, false);
    println!("CartPole seed 0: mean deterministic return {ret} in {:.1} s", t.elapsed().as_secs_f64());
    assert_eq!(ppo.counters.num_timesteps, 100_096, "391 rollouts of 8 x 32 steps, as SB3");
    assert_eq!(ppo.counters.gradient_steps, 391 * 20);
    assert!(ret >= 475.0, "mean deterministic return {ret} < 475");
}

// ---------------------------------------------------------------- gradient of the full loss

/// A random minibatch whose old log-probabilities are the current ones shifted by up to +-0.5,
/// so that with clip range 0.2 some samples are clipped and some are not.
fn random_batch(ppo: &Ppo, b: usize, rng: &mut Rng) -> Minibatch {
    let obs_dim = ppo.policy.obs_dim;
    let obs = Array2::from_shape_simple_fn((b, obs_dim), || rng.normal());
    let actions = match &ppo.policy.action_space {
        ActionSpace::MultiDiscrete(nvec) => {
            Array2::from_shape_fn((b, nvec.len()), |(_, k)| rng.below(nvec[k] as u64) as f64)
        }
        ActionSpace::Box { low, .. } => Array2::from_shape_simple_fn((b, low.len()), || rng.normal()),
        ActionSpace::Discrete(n) => Array2::from_shape_simple_fn((b, 1), || rng.below(*n as u64) as f64),
    };
    let ev = ppo.policy.evaluate(obs.view(), actions.view());
    let old_log_prob = &ev.log_prob + &Array1::from_shape_simple_fn(b, || rng.uniform() - 0.5);
    Minibatch {
        obs,
        actions,
        old_log_prob,
        advantages: Array1::from_shape_simple_fn(b, || rng.normal()),
        returns: Array1::from_shape_simple_fn(b, || rng.normal()),
    }
}

fn check_full_loss_gradient(space: ActionSpace) {
    let cfg = PpoConfig { policy_net: vec![8, 8], value_net: vec![8, 8], ..PpoConfig::default() };
    let mut ppo = Ppo::new(cfg, 5, space).unwrap();
    // Larger weights than the SB3 init (whose 0.01 head makes the policy nearly uniform).
    let mut rng = Rng::new(42);
    for p in &mut ppo.policy.params {
        *p = 0.6 * rng.normal();
    }
    let mb = random_batch(&ppo, 9, &mut rng);
    let coefs = LossCoefs { clip_range: 0.2, ent_coef: 0.05, vf_coef: 0.5 };
    let (terms, grad) = loss_and_grad(&ppo.policy, &mb, coefs, true);
    assert!(terms.clip_fraction > 0.0 && terms.clip_fraction < 1.0, "clip fraction {}", terms.clip_fraction);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for (i, &g) in grad.iter().enumerate() {
        let mut pol = ppo.policy.clone();
        pol.params[i] += h;
        let up = loss_and_grad(&pol, &mb, coefs, true).0.loss;
        pol.params[i] -= 2.0 * h;
        let down = loss_and_grad(&pol, &mb, coefs, true).0.loss;
        let numeric = (up - down) / (2.0 * h);
        let err = (numeric - g).abs() / g.abs().max(numeric.abs()).max(1e-3);
        worst = worst.max(err);
        assert!(err < 1e-5, "parameter {i}: analytic {g} numeric {numeric}");
    }
    println!("{} parameters, worst relative error {worst:.2e}", grad.len());
}

#[test]
fn full_ppo_loss_gradient_multidiscrete() {
    check_full_loss_gradient(ActionSpace::MultiDiscrete(vec![3, 3, 3, 3]));
}

#[test]
fn full_ppo_loss_gradient_gaussian() {
    check_full_loss_gradient(ActionSpace::Box { low: vec![-1.0; 2], high: vec![1.0; 2] });
}

// ------------------------------------------------------------- loss pieces on a fixed batch

#[test]
fn loss_pieces_by_hand_on_a_uniform_policy() {
    // All parameters zero: every categorical is uniform (log p = -ln 3 per entry), V = 0.
    let mut ppo = Ppo::new(PpoConfig::default(), 2, ActionSpace::MultiDiscrete(vec![3, 3, 3, 3])).unwrap();
    ppo.policy.params.iter_mut().for_each(|p| *p = 0.0);
    let lp = -4.0 * 3f64.ln();
    // Ratios 1.5, 1.0, 0.5 through the old log-probabilities.
    let mb = Minibatch {
        obs: array![[0.1, 0.2], [0.3, -0.4], [1.0, 0.0]],
        actions: array![[0.0, 1.0, 2.0, 0.0], [1.0, 1.0, 1.0, 1.0], [2.0, 0.0, 0.0, 2.0]],
        old_log_prob: array![lp - 1.5f64.ln(), lp, lp - 0.5f64.ln()],
        advantages: array![1.0, 2.0, 3.0],
        returns: array![1.0, -2.0, 0.5],
    };
    let coefs = LossCoefs { clip_range: 0.2, ent_coef: 0.01, vf_coef: 0.5 };
    let (t, _) = loss_and_grad(&ppo.policy, &mb, coefs, true);
    // Normalised advantages: (A - 2) / (1 + 1e-8) = [-a, 0, a] with a = 1/(1 + 1e-8).
    let a = 1.0 / (1.0 + 1e-8);
    // Sample 0: A < 0, ratio 1.5: min(-1.5a, -1.2a) = -1.5a. Sample 2: A > 0, ratio 0.5: 0.5a.
    let pg = -(-1.5 * a + 0.0 + 0.5 * a) / 3.0;
    assert!((t.policy_loss - pg).abs() < 1e-15, "{} vs {pg}", t.policy_loss);
    let vl = (1.0 + 4.0 + 0.25) / 3.0;
    assert!((t.value_loss - vl).abs() < 1e-15);
    assert!((t.entropy_loss + 4.0 * 3f64.ln()).abs() < 1e-14);
    assert!((t.loss - (pg + 0.01 * t.entropy_loss + 0.5 * vl)).abs() < 1e-15);
    assert!((t.clip_fraction - 2.0 / 3.0).abs() < 1e-15);
    // Without normalisation the raw advantages enter: min(1.5, 1.2) = 1.2, 2, min(1.5, 2.4) = 1.5.
    let (raw, _) = loss_and_grad(&ppo.policy, &mb, coefs, false);
    assert!((raw.policy_loss + (1.2 + 2.0 + 1.5) / 3.0).abs() < 1e-15);
    // A minibatch of one is not normalised (its std is undefined).
    let one = Minibatch {
        obs: array![[0.0, 0.0]],
        actions: array![[0.0, 0.0, 0.0, 0.0]],
        old_log_prob: array![lp],
        advantages: array![7.0],
        returns: array![0.0],
    };
    let (t1, _) = loss_and_grad(&ppo.policy, &one, coefs, true);
    assert!((t1.policy_loss + 7.0).abs() < 1e-15);
}

/// obs = [steps taken]; reward 1 per step; the episode ends after `limit` steps, by the time limit
/// (truncated) or for real (terminated).
#[derive(Clone)]
struct Counter {
    steps: u64,
    limit: u64,
    truncate: bool,
}

impl softrod::rl::Environment for Counter {
    fn obs_dim(&self) -> usize {
        1
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(2)
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, softrod::rl::RlError> {
        self.steps = 0;
        Ok(vec![0.0])
    }
    fn step(&mut self, _a: &[f64]) -> Result<softrod::rl::env::Transition, softrod::rl::RlError> {
        self.steps += 1;
        let end = self.steps >= self.limit;
        Ok(softrod::rl::env::Transition {
            obs: vec![self.steps as f64],
            reward: 1.0,
            terminated: end && !self.truncate,
            truncated: end && self.truncate,
            info: vec![("steps", self.steps as f64)],
        })
    }
}

#[test]
fn gae_through_the_collector_with_and_without_truncation() {
    let (gamma, lambda) = (0.9, 0.5);
    // (truncated by the env, bootstrap_truncation): without the bootstrap a truncation is an end.
    for (truncate, bootstrap) in [(true, true), (true, false), (false, true)] {
        let mut env = Vectorized::new(vec![Counter { steps: 0, limit: 2, truncate }], false);
        let cfg = PpoConfig { n_steps: 3, batch_size: 3, gamma, gae_lambda: lambda, bootstrap_truncation: bootstrap, ..PpoConfig::default() };
        let mut ppo = Ppo::new(cfg, 1, ActionSpace::Discrete(2)).unwrap();
        // Zero weights and value-head bias 0.5: V(s) = 0.5 for every s.
        ppo.policy.params.iter_mut().for_each(|p| *p = 0.0);
        let v_bias = ppo.policy.pi.n_params() + ppo.policy.vf.n_params() - 1;
        ppo.policy.params[v_bias] = 0.5;
        let (buf, episodes) = ppo.collect_rollout(&mut env).unwrap();
        // Steps: s0 -> s1, s1 -> end (final obs [2]) and reset to s0, s0 -> s1.
        let boot = if truncate && bootstrap { gamma * 0.5 } else { 0.0 };
        assert_eq!(buf.rewards.column(0).to_vec(), vec![1.0, 1.0 + boot, 1.0]);
        assert_eq!(buf.episode_starts.column(0).to_vec(), vec![1.0, 0.0, 1.0]);
        let d0 = 1.0 + gamma * 0.5 - 0.5;
        let d1 = 1.0 + boot - 0.5; // no bootstrap through the episode boundary
        let d2 = 1.0 + gamma * 0.5 - 0.5; // V(last obs) = 0.5, not done
        let want = [d0 + gamma * lambda * d1, d1, d2];
        for (t, w) in want.iter().enumerate() {
            assert!((buf.advantages[[t, 0]] - w).abs() < 1e-15, "truncate {truncate} bootstrap {bootstrap} step {t}");
            assert!((buf.returns[[t, 0]] - (w + 0.5)).abs() < 1e-15);
        }
        assert_eq!(episodes.len(), 1);
        assert_eq!(episodes[0].ret, 2.0, "the episode return excludes the bootstrap");
        assert_eq!((episodes[0].truncated, episodes[0].terminated), (truncate, !truncate));
        assert_eq!(episodes[0].info, vec![("steps", 2.0)]);
    }
}

// ------------------------------------------------------------ determinism and checkpoints

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn short_cartpole(seed: u64, parallel: bool, iterations: usize) -> Ppo {
    let mut env = Vectorized::new((0..4).map(CartPole::new).collect(), parallel);
    let cfg = PpoConfig { seed, n_steps: 64, batch_size: 64, n_epochs: 4, ..PpoConfig::zoo_cartpole() };
    let mut ppo = Ppo::new(cfg, 4, ActionSpace::Discrete(2)).unwrap();
    for _ in 0..iterations {
        ppo.iterate(&mut env).unwrap();
    }
    ppo
}

#[test]
fn same_seed_same_bits_on_1_and_2_threads() {
    let a = short_cartpole(3, false, 4);
    let b = short_cartpole(3, false, 4);
    assert_eq!(bits(&a.policy.params), bits(&b.policy.params));
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    let one = pool(1).install(|| short_cartpole(3, true, 4));
    let two = pool(2).install(|| short_cartpole(3, true, 4));
    assert_eq!(bits(&a.policy.params), bits(&one.policy.params));
    assert_eq!(bits(&a.policy.params), bits(&two.policy.params));
    assert_eq!(a.to_checkpoint(), two.to_checkpoint());
    let other = short_cartpole(4, false, 4);
    assert_ne!(bits(&a.policy.params), bits(&other.policy.params));
}

fn tmp(name: &str) -> std::path::PathBuf {
    super::common::tmp("ppo-test", name)
}

#[test]
fn checkpoint_round_trip_is_bit_exact_and_resume_continues_the_same_run() {
    let mut env = Vectorized::new((0..4).map(CartPole::new).collect(), false);
    let cfg = PpoConfig { n_steps: 64, batch_size: 64, n_epochs: 4, ..PpoConfig::zoo_cartpole() };
    let mut a = Ppo::new(cfg, 4, ActionSpace::Discrete(2)).unwrap();
    for _ in 0..3 {
        a.iterate(&mut env).unwrap();
    }
    let path = tmp("resume.ckpt");
    a.save(&path).unwrap();
    let env_at_save = env.clone();
    let mut b = Ppo::load(&path).unwrap();
    assert_eq!(bits(&a.policy.params), bits(&b.policy.params));
    assert_eq!(bits(&a.adam.m), bits(&b.adam.m));
    assert_eq!(bits(&a.adam.v), bits(&b.adam.v));
    assert_eq!(a.to_checkpoint(), b.to_checkpoint());
    // Save again: the same bytes.
    let path2 = tmp("resume2.ckpt");
    b.save(&path2).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), std::fs::read(&path2).unwrap());
    // Continue both: the loaded one with the env as it was at the save.
    let mut env_b = env_at_save;
    for _ in 0..3 {
        let sa = a.iterate(&mut env).unwrap();
        let sb = b.iterate(&mut env_b).unwrap();
        assert_eq!(sa, sb);
    }
    assert_eq!(bits(&a.policy.params), bits(&b.policy.params));
    assert_eq!(a.to_checkpoint(), b.to_checkpoint());
    // Resuming into fresh envs: forget the collector state, the next rollout resets.
    let mut c = Ppo::load(&path).unwrap();
    c.forget_rollout_state();
    let mut fresh = Vectorized::new((0..4).map(CartPole::new).collect(), false);
    c.iterate(&mut fresh).unwrap();
    assert_eq!(c.counters.env_resets, 2);
}

/// Observation normalisation: the statistics count every observation the envs returned (the
/// reset batch and each step's), the policy acts on normalised inputs, `predict` normalises raw
/// observations with the frozen statistics, and a checkpoint carries them (resume is bit exact).
#[test]
fn normalized_observations_are_counted_applied_and_checkpointed() {
    let mut env = Vectorized::new((0..4).map(CartPole::new).collect(), false);
    let cfg = PpoConfig { n_steps: 16, batch_size: 32, n_epochs: 2, normalize_observations: true, ..PpoConfig::zoo_cartpole() };
    let mut a = Ppo::new(cfg, 4, ActionSpace::Discrete(2)).unwrap();
    let (buf, _) = a.collect_rollout(&mut env).unwrap();
    let n = a.obs_norm.as_ref().unwrap();
    assert!((n.count - (4.0 + 16.0 * 4.0 + 1e-4)).abs() < 1e-9, "count {}", n.count);
    // The buffer holds normalised observations: bounded by the clip and roughly standardised.
    assert!(buf.obs.iter().all(|o| o.abs() <= 10.0));
    let raw = ndarray::array![[0.01, -0.02, 0.03, 0.5]];
    let mut normed = raw.clone();
    a.normalize(&mut normed);
    assert_ne!(raw, normed);
    assert_eq!(a.predict(raw.view()), a.policy.act(normed.view(), None).actions);
    a.update(&buf);
    let path = tmp("normalized.ckpt");
    a.save(&path).unwrap();
    let mut b = Ppo::load(&path).unwrap();
    assert_eq!(a.to_checkpoint(), b.to_checkpoint());
    let mut env_b = env.clone();
    for _ in 0..2 {
        assert_eq!(a.iterate(&mut env).unwrap(), b.iterate(&mut env_b).unwrap());
    }
    assert_eq!(a.to_checkpoint(), b.to_checkpoint());
    // A checkpoint whose switch and statistics disagree is refused.
    let mut ck = a.to_checkpoint();
    ck.obs_norm = None;
    assert!(Ppo::from_checkpoint(ck).unwrap_err().to_string().contains("normalize_observations"));
    let mut ck = a.to_checkpoint();
    ck.obs_norm.as_mut().unwrap().var[0] = -1.0;
    assert!(Ppo::from_checkpoint(ck).unwrap_err().to_string().contains("observation statistics"));
}

fn error_text(r: Result<Ppo, softrod::rl::RlError>) -> String {
    r.expect_err("expected an error").to_string()
}

#[test]
fn corrupt_and_mismatched_checkpoints_are_clear_errors() {
    let ppo = short_cartpole(0, false, 1);
    let path = tmp("good.ckpt");
    ppo.save(&path).unwrap();
    let good = std::fs::read(&path).unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = tmp(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    // One changed digit deep in the weights.
    let mut flipped = good.clone();
    let i = good.len() / 2 + (good[good.len() / 2..].iter().position(|b| b.is_ascii_digit()).unwrap());
    flipped[i] = if flipped[i] == b'1' { b'2' } else { b'1' };
    let e = error_text(Ppo::load(write("flipped.ckpt", &flipped)));
    assert!(e.contains("corrupt") && e.contains("flipped.ckpt"), "{e}");
    let e = error_text(Ppo::load(write("short.ckpt", &good[..good.len() - 10])));
    assert!(e.contains("truncated"), "{e}");
    let e = error_text(Ppo::load(write("other.ckpt", b"{\"hello\": 1}\n")));
    assert!(e.contains("not a softrod PPO checkpoint"), "{e}");
    let e = error_text(Ppo::load(write("empty.ckpt", b"")));
    assert!(e.contains("not a softrod PPO checkpoint"), "{e}");
    let newer = String::from_utf8(good.clone()).unwrap().replacen("checkpoint 1 ", "checkpoint 2 ", 1);
    let e = error_text(Ppo::load(write("v2.ckpt", newer.as_bytes())));
    assert!(e.contains("format version 2"), "{e}");
    let e = error_text(Ppo::load(tmp("missing.ckpt")));
    assert!(e.contains("missing.ckpt"), "{e}");
    // A consistent file (valid checksum) whose content does not fit together.
    let mut ck = ppo.to_checkpoint();
    ck.params.pop();
    let e = error_text(Ppo::load(write("params.ckpt", &softrod::rl::checkpoint::encode(&ck))));
    assert!(e.contains("parameters stored"), "{e}");
    let mut ck = ppo.to_checkpoint();
    ck.config.gamma = 2.0;
    let e = error_text(Ppo::load(write("gamma.ckpt", &softrod::rl::checkpoint::encode(&ck))));
    assert!(e.contains("gamma"), "{e}");
    // Consistent files describing impossible learners are errors, not panics.
    let mut ck = ppo.to_checkpoint();
    ck.action_space = ActionSpace::MultiDiscrete(vec![3, 0]);
    assert!(Ppo::from_checkpoint(ck).unwrap_err().to_string().contains("MultiDiscrete"));
    let mut ck = ppo.to_checkpoint();
    ck.config.policy_net = vec![usize::MAX / 2, usize::MAX / 2];
    // Refused by the config's size bound (which names the field and the bound) before any allocation.
    let e = Ppo::from_checkpoint(ck).unwrap_err().to_string();
    assert!(e.contains("ppo.policy_net") && e.contains("16384"), "{e}");
    let mut ck = ppo.to_checkpoint();
    ck.action_space = ActionSpace::Box { low: vec![1.0], high: vec![0.0] };
    assert!(Ppo::from_checkpoint(ck).unwrap_err().to_string().contains("low <= high"));
    let mut ck = ppo.to_checkpoint();
    ck.rng = serde_json::from_str(r#"{"s": [0, 0, 0, 0]}"#).unwrap();
    assert!(Ppo::from_checkpoint(ck).unwrap_err().to_string().contains("all zero"));
    // Valid checksum over text that is not the checkpoint schema.
    let payload = b"{\"config\": 3}";
    let mut bad = format!(
        "softrod-ppo-checkpoint 1 fnv1a64={:016x} bytes={}\n",
        softrod::rl::checkpoint::fnv1a64(payload),
        payload.len()
    )
    .into_bytes();
    bad.extend_from_slice(payload);
    let e = error_text(Ppo::load(write("schema.ckpt", &bad)));
    assert!(e.contains("malformed content"), "{e}");
    // A good checkpoint used with the wrong env.
    let mut loaded = Ppo::load(&path).unwrap();
    let mut wrong = Vectorized::new(vec![Counter { steps: 0, limit: 3, truncate: true }; 4], false);
    let e = loaded.iterate(&mut wrong).unwrap_err().to_string();
    assert!(e.contains("observation values"), "{e}");
    let mut fewer = Vectorized::new((0..2).map(CartPole::new).collect(), false);
    let e = loaded.iterate(&mut fewer).unwrap_err().to_string();
    assert!(e.contains("forget_rollout_state"), "{e}");
}

// ---------------------------------------------------------------- the Gaussian (Box) policy

/// One-step episodes: reward -(a - 0.5)^2 whatever the observation.
#[derive(Clone)]
struct Bandit;

impl softrod::rl::Environment for Bandit {
    fn obs_dim(&self) -> usize {
        1
    }
    fn action_space(&self) -> ActionSpace {
        ActionSpace::Box { low: vec![-2.0], high: vec![2.0] }
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, softrod::rl::RlError> {
        Ok(vec![1.0])
    }
    fn step(&mut self, a: &[f64]) -> Result<softrod::rl::env::Transition, softrod::rl::RlError> {
        assert!((-2.0..=2.0).contains(&a[0]), "Box actions are clipped before the env");
        Ok(softrod::rl::env::Transition {
            obs: vec![1.0],
            reward: -(a[0] - 0.5) * (a[0] - 0.5),
            terminated: true,
            truncated: false,
            info: Vec::new(),
        })
    }
}

#[test]
fn gaussian_policy_learns_a_continuous_bandit() {
    let mut env = Vectorized::new(vec![Bandit; 4], false);
    let cfg = PpoConfig {
        n_steps: 64,
        batch_size: 64,
        learning_rate: softrod::rl::Schedule::Constant(3e-3),
        total_timesteps: 4 * 64 * 60,
        ..PpoConfig::default()
    };
    let mut ppo = Ppo::new(cfg, 1, env.action_space()).unwrap();
    assert_eq!(ppo.policy.log_std(), &[0.0]);
    ppo.learn(&mut env, |_, _| true).unwrap();
    let mean = ppo.predict_one(&[1.0])[0];
    assert!((mean - 0.5).abs() < 0.1, "deterministic action {mean}");
    assert!(ppo.policy.log_std()[0] < -0.5, "the policy narrows: log_std {}", ppo.policy.log_std()[0]);
}

// ------------------------------------------------------------------ the soft-robot adapter

mod robot {
    use super::bits;
    use softrod::rl::{evaluate, train, TrainConfig};
    use softrod::rl::{Ppo, Schedule};

    const THESIS_YAML: &str = include_str!("../../configs/thesis.yaml");

    /// The thesis model with short control steps and episodes, so a run takes well under a second.
    fn small(extra: &[&str]) -> TrainConfig {
        let mut o: Vec<String> = [
            "actuation.steps_per_control=20",
            "env.max_episode_steps=6",
            "ppo.n_steps=6",
            "ppo.batch_size=3",
            "ppo.n_epochs=2",
            "ppo.total_timesteps=24",
            "train.checkpoint_every=2",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        o.extend(extra.iter().map(|s| s.to_string()));
        TrainConfig::from_yaml(THESIS_YAML, "thesis.yaml", &o).unwrap()
    }

    fn out_dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("softrod-ppo-robot-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn train_config_yaml_defaults_overrides_and_errors() {
        let c = TrainConfig::from_yaml(THESIS_YAML, "thesis.yaml", &[]).unwrap();
        assert_eq!(c, TrainConfig::thesis());
        assert_eq!((c.ppo.n_steps, c.ppo.batch_size, c.ppo.total_timesteps), (60, 60, 90_000));
        assert_eq!((c.ppo.n_epochs, c.ppo.gamma, c.ppo.gae_lambda, c.ppo.vf_coef), (10, 0.99, 0.95, 0.5));
        assert_eq!(c.ppo.learning_rate, Schedule::Constant(3e-4));
        let text =
            format!("{THESIS_YAML}\nppo:\n  batch_size: 15\n  learning_rate: {{linear: 0.001}}\ntrain:\n  n_envs: 2\n");
        let c =
            TrainConfig::from_yaml(&text, "t.yaml", &["ppo.seed=7".into(), "env.reward.scenario=1".into()]).unwrap();
        assert_eq!((c.ppo.batch_size, c.ppo.seed, c.train.n_envs, c.sim.env.reward.scenario), (15, 7, 2, 1));
        assert_eq!(c.ppo.learning_rate, Schedule::Linear { linear: 1e-3 });
        assert_eq!(TrainConfig::from_yaml(&c.to_yaml(), "round trip", &[]).unwrap(), c);
        // Only ppo/train sections: the thesis model.
        let c = TrainConfig::from_yaml("ppo:\n  batch_size: 30\n", "p.yaml", &[]).unwrap();
        assert_eq!((c.sim.clone(), c.ppo.batch_size), (softrod::Config::thesis(), 30));
        let e = TrainConfig::from_yaml("ppo:\n  batchsize: 30\n", "p.yaml", &[]).unwrap_err().to_string();
        assert!(e.contains("batchsize") && e.contains("p.yaml"), "{e}");
        let e = TrainConfig::from_yaml("", "p.yaml", &["ppo.gamma=1.5".into()]).unwrap_err().to_string();
        assert!(e.contains("gamma"), "{e}");
        let e = TrainConfig::from_yaml("", "p.yaml", &["train.n_envs=0".into()]).unwrap_err().to_string();
        assert!(e.contains("n_envs"), "{e}");
    }

    #[test]
    fn train_writes_curve_and_checkpoints_and_evaluate_reads_them() {
        let cfg = small(&["train.n_envs=2"]);
        let dir = out_dir("train");
        let mut lines = Vec::new();
        let s = train(&cfg, &dir, None, |p| lines.push(p.line())).unwrap();
        // 24 steps over 2 envs: 2 updates of 6 steps x 2 envs, 4 episodes of 6 control steps.
        assert_eq!((s.timesteps, s.episodes, lines.len()), (24, 4, 2));
        assert!(lines[1].contains("100%") && lines[1].contains("ep 4"), "{}", lines[1]);
        let curve = std::fs::read_to_string(dir.join("learning_curve.csv")).unwrap();
        let rows: Vec<&str> = curve.lines().collect();
        assert_eq!(rows[0], "episode,timesteps,update,env,return,length,final_tip_error,terminated,truncated");
        assert_eq!(rows.len(), 5);
        for (i, r) in rows[1..].iter().enumerate() {
            let f: Vec<&str> = r.split(',').collect();
            assert_eq!(f[0], (i + 1).to_string());
            assert_eq!(f[5], "6");
            let tip: f64 = f[6].parse().unwrap();
            assert!(tip > 0.0 && tip < 0.1, "{tip}");
            assert_eq!((f[7], f[8]), ("0", "1"), "time-limit truncation");
        }
        assert_eq!(std::fs::read_to_string(dir.join("updates.csv")).unwrap().lines().count(), 3);
        assert!(dir.join("checkpoints/update_000002.ckpt").exists());
        assert!(dir.join("config.yaml").exists());
        let rep = evaluate(&s.final_checkpoint, 0).unwrap();
        assert_eq!(rep.time.len(), 7, "the reset state and 6 control steps");
        assert_eq!(rep.final_error(), rep.error[6]);
        assert!(!rep.terminated && rep.blowup.is_none());
        let csv = dir.join("trajectory.csv");
        rep.write(&csv.to_string_lossy(), &[]).unwrap();
        let t = std::fs::read_to_string(&csv).unwrap();
        assert!(t.starts_with(
            "step,time,a1,a2,a3,a4,reward,tip_x,tip_y,tip_z,target_x,target_y,target_z,tip_error,F1,F2,F3,F4\n"
        ));
        assert_eq!(t.lines().count(), 8);
        // The deterministic policy is the same on every call.
        assert_eq!(evaluate(&s.final_checkpoint, 0).unwrap(), rep);
    }

    #[test]
    fn resumed_training_matches_an_uninterrupted_run() {
        // n_steps = episode length and a fixed target: every update starts from the reset state,
        // so fresh envs after a resume see exactly what the uninterrupted run saw.
        let full = small(&["ppo.total_timesteps=48"]);
        let d_full = out_dir("full");
        train(&full, &d_full, None, |_| {}).unwrap();
        let d_part = out_dir("part");
        train(&small(&[]), &d_part, None, |_| {}).unwrap();
        let s = train(&full, &d_part, Some(&d_part.join("final.ckpt")), |_| {}).unwrap();
        assert_eq!(s.episodes, 8);
        let a = Ppo::load(d_full.join("final.ckpt")).unwrap();
        let b = Ppo::load(d_part.join("final.ckpt")).unwrap();
        assert_eq!(bits(&a.policy.params), bits(&b.policy.params));
        assert_eq!(bits(&a.adam.v), bits(&b.adam.v));
        assert_eq!(a.rng, b.rng);
        let curve = |d: &std::path::Path| std::fs::read_to_string(d.join("learning_curve.csv")).unwrap();
        assert_eq!(curve(&d_full), curve(&d_part));
        // Another config is refused.
        let other = small(&["ppo.total_timesteps=48", "ppo.batch_size=2"]);
        let e = train(&other, &out_dir("other"), Some(&d_part.join("final.ckpt")), |_| {}).unwrap_err().to_string();
        assert!(e.contains("other PPO settings"), "{e}");
        let moved = small(&["ppo.total_timesteps=48", "env.target.position=[0.0, 0.05, 0.08]"]);
        let e = train(&moved, &out_dir("moved"), Some(&d_part.join("final.ckpt")), |_| {}).unwrap_err().to_string();
        assert!(e.contains("different simulator"), "{e}");
    }

    /// Best-snapshot selection only watches: training with it gives the same final learner, and
    /// `best.ckpt` holds the snapshot with the lowest final tip error in `evaluations.csv`.
    #[test]
    fn best_snapshot_selection_does_not_change_training() {
        let cfg = small(&["ppo.total_timesteps=48", "ppo.normalize_observations=true"]);
        let plain = out_dir("plain");
        train(&cfg, &plain, None, |_| {}).unwrap();
        let mut watched = cfg.clone();
        watched.train.eval_every = 1;
        let dir = out_dir("watched");
        let s = train(&watched, &dir, None, |_| {}).unwrap();
        assert_eq!(std::fs::read(plain.join("final.ckpt")).unwrap(), std::fs::read(dir.join("final.ckpt")).unwrap());
        let evals = std::fs::read_to_string(dir.join("evaluations.csv")).unwrap();
        let errors: Vec<f64> = evals.lines().skip(1).map(|l| l.split(',').nth(2).unwrap().parse().unwrap()).collect();
        assert_eq!(errors.len(), 8, "one evaluation per update (48 steps, 6 per update)");
        let best = s.best.expect("a best snapshot");
        assert_eq!(best.final_tip_error, errors.iter().copied().fold(f64::INFINITY, f64::min));
        let rep = evaluate(&best.checkpoint, 0).unwrap();
        assert_eq!(rep.final_error(), best.final_tip_error);
    }

    #[test]
    fn robot_training_is_the_same_on_1_and_2_threads() {
        let run = |threads: usize, name: &str| {
            let dir = out_dir(name);
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| train(&small(&["train.n_envs=3"]), &dir, None, |_| {}).unwrap());
            std::fs::read(dir.join("final.ckpt")).unwrap()
        };
        let one = run(1, "t1");
        assert_eq!(one, run(2, "t2"));
        // Called from outside any pool, `train` runs its loop inside a pool of its own.
        let dir = out_dir("t_outside");
        train(&small(&["train.n_envs=3"]), &dir, None, |_| {}).unwrap();
        assert_eq!(one, std::fs::read(dir.join("final.ckpt")).unwrap());
    }
}

/// The thesis run 1B (batch SOFTROD_BATCH, default 60) on the real model for SOFTROD_EPISODES
/// episodes (default 20): time per episode and the deterministic policy's tip error.
#[test]
#[ignore = "minutes: SOFTROD_EPISODES=200 cargo test --release --test integration ppo::thesis_run -- --ignored --nocapture"]
fn thesis_run_1b_report() {
    use softrod::rl::{evaluate, train, TrainConfig};
    let episodes: u64 = std::env::var("SOFTROD_EPISODES").ok().and_then(|v| v.parse().ok()).unwrap_or(20);
    let batch: String = std::env::var("SOFTROD_BATCH").unwrap_or_else(|_| "60".into());
    let cfg = TrainConfig::from_yaml(
        include_str!("../../configs/thesis.yaml"),
        "thesis.yaml",
        &[format!("ppo.total_timesteps={}", 60 * episodes), format!("ppo.batch_size={batch}")],
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("softrod-ppo-thesis-run-b{batch}-e{episodes}"));
    let mut gradient_steps = 0;
    let t = Instant::now();
    let s = train(&cfg, &dir, None, |p| {
        if p.update % 10 == 0 || p.timesteps >= p.total_timesteps {
            println!("{}", p.line());
        }
        gradient_steps += p.stats.gradient_steps;
    })
    .unwrap();
    let wall = t.elapsed().as_secs_f64();
    println!(
        "{} episodes in {wall:.1} s ({:.3} s/episode); {gradient_steps} gradient steps",
        s.episodes,
        wall / s.episodes as f64
    );
    let rep = evaluate(&s.final_checkpoint, 0).unwrap();
    println!(
        "deterministic policy: final tip error {:.2} mm, mean over the last second {:.2} mm, return {:.3}",
        rep.final_error() * 1e3,
        rep.mean_error_last(1.0) * 1e3,
        rep.episode_return()
    );
}
