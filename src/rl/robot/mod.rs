//! Robot-specific training: [`training`] (the `softrod train` loop and its files),
//! [`train_config`] (its YAML), [`eval`] (a trained policy's episodes, `softrod eval`), [`thesis_runs`] (the thesis' seven runs and the two recipes), [`imitation`] (the
//! lattice-expert warm start), and here the adapters of the soft-robot environment of [`crate::env`] (thesis MDP: MultiDiscrete [3, 3, 3, 3] actions,
//! 40 observations (more with `env.observation`), 60 control steps) behind the [`VecEnvironment`] and [`Environment`] traits PPO trains on.
//!
//! Each step reports the named scalars `tip_error` (m), `time` (s), `bonus` (0/1) and
//! `blowup` (0/1); the trainer keeps those of an episode's last step.

pub mod greedy;
pub mod imitation;
pub mod imitation_state;
pub mod eval;
pub mod thesis_runs;
pub mod train_config;
pub mod training;

use crate::rl::env::{ActionSpace, Environment, Info, Transition, VecEnvironment, VecTransition};
use crate::rl::error::RlError;
use crate::config::Config;
use crate::env::{self as robot, StepResult};
use ndarray::{Array2, ArrayView2};

/// Converts one f64 action row (choice indices) to the env's u8 coding, checking each entry.
fn to_choices(row: &[f64], nvec: &[u8], out: &mut Vec<u8>) -> Result<(), RlError> {
    if row.len() != nvec.len() {
        return Err(RlError::Env(format!("action has {} values: expected {}", row.len(), nvec.len())));
    }
    for (k, (&a, &n)) in row.iter().zip(nvec).enumerate() {
        if a.fract() != 0.0 || a < 0.0 || a >= n as f64 {
            return Err(RlError::Env(format!("action a{} = {a}: allowed 0..{}", k + 1, n - 1)));
        }
        out.push(a as u8);
    }
    Ok(())
}

fn info_of(r: &StepResult) -> Info {
    vec![
        ("tip_error", r.info.tip_error),
        ("time", r.info.time),
        ("bonus", r.info.bonus as u8 as f64),
        ("blowup", r.info.blowup.is_some() as u8 as f64),
    ]
}

fn space(nvec: &[u8]) -> ActionSpace {
    ActionSpace::MultiDiscrete(nvec.iter().map(|&n| n as usize).collect())
}

/// [`crate::env::VecEnv`] (rayon-parallel, auto-reset) as a PPO [`VecEnvironment`].
#[derive(Debug)]
pub struct RobotVecEnv {
    pub inner: robot::VecEnv,
    nvec: Vec<u8>,
    flat: Vec<u8>,
}

impl RobotVecEnv {
    pub fn new(cfg: &Config, num_envs: usize) -> Result<Self, RlError> {
        let inner = robot::VecEnv::new(cfg, num_envs)?;
        let nvec = inner.envs()[0].action_space().nvec.clone();
        Ok(Self { inner, nvec, flat: Vec::new() })
    }
}

impl VecEnvironment for RobotVecEnv {
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }

    fn obs_dim(&self) -> usize {
        self.inner.envs()[0].obs_dim()
    }

    fn action_space(&self) -> ActionSpace {
        space(&self.nvec)
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Array2<f64>, RlError> {
        let (obs, _) = self.inner.reset(seed);
        Ok(Array2::from_shape_fn((obs.len(), self.obs_dim()), |(i, j)| obs[i][j]))
    }

    fn step(&mut self, actions: ArrayView2<f64>) -> Result<VecTransition, RlError> {
        self.flat.clear();
        for r in actions.rows() {
            to_choices(r.as_slice().expect("contiguous action rows"), &self.nvec, &mut self.flat)?;
        }
        let dim = self.obs_dim();
        let res = self.inner.step(&self.flat)?;
        Ok(VecTransition {
            obs: Array2::from_shape_fn((res.len(), dim), |(i, j)| res[i].obs[j]),
            rewards: res.iter().map(|r| r.reward).collect(),
            terminated: res.iter().map(|r| r.terminated).collect(),
            truncated: res.iter().map(|r| r.truncated).collect(),
            final_obs: res.iter().map(|r| r.info.final_observation.map(|o| o.to_vec())).collect(),
            info: res.iter().map(info_of).collect(),
        })
    }
}

/// One [`crate::env::Env`] as a PPO [`Environment`] (for evaluation).
#[derive(Clone, Debug)]
pub struct RobotEnv {
    pub inner: robot::Env,
    nvec: Vec<u8>,
}

impl RobotEnv {
    pub fn new(cfg: &Config) -> Result<Self, RlError> {
        let inner = robot::Env::new(cfg)?;
        let nvec = inner.action_space().nvec.clone();
        Ok(Self { inner, nvec })
    }
}

impl Environment for RobotEnv {
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }

    fn action_space(&self) -> ActionSpace {
        space(&self.nvec)
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RlError> {
        Ok(self.inner.reset(seed).0.to_vec())
    }

    fn step(&mut self, action: &[f64]) -> Result<Transition, RlError> {
        let mut a = Vec::with_capacity(action.len());
        to_choices(action, &self.nvec, &mut a)?;
        let r = self.inner.step(&a)?;
        Ok(Transition {
            obs: r.obs.to_vec(),
            reward: r.reward,
            terminated: r.terminated,
            truncated: r.truncated,
            info: info_of(&r),
        })
    }
}
