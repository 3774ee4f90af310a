//! Proximal Policy Optimization as Stable-Baselines3 2.x runs it (the loop of CleanRL's ppo.py):
//! collect n_steps from every env, compute GAE, then n_epochs passes over freshly shuffled
//! minibatches of the clipped-surrogate objective, each step clipped to a global gradient norm
//! and applied by Adam. Schedules (learning rate, clip range) follow progress_remaining.
//!
//! Determinism: one [`Rng`] stream drives initialisation, action sampling and minibatch
//! permutations in a fixed order; nothing here depends on thread count. Nor on the CPU: the
//! network's products sum in one fixed order on every lane width ([`crate::lanes::gemm`]) and
//! tanh, exp and log come from the pure-Rust `libm`, not the platform's.
#![warn(missing_docs)]

use super::adam::Adam;
use super::buffer::{Minibatch, RolloutBuffer};
use super::clip_grad::clip_grad_norm;
use super::env::{ActionSpace, Info, VecEnvironment};
use super::error::RlError;
use super::loss::{normalize_advantages, ppo_loss, LossCoefs, LossTerms};
use super::mlp::row;
use super::obs_norm::ObsNormalizer;
use super::policy::ActorCritic;
use super::rng::Rng;
use super::schedule::{progress_remaining, Schedule};
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};

/// Every hyperparameter, defaulting to Stable-Baselines3's PPO (with `MlpPolicy`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Steps per env per rollout (SB3 2048; thesis 60).
    pub n_steps: usize,
    /// Minibatch size (SB3 64; thesis 60 / 30 / 20 / 15).
    pub batch_size: usize,
    /// Passes over the rollout per update.
    pub n_epochs: usize,
    /// Discount factor.
    pub gamma: f64,
    /// GAE lambda.
    pub gae_lambda: f64,
    /// Clip range of the probability ratio (constant or linear decay).
    pub clip_range: Schedule,
    /// Adam's learning rate (constant or linear decay).
    pub learning_rate: Schedule,
    /// Entropy coefficient.
    pub ent_coef: f64,
    /// Value-loss coefficient.
    pub vf_coef: f64,
    /// Gradient clipping by global norm.
    pub max_grad_norm: f64,
    /// Normalise the advantages per minibatch.
    pub normalize_advantage: bool,
    /// With `normalize_advantage`, standardise over the whole rollout once, before the epochs,
    /// with the population std and no epsilon: (A - mean) / std, as Stable-Baselines 2's PPO1
    /// (baselines' `pposgd_simple`) does; off is SB3's per-minibatch rule. Not written when off,
    /// so configs and checkpoints made before it keep their bytes.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub normalize_advantage_over_rollout: bool,
    /// Stop an update's epochs once approx_kl > 1.5 target_kl (SB3; off by default).
    pub target_kl: Option<f64>,
    /// Adam epsilon (SB3 passes 1e-5 to PyTorch's Adam).
    pub adam_eps: f64,
    /// Hidden widths of the policy and value networks (SB3 `net_arch = dict(pi=[64, 64], vf=[64, 64])`).
    pub policy_net: Vec<usize>,
    /// Hidden layer widths of the value network.
    pub value_net: Vec<usize>,
    /// Initial log standard deviation of a Box policy.
    pub log_std_init: f64,
    /// Environment steps of the whole run (sum over envs), as `learn(total_timesteps)`; 0 makes
    /// no update (after `train.imitation`, the imitation policy is then the final one).
    pub total_timesteps: u64,
    /// Seed of the weights and the sampling.
    pub seed: u64,
    /// Normalise observations by running mean and variance, as SB3's `VecNormalize(norm_obs=True,
    /// norm_reward=False)`; frozen at evaluation, stored in checkpoints (see [`super::obs_norm`]).
    pub normalize_observations: bool,
    /// Normalised observations are clipped to [-clip, clip] (VecNormalize's `clip_obs`).
    pub clip_observations: f64,
    /// On time-limit truncation add gamma V(final observation) to the last reward (SB3 >= 1.1
    /// with Gymnasium's `truncated`). False treats the time limit as the end of the task, as
    /// gym's `done = True` without the bootstrap did.
    pub bootstrap_truncation: bool,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: Schedule::Constant(0.2),
            learning_rate: Schedule::Constant(3e-4),
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            normalize_advantage: true,
            normalize_advantage_over_rollout: false,
            target_kl: None,
            adam_eps: 1e-5,
            policy_net: vec![64, 64],
            value_net: vec![64, 64],
            log_std_init: 0.0,
            total_timesteps: 1_000_000,
            seed: 0,
            normalize_observations: false,
            clip_observations: 10.0,
            bootstrap_truncation: true,
        }
    }
}

