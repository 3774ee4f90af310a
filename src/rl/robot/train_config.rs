//! The training config: the simulator's YAML (rod, time, damping, actuation, env; absent means
//! the thesis model) plus the `ppo:` and `train:` sections read here:
//!
//! ```yaml
//! ppo:                  # fields absent take the SB3 default, except the thesis run 1B values
//!   n_steps: 60         #   n_steps 60 (one episode per update), batch_size 60, total 90000 steps
//!   batch_size: 15      #   (1500 episodes): set batch_size 60 / 30 / 20 / 15 for runs 1B-4
//!   total_timesteps: 360000
//!   learning_rate: 3.0e-4        # or {linear: 3.0e-4}
//!   seed: 0
//! train:
//!   n_envs: 1           # parallel environments (rayon); the thesis used 1
//!   checkpoint_every: 100   # updates between checkpoints (0: only the final one)
//! ```

use super::imitation::ImitationOptions;
use crate::config::Config;
use crate::error::Error;
use crate::rl::error::RlError;
use crate::rl::ppo::PpoConfig;
use serde::{Deserialize, Serialize};
use serde_norway::{Mapping, Value};
use std::path::Path;

/// The `train:` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainOptions {
    /// Parallel environments (env i reset with seed + i).
    pub n_envs: usize,
    /// Updates between checkpoints; 0 saves only the final one.
    pub checkpoint_every: u64,
    /// Best-snapshot selection as SB3's `EvalCallback`: every this many updates the deterministic
    /// policy runs one episode (reset seed 0) and `best.ckpt` keeps the policy with the lowest
    /// final tip error so far (ties: the higher return). 0: off. With a fixed start and target
    /// that episode *is* the test episode, so a number from `best.ckpt` is chosen by selection.
    pub eval_every: u64,
    /// Imitation warm start before PPO (goal-conditioned reaching; off by default).
    pub imitation: ImitationOptions,
    /// Of the `n_envs` training envs, the first this many draw moving targets (the
    /// `env.target.path_*` settings) instead of the config's sampled targets, in the imitation
    /// rounds and in PPO: one run learns reaching and tracking. Needs `env.target.mode: sampled`
    /// and, with imitation rounds, `env.observation.goal_lattice` (the expert on a moving target
    /// is the goal encoder's lattice vector). 0: off.
    pub moving_envs: usize,
}

impl Default for TrainOptions {
    fn default() -> Self {
        Self { n_envs: 1, checkpoint_every: 100, eval_every: 0, imitation: ImitationOptions::default(), moving_envs: 0 }
    }
}

/// Simulator + environment config, PPO hyperparameters and training options.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainConfig {
    pub sim: Config,
    pub ppo: PpoConfig,
    pub train: TrainOptions,
}

/// Most parallel environments (each holds a simulation; far beyond what one machine steps usefully).
pub const MAX_ENVS: usize = 1024;

/// The `ppo:` defaults of a training file: SB3's, with the thesis run 1B's n_steps = 60,
/// batch_size = 60 and 1500 episodes.
pub fn thesis_ppo_defaults() -> PpoConfig {
    PpoConfig::thesis(60, 1500)
}

fn yaml_err(source: &str, message: impl ToString) -> RlError {
    RlError::Softrod(Error::Yaml { source: source.to_string(), message: message.to_string() })
}

