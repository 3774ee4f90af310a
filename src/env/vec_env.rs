//! N environments stepped in parallel on a rayon thread pool, with auto-reset
//! (Stable-Baselines3's `VecEnv` semantics).
//!
//! - Env i has its own generator, seeded with `seed + i` at `reset(Some(seed))` (and with i at
//!   construction); environments share nothing mutable except the sampled-target pool, whose
//!   points depend only on their index. So every number is the same whatever the number of
//!   threads: run under `pool.install(..)` to choose the pool, or use the global one. Put the
//!   whole stepping loop inside `install` rather than each step: from outside, every step wakes
//!   the workers and leaves the calling thread idle (1.3-1.8x on 2 threads instead of 1.7-2.0x,
//!   `examples/probes/vec_env_scaling.rs`).
//! - When env i's episode ends on a step, its result keeps that step's reward, flags and info,
//!   `info.final_observation` holds the episode's last observation, and `obs` is the first
//!   observation of the next episode (env i is reset without a seed: its generator continues).
//!   This is [`AutoReset::SameStep`], the default. [`AutoReset::NextStep`] (Gymnasium's default,
//!   which RLlib expects) returns the last observation itself, and resets env i on the *next*
//!   step instead of stepping it: that step's action for env i is ignored, its reward is 0 and
//!   its flags are false.
#![warn(missing_docs)]

use super::error::StepError;
use super::info::{Info, StepResult};
use super::observation::Observation;
use super::Env;
use crate::config::Config;
use crate::error::ConfigError;
use rayon::prelude::*;

pub use crate::autoreset::AutoReset;

/// The auto-reset rule sees an [`Env`] this way.
impl crate::autoreset::Episodic for Env {
    type Action = [u8];
    type Obs = (Observation, Info);
    type Out = StepResult;
    type Error = StepError;
    fn needs_reset(&self) -> bool {
        Env::needs_reset(self)
    }
    fn step_env(&mut self, action: &[u8]) -> Result<StepResult, StepError> {
        self.step(action)
    }
    fn reset_env(&mut self) -> Result<(Observation, Info), StepError> {
        Ok(self.reset(None))
    }
    fn done(out: &StepResult) -> bool {
        out.done()
    }
    fn with_next_episode(out: &mut StepResult, first: (Observation, Info)) {
        out.info.final_observation = Some(out.obs);
        out.obs = first.0;
    }
    fn reset_only((obs, info): (Observation, Info)) -> StepResult {
        StepResult { obs, reward: 0.0, terminated: false, truncated: false, info }
    }
}

/// N environments stepped in parallel with auto-reset (see the module doc).
#[derive(Debug)]
pub struct VecEnv {
    envs: Vec<Env>,
    /// The last step's results, one per env (reused: a step allocates nothing).
    results: Vec<StepResult>,
    action_len: usize,
    ready: bool,
    autoreset: AutoReset,
}

/// The most rod elements all envs of a [`VecEnv`] hold together (~2.5 GB).
pub const MAX_ELEMENTS: usize = 1 << 20;

impl VecEnv {
    /// `num_envs` copies of the environment `cfg` describes, sharing one target pool when
    /// sampled. Call [`VecEnv::reset`] before stepping.
    pub fn new(cfg: &Config, num_envs: usize) -> Result<Self, ConfigError> {
        if num_envs == 0 {
            return Err(ConfigError::new("num_envs", 0, "at least 1"));
        }
        // Memory: each env holds its rod, its reset state and the step's scratch, ~2.4 kB an
        // element (measured: 50 envs of 10 000 elements, 1.2 GB); refused before allocating.
        let elements = num_envs as u128 * (cfg.rod.n_elements as u128 + 1);
        if elements > MAX_ELEMENTS as u128 {
            return Err(ConfigError::new(
                "num_envs",
                format!("{num_envs} (with rod.n_elements = {}: ~{:.1} GB)", cfg.rod.n_elements, elements as f64 * 2.4e3 / 1e9),
                format!("num_envs x (rod.n_elements + 1) <= {MAX_ELEMENTS} (memory, ~2.4 kB an element)"),
            ));
        }
        // The clones share the first env's target or path pool.
        let first = Env::new(cfg)?;
        let envs: Vec<Env> = (0..num_envs)
            .map(|i| {
                let mut e = first.clone();
                e.seed(i as u64);
                e
            })
            .collect();
        let action_len = first.action_space().nvec.len();
        Ok(Self { results: Vec::with_capacity(num_envs), envs, action_len, ready: false, autoreset: AutoReset::SameStep })
    }

    /// Chooses the auto-reset mode (default [`AutoReset::SameStep`]).
    pub fn with_autoreset(mut self, mode: AutoReset) -> Self {
        self.autoreset = mode;
        self
    }

    /// The auto-reset mode.
    pub fn autoreset(&self) -> AutoReset {
        self.autoreset
    }

    /// Number of environments.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Values per env in the flat action slice of [`VecEnv::step`].
    pub fn action_len(&self) -> usize {
        self.action_len
    }

    /// The environments.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// The environments, to change one's target source (the next reset uses it).
    pub(crate) fn envs_mut(&mut self) -> &mut [Env] {
        &mut self.envs
    }

    /// Resets every env in parallel; env i with seed `seed + i` (or continuing its generator).
    pub fn reset(&mut self, seed: Option<u64>) -> (Vec<Observation>, Vec<Info>) {
        let out: Vec<(Observation, Info)> = self
            .envs
            .par_iter_mut()
            .enumerate()
            .map(|(i, e)| e.reset(seed.map(|s| s.wrapping_add(i as u64))))
            .collect();
        self.results.clear();
        self.results.extend(out.iter().map(|(obs, info)| StepResult {
            obs: *obs,
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: info.clone(),
        }));
        self.ready = true;
        out.into_iter().unzip()
    }

    /// One control step of every env: `actions` holds env 0's action, then env 1's, ...
    /// (`action_len` values each). All actions are checked first; on an error no env moves.
    pub fn step(&mut self, actions: &[u8]) -> Result<&[StepResult], StepError> {
        if !self.ready {
            return Err(StepError::NeedsReset);
        }
        let k = self.action_len;
        if actions.len() != k * self.envs.len() {
            return Err(super::spaces::ActionError::Length { got: actions.len(), expected: k * self.envs.len() }.into());
        }
        for (e, a) in self.envs.iter().zip(actions.chunks_exact(k)) {
            e.action_space().check(a)?;
        }
        let mode = self.autoreset;
        self.envs.par_iter_mut().zip(self.results.par_iter_mut()).zip(actions.par_chunks_exact(k)).for_each(
            |((env, out), a)| {
                *out = crate::autoreset::step(mode, env, a).expect("actions were checked and every episode is running (auto-reset)");
            },
        );
        Ok(&self.results)
    }

    /// The last step's results (after `reset`: the first observations, zero rewards; empty
    /// before the first reset).
    pub fn results(&self) -> &[StepResult] {
        &self.results
    }
}