impl PpoConfig {
    /// rl-baselines3-zoo's tuned CartPole-v1 settings (to be run on 8 envs).
    pub fn zoo_cartpole() -> Self {
        Self {
            n_steps: 32,
            batch_size: 256,
            n_epochs: 20,
            gamma: 0.98,
            gae_lambda: 0.8,
            clip_range: Schedule::Linear { linear: 0.2 },
            learning_rate: Schedule::Linear { linear: 1e-3 },
            ent_coef: 0.0,
            total_timesteps: 100_000,
            ..Self::default()
        }
    }

    /// The thesis: SB3 defaults except n_steps = 60 (one episode per update) and `batch_size`.
    pub fn thesis(batch_size: usize, episodes: u64) -> Self {
        Self { n_steps: 60, batch_size, total_timesteps: 60 * episodes, ..Self::default() }
    }

    /// Every field in its allowed range; sizes bounded so that the buffers and networks they
    /// allocate fit in memory (an error naming the field, never an allocation failure).
    pub fn validate(&self) -> Result<(), RlError> {
        let rollout = format!("an integer in 1..={MAX_ROLLOUT} (the rollout buffer holds n_steps x n_envs samples)");
        if !(1..=MAX_ROLLOUT).contains(&self.n_steps) {
            return Err(RlError::config("n_steps", self.n_steps, &rollout));
        }
        if !(1..=MAX_ROLLOUT).contains(&self.batch_size) {
            return Err(RlError::config("batch_size", self.batch_size, &rollout));
        }
        if !(1..=MAX_EPOCHS).contains(&self.n_epochs) {
            return Err(RlError::config("n_epochs", self.n_epochs, &format!("an integer in 1..={MAX_EPOCHS}")));
        }
        let unit = |name: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(RlError::config(name, v, "a number in [0, 1]"))
            }
        };
        unit("gamma", self.gamma)?;
        unit("gae_lambda", self.gae_lambda)?;
        let nonneg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(RlError::config(name, v, "a finite number >= 0"))
            }
        };
        nonneg("ent_coef", self.ent_coef)?;
        nonneg("vf_coef", self.vf_coef)?;
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(RlError::config(name, v, "a finite number > 0"))
            }
        };
        positive("max_grad_norm", self.max_grad_norm)?;
        positive("clip_observations", self.clip_observations)?;
        positive("adam_eps", self.adam_eps)?;
        positive("learning_rate", self.learning_rate.initial())?;
        positive("clip_range", self.clip_range.initial())?;
        if let Some(kl) = self.target_kl {
            positive("target_kl", kl)?;
        }
        if !self.log_std_init.is_finite() {
            return Err(RlError::config("log_std_init", self.log_std_init, "a finite number"));
        }
        for (name, net) in [("policy_net", &self.policy_net), ("value_net", &self.value_net)] {
            let weights: u128 = net.windows(2).map(|w| w[0] as u128 * w[1] as u128).sum();
            if net.contains(&0) || net.len() > MAX_LAYERS || net.iter().any(|&w| w > MAX_WIDTH) || weights > MAX_HIDDEN_WEIGHTS as u128 {
                return Err(RlError::config(
                    name,
                    format!("{net:?}"),
                    &format!("at most {MAX_LAYERS} hidden widths, each in 1..={MAX_WIDTH}, with at most {MAX_HIDDEN_WEIGHTS} weights between hidden layers (memory)"),
                ));
            }
        }
        Ok(())
    }
}

