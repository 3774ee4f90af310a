//! The episode loop.

use super::{Controller, Episode};
use crate::actuation::MAX_ACTUATORS;
use crate::env::{Env, StepError, StepResult};
use std::fmt;

/// What [`run_observed`] reports to its observer: the reset, then every control step.
pub enum Event<'a> {
    /// The env after reset.
    Reset(&'a Env),
    /// The env after control step `action` returned `result`.
    Step { env: &'a Env, action: &'a [u8], result: &'a StepResult },
}

/// Why an episode could not be played.
#[derive(Debug)]
pub enum EpisodeError {
    /// The env refused control step `step` (1-based): an action outside the action space.
    Step { step: usize, error: StepError },
    /// The observer failed (a recording that could not be written, ...).
    Observer(crate::Error),
}

impl fmt::Display for EpisodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Step { step, error } => write!(f, "control step {step}: {error}"),
            Self::Observer(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for EpisodeError {}

/// Resets `env` with `seed` and lets `controller` act until the episode ends (terminated,
/// truncated, or the controller stops).
pub fn run(env: &mut Env, seed: u64, controller: &mut dyn Controller) -> Result<Episode, EpisodeError> {
    run_observed(env, seed, controller, &mut |_| Ok(()))
}

/// As [`run`], calling `observe` after the reset and after every control step (a recording, a
/// JSON line per step, ...).
pub fn run_observed(
    env: &mut Env,
    seed: u64,
    controller: &mut dyn Controller,
    observe: &mut dyn FnMut(Event) -> Result<(), crate::Error>,
) -> Result<Episode, EpisodeError> {
    let (obs, info) = env.reset(Some(seed));
    observe(Event::Reset(env)).map_err(EpisodeError::Observer)?;
    let steps = env.max_episode_steps() as usize;
    let mut episode = Episode::start(&info, env.reward().blowup_penalty, steps);
    controller.reset(&obs, &info);
    let k = info.actuators;
    let mut buf = [0u8; MAX_ACTUATORS];
    let (mut obs, mut info) = (obs, info);
    loop {
        let action = &mut buf[..k];
        if !controller.act(&obs, &info, action) {
            return Ok(episode);
        }
        let r = env.step(action).map_err(|error| EpisodeError::Step { step: episode.len() + 1, error })?;
        observe(Event::Step { env, action, result: &r }).map_err(EpisodeError::Observer)?;
        episode.push(action, &r);
        if r.done() {
            return Ok(episode);
        }
        obs = r.obs;
        info = r.info;
    }
}
