//! The rollout buffer (Stable-Baselines3 `RolloutBuffer`): n_steps x n_envs transitions, their
//! GAE(lambda) advantages and returns, and minibatches by index.
//!
//! GAE (Schulman et al. 2016), backwards over t with `episode_start[t]` marking that s_t began a
//! new episode (so s_{t+1} does not follow s_t when `episode_start[t+1] = 1`):
//!
//! ```text
//! nonterminal = 1 - episode_start[t+1]   (for the last step: 1 - done after the rollout)
//! delta_t = r_t + gamma V(s_{t+1}) nonterminal - V(s_t)
//! A_t = delta_t + gamma lambda nonterminal A_{t+1};   return_t = A_t + V(s_t)
//! ```
//!
//! A time-limit truncation is not a terminal state: the collector has already added
//! gamma V(final observation) to that step's reward, so cutting the recursion there is right.

use ndarray::{s, Array1, Array2, ArrayView2};

/// Advantages for rewards, values and episode starts shaped (n_steps, n_envs); `last_values` is
/// V of the observation after the last step and `last_dones` whether that step ended an episode.
pub fn gae(
    rewards: &Array2<f64>,
    values: &Array2<f64>,
    episode_starts: &Array2<f64>,
    last_values: &[f64],
    last_dones: &[bool],
    gamma: f64,
    gae_lambda: f64,
) -> Array2<f64> {
    let (n_steps, n_envs) = rewards.dim();
    let mut adv = Array2::zeros((n_steps, n_envs));
    for e in 0..n_envs {
        let mut last_gae = 0.0;
        for t in (0..n_steps).rev() {
            let (next_nonterminal, next_value) = if t == n_steps - 1 {
                (if last_dones[e] { 0.0 } else { 1.0 }, last_values[e])
            } else {
                (1.0 - episode_starts[[t + 1, e]], values[[t + 1, e]])
            };
            let delta = rewards[[t, e]] + gamma * next_value * next_nonterminal - values[[t, e]];
            last_gae = delta + gamma * gae_lambda * next_nonterminal * last_gae;
            adv[[t, e]] = last_gae;
        }
    }
    adv
}

/// The samples of one minibatch.
#[derive(Clone, Debug)]
pub struct Minibatch {
    pub obs: Array2<f64>,
    pub actions: Array2<f64>,
    pub old_log_prob: Array1<f64>,
    pub advantages: Array1<f64>,
    pub returns: Array1<f64>,
}

#[derive(Clone, Debug)]
pub struct RolloutBuffer {
    pub n_steps: usize,
    pub n_envs: usize,
    /// Rows = step * n_envs + env.
    pub obs: Array2<f64>,
    pub actions: Array2<f64>,
    /// (n_steps, n_envs) from here on.
    pub rewards: Array2<f64>,
    pub episode_starts: Array2<f64>,
    pub values: Array2<f64>,
    pub log_probs: Array2<f64>,
    pub advantages: Array2<f64>,
    pub returns: Array2<f64>,
    pos: usize,
}

impl RolloutBuffer {
    pub fn new(n_steps: usize, n_envs: usize, obs_dim: usize, act_dim: usize) -> Self {
        let z = || Array2::zeros((n_steps, n_envs));
        Self {
            n_steps,
            n_envs,
            obs: Array2::zeros((n_steps * n_envs, obs_dim)),
            actions: Array2::zeros((n_steps * n_envs, act_dim)),
            rewards: z(),
            episode_starts: z(),
            values: z(),
            log_probs: z(),
            advantages: z(),
            returns: z(),
            pos: 0,
        }
    }