/// Most samples of one rollout (n_steps x n_envs): ~0.4 GB of buffer with the thesis observation.
pub const MAX_ROLLOUT: usize = 1 << 20;
/// Most epochs per update.
pub const MAX_EPOCHS: usize = 1000;
/// Most hidden layers of a network.
pub const MAX_LAYERS: usize = 16;
/// Widest hidden layer.
pub const MAX_WIDTH: usize = 16384;
/// Most weights between hidden layers (16.8 M: ~0.5 GB with gradients and Adam's two moments).
pub const MAX_HIDDEN_WEIGHTS: usize = 1 << 24;

/// Training counters (SB3's `num_timesteps`, `_n_updates`, ...).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// Environment steps so far, summed over envs.
    pub num_timesteps: u64,
    /// Rollout + update cycles done.
    pub iterations: u64,
    /// Gradient steps done.
    pub gradient_steps: u64,
    /// Episodes finished during training.
    pub episodes: u64,
    /// Times the vectorised env was reset by the trainer (seed = seed + resets * n_envs).
    pub env_resets: u64,
}

/// Where the collector stands between rollouts: SB3's `_last_obs`, `_last_episode_starts`, and
/// the running returns/lengths of the Monitor wrapper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RolloutState {
    /// Each env's last observation.
    pub last_obs: Vec<Vec<f64>>,
    /// Whether each env's last observation starts an episode.
    pub last_episode_starts: Vec<bool>,
    /// Return so far of each env's running episode.
    pub episode_returns: Vec<f64>,
    /// Length so far of each env's running episode.
    pub episode_lengths: Vec<u64>,
}

/// One finished episode (return = the env's rewards, without the truncation bootstrap).
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRecord {
    /// Which env.
    pub env: usize,
    /// Undiscounted return.
    pub ret: f64,
    /// Steps.
    pub length: u64,
    /// Ended by the MDP.
    pub terminated: bool,
    /// Ended by the time limit.
    pub truncated: bool,
    /// The env's named scalars on the episode's last step.
    pub info: Info,
}

/// What one `iterate` did. Equality compares the results, not the two wall times.
#[derive(Clone, Debug)]
pub struct IterationStats {
    /// Episodes that ended during the rollout.
    pub episodes: Vec<EpisodeRecord>,
    /// Loss terms averaged over the gradient steps of this update.
    pub loss: LossTerms,
    /// Learning rate of this update.
    pub learning_rate: f64,
    /// Clip range of this update.
    pub clip_range: f64,
    /// Explained variance of the value predictions (SB3 `train/explained_variance`).
    pub explained_variance: f64,
    /// Minibatch gradient steps taken.
    pub gradient_steps: u64,
    /// Epochs run (fewer than n_epochs if target_kl stopped the update).
    pub epochs: usize,
    /// Wall time of the rollout (the environments and the policy's forward passes), as
    /// [`Ppo::iterate`] measured it (zero from [`Ppo::update`] alone).
    pub rollout_time: std::time::Duration,
    /// Wall time of the update, as [`Ppo::iterate`] measured it.
    pub update_time: std::time::Duration,
}

impl PartialEq for IterationStats {
    fn eq(&self, o: &Self) -> bool {
        self.episodes == o.episodes
            && self.loss == o.loss
            && self.learning_rate == o.learning_rate
            && self.clip_range == o.clip_range
            && self.explained_variance == o.explained_variance
            && self.gradient_steps == o.gradient_steps
            && self.epochs == o.epochs
    }
}

