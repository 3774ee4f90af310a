//! The seven PPO runs of the thesis (docs/training.md, "PPO") and their training configs.

use crate::rl::error::RlError;
use super::train_config::TrainConfig;
use crate::config::Config;

/// One thesis run: reward scenario, target, minibatch size, episodes and the thesis' numbers.
#[derive(Clone, Copy, Debug)]
pub struct ThesisRun {
    pub name: &'static str,
    pub scenario: u8,
    pub target: [f64; 3],
    pub batch: usize,
    pub episodes: u64,
    pub thesis_tip_mm: f64,
    pub thesis_return: Option<f64>,
    pub thesis_mean_return: f64,
}

/// Reward-design target (runs 1-3), m.
pub const TARGET_A: [f64; 3] = [0.0, -0.0836, 0.0462];
/// Mini-batch target (runs 1B-4), m.
pub const TARGET_B: [f64; 3] = [0.0592, 0.0, 0.0783];

pub const THESIS_RUNS: [ThesisRun; 7] = [
    ThesisRun { name: "1", scenario: 1, target: TARGET_A, batch: 60, episodes: 500, thesis_tip_mm: 2.03, thesis_return: Some(-2.31), thesis_mean_return: -2.46 },
    ThesisRun { name: "2", scenario: 2, target: TARGET_A, batch: 60, episodes: 500, thesis_tip_mm: 18.0, thesis_return: Some(-2.55), thesis_mean_return: -2.58 },
    ThesisRun { name: "3", scenario: 3, target: TARGET_A, batch: 60, episodes: 500, thesis_tip_mm: 6.0, thesis_return: Some(-1.82), thesis_mean_return: -2.22 },
    ThesisRun { name: "1B", scenario: 3, target: TARGET_B, batch: 60, episodes: 1500, thesis_tip_mm: 5.6, thesis_return: Some(-1.22), thesis_mean_return: -1.30 },
    ThesisRun { name: "2B", scenario: 3, target: TARGET_B, batch: 30, episodes: 1500, thesis_tip_mm: 9.0, thesis_return: Some(-1.11), thesis_mean_return: -1.20 },
    ThesisRun { name: "3B", scenario: 3, target: TARGET_B, batch: 20, episodes: 1500, thesis_tip_mm: 6.0, thesis_return: Some(-1.04), thesis_mean_return: -1.22 },
    ThesisRun { name: "4", scenario: 3, target: TARGET_B, batch: 15, episodes: 6000, thesis_tip_mm: 0.3, thesis_return: None, thesis_mean_return: -1.13 },
];

/// The run called `name` ("1", "2", "3", "1B", "2B", "3B", "4").
pub fn thesis_run(name: &str) -> Option<ThesisRun> {
    THESIS_RUNS.iter().copied().find(|r| r.name.eq_ignore_ascii_case(name))
}

/// How a thesis run is trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recipe {
    /// Like for like: Stable-Baselines3's defaults with the thesis' n_steps and batch size.
    Thesis,
    /// softrod's tuned recipe, `configs/ppo_tuned.yaml` (the thesis' settings plus its switches).
    Tuned,
}

/// The tuned recipe's file, compiled in so the library and the command line use the same one.
pub const TUNED_RECIPE_YAML: &str = include_str!("../../../configs/ppo_tuned.yaml");

impl Recipe {
    pub fn name(self) -> &'static str {
        match self {
            Recipe::Thesis => "thesis",
            Recipe::Tuned => "tuned",
        }
    }
}

impl ThesisRun {
    /// The training config of this run with `seed`, for `episodes` episodes (the thesis'
    /// count unless given): the thesis model, n_steps 60, one environment, final checkpoint only.
    pub fn train_config(&self, seed: u64, episodes: Option<u64>) -> Result<TrainConfig, RlError> {
        self.train_config_with(Recipe::Thesis, seed, episodes)
    }

    /// As [`ThesisRun::train_config`] with the given recipe.
    pub fn train_config_with(&self, recipe: Recipe, seed: u64, episodes: Option<u64>) -> Result<TrainConfig, RlError> {
        let t = self.target;
        let mut overrides = vec![
            format!("env.reward.scenario={}", self.scenario),
            format!("env.target.position=[{}, {}, {}]", t[0], t[1], t[2]),
            format!("ppo.batch_size={}", self.batch),
            format!("ppo.total_timesteps={}", episodes.unwrap_or(self.episodes) * 60),
            format!("ppo.seed={seed}"),
            "train.checkpoint_every=0".to_string(),
        ];
        match recipe {
            Recipe::Thesis => TrainConfig::from_yaml(&Config::thesis().to_yaml(), recipe.name(), &overrides),
            Recipe::Tuned => {
                // The recipe file is read as `softrod train --config` reads it; its own keys win over
                // the run's (it sets its batch size: 60 over run 4's 15), so those run keys are dropped.
                let source = "configs/ppo_tuned.yaml";
                let file: serde_norway::Value = serde_norway::from_str(TUNED_RECIPE_YAML)
                    .map_err(|e| RlError::Softrod(crate::error::Error::Yaml { source: source.into(), message: e.to_string() }))?;
                overrides.retain(|o| !sets_key(&file, o.split('=').next().unwrap_or("")));
                TrainConfig::from_yaml(TUNED_RECIPE_YAML, source, &overrides)
            }
        }
    }
}

/// `root` (a YAML mapping) has a value at the dotted `key`.
fn sets_key(root: &serde_norway::Value, key: &str) -> bool {
    let mut node = root;
    for part in key.split('.') {
        match node.get(part) {
            Some(v) => node = v,
            None => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tuned recipe parses, keeps the run's MDP and applies every key of its file.
    #[test]
    fn tuned_recipe_applies_its_file() {
        let run = thesis_run("4").unwrap();
        let tuned = run.train_config_with(Recipe::Tuned, 3, Some(100)).unwrap();
        let thesis = run.train_config(3, Some(100)).unwrap();
        let mut observed = tuned.sim.clone();
        assert!(observed.env.observation.forces && observed.env.observation.time && !thesis.sim.env.observation.forces);
        observed.env.observation = thesis.sim.env.observation.clone();
        assert_eq!(observed, thesis.sim, "the recipe changes the learner and what it observes, not the dynamics, reward or target");
        assert!(tuned.ppo.normalize_observations && !thesis.ppo.normalize_observations);
        assert_eq!((tuned.ppo.ent_coef, thesis.ppo.ent_coef), (0.01, 0.0));
        assert_eq!((tuned.train.n_envs, tuned.ppo.batch_size), (4, 60), "the recipe's keys win over the run's");
        assert_eq!(tuned.ppo.seed, 3);
        assert_eq!(tuned.ppo.total_timesteps, 6000);
        let file: serde_norway::Value = serde_norway::from_str(TUNED_RECIPE_YAML).unwrap();
        assert!(sets_key(&file, "ppo.batch_size") && sets_key(&file, "env.observation.forces") && !sets_key(&file, "ppo.seed"));
    }
}
