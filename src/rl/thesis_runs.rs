//! The seven PPO runs of the thesis (DESIGN.md section 5) and their training configs.

use super::error::RlError;
use super::train::TrainConfig;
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

impl ThesisRun {
    /// The training config of this run with `seed`, for `episodes` episodes (the thesis'
    /// count unless given): the thesis model, n_steps 60, one environment, final checkpoint only.
    pub fn train_config(&self, seed: u64, episodes: Option<u64>) -> Result<TrainConfig, RlError> {
        let t = self.target;
        let overrides = vec![
            format!("env.reward.scenario={}", self.scenario),
            format!("env.target.position=[{}, {}, {}]", t[0], t[1], t[2]),
            format!("ppo.batch_size={}", self.batch),
            format!("ppo.total_timesteps={}", episodes.unwrap_or(self.episodes) * 60),
            format!("ppo.seed={seed}"),
            "train.checkpoint_every=0".to_string(),
        ];
        TrainConfig::from_yaml(&Config::thesis().to_yaml(), "thesis", &overrides)
    }
}