/// A PPO learner: config, policy, optimiser, random stream, counters and collector state.
#[derive(Clone, Debug)]
pub struct Ppo {
    /// The hyperparameters.
    pub config: PpoConfig,
    /// The policy and value networks.
    pub policy: ActorCritic,
    /// The optimiser's state.
    pub adam: Adam,
    /// The random stream (sampling, minibatch shuffles).
    pub rng: Rng,
    /// Steps, updates and episodes so far.
    pub counters: Counters,
    /// None until the first rollout resets the env (and after [`Ppo::forget_rollout_state`]).
    pub rollout: Option<RolloutState>,
    /// What the learner trains on, as text stored in checkpoints (the trainer puts the
    /// simulation + environment YAML here so `evaluate` can rebuild the env); opaque to PPO.
    pub env_config: Option<String>,
    /// Running observation statistics (`config.normalize_observations`), updated while collecting.
    pub obs_norm: Option<ObsNormalizer>,
}

/// Loss and dL/dparams of one minibatch (SB3 `train()` inner loop, before clipping).
pub fn loss_and_grad(policy: &ActorCritic, mb: &Minibatch, coefs: LossCoefs, normalize: bool) -> (LossTerms, Vec<f64>) {
    let mut grad = vec![0.0; policy.n_params()];
    let terms = loss_and_grad_into(policy, mb, coefs, normalize, &mut grad);
    (terms, grad)
}

/// [`loss_and_grad`] with the gradient written into `grad` (the update's one buffer: a fresh
/// 100 kB vector a minibatch went back to the system and faulted in again).
pub fn loss_and_grad_into(policy: &ActorCritic, mb: &Minibatch, coefs: LossCoefs, normalize: bool, grad: &mut [f64]) -> LossTerms {
    let ev = policy.evaluate(mb.obs.view(), mb.actions.view());
    let adv = mb.advantages.to_vec();
    let adv = if normalize { normalize_advantages(&adv) } else { adv };
    let (terms, g) = ppo_loss(
        ev.log_prob.as_slice().unwrap(),
        mb.old_log_prob.as_slice().unwrap(),
        &adv,
        ev.values.as_slice().unwrap(),
        mb.returns.as_slice().unwrap(),
        ev.entropy.as_slice().unwrap(),
        coefs,
    );
    policy.backward(&ev, mb.actions.view(), &g.d_log_prob, &g.d_value, &g.d_entropy, grad);
    terms
}

/// 1 - Var(returns - values) / Var(returns) (NaN when the returns are constant).
fn explained_variance(values: &Array2<f64>, returns: &Array2<f64>) -> f64 {
    let var = |a: &Array2<f64>| {
        let m = a.mean().unwrap();
        a.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / a.len() as f64
    };
    let vr = var(returns);
    if vr == 0.0 {
        f64::NAN
    } else {
        1.0 - var(&(returns - values)) / vr
    }
}

fn rows(a: &Array2<f64>) -> Vec<Vec<f64>> {
    a.rows().into_iter().map(|r| r.to_vec()).collect()
}

fn from_rows(r: &[Vec<f64>]) -> Array2<f64> {
    let dim = r.first().map_or(0, Vec::len);
    Array2::from_shape_vec((r.len(), dim), r.concat()).unwrap()
}

impl Ppo {
    /// A fresh learner for envs with `obs_dim` observations and `action_space` actions; the
    /// policy is drawn from `Rng::new(config.seed)`.
    pub fn new(config: PpoConfig, obs_dim: usize, action_space: ActionSpace) -> Result<Self, RlError> {
        config.validate()?;
        crate::lanes::Isa::from_env().map_err(|e| RlError::Config { field: e.field, value: e.value, allowed: e.allowed })?;
        ActorCritic::check_shape(obs_dim, &action_space, &config.policy_net, &config.value_net)?;
        let mut rng = Rng::new(config.seed);
        let policy = ActorCritic::new(
            obs_dim,
            &action_space,
            &config.policy_net,
            &config.value_net,
            config.log_std_init,
            &mut rng,
        );
        let adam = Adam::new(policy.n_params(), config.adam_eps);
        let obs_norm = config.normalize_observations.then(|| ObsNormalizer::new(obs_dim, config.clip_observations));
        Ok(Self { config, policy, adam, rng, counters: Counters::default(), rollout: None, env_config: None, obs_norm })
    }