/// Writes `over` onto `base`: mappings key by key (recursively), anything else replaced.
fn overlay(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => overlay(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// `defaults` with the keys of `user` (a mapping, or absent) written over it.
fn merged<T: Serialize>(defaults: &T, user: Option<Value>, section: &str, source: &str) -> Result<Value, RlError> {
    let mut base = serde_norway::to_value(defaults).expect("defaults serialise");
    match user {
        None | Some(Value::Null) => {}
        Some(m @ Value::Mapping(_)) => overlay(&mut base, m),
        Some(other) => return Err(yaml_err(source, format!("`{section}` must be a mapping, found {other:?}"))),
    }
    Ok(base)
}

impl TrainConfig {
    /// The thesis model and MDP with the run 1B PPO settings.
    pub fn thesis() -> Self {
        Self { sim: Config::thesis(), ppo: thesis_ppo_defaults(), train: TrainOptions::default() }
    }

    /// Parses a training config; `overrides` are `key=value` with dotted keys (`ppo.batch_size=30`,
    /// `train.n_envs=4`, `env.reward.scenario=1`, ...). A file with a `rod:` section describes the
    /// whole model; a file without one is a recipe over the thesis model, its simulator keys
    /// written over the thesis config. Everything is validated.
    pub fn from_yaml(text: &str, source: &str, overrides: &[String]) -> Result<Self, RlError> {
        crate::config::check_yaml_limits(text, source)?;
        for o in overrides {
            crate::config::check_yaml_limits(o, "--set")?;
        }
        let mut root: Value = serde_norway::from_str(text).map_err(|e| yaml_err(source, e))?;
        if root.is_null() {
            root = Value::Mapping(Mapping::new());
        }
        let map = root.as_mapping_mut().ok_or_else(|| yaml_err(source, "the config must be a mapping"))?;
        let mut ppo = map.remove("ppo");
        let mut train = map.remove("train");
        let mut sim_overrides = Vec::new();
        for o in overrides {
            // `ppo.x=v` and `train.x=v` go to those sections; everything else is the simulator's.
            let (target, prefix) = match o.split_once('.').map(|(section, _)| section) {
                Some("ppo") => (&mut ppo, "ppo."),
                Some("train") => (&mut train, "train."),
                _ => {
                    sim_overrides.push(o.clone());
                    continue;
                }
            };
            let t = target.get_or_insert_with(|| Value::Mapping(Mapping::new()));
            crate::config::set_dotted(t, &o[prefix.len()..], prefix).map_err(|m| yaml_err(source, m))?;
        }
        // A file with a `rod:` section describes the whole model; one without is a recipe over
        // the thesis model (e.g. `env: {observation: {forces: true}}`): its keys are written over
        // the thesis config, section by section.
        let sim_root = if map.contains_key("rod") {
            root
        } else {
            let mut base = serde_norway::to_value(Config::thesis()).expect("a Config serialises");
            overlay(&mut base, root);
            base
        };
        let sim_text = serde_norway::to_string(&sim_root).map_err(|e| yaml_err(source, e))?;
        let sim = Config::from_yaml_with_overrides(&sim_text, source, &sim_overrides)?;
        let ppo: PpoConfig = serde_norway::from_value(merged(&thesis_ppo_defaults(), ppo, "ppo", source)?)
            .map_err(|e| yaml_err(source, format!("ppo: {e}")))?;
        ppo.validate()?;
        let train: TrainOptions = serde_norway::from_value(merged(&TrainOptions::default(), train, "train", source)?)
            .map_err(|e| yaml_err(source, format!("train: {e}")))?;
        if !(1..=MAX_ENVS).contains(&train.n_envs) || train.n_envs * ppo.n_steps > crate::rl::ppo::MAX_ROLLOUT {
            return Err(RlError::Config {
                field: "train.n_envs".into(),
                value: train.n_envs.to_string(),
                allowed: format!(
                    "an integer in 1..={MAX_ENVS} with n_envs x ppo.n_steps <= {} (the rollout buffer; n_steps = {})",
                    crate::rl::ppo::MAX_ROLLOUT,
                    ppo.n_steps
                ),
            });
        }
        train.imitation.validate()?;
        let four = sim.actuation.layout()?.angles_deg.len() == 4;
        if train.imitation.demonstrations > 0 && !four {
            return Err(RlError::config("train.imitation.demonstrations", train.imitation.demonstrations, "0 unless the actuation has the thesis' 4 actuators"));
        }
        if train.imitation.rounds > 0 && (sim.env.target.mode != crate::env::TargetMode::Sampled || !four) {
            return Err(RlError::config(
                "train.imitation.rounds",
                train.imitation.rounds,
                "0 unless env.target.mode is sampled with the thesis' 4 actuators (the expert is the pool's lattice vector)",
            ));
        }
        if train.moving_envs > 0 {
            if train.moving_envs > train.n_envs || sim.env.target.mode != crate::env::TargetMode::Sampled {
                return Err(RlError::config("train.moving_envs", train.moving_envs, &format!("an integer in 0..=train.n_envs ({}) with env.target.mode: sampled", train.n_envs)));
            }
            if train.imitation.rounds > 0 && !sim.env.observation.goal_lattice {
                return Err(RlError::config("train.moving_envs", train.moving_envs, "0 with imitation rounds unless env.observation.goal_lattice is true (the moving-target expert)"));
            }
        }
        let name = train.imitation.expert.name();
        if sim.env.residual && train.imitation.rounds > 0 && train.imitation.expert != super::imitation::Expert::Encoder {
            return Err(RlError::config("train.imitation.expert", name, "encoder with env.residual (the residual's expert is the encoder's: action 0)"));
        }
        if train.imitation.expert.uses_encoder() {
            if !sim.env.observation.goal_lattice {
                return Err(RlError::config("train.imitation.expert", name, "drawn unless env.observation.goal_lattice is true (the encoder's vector is the goal encoding's)"));
            }
            if train.imitation.demonstrations > 0 {
                return Err(RlError::config("train.imitation.demonstrations", train.imitation.demonstrations, &format!("0 with train.imitation.expert: {name} (a demonstration plays its drawn vector)")));
            }
        }
        Ok(Self { sim, ppo, train })
    }

    pub fn load(path: impl AsRef<Path>, overrides: &[String]) -> Result<Self, RlError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| RlError::io(path, e))?;
        Self::from_yaml(&text, &path.display().to_string(), overrides)
    }

    /// The whole config as YAML (simulator sections, then `ppo:` and `train:`).
    pub fn to_yaml(&self) -> String {
        let mut root: Value = serde_norway::to_value(&self.sim).expect("a Config serialises");
        let m = root.as_mapping_mut().unwrap();
        m.insert("ppo".into(), serde_norway::to_value(&self.ppo).expect("PpoConfig serialises"));
        m.insert("train".into(), serde_norway::to_value(&self.train).expect("TrainOptions serialises"));
        serde_norway::to_string(&root).expect("YAML value serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The goal recipe loads; `train.moving_envs` is refused beyond `n_envs`, and with imitation
    /// rounds but no goal encoding (no expert on a moving target), naming the field.
    #[test]
    fn goal_recipe_loads_and_moving_envs_are_checked() {
        let text = include_str!("../../../configs/goal_reaching.yaml");
        let t = TrainConfig::from_yaml(text, "goal_reaching.yaml", &[]).unwrap();
        assert_eq!((t.train.moving_envs, t.train.n_envs, t.ppo.total_timesteps), (4, 8, 0));
        assert!(t.sim.env.observation.goal_lattice);
        for (set, needle) in [(&["train.moving_envs=9"][..], "train.n_envs (8)"), (&["env.observation.goal_lattice=false", "env.observation.goal_lead=0"][..], "goal_lattice is true")] {
            let sets: Vec<String> = set.iter().map(|s| s.to_string()).collect();
            let e = TrainConfig::from_yaml(text, "g", &sets).unwrap_err().to_string();
            assert!(e.contains("train.moving_envs") && e.contains(needle), "{set:?}: {e}");
        }
    }

    /// `train.imitation.expert: encoder` and `nudge` (the goal recipe's) need the goal encoding
    /// and no demonstrations, `nudge` also no `env.residual`, each refusal naming its field;
    /// `drawn` (the default) is not written to a config (checkpoints embedding the default keep
    /// their bytes).
    #[test]
    fn the_encoder_experts_are_checked_and_serialised_only_when_set() {
        use super::super::imitation::Expert;
        let text = include_str!("../../../configs/goal_reaching.yaml");
        let sets = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        for (name, expert) in [("encoder", Expert::Encoder), ("nudge", Expert::Nudge)] {
            let set = format!("train.imitation.expert={name}");
            let ok = TrainConfig::from_yaml(text, "g", &sets(&[&set])).unwrap();
            assert_eq!(ok.train.imitation.expert, expert);
            assert!(serde_norway::to_string(&ok.train).unwrap().contains(&format!("expert: {name}")));
            let e = TrainConfig::from_yaml(text, "g", &sets(&[&set, "train.imitation.demonstrations=10"])).unwrap_err().to_string();
            assert!(e.contains("train.imitation.demonstrations") && e.contains(&format!("expert: {name}")), "{e}");
            let e = TrainConfig::from_yaml(text, "g", &sets(&[&set, "env.observation.goal_lattice=false", "env.observation.goal_lead=0", "train.moving_envs=0"])).unwrap_err().to_string();
            assert!(e.contains("train.imitation.expert") && e.contains("goal_lattice"), "{e}");
        }
        let e = TrainConfig::from_yaml(text, "g", &sets(&["train.imitation.expert=nudge", "env.residual=true"])).unwrap_err().to_string();
        assert!(e.contains("train.imitation.expert") && e.contains("nudge") && e.contains("env.residual"), "{e}");
        let drawn = TrainConfig::from_yaml(text, "g", &sets(&["train.imitation.expert=drawn", "train.imitation.demonstrations=10"])).unwrap();
        let yaml = serde_norway::to_string(&drawn.train).unwrap();
        assert!(!yaml.contains("expert"), "{yaml}");
    }

    /// A training file without `rod:` is a recipe over the thesis model; with one it is the whole model.
    #[test]
    fn a_recipe_file_is_written_over_the_thesis_model() {
        let t = TrainConfig::from_yaml("env:\n  observation:\n    forces: true\nppo:\n  ent_coef: 0.01\n", "r", &[]).unwrap();
        let mut expect = Config::thesis();
        expect.env.observation.forces = true;
        assert_eq!(t.sim, expect);
        assert_eq!(t.ppo.ent_coef, 0.01);
        assert_eq!(t.ppo.n_steps, thesis_ppo_defaults().n_steps, "ppo keys the file leaves out keep their defaults");
        let e = TrainConfig::from_yaml("rod:\n  length: 0.2\n", "r", &[]).unwrap_err().to_string();
        assert!(e.contains("missing field"), "a whole-model file must be whole: {e}");
        let e = TrainConfig::from_yaml("env:\n  observation:\n    colour: 1\n", "r", &[]).unwrap_err().to_string();
        assert!(e.contains("unknown field `colour`"), "{e}");
    }
}
