//! Evaluating a trained policy on the soft robot, the library side of `softrod eval`: a
//! checkpoint's deterministic (argmax) policy for one episode ([`evaluate`]), on K models
//! ([`evaluate_models`]); loading a checkpoint with its stored config ([`load_policy`]).

use super::greedy::Greedy;
use crate::config::Config;
use crate::env::Env as RobotEnv;
use crate::episode::{self, Episode, Event};
use crate::error::Error;
use crate::rl::error::RlError;
use crate::rl::ppo::Ppo;
use std::path::Path;

/// Runs one episode of `ppo`'s deterministic policy on the env `cfg` describes, reset with `seed`.
pub fn evaluate_with(ppo: &Ppo, cfg: &Config, seed: u64) -> Result<Episode, RlError> {
    evaluate_observed(ppo, cfg, seed, &mut |_| Ok(()))
}

/// As [`evaluate_with`], calling `observe` after the reset and after every step (a recording,
/// for one: [`crate::recording::EnvRecorder::observe`]).
pub fn evaluate_observed(ppo: &Ppo, cfg: &Config, seed: u64, observe: &mut dyn FnMut(&RobotEnv) -> Result<(), Error>) -> Result<Episode, RlError> {
    let mut env = RobotEnv::new(cfg)?;
    let episode = episode::run_observed(&mut env, seed, &mut Greedy(ppo), &mut |e| match e {
        Event::Reset(env) | Event::Step { env, .. } => observe(env),
    })?;
    Ok(episode)
}

/// Loads a checkpoint written by [`train`] and evaluates its deterministic policy on the
/// simulator/environment config stored in it.
pub fn evaluate(checkpoint: impl AsRef<Path>, seed: u64) -> Result<Episode, RlError> {
    let (ppo, cfg) = load_policy(checkpoint, &[])?;
    evaluate_with(&ppo, &cfg, seed)
}

/// A checkpoint's policy and its stored simulator/environment config with `overrides`
/// (`key=value`, e.g. `forcing.gravity=[0, 0, -9.81]`: the policy on another model). The
/// checkpoint is a training run's (`final.ckpt`) or a policy checkpoint (`policy.ckpt`, also
/// gzip-compressed: [`Ppo::load_for_evaluation`]); the learner is for acting only.
pub fn load_policy(checkpoint: impl AsRef<Path>, overrides: &[String]) -> Result<(Ppo, Config), RlError> {
    let path = checkpoint.as_ref();
    let ppo = Ppo::load_for_evaluation(path)?;
    let yaml = ppo
        .env_config
        .as_deref()
        .ok_or_else(|| RlError::checkpoint(path, "holds no simulator/environment config (not written by `train`)"))?;
    let source = format!("{} (stored config)", path.display());
    let cfg = Config::from_yaml_with_overrides(yaml, &source, overrides)?;
    // Overrides may change the model (E, gravity, obstacles, ...), not what the policy sees or
    // the actions it takes: the network was trained on those.
    let trained = Config::from_yaml_with_overrides(yaml, &source, &[])?;
    for ((field, was), (_, now)) in interface_fields(&trained).into_iter().zip(interface_fields(&cfg)) {
        if was != now {
            return Err(RlError::config(
                field,
                now,
                &format!("{was}, as the checkpoint was trained (what the policy observes and how it acts are fixed by its training; overrides may change the model)"),
            ));
        }
    }
    Ok((ppo, cfg))
}

/// The config fields that make a policy's observation and action spaces.
fn interface_fields(c: &Config) -> [(&'static str, String); 9] {
    let o = &c.env.observation;
    [
        ("env.observation.forces", o.forces.to_string()),
        ("env.observation.time", o.time.to_string()),
        ("env.observation.error", o.error.to_string()),
        ("env.observation.goal_lattice", o.goal_lattice.to_string()),
        ("env.observation.goal_lead", o.goal_lead.to_string()),
        ("env.observation.goal_miss", o.goal_miss.to_string()),
        ("env.obstacles.observe", c.env.obstacles.observe.to_string()),
        ("actuation.layout", format!("{:?}", c.actuation.layout)),
        ("actuation.angles_deg", format!("{:?}", c.actuation.angles_deg)),
    ]
}

/// One episode of [`evaluate_models`]: its reset seed, the model it ran on, the result.
#[derive(Clone, Debug)]
pub struct ModelEval {
    pub seed: u64,
    pub model: crate::env::ModelFactors,
    pub episode: Episode,
}

/// The deterministic policy on `k` models: episode i is reset with seed `seed + i`, which
/// draws its model from the config's `domain_randomization` section (all nominal without one).
pub fn evaluate_models(ppo: &Ppo, cfg: &Config, seed: u64, k: usize) -> Result<Vec<ModelEval>, RlError> {
    (0..k as u64)
        .map(|i| {
            let s = seed + i;
            let model = cfg.domain_randomization.as_ref().map(|d| d.model_for_seed(s)).unwrap_or(crate::env::ModelFactors::NOMINAL);
            Ok(ModelEval { seed: s, model, episode: evaluate_with(ppo, cfg, s)? })
        })
        .collect()
}