    /// Errors unless `env` has this learner's observation size and action space.
    pub fn check_env(&self, env: &dyn VecEnvironment) -> Result<(), RlError> {
        if env.obs_dim() != self.policy.obs_dim {
            return Err(RlError::Mismatch(format!(
                "the policy takes {} observation values, the env gives {}",
                self.policy.obs_dim,
                env.obs_dim()
            )));
        }
        if env.action_space() != self.policy.action_space {
            return Err(RlError::Mismatch(format!(
                "the policy acts in {:?}, the env in {:?}",
                self.policy.action_space,
                env.action_space()
            )));
        }
        if let Some(r) = &self.rollout {
            if r.last_obs.len() != env.num_envs() {
                return Err(RlError::Mismatch(format!(
                    "the saved rollout state has {} envs, the env {} (call forget_rollout_state to reset)",
                    r.last_obs.len(),
                    env.num_envs()
                )));
            }
        }
        Ok(())
    }

    /// Drops the collector state, so the next rollout resets the env (use after loading a
    /// checkpoint into a freshly built env).
    pub fn forget_rollout_state(&mut self) {
        self.rollout = None;
    }

    /// 1 at the start of training, 0 at the end (SB3's `_current_progress_remaining`).
    pub fn progress_remaining(&self) -> f64 {
        progress_remaining(self.counters.num_timesteps, self.config.total_timesteps)
    }

    /// True once `total_timesteps` steps have been collected.
    pub fn done(&self) -> bool {
        self.counters.num_timesteps >= self.config.total_timesteps
    }

    /// Box actions are clipped to the space before they reach the env (SB3); others pass.
    fn env_actions(&self, actions: &Array2<f64>) -> Array2<f64> {
        match &self.policy.action_space {
            ActionSpace::Box { low, high } => {
                let mut a = actions.clone();
                for mut r in a.rows_mut() {
                    for (i, v) in r.iter_mut().enumerate() {
                        *v = v.clamp(low[i], high[i]);
                    }
                }
                a
            }
            _ => actions.clone(),
        }
    }

    /// Deterministic actions for a batch of raw observations (argmax per entry, or the clipped
    /// mean), normalised with the frozen statistics when the learner normalises.
    pub fn predict(&self, obs: ArrayView2<f64>) -> Array2<f64> {
        let mut o = obs.to_owned();
        self.normalize(&mut o);
        self.env_actions(&self.policy.act(o.view(), None).actions)
    }

    /// With observation normalisation on, normalises the rows of `obs` in place with the current
    /// statistics; without it, leaves them as they are.
    pub fn normalize(&self, obs: &mut Array2<f64>) {
        if let Some(n) = &self.obs_norm {
            for mut r in obs.rows_mut() {
                n.apply(r.as_slice_mut().expect("rows of a standard-layout array are contiguous"));
            }
        }
    }

    /// Training side of [`Ppo::normalize`]: merges the rows into the running statistics first
    /// (VecNormalize updates, then normalises, every batch the envs return).
    fn update_and_normalize(&mut self, obs: &mut Array2<f64>) {
        if let Some(n) = &mut self.obs_norm {
            n.update(obs.rows().into_iter().map(|r| r.to_slice().expect("contiguous rows")));
        }
        self.normalize(obs);
    }

    /// Deterministic action for one observation.
    pub fn predict_one(&self, obs: &[f64]) -> Vec<f64> {
        self.predict(row(obs)).row(0).to_vec()
    }