    pub fn len(&self) -> usize {
        self.n_steps * self.n_envs
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn is_full(&self) -> bool {
        self.pos == self.n_steps
    }

    /// Starts a new rollout.
    pub fn clear(&mut self) {
        self.pos = 0;
    }

    /// Stores step `pos` of every env: the observation acted on, the action, the reward (with
    /// any truncation bootstrap), whether the observation began an episode, V(s) and log pi(a|s).
    pub fn add(
        &mut self,
        obs: ArrayView2<f64>,
        actions: ArrayView2<f64>,
        rewards: &[f64],
        episode_starts: &[bool],
        values: &Array1<f64>,
        log_probs: &Array1<f64>,
    ) {
        assert!(self.pos < self.n_steps, "rollout buffer full");
        let (t, n) = (self.pos, self.n_envs);
        self.obs.slice_mut(s![t * n..(t + 1) * n, ..]).assign(&obs);
        self.actions.slice_mut(s![t * n..(t + 1) * n, ..]).assign(&actions);
        for e in 0..n {
            self.rewards[[t, e]] = rewards[e];
            self.episode_starts[[t, e]] = if episode_starts[e] { 1.0 } else { 0.0 };
            self.values[[t, e]] = values[e];
            self.log_probs[[t, e]] = log_probs[e];
        }
        self.pos += 1;
    }

    /// GAE advantages and returns = advantages + values.
    pub fn compute_returns_and_advantage(&mut self, last_values: &[f64], last_dones: &[bool], gamma: f64, lambda: f64) {
        self.advantages =
            gae(&self.rewards, &self.values, &self.episode_starts, last_values, last_dones, gamma, lambda);
        self.returns = &self.advantages + &self.values;
    }

    /// A copy whose advantages are standardised over the whole rollout, (A - mean) / std with
    /// the population std (numpy's `std`), as PPO1 does once before its epochs. A rollout whose
    /// advantages are all equal (std 0) keeps them centred and unscaled.
    pub fn with_standardised_advantages(&self) -> Self {
        let n = self.advantages.len() as f64;
        let mean = self.advantages.iter().sum::<f64>() / n;
        let var = self.advantages.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / n;
        let std = var.sqrt();
        let scale = if std > 0.0 { std } else { 1.0 };
        let mut out = self.clone();
        out.advantages.mapv_inplace(|a| (a - mean) / scale);
        out
    }

    /// The samples with flat indices `idx` (row = step * n_envs + env).
    pub fn minibatch(&self, idx: &[usize]) -> Minibatch {
        let flat = |a: &Array2<f64>| -> Array1<f64> {
            let v: ArrayView2<f64> = a.view();
            Array1::from_iter(idx.iter().map(|&i| v[[i / self.n_envs, i % self.n_envs]]))
        };
        Minibatch {
            obs: self.obs.select(ndarray::Axis(0), idx),
            actions: self.actions.select(ndarray::Axis(0), idx),
            old_log_prob: flat(&self.log_probs),
            advantages: flat(&self.advantages),
            returns: flat(&self.returns),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn gae_one_env_no_episode_end_by_hand() {
        // gamma 0.9, lambda 0.5; r = [1, 2], V = [0.5, 1.0], V(s_2) = 2.
        let adv = gae(&array![[1.0], [2.0]], &array![[0.5], [1.0]], &array![[1.0], [0.0]], &[2.0], &[false], 0.9, 0.5);
        let d1 = 2.0 + 0.9 * 2.0 - 1.0; // 2.8
        let d0 = 1.0 + 0.9 * 1.0 - 0.5; // 1.4
        assert!((adv[[1, 0]] - d1).abs() < 1e-15);
        assert!((adv[[0, 0]] - (d0 + 0.45 * d1)).abs() < 1e-15);
    }

    #[test]
    fn gae_cuts_at_episode_start_and_final_done() {
        // Step 1 begins a new episode: A_0 = r_0 - V_0 (no bootstrap across the boundary).
        let adv = gae(&array![[1.0], [2.0]], &array![[0.5], [1.0]], &array![[0.0], [1.0]], &[2.0], &[true], 0.9, 0.5);
        assert!((adv[[0, 0]] - 0.5).abs() < 1e-15);
        assert!((adv[[1, 0]] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rollout_standardisation_is_population_std_and_keeps_returns() {
        let mut b = RolloutBuffer::new(2, 2, 1, 1);
        b.advantages = array![[1.0, 2.0], [3.0, 6.0]];
        b.returns = array![[9.0, 8.0], [7.0, 6.0]];
        let s = b.with_standardised_advantages();
        // mean 3, population variance (4 + 1 + 0 + 9) / 4 = 3.5
        let sd = 3.5f64.sqrt();
        assert_eq!(s.advantages, array![[-2.0 / sd, -1.0 / sd], [0.0, 3.0 / sd]]);
        assert_eq!(s.returns, b.returns);
        let mut flat = RolloutBuffer::new(1, 2, 1, 1);
        flat.advantages = array![[4.0, 4.0]];
        assert_eq!(flat.with_standardised_advantages().advantages, array![[0.0, 0.0]]);
    }
}
