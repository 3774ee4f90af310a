//! What PPO trains on: a vectorised environment with Gymnasium step semantics
//! (obs, reward, terminated, truncated) and Stable-Baselines3 `VecEnv` auto-reset: an env whose
//! episode ended returns the FIRST observation of its next episode, and the last observation of
//! the finished one separately (`final_obs`), so PPO can bootstrap a truncated episode with
//! gamma V(final_obs).
//!
//! Actions travel as f64 rows: choice indices for Discrete/MultiDiscrete (exact small integers),
//! values for Box.

use super::error::RlError;
use ndarray::{Array2, ArrayView2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Gymnasium action spaces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionSpace {
    /// One choice in 0..n.
    Discrete(usize),
    /// Entry k in `0..nvec[k]`.
    MultiDiscrete(Vec<usize>),
    /// Continuous, within [low, high] per dimension (the policy's sample is clipped to it).
    Box { low: Vec<f64>, high: Vec<f64> },
}

impl ActionSpace {
    /// Values per action row.
    pub fn dim(&self) -> usize {
        match self {
            ActionSpace::Discrete(_) => 1,
            ActionSpace::MultiDiscrete(nvec) => nvec.len(),
            ActionSpace::Box { low, .. } => low.len(),
        }
    }
}

/// Named scalars an env reports on a step (Gymnasium's `info`, numbers only), e.g. `tip_error`.
pub type Info = Vec<(&'static str, f64)>;

/// One step of one env.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub obs: Vec<f64>,
    pub reward: f64,
    /// A real end of the episode (no bootstrap).
    pub terminated: bool,
    /// Cut by the time limit (bootstrap from the last observation).
    pub truncated: bool,
    pub info: Info,
}

/// A single environment (Gymnasium `Env`).
pub trait Environment: Send {
    fn obs_dim(&self) -> usize;
    fn action_space(&self) -> ActionSpace;
    /// Starts an episode; `Some(seed)` reseeds the env's own random stream first.
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RlError>;
    fn step(&mut self, action: &[f64]) -> Result<Transition, RlError>;
}

/// One step of all envs.
#[derive(Clone, Debug, PartialEq)]
pub struct VecTransition {
    /// Next observations (n_envs x obs_dim); a finished env's row is its reset observation.
    pub obs: Array2<f64>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    /// The last observation of each episode that ended on this step.
    pub final_obs: Vec<Option<Vec<f64>>>,
    pub info: Vec<Info>,
}

/// A vectorised environment (SB3 `VecEnv`).
pub trait VecEnvironment {
    fn num_envs(&self) -> usize;
    fn obs_dim(&self) -> usize;
    fn action_space(&self) -> ActionSpace;
    /// Resets every env; with `Some(seed)` env i is seeded with seed + i (as SB3's `VecEnv.seed`).
    fn reset(&mut self, seed: Option<u64>) -> Result<Array2<f64>, RlError>;
    /// Steps every env with its row of `actions`, resetting those whose episode ended.
    fn step(&mut self, actions: ArrayView2<f64>) -> Result<VecTransition, RlError>;
}

/// Any `Environment`, cloned n times, stepped in order or on the rayon pool. Each env is independent and
/// the results are gathered by index, so both ways give bit-identical transitions.
#[derive(Clone, Debug)]
pub struct Vectorized<E> {
    pub envs: Vec<E>,
    /// Step the envs on the current rayon thread pool.
    pub parallel: bool,
}

impl<E: Environment> Vectorized<E> {
    pub fn new(envs: Vec<E>, parallel: bool) -> Self {
        assert!(!envs.is_empty(), "a vectorised env needs at least one env");
        Self { envs, parallel }
    }
}

/// The auto-reset rule ([`crate::autoreset`]) sees an [`Environment`] this way: same-step
/// resets only (the generic trait has no "episode ended" query); the result carries the final
/// observation when the episode ended.
struct AutoResetting<'a, E>(&'a mut E);

impl<E: Environment> crate::autoreset::Episodic for AutoResetting<'_, E> {
    type Action = [f64];
    type Obs = Vec<f64>;
    type Out = (Transition, Option<Vec<f64>>);
    type Error = RlError;
    fn needs_reset(&self) -> bool {
        false
    }
    fn step_env(&mut self, action: &[f64]) -> Result<Self::Out, RlError> {
        Ok((self.0.step(action)?, None))
    }
    fn reset_env(&mut self) -> Result<Vec<f64>, RlError> {
        self.0.reset(None)
    }
    fn done((t, _): &Self::Out) -> bool {
        t.terminated || t.truncated
    }
    fn with_next_episode((t, last): &mut Self::Out, first: Vec<f64>) {
        *last = Some(std::mem::replace(&mut t.obs, first));
    }
    fn reset_only(_: Vec<f64>) -> Self::Out {
        unreachable!("needs_reset is false: no next-step reset")
    }
}

/// Steps one env and auto-resets it when its episode ended: (transition with the reset
/// observation, the final observation if the episode ended).
fn step_one<E: Environment>(env: &mut E, action: &[f64]) -> Result<(Transition, Option<Vec<f64>>), RlError> {
    crate::autoreset::step(crate::autoreset::AutoReset::SameStep, &mut AutoResetting(env), action)
}

fn stack(rows: &[Vec<f64>], dim: usize) -> Array2<f64> {
    let mut a = Array2::zeros((rows.len(), dim));
    for (mut r, v) in a.rows_mut().into_iter().zip(rows) {
        r.assign(&ndarray::ArrayView1::from(v.as_slice()));
    }
    a
}

impl<E: Environment> VecEnvironment for Vectorized<E> {
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    fn obs_dim(&self) -> usize {
        self.envs[0].obs_dim()
    }

    fn action_space(&self) -> ActionSpace {
        self.envs[0].action_space()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Array2<f64>, RlError> {
        let obs = self
            .envs
            .iter_mut()
            .enumerate()
            .map(|(i, e)| e.reset(seed.map(|s| s.wrapping_add(i as u64))))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(stack(&obs, self.obs_dim()))
    }

    fn step(&mut self, actions: ArrayView2<f64>) -> Result<VecTransition, RlError> {
        if actions.nrows() != self.envs.len() {
            return Err(RlError::Env(format!("{} action rows for {} envs", actions.nrows(), self.envs.len())));
        }
        let rows: Vec<Vec<f64>> = actions.rows().into_iter().map(|r| r.to_vec()).collect();
        let results: Vec<_> = if self.parallel {
            self.envs.par_iter_mut().zip(rows.par_iter()).map(|(e, a)| step_one(e, a)).collect()
        } else {
            self.envs.iter_mut().zip(&rows).map(|(e, a)| step_one(e, a)).collect()
        };
        let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
        let obs: Vec<Vec<f64>> = results.iter().map(|(t, _)| t.obs.clone()).collect();
        Ok(VecTransition {
            obs: stack(&obs, self.obs_dim()),
            rewards: results.iter().map(|(t, _)| t.reward).collect(),
            terminated: results.iter().map(|(t, _)| t.terminated).collect(),
            truncated: results.iter().map(|(t, _)| t.truncated).collect(),
            info: results.iter().map(|(t, _)| t.info.clone()).collect(),
            final_obs: results.into_iter().map(|(_, f)| f).collect(),
        })
    }
}