    /// A sampled action for one observation, clipped to the box as the env receives it during
    /// training (Stable-Baselines 2's `predict(deterministic=False)`, its default).
    pub fn sample_one(&self, obs: &[f64], rng: &mut Rng) -> Vec<f64> {
        let mut o = row(obs).to_owned();
        self.normalize(&mut o);
        self.env_actions(&self.policy.act(o.view(), Some(rng)).actions).row(0).to_vec()
    }

    /// One SB3 `learn` iteration: collect a rollout, then update the policy.
    pub fn iterate(&mut self, env: &mut dyn VecEnvironment) -> Result<IterationStats, RlError> {
        self.check_env(env)?;
        let start = std::time::Instant::now();
        let (buffer, episodes) = self.collect_rollout(env)?;
        let collected = std::time::Instant::now();
        let mut stats = self.update(&buffer);
        stats.rollout_time = collected - start;
        stats.update_time = collected.elapsed();
        stats.episodes = episodes;
        self.counters.iterations += 1;
        Ok(stats)
    }

    /// Iterates until `total_timesteps`; `on_iteration` sees the learner after each update and
    /// stops training by returning false.
    pub fn learn(
        &mut self,
        env: &mut dyn VecEnvironment,
        mut on_iteration: impl FnMut(&Ppo, &IterationStats) -> bool,
    ) -> Result<(), RlError> {
        while !self.done() {
            let stats = self.iterate(env)?;
            if !on_iteration(self, &stats) {
                break;
            }
        }
        Ok(())
    }

    /// SB3 `collect_rollouts`: n_steps steps of every env with sampled actions.
    pub fn collect_rollout(&mut self, env: &mut dyn VecEnvironment) -> Result<(RolloutBuffer, Vec<EpisodeRecord>), RlError> {
        let n_envs = env.num_envs();
        if self.rollout.is_none() {
            let seed = self.config.seed.wrapping_add(self.counters.env_resets.wrapping_mul(n_envs as u64));
            let mut obs = env.reset(Some(seed))?;
            self.update_and_normalize(&mut obs);
            self.counters.env_resets += 1;
            self.rollout = Some(RolloutState {
                last_obs: rows(&obs),
                last_episode_starts: vec![true; n_envs],
                episode_returns: vec![0.0; n_envs],
                episode_lengths: vec![0; n_envs],
            });
        }
        let mut st = self.rollout.take().unwrap();
        let mut last_obs = from_rows(&st.last_obs);
        let mut buffer =
            RolloutBuffer::new(self.config.n_steps, n_envs, self.policy.obs_dim, self.policy.action_space.dim());
        let mut episodes = Vec::new();
        while !buffer.is_full() {
            let act = self.policy.act(last_obs.view(), Some(&mut self.rng));
            let mut tr = env.step(self.env_actions(&act.actions).view())?;
            self.update_and_normalize(&mut tr.obs);
            self.counters.num_timesteps += n_envs as u64;
            let mut rewards = tr.rewards.clone();
            #[allow(clippy::needless_range_loop)] // e indexes six parallel per-env arrays
            for e in 0..n_envs {
                st.episode_returns[e] += tr.rewards[e];
                st.episode_lengths[e] += 1;
                let done = tr.terminated[e] || tr.truncated[e];
                // Time-limit bootstrap: r += gamma V(final observation) when cut, not ended.
                if self.config.bootstrap_truncation && tr.truncated[e] && !tr.terminated[e] {
                    let fin = tr.final_obs[e]
                        .as_ref()
                        .ok_or_else(|| RlError::Env(format!("env {e} was truncated without a final observation")))?;
                    let mut fin = row(fin).to_owned();
                    self.normalize(&mut fin);
                    rewards[e] += self.config.gamma * self.policy.values(fin.view())[0];
                }
                if done {
                    episodes.push(EpisodeRecord {
                        env: e,
                        ret: st.episode_returns[e],
                        length: st.episode_lengths[e],
                        terminated: tr.terminated[e],
                        truncated: tr.truncated[e],
                        info: tr.info[e].clone(),
                    });
                    st.episode_returns[e] = 0.0;
                    st.episode_lengths[e] = 0;
                    self.counters.episodes += 1;
                }
            }
            buffer.add(
                last_obs.view(),
                act.actions.view(),
                &rewards,
                &st.last_episode_starts,
                &act.values,
                &act.log_prob,
            );
            last_obs = tr.obs;
            st.last_episode_starts = (0..n_envs).map(|e| tr.terminated[e] || tr.truncated[e]).collect();
        }
        let last_values = self.policy.values(last_obs.view());
        buffer.compute_returns_and_advantage(
            last_values.as_slice().unwrap(),
            &st.last_episode_starts,
            self.config.gamma,
            self.config.gae_lambda,
        );
        st.last_obs = rows(&last_obs);
        self.rollout = Some(st);
        Ok((buffer, episodes))
    }

    /// SB3 `PPO.train`: n_epochs over reshuffled minibatches of the buffer.
    pub fn update(&mut self, buffer: &RolloutBuffer) -> IterationStats {
        let progress = self.progress_remaining();
        let lr = self.config.learning_rate.value(progress);
        let coefs = LossCoefs {
            clip_range: self.config.clip_range.value(progress),
            ent_coef: self.config.ent_coef,
            vf_coef: self.config.vf_coef,
        };
        let over_rollout = self.config.normalize_advantage && self.config.normalize_advantage_over_rollout;
        let standardised;
        let buffer = if over_rollout {
            standardised = buffer.with_standardised_advantages();
            &standardised
        } else {
            buffer
        };
        let per_minibatch = self.config.normalize_advantage && !over_rollout;
        let mut sum = LossTerms::default();
        let mut steps = 0u64;
        let mut epochs = 0;
        let mut grad = vec![0.0; self.policy.n_params()];
        'epochs: for _ in 0..self.config.n_epochs {
            epochs += 1;
            let perm = self.rng.permutation(buffer.len());
            for idx in perm.chunks(self.config.batch_size) {
                let mb = buffer.minibatch(idx);
                let t = loss_and_grad_into(&self.policy, &mb, coefs, per_minibatch, &mut grad);
                if let Some(kl) = self.config.target_kl {
                    if t.approx_kl > 1.5 * kl {
                        break 'epochs;
                    }
                }
                clip_grad_norm(&mut grad, self.config.max_grad_norm);
                self.adam.step(&mut self.policy.params, &grad, lr);
                steps += 1;
                for (s, v) in [
                    (&mut sum.policy_loss, t.policy_loss),
                    (&mut sum.value_loss, t.value_loss),
                    (&mut sum.entropy_loss, t.entropy_loss),
                    (&mut sum.loss, t.loss),
                    (&mut sum.approx_kl, t.approx_kl),
                    (&mut sum.clip_fraction, t.clip_fraction),
                ] {
                    *s += v;
                }
            }
        }
        self.counters.gradient_steps += steps;
        let n = steps.max(1) as f64;
        let mean = LossTerms {
            policy_loss: sum.policy_loss / n,
            value_loss: sum.value_loss / n,
            entropy_loss: sum.entropy_loss / n,
            loss: sum.loss / n,
            approx_kl: sum.approx_kl / n,
            clip_fraction: sum.clip_fraction / n,
        };
        IterationStats {
            episodes: Vec::new(),
            loss: mean,
            learning_rate: lr,
            clip_range: coefs.clip_range,
            explained_variance: explained_variance(&buffer.values, &buffer.returns),
            gradient_steps: steps,
            epochs,
            rollout_time: Default::default(),
            update_time: Default::default(),
        }
    }
}
